"""Engineering constraints of the mount design: static sag, powertrain modes, mass, packaging.

Static model (a modelling choice, stated here once)
---------------------------------------------------
The powertrain is a rigid body with the three DOFs (x_p, y_p, γ) on its
mounts, the sprung mass (frame) held. Each mount is an axial spring of
stiffness k_i = A_i·E/h_i along e_i, E = E0 (static) or Re E(ω) (storage
modulus at a frequency); the mounts' own mass (≈ 0.06 kg each in the preset)
is neglected. The swing arm is left out: it is a pin-jointed two-force link
whose other end, the rear axle, has no horizontal restraint but the link itself
(MODEL.md section 2), so it carries no static force and adds no static
stiffness. The 3×3 stiffness is

    K = Σ_i k_i g_i g_iᵀ,   g_i = (e_x, e_y, a_i e_y − b_i e_x),

with (a_i, b_i) the powertrain attachment point from its centre of mass, and
the mass matrix M = diag(m_p, m_p, I_p).

- Static sag: K d = (0, −m_p g, 0); the sag at a powertrain point (a, b) is
  −(d_y + a d_γ) [m], positive downward (the centre of mass by default).
- Rigid-body modes of the powertrain on its mounts: K φ = ω² M φ.

Mode bounds as smooth constraints
---------------------------------
All modes lie at or above ω_min exactly when B = M^(−½) K M^(−½)/ω_min² − I is
positive semi-definite (below ω_max: B = I − M^(−½) K M^(−½)/ω_max²). The NLP
states this exactly and smoothly with an auxiliary lower-triangular factor,

    B(x) − L Lᵀ = 0,   L lower triangular (6 extra variables, free),

since a real symmetric matrix is PSD exactly when it has such a (Cholesky)
factor. Unlike the leading principal minors (whose non-negativity does not
imply PSD on the boundary) or the invariants tr B, Σ minors, det B ≥ 0
(exact, but their gradients vanish when two modes meet at a bound, which is
where a comfort optimum puts them), the factor form keeps regular gradients
when several modes coalesce at the bound. :func:`mode_invariants` gives the
invariants for checks.

With ``modulus="storage"`` the stiffness at a bound uses Re E(ω_bound): the
undamped modal frequencies with the frequency-dependent storage modulus solve
det(K(ω) − ω² M) = 0, and because Re E grows far slower than ω² (as ω^0.3 for
the preset), λ_j(ω) − ω² changes sign once, so the test at ω_bound is exact.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg

from .material import complex_modulus
from .objectives import BandPeak, GraphContext, Metric, NumericParameters
from .params import ParameterError

__all__ = [
    "GRAVITY",
    "powertrain_stiffness",
    "static_deflection",
    "mode_frequencies",
    "mode_invariants",
    "StaticSag",
    "MountMass",
    "ParameterCombination",
    "ParameterExpression",
    "Constraint",
    "ModeBounds",
    "ReportEntry",
    "at_most",
    "at_least",
    "not_worse_than",
]

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""


def _lib(*xs: Any) -> Any:
    return ca if any(isinstance(x, (ca.MX, ca.SX, ca.DM)) for x in xs) else math


def _mount_stiffness(P: Any, name: str, modulus: str, f_hz: float | None) -> Any:
    pre = f"mounts.{name}."
    D, h = P[pre + "D"], P[pre + "h"]
    if modulus == "static":
        E = P[pre + "material.E0"]
    elif modulus == "storage":
        if f_hz is None or not f_hz > 0:
            raise ParameterError("modulus='storage' needs a frequency f_hz > 0 [Hz].")
        mat = [P[pre + "material." + k] for k in ("E0", "E_alpha", "E_beta", "tau",
                                                  "alpha", "beta")]
        E = complex_modulus(*mat, 2.0 * math.pi * f_hz)[0]
    else:
        raise ParameterError(f"modulus must be 'static' or 'storage'; got {modulus!r}.")
    return math.pi / 4.0 * D * D * E / h


def powertrain_stiffness(P: Any, mounts: Sequence[str], modulus: str = "static",
                         f_hz: float | None = None) -> list[list[Any]]:
    """3×3 stiffness of the powertrain (x_p, y_p, γ) on its mounts, frame held.

    Parameters
    ----------
    P : GraphContext or NumericParameters
        Parameter entries by name (MX or float).
    mounts : sequence of str
        Mount names.
    modulus : {"static", "storage"}
        E0, or the storage modulus Re E(2π f_hz).
    f_hz : float, optional
        Frequency of the storage modulus [Hz].

    Returns
    -------
    list of lists
        K [N/m, N/rad, N m/rad], entries MX or float.
    """
    K: list[list[Any]] = [[0.0] * 3 for _ in range(3)]
    for name in mounts:
        pre = f"mounts.{name}."
        lib = _lib(P[pre + "angle"])
        ex, ey = lib.cos(P[pre + "angle"]), lib.sin(P[pre + "angle"])
        a, b = P[pre + "on_powertrain.x"], P[pre + "on_powertrain.y"]
        g = (ex, ey, a * ey - b * ex)
        k = _mount_stiffness(P, name, modulus, f_hz)
        for i in range(3):
            for j in range(3):
                K[i][j] = K[i][j] + k * g[i] * g[j]
    return K


def _det3(K: list[list[Any]]) -> Any:
    return (K[0][0] * (K[1][1] * K[2][2] - K[1][2] * K[2][1])
            - K[0][1] * (K[1][0] * K[2][2] - K[1][2] * K[2][0])
            + K[0][2] * (K[1][0] * K[2][1] - K[1][1] * K[2][0]))


def _solve3(K: list[list[Any]], r: Sequence[Any]) -> list[Any]:
    """K x = r by Cramer's rule (floats or MX scalars; K non-singular)."""
    det = _det3(K)
    out = []
    for c in range(3):
        Kc = [[r[i] if j == c else K[i][j] for j in range(3)] for i in range(3)]
        out.append(_det3(Kc) / det)
    return out


def static_deflection(P: Any, mounts: Sequence[str], gravity: float = GRAVITY) -> list[Any]:
    """Static displacement (d_x [m], d_y [m], d_γ [rad]) of the powertrain under m_p·g."""
    K = powertrain_stiffness(P, mounts, "static")
    return _solve3(K, (0.0, -P["m_p"] * gravity, 0.0))


def _scaled_stiffness(P: Any, mounts: Sequence[str], modulus: str,
                      f_hz: float | None) -> list[list[Any]]:
    """M^(−½) K M^(−½) [1/s²]."""
    K = powertrain_stiffness(P, mounts, modulus, f_hz)
    lib = _lib(P["m_p"], P["I_p"])
    s = (1.0 / lib.sqrt(P["m_p"]), 1.0 / lib.sqrt(P["m_p"]), 1.0 / lib.sqrt(P["I_p"]))
    return [[s[i] * K[i][j] * s[j] for j in range(3)] for i in range(3)]


_TRIL = ((0, 0), (1, 0), (1, 1), (2, 0), (2, 1), (2, 2))


def _mode_matrix(P: Any, mounts: Sequence[str], f_bound: float, side: str,
                 modulus: str) -> list[list[Any]]:
    """B of the module docstring for one bound (PSD iff the bound holds)."""
    if side not in ("min", "max"):
        raise ParameterError(f"side must be 'min' or 'max'; got {side!r}.")
    w2 = (2.0 * math.pi * f_bound) ** 2
    A = _scaled_stiffness(P, mounts, modulus, f_bound)
    sign = 1.0 if side == "min" else -1.0
    return [[sign * (A[i][j] / w2 - (1.0 if i == j else 0.0)) for j in range(3)]
            for i in range(3)]


def mode_invariants(P: Any, mounts: Sequence[str], f_bound: float, side: str,
                    modulus: str = "storage") -> list[Any]:
    """(tr B, Σ principal 2×2 minors, det B): all >= 0 iff every mode is on the right side.

    Parameters
    ----------
    f_bound : float
        The bound [Hz], > 0.
    side : {"min", "max"}
        ``"min"``: every mode >= f_bound; ``"max"``: every mode <= f_bound.
    """
    B = _mode_matrix(P, mounts, f_bound, side, modulus)
    e1 = B[0][0] + B[1][1] + B[2][2]
    e2 = (B[0][0] * B[1][1] - B[0][1] * B[1][0] + B[0][0] * B[2][2] - B[0][2] * B[2][0]
          + B[1][1] * B[2][2] - B[1][2] * B[2][1])
    return [e1, e2, _det3(B)]


def mode_frequencies(model_or_names: Any, p: Any, modulus: str = "static",
                     iterations: int = 60, rtol: float = 1e-12) -> np.ndarray:
    """Rigid-body mode frequencies [Hz] of the powertrain on its mounts, ascending.

    Parameters
    ----------
    model_or_names : PlanarModel or sequence of str
        A model (for its parameter names) or the parameter names.
    p : array_like
        Numeric flat parameter vector.
    modulus : {"static", "storage"}
        ``"storage"`` solves f = eig(K(Re E(2πf)), M) by fixed-point iteration
        for each mode.
    """
    names = getattr(model_or_names, "parameter_names", model_or_names)
    P = NumericParameters(names, p)
    M = np.diag([P["m_p"], P["m_p"], P["I_p"]])

    def eig(modulus_: str, f: float | None) -> np.ndarray:
        K = np.array(powertrain_stiffness(P, P.mount_names, modulus_, f), dtype=float)
        return np.sqrt(np.maximum(scipy.linalg.eigh(K, M, eigvals_only=True), 0.0)) / (2 * np.pi)

    f0 = eig("static", None)
    if modulus == "static":
        return f0
    out = []
    for j in range(3):
        f = f0[j]
        for _ in range(iterations):
            f_new = eig("storage", f)[j]
            if abs(f_new - f) <= rtol * f:
                f = f_new
                break
            f = f_new
        out.append(f)
    return np.array(out)


# --------------------------------------------------------------------------- metrics


@dataclass(frozen=True)
class ParameterMetric(Metric):
    """A metric that is a closed-form function ``_value(P)`` of the named parameters.

    ``P[name]`` is an MX entry of the NLP's parameter vector in :meth:`symbolic`
    and a float in :meth:`numeric`: one expression serves both.
    """

    def _value(self, P: Any) -> Any:
        raise NotImplementedError

    def symbolic(self, ctx: GraphContext) -> Any:
        return self._value(ctx)

    def numeric(self, model: Any, p: np.ndarray) -> float:
        return float(self._value(NumericParameters(model.parameter_names, p)))


@dataclass(frozen=True)
class StaticSag(ParameterMetric):
    """Static sag of the powertrain on its mounts under its weight [m] (module docstring).

    Parameters
    ----------
    point : (float, float)
        Powertrain point (a, b) from its centre of mass [m] where the vertical
        deflection is measured; default the centre of mass.
    gravity : float
        [m/s²].
    """

    point: tuple[float, float] = (0.0, 0.0)
    gravity: float = GRAVITY
    name: str = "static_sag"
    unit: str = "m"

    def _value(self, P: Any) -> Any:
        d = static_deflection(P, P.mount_names, self.gravity)
        return -(d[1] + self.point[0] * d[2])


@dataclass(frozen=True)
class MountMass(ParameterMetric):
    """Total mass ρ·(πD²/4)·h of the mounts [kg] (all, or the named ones)."""

    mounts: tuple[str, ...] | None = None
    name: str = "mount_mass"
    unit: str = "kg"

    def _value(self, P: Any) -> Any:
        total = 0.0
        for m in (self.mounts or P.mount_names):
            pre = f"mounts.{m}."
            total = total + P[pre + "material.rho"] * math.pi / 4 * P[pre + "D"] ** 2 * P[pre + "h"]
        return total


@dataclass(frozen=True)
class ParameterCombination(ParameterMetric):
    """Σ c_j·p_j over named parameters: packaging bounds such as a mount spacing.

    Example: ``ParameterCombination({"mounts.front_vertical.on_powertrain.x": 1.0,
    "mounts.rear_vertical.on_powertrain.x": -1.0}, name="vertical_spacing")``.
    """

    coefficients: Mapping[str, float] | tuple[tuple[str, float], ...] = ()
    name: str = "parameter_combination"
    unit: str = ""

    def __post_init__(self) -> None:
        items = tuple(dict(self.coefficients).items())
        if not items:
            raise ParameterError("ParameterCombination: coefficients must name at least one "
                                 "parameter.")
        object.__setattr__(self, "coefficients", items)

    def _value(self, P: Any) -> Any:
        total = 0.0
        for path, c in self.coefficients:
            try:
                total = total + float(c) * P[path]
            except KeyError:
                raise ParameterError(f"{self.name}: unknown parameter path {path!r}.") from None
        return total


@dataclass(frozen=True)
class ParameterExpression(ParameterMetric):
    """A user metric ``function(P)`` of the parameters, P[name] an MX or a float.

    Write the function with operators and ``casadi`` functions (``ca.sqrt``
    works on floats too), e.g. ``lambda P: P["mounts.front_vertical.D"] /
    P["mounts.front_vertical.h"]``.
    """

    function: Callable[[Any], Any] = lambda P: 0.0  # noqa: E731
    name: str = "expression"
    unit: str = ""

    def _value(self, P: Any) -> Any:
        return self.function(P)


# --------------------------------------------------------------------------- constraints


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
        Any metric; a :class:`~mountopt.objectives.BandPeak` gives one row per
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
        for b in (self.lower, self.upper):
            if b is not None and not math.isfinite(float(b)):
                raise ParameterError(f"Constraint {self.label!r}: bounds must be finite; got "
                                     f"{b!r} (omit a side instead of passing inf).")
        if self.lower is not None and self.upper is not None and self.lower > self.upper:
            raise ParameterError(f"Constraint {self.label!r}: lower {self.lower!r} > upper "
                                 f"{self.upper!r}.")
        if isinstance(self.metric, BandPeak) and self.lower is not None:
            raise ParameterError(f"Constraint {self.label!r}: a band peak admits only an "
                                 "upper bound.")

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
        lo, hi = self.bounds(baseline)
        s = self.scale(baseline)
        if isinstance(self.metric, BandPeak):
            f = self.metric.grid_parameter(ctx, grid_key)
            e = self.metric.samples(ctx, f) / s**2
            n = self.metric.n_frequencies
            return (e, np.full(n, -np.inf), np.full(n, (hi / s) ** 2),
                    [f"{self.label}[{i}]" for i in range(n)])
        e = self.metric.symbolic(ctx) / s
        return (e, np.array([-np.inf if lo is None else lo / s]),
                np.array([np.inf if hi is None else hi / s]), [self.label])

    def numeric_rows(self, model: Any, p: np.ndarray, baseline: float,
                     grid: np.ndarray | None = None, aux: Any = None) -> np.ndarray:
        s = self.scale(baseline)
        if isinstance(self.metric, BandPeak):
            return self.metric.numeric_samples(model, p, self.metric.grid if grid is None
                                               else grid) / s**2
        return np.array([self.metric.numeric(model, p) / s])

    def report(self, model: Any, p: np.ndarray, baseline: float,
               grid: np.ndarray | None = None) -> list[ReportEntry]:
        lo, hi = self.bounds(baseline)
        if isinstance(self.metric, BandPeak):
            v = self.metric.numeric(model, p, grid)
        else:
            v = self.metric.numeric(model, p)
        return [ReportEntry(self.label, float(v), lo, hi, self.metric.unit)]


@dataclass(frozen=True)
class ModeBounds:
    """Every rigid-body mode of the powertrain on its mounts within [f_min, f_max].

    Parameters
    ----------
    f_min, f_max : float, optional
        Bounds [Hz]: e.g. above the sprung bounce, and below the wheel-hop
        modes / the motor's lowest excitation order.
    modulus : {"storage", "static"}
        Mount stiffness at the bound frequency (storage modulus) or static.
    name : str
    """

    f_min: float | None = None
    f_max: float | None = None
    modulus: str = "storage"
    name: str = "powertrain_modes"

    def __post_init__(self) -> None:
        if self.f_min is None and self.f_max is None:
            raise ParameterError("ModeBounds: give f_min or f_max [Hz].")
        for b in (self.f_min, self.f_max):
            if b is not None and not (math.isfinite(b) and b > 0):
                raise ParameterError(f"ModeBounds: bounds must be finite and > 0 Hz; got {b!r}.")
        if self.f_min is not None and self.f_max is not None and self.f_min >= self.f_max:
            raise ParameterError(f"ModeBounds: f_min {self.f_min} Hz must be < f_max "
                                 f"{self.f_max} Hz.")
        if self.modulus not in ("storage", "static"):
            raise ParameterError(f"ModeBounds: modulus must be 'storage' or 'static'; got "
                                 f"{self.modulus!r}.")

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
                for i, j in _TRIL]

    def aux_start(self, model: Any, p: np.ndarray) -> np.ndarray:
        """Start values of the factors: Cholesky of B projected onto the PSD cone."""
        P = NumericParameters(model.parameter_names, p)
        out = []
        for side, b in self._sides():
            B = np.array(_mode_matrix(P, P.mount_names, b, side, self.modulus), dtype=float)
            w, V = np.linalg.eigh(0.5 * (B + B.T))
            Bp = (V * np.maximum(w, 1e-3)) @ V.T
            L = np.linalg.cholesky(Bp)
            out += [L[i, j] for i, j in _TRIL]
        return np.array(out)

    def _residual(self, P: Any, aux: Any) -> list[Any]:
        out = []
        for k, (side, b) in enumerate(self._sides()):
            B = _mode_matrix(P, P.mount_names, b, side, self.modulus)
            L = [[0.0] * 3 for _ in range(3)]
            for m, (i, j) in enumerate(_TRIL):
                L[i][j] = aux[6 * k + m]
            for i, j in _TRIL:
                llt = sum(L[i][q] * L[j][q] for q in range(3))
                out.append(B[i][j] - llt)
        return out

    def rows(self, ctx: GraphContext, baseline: float, grid_key: str,
             aux: Any = None) -> tuple[Any, np.ndarray, np.ndarray, list[str]]:
        names = [f"{self.name}.{side}.B{i}{j}" for side, _ in self._sides() for i, j in _TRIL]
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


def at_most(metric: Metric, upper: float, name: str | None = None) -> Constraint:
    """metric <= upper [metric unit]."""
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
