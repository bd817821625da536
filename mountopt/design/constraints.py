"""Constraints of a design problem: bounds on metrics and the mount-system mode window.

:class:`Constraint` bounds any :class:`~mountopt.metrics.base.Metric` (absolute
or relative to the baseline design); :class:`MountSystemModeBounds` keeps the
mount-system modes (the rigid-body modes of the powertrain on its mounts with
the frame held, :mod:`mountopt.physics.statics`) inside a window.
``at_most``, ``at_least`` and ``not_worse_than`` build them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.mode_window import LOWER_TRIANGLE, mode_matrix
from mountopt.errors import ParameterError
from mountopt.metrics.base import GraphContext, Metric, SampledPeak
from mountopt.modal.mount_system import mode_frequencies
from mountopt.vehicle.parameter_vector import NumericParameters
from mountopt.vehicle.validation import check_real

__all__ = ["Constraint", "MountSystemModeBounds", "ReportEntry", "at_most", "at_least",
           "not_worse_than"]



@dataclass(frozen=True)
class ReportEntry:
    """A constraint's value against its bounds, in the metric's units."""

    name: str
    value: float
    lower: float | None
    upper: float | None
    unit: str

    @property
    def violation(self) -> float:
        v = 0.0
        if self.lower is not None:
            v = max(v, self.lower - self.value)
        if self.upper is not None:
            v = max(v, self.value - self.upper)
        return v


@dataclass(frozen=True)
class Constraint:
    """lower <= metric <= upper (an ε-constraint when the metric could be an objective).

    Parameters
    ----------
    metric : Metric
        Any metric; a :class:`~mountopt.metrics.base.SampledPeak` gives one row per
        grid frequency (|F(f_i)|² <= upper²) and admits only an upper bound.
    lower, upper : float, optional
        Bounds in the metric's unit, or, with ``relative=True``, as multiples
        of the metric's value at the baseline vehicle.
    relative : bool
        Bounds relative to the baseline (``upper=1.05``: at most 5 % worse).
    name : str, optional
        Defaults to the metric's name.
    """

    metric: Metric
    lower: float | None = None
    upper: float | None = None
    relative: bool = False
    name: str | None = None

    def __post_init__(self) -> None:
        if self.lower is None and self.upper is None:
            raise ParameterError(f"Constraint {self.label!r}: give a lower or an upper bound.")
        if not isinstance(self.metric, Metric):
            raise ParameterError(f"Constraint: metric must be a Metric; got {self.metric!r}.")
        for side in ("lower", "upper"):
            b = getattr(self, side)
            if b is not None:
                object.__setattr__(self, side, check_real(
                    f"Constraint {self.label!r}: {side} (omit a side instead of passing inf)",
                    b, self.metric.unit))
        if self.lower is not None and self.upper is not None and self.lower > self.upper:
            raise ParameterError(f"Constraint {self.label!r}: lower {self.lower!r} > upper "
                                 f"{self.upper!r}.")
        if isinstance(self.metric, SampledPeak) and self.lower is not None:
            raise ParameterError(f"Constraint {self.label!r}: a band peak admits only an "
                                 "upper bound.")
        hook = getattr(self.metric, "check_bounds", None)   # a metric's own bound range
        if hook is not None:
            hook(self.lower, self.upper, self.relative)

    @property
    def label(self) -> str:
        return self.name or self.metric.name

    def bounds(self, baseline: float) -> tuple[float | None, float | None]:
        """Absolute bounds [metric unit]."""
        f = baseline if self.relative else 1.0
        return (None if self.lower is None else self.lower * f,
                None if self.upper is None else self.upper * f)

    def scale(self, baseline: float) -> float:
        """Row scale: the baseline value (or the largest bound if it is zero)."""
        lo, hi = self.bounds(baseline)
        cands = [abs(baseline)] + [abs(b) for b in (lo, hi) if b is not None]
        s = abs(baseline) if abs(baseline) > 0 else max(cands)
        return s if s > 0 else 1.0

    n_aux = 0

    def baseline(self, model: Any, p0: np.ndarray) -> float:
        return float(self.metric.numeric(model, p0))

    def rows(self, ctx: GraphContext, baseline: float, grid_key: str,
             aux: Any = None) -> tuple[Any, np.ndarray, np.ndarray, list[str]]:
        """(expression column, lower, upper, row names) of the scaled rows."""
        s = self.scale(baseline)
        if isinstance(self.metric, SampledPeak):
            f = self.metric.grid_parameter(ctx, grid_key)
            e = self.metric.samples(ctx, f) / s**2
        else:
            e = self.metric.symbolic(ctx) / s
        return (e, *self.row_bounds(ctx.model, baseline))

    def row_bounds(self, model: Any, baseline: float
                   ) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """(lower, upper, row names) of the scaled rows of :meth:`rows`, without their
        expressions."""
        lo, hi = self.bounds(baseline)
        s = self.scale(baseline)
        if isinstance(self.metric, SampledPeak):
            n = int(np.size(self.metric.sample_grid(model)))
            return (np.full(n, -np.inf), np.full(n, (hi / s) ** 2),
                    [f"{self.label}[{i}]" for i in range(n)])
        return (np.array([-np.inf if lo is None else lo / s]),
                np.array([np.inf if hi is None else hi / s]), [self.label])

    def numeric_rows(self, model: Any, p: np.ndarray, baseline: float,
                     grid: np.ndarray | None = None, aux: Any = None) -> np.ndarray:
        s = self.scale(baseline)
        if isinstance(self.metric, SampledPeak):
            f = self.metric.sample_grid(model) if grid is None else grid
            return self.metric.numeric_samples(model, p, f) / s**2
        return np.array([self.metric.numeric(model, p) / s])

    def report(self, model: Any, p: np.ndarray, baseline: float,
               grid: np.ndarray | None = None, value: float | None = None
               ) -> list[ReportEntry]:
        """The constraint's entry at ``p``; ``value``: its metric's value there, when the
        caller has it (``metric.numeric(model, p[, grid])``)."""
        lo, hi = self.bounds(baseline)
        if value is not None:
            v = value
        elif isinstance(self.metric, SampledPeak):
            v = self.metric.numeric(model, p, grid)
        else:
            v = self.metric.numeric(model, p)
        return [ReportEntry(self.label, float(v), lo, hi, self.metric.unit)]


@dataclass(frozen=True)
class MountSystemModeBounds:
    """Every mount-system mode within [f_min, f_max]: the powertrain on its mounts, frame held.

    The bounded modes are the three rigid-body modes (fore-aft, bounce, pitch)
    of the powertrain alone on its mounts, with the frame (sprung mass) held,
    the swing arm, suspensions and tyres left out and the mounts massless
    springs A·E/h (:mod:`mountopt.physics.statics`): the usual "mount-system
    modes" of powertrain mounting. They are NOT the modes of the whole vehicle
    that :func:`mountopt.modal.solver.modes` lists (whose ``"powertrain x"``,
    ``"powertrain y"`` and ``"powertrain pitch"`` modes move the frame and the
    swing arm too and lie elsewhere: 9.2, 12.9 and 14.3 Hz for the preset
    against 9.8, 9.8 and 12.8 Hz held-frame). Check a design against the table
    of :func:`mountopt.modal.mount_system.mount_system_modes`, also given as
    ``modes(...).mount_system_modes``; the constraint's report reads the same
    frequencies.

    Parameters
    ----------
    f_min, f_max : float, optional
        Bounds [Hz]: e.g. above the sprung bounce, and below the wheel-hop
        modes / the motor's lowest excitation order.
    modulus : {"storage", "static"}
        Mount stiffness at each mode's own frequency (storage modulus Re E,
        exact at the bound: module docstring of the statics) or static (E0).
    name : str
    """

    f_min: float | None = None
    f_max: float | None = None
    modulus: str = "storage"
    name: str = "mount_system_modes"

    def __post_init__(self) -> None:
        if self.f_min is None and self.f_max is None:
            raise ParameterError("MountSystemModeBounds: give f_min or f_max [Hz].")
        for b in (self.f_min, self.f_max):
            if b is not None and not (math.isfinite(b) and b > 0):
                raise ParameterError(f"MountSystemModeBounds: bounds must be finite and > 0 Hz; "
                                     f"got {b!r}.")
        if self.f_min is not None and self.f_max is not None and self.f_min >= self.f_max:
            raise ParameterError(f"MountSystemModeBounds: f_min {self.f_min} Hz must be < f_max "
                                 f"{self.f_max} Hz.")
        if self.modulus not in ("storage", "static"):
            raise ParameterError(f"MountSystemModeBounds: modulus must be 'storage' or 'static'; "
                                 f"got {self.modulus!r}.")

    @property
    def label(self) -> str:
        return self.name

    def _sides(self) -> list[tuple[str, float]]:
        return [(s, b) for s, b in (("min", self.f_min), ("max", self.f_max)) if b is not None]

    def baseline(self, model: Any, p0: np.ndarray) -> float:
        return 0.0

    @property
    def n_aux(self) -> int:
        """Auxiliary NLP variables: one lower-triangular 3×3 factor per bound."""
        return 6 * len(self._sides())

    def aux_names(self) -> list[str]:
        return [f"{self.name}.{side}.L{i}{j}" for side, _ in self._sides()
                for i, j in LOWER_TRIANGLE]

    def aux_start(self, model: Any, p: np.ndarray) -> np.ndarray:
        """Start values of the factors: Cholesky of B projected onto the PSD cone."""
        P = NumericParameters(model.parameter_names, p)
        out = []
        for side, b in self._sides():
            B = np.array(mode_matrix(P, P.mount_names, b, side, self.modulus), dtype=float)
            w, V = np.linalg.eigh(0.5 * (B + B.T))
            Bp = (V * np.maximum(w, 1e-3)) @ V.T
            L = np.linalg.cholesky(Bp)
            out += [L[i, j] for i, j in LOWER_TRIANGLE]
        return np.array(out)

    def _residual(self, P: Any, aux: Any) -> list[Any]:
        out = []
        for k, (side, b) in enumerate(self._sides()):
            B = mode_matrix(P, P.mount_names, b, side, self.modulus)
            L = [[0.0] * 3 for _ in range(3)]
            for m, (i, j) in enumerate(LOWER_TRIANGLE):
                L[i][j] = aux[6 * k + m]
            for i, j in LOWER_TRIANGLE:
                llt = sum(L[i][q] * L[j][q] for q in range(3))
                out.append(B[i][j] - llt)
        return out

    def rows(self, ctx: GraphContext, baseline: float, grid_key: str,
             aux: Any = None) -> tuple[Any, np.ndarray, np.ndarray, list[str]]:
        names = [f"{self.name}.{side}.B{i}{j}" for side, _ in self._sides()
                 for i, j in LOWER_TRIANGLE]
        n = len(names)
        return ca.vertcat(*self._residual(ctx, aux)), np.zeros(n), np.zeros(n), names

    def numeric_rows(self, model: Any, p: np.ndarray, baseline: float,
                     grid: np.ndarray | None = None, aux: Any = None) -> np.ndarray:
        P = NumericParameters(model.parameter_names, p)
        return np.array(self._residual(P, np.asarray(aux, dtype=float)), dtype=float)

    def report(self, model: Any, p: np.ndarray, baseline: float,
               grid: np.ndarray | None = None) -> list[ReportEntry]:
        f = mode_frequencies(model, p, self.modulus)
        out = []
        if self.f_min is not None:
            out.append(ReportEntry(f"{self.name}.lowest", float(f[0]), self.f_min, None, "Hz"))
        if self.f_max is not None:
            out.append(ReportEntry(f"{self.name}.highest", float(f[-1]), None, self.f_max,
                                   "Hz"))
        return out


def at_most(metric: Metric, upper: float | None = None, name: str | None = None) -> Constraint:
    """metric <= upper [metric unit]; without ``upper``, the metric's own ``clearance``
    (e.g. :class:`~mountopt.metrics.transient_metrics.Excursion`)."""
    if upper is None:
        upper = getattr(metric, "clearance", None)
        if upper is None:
            raise ParameterError(f"at_most({getattr(metric, 'name', metric)!r}): give an upper "
                                 "bound (the metric has no clearance).")
    return Constraint(metric, upper=upper, name=name)


def at_least(metric: Metric, lower: float, name: str | None = None) -> Constraint:
    """metric >= lower [metric unit]."""
    return Constraint(metric, lower=lower, name=name)


def not_worse_than(metric: Metric, fraction: float = 0.0, name: str | None = None) -> Constraint:
    """metric <= (1 + fraction)·(its baseline value): 'not worse than the baseline by more
    than ``fraction``'."""
    if not (math.isfinite(fraction) and fraction > -1.0):
        raise ParameterError(f"not_worse_than: fraction must be > -1; got {fraction!r}.")
    return Constraint(metric, upper=1.0 + fraction, relative=True, name=name)
