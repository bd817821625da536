"""The one metric family: :class:`Metric`, its graph context and the band peak.

A *metric* is a scalar quantity of a design that can be an objective or a
constraint of :func:`mountopt.design.solve.solve`. Each metric has two
evaluations that share nothing but :class:`~mountopt.physics.model.PlanarModel`:

``symbolic(ctx)``
    A CasADi MX expression of the parameter vector held by a
    :class:`GraphContext` (the graph IPOPT differentiates). It calls the
    mapped model Function ``model.frf(n)`` with the MX parameter vector.
``numeric(model, p)``
    A float through :meth:`PlanarModel.frequency_response` and the numpy
    paths of :mod:`mountopt.metrics.comfort` (the independent re-evaluation used for
    the before/after tables, the fine-grid verification and the KKT check).

The peak over a band is not smooth; :class:`BandPeak` metrics expose the
squared samples on their grid, and the optimiser turns them into the
epigraph form (objective) or into one row per frequency (constraint). The
grid of a band peak is an NLP *parameter* (``ctx.parameter``), so the
optimiser can move grid points onto peaks without rebuilding the graph.

All quantities SI; frequencies in Hz.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import NonFiniteError, ParameterError
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.parameters import NumericParameters

__all__ = [
    "GraphContext",
    "NumericParameters",
    "Metric",
    "BandPeak",
    "PeakCheck",
    "local_maxima",
    "refined_grid",
]


class GraphContext:
    """The symbolic side of the metrics: the model graph at an MX parameter vector.

    Parameters
    ----------
    model : PlanarModel
        Gives ``frf(n)`` and the parameter names.
    p : casadi.MX
        The full flat parameter vector (n_p × 1), design entries symbolic.

    Notes
    -----
    Run-time inputs stay NLP *parameters*, never numbers baked into the graph:
    the grid of a band peak (:meth:`parameter`), the forward speed of a metric
    (:meth:`speed`) and the excitation weights u (registered by
    :meth:`response`). The optimiser collects them in ``nlp_parameters``
    and sets their values at solve time, so one built (and compiled) NLP serves
    every speed. The speed and the excitation of a metric are registered under
    the current :meth:`scope` (one per objective term or constraint), so two
    metrics never share a run-time value by accident.

    Calls of the mapped model are cached by (frequencies, speed, excitation), so
    a metric that asks twice for the same response makes one call.
    """

    def __init__(self, model: PlanarModel, p: ca.MX) -> None:
        self.model = model
        self.p = p
        self.names = list(model.parameter_names)
        self._idx = {n: i for i, n in enumerate(self.names)}
        self._calls: dict[Any, dict[str, ca.MX]] = {}
        self._scope = ""
        self.nlp_parameters: dict[str, tuple[ca.MX, np.ndarray]] = {}

    def __getitem__(self, name: str) -> ca.MX:
        return self.p[self._idx[name]]

    @property
    def mount_names(self) -> list[str]:
        return list(self.model.mounts)

    @contextmanager
    def scope(self, key: str) -> Iterator[GraphContext]:
        """Register the run-time parameters of the metrics built inside under ``key``.

        ``ctx.speed(...)`` then registers ``"speed.<key>"`` (without a scope:
        ``"speed"``); the optimiser uses one scope per objective term and
        constraint.
        """
        outer, self._scope = self._scope, str(key)
        try:
            yield self
        finally:
            self._scope = outer

    def scoped_name(self, name: str) -> str:
        """``name`` qualified by the current scope (``"speed.objective0.peak_force"``)."""
        return f"{name}.{self._scope}" if self._scope else name

    def parameter(self, name: str, value: Any) -> ca.MX:
        """An NLP parameter (a symbol whose value is set at solve time), registered once."""
        value = np.atleast_1d(np.asarray(value, dtype=float))
        if name not in self.nlp_parameters:
            sym = ca.MX.sym(name, *((value.shape[0], 1) if value.ndim == 1 else value.shape))
            self.nlp_parameters[name] = (sym, value)
        return self.nlp_parameters[name][0]

    def speed(self, value: Any) -> ca.MX:
        """The forward speed(s) V [m/s] of the metric being built, as an NLP parameter.

        ``value`` (a number or one number per speed) is the default value;
        the column symbol ``"speed.<scope>"`` is returned. Raises
        ParameterError if the scope already holds a speed of another size.
        """
        v = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
        if v.size == 0 or np.any(~np.isfinite(v) | (v <= 0)):
            raise ParameterError(f"speed must be finite and > 0 m/s; got {value!r}.")
        name = self.scoped_name("speed")
        if name in self.nlp_parameters and self.nlp_parameters[name][1].size != v.size:
            raise ParameterError(f"GraphContext: scope {self._scope!r} already has a speed of "
                                 f"{self.nlp_parameters[name][1].size} value(s); one metric "
                                 "per scope.")
        return self.parameter(name, v)

    def excitation(self, excitation: str) -> ca.MX:
        """The excitation weights u (4 × 1) of a named excitation, as an NLP parameter
        ``"excitation.<scope>"`` (``"excitation.<scope>.<name>"`` for a second
        excitation in one scope)."""
        u = PlanarModel.excitation_vector(excitation)
        name = self.scoped_name("excitation")
        if name in self.nlp_parameters and not np.array_equal(self.nlp_parameters[name][1], u):
            name = f"{name}.{excitation}"
        return self.parameter(name, u)

    def response(self, f: Any, speed: Any, excitation: str) -> dict[str, ca.MX]:
        """Outputs of ``model.frf(n)`` at frequencies ``f`` (numbers or a 1×n / n×1 MX).

        ``speed`` is a scalar MX (an entry of :meth:`speed`) or a number (then
        registered as the scope's speed parameter); the excitation weights are
        the NLP parameter of :meth:`excitation`. Numeric grids are cached by
        their values, symbolic ones (and speeds) by their node.
        """
        if not isinstance(speed, ca.MX):
            speed = self.speed(speed)
        if speed.numel() != 1:
            raise ParameterError(f"GraphContext.response: speed must be one value; got "
                                 f"{speed.numel()}.")
        u = self.excitation(excitation)
        if isinstance(f, ca.MX):
            n = int(f.numel())
            fk = ("sym", f.__hash__())
            frow = ca.reshape(f, 1, n)
        else:
            fa = np.asarray(f, dtype=float).ravel()
            n = fa.size
            fk = ("num", fa.tobytes())
            frow = ca.DM(fa[None, :])
        k = (fk, speed.__hash__(), u.__hash__())
        if k not in self._calls:
            out = self.model.frf(n)(self.p, frow, speed, u)
            self._calls[k] = dict(zip(self.model.frf_1.name_out(), out))
        return self._calls[k]

    def parameter_column(self) -> tuple[ca.MX, np.ndarray]:
        """(q, q0): every registered NLP parameter stacked in one column, and its defaults.

        ``ca.Function("J", [p, q], [J])`` called with ``q0`` evaluates an expression
        of this context outside an NLP (band-peak grids, speeds and excitation
        weights at the metrics' own values).
        """
        syms = [s for s, _ in self.nlp_parameters.values()]
        vals = [np.ravel(v) for _, v in self.nlp_parameters.values()]
        q = ca.vertcat(*syms) if syms else ca.MX(0, 1)
        return q, (np.concatenate(vals) if vals else np.zeros(0))


class Metric:
    """A scalar design metric (see the module docstring).

    Subclasses set :attr:`name`, :attr:`unit` and implement :meth:`symbolic`
    and :meth:`numeric`. :meth:`fine` re-evaluates on a grid twice as fine
    (metrics without a grid return :meth:`numeric`).
    """

    name: str = "metric"
    unit: str = ""

    def symbolic(self, ctx: GraphContext) -> Any:
        """CasADi expression of the metric at ``ctx.p``."""
        raise NotImplementedError

    def numeric(self, model: PlanarModel, p: np.ndarray) -> float:
        """The metric's value at the numeric parameter vector ``p``."""
        raise NotImplementedError

    def fine(self, model: PlanarModel, p: np.ndarray, factor: int = 2) -> float:
        """The value on a grid ``factor`` times as fine (no grid: :meth:`numeric`)."""
        return self.numeric(model, p)

    def at_speed(self, speed: float) -> Metric:
        """This metric with every forward speed set to ``speed`` [m/s] (the same
        number of speeds, so the same graph). Metrics without a speed: itself.

        A metric that registers its speed with :meth:`GraphContext.speed` implements
        it, so that ``solve(..., fixed={"speed": V})`` moves the graph (the NLP
        parameter ``"speed.<scope>"``) and the numbers together; one that keeps its
        own speed (returns itself) keeps its parameter too."""
        return self

    def label(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name

    def finite(self, value: Any, model: PlanarModel, p: np.ndarray) -> float:
        """``value`` as a float, or NonFiniteError naming the metric and the parameters."""
        v = float(value)
        if not math.isfinite(v):
            raise NonFiniteError(f"{self.name}: the value is {v!r} with "
                                 f"{model.describe_changes(np.asarray(p, dtype=float))}.")
        return v

    def curve(self, model: PlanarModel, p: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, str, str] | None:
        """(f [Hz], y, y-label, x-scale) to plot before/after; None for a scalar metric."""
        return None


def refined_grid(f: np.ndarray, factor: int, log: bool) -> np.ndarray:
    """A grid ``factor`` times as fine that contains every point of ``f``."""
    if factor < 1 or int(factor) != factor:
        raise ParameterError(f"refinement factor must be an integer >= 1; got {factor!r}.")
    u = np.log(f) if log else f
    t = np.linspace(0.0, 1.0, int(factor) + 1)[:-1]
    fine = (u[:-1, None] + (u[1:] - u[:-1])[:, None] * t[None, :]).ravel()
    fine = np.append(fine, u[-1])
    return np.exp(fine) if log else fine


def local_maxima(y: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of a sampled curve, end points included."""
    y = np.asarray(y, dtype=float)
    if y.size < 3:
        return np.array([int(np.argmax(y))])
    left = np.r_[True, y[1:] >= y[:-1]]
    right = np.r_[y[:-1] >= y[1:], True]
    return np.flatnonzero(left & right)


@dataclass(frozen=True)
class PeakCheck:
    """How well a band-peak grid resolves the maximum (all values in the metric's unit).

    Attributes
    ----------
    grid_peak : float
        Max over the optimisation grid (what the epigraph sees).
    fine_peak : float
        Max over the grid ``factor`` times as fine.
    refined_peak : float
        Max after a bounded scalar search around every local maximum of the
        fine grid (the continuous band maximum to the search's tolerance).
    peak_frequencies : numpy.ndarray
        Frequencies [Hz] of the refined local maxima that exceed the grid
        peak, highest first (the points to add to the grid).
    f_peak : float
        Frequency [Hz] of ``refined_peak``.
    """

    grid_peak: float
    fine_peak: float
    refined_peak: float
    f_peak: float
    peak_frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def excess(self) -> float:
        """Relative excess of the continuous maximum over the grid maximum."""
        return self.refined_peak / self.grid_peak - 1.0 if self.grid_peak > 0 else math.inf


class BandPeak(Metric):
    """Max over a frequency band of a sampled non-negative quantity.

    Subclasses implement :meth:`samples` (symbolic squared magnitudes on a
    grid) and :meth:`numeric_samples`. The metric value is
    ``sqrt(max samples)``.
    """

    band: tuple[float, float]
    n_frequencies: int
    spacing: str

    @property
    def grid(self) -> np.ndarray:
        lo, hi = self.band
        if self.spacing == "log":
            return np.geomspace(lo, hi, self.n_frequencies)
        return np.linspace(lo, hi, self.n_frequencies)

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        """Squared magnitudes (column, one per frequency of ``f``)."""
        raise NotImplementedError

    def numeric_samples(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        """Squared magnitudes at the frequencies ``f`` [Hz], numerically."""
        raise NotImplementedError

    def grid_parameter(self, ctx: GraphContext, key: str) -> ca.MX:
        """The grid as an NLP parameter called ``key``."""
        return ctx.parameter(key, self.grid)

    def symbolic(self, ctx: GraphContext) -> Any:
        return ca.sqrt(ca.mmax(self.samples(ctx, self.grid)))

    def numeric(self, model: PlanarModel, p: np.ndarray, f: np.ndarray | None = None) -> float:
        f = self.grid if f is None else f
        return self.finite(math.sqrt(max(float(np.max(self.numeric_samples(model, p, f))), 0.0)),
                           model, p)

    def fine(self, model: PlanarModel, p: np.ndarray, factor: int = 2) -> float:
        return self.numeric(model, p, refined_grid(self.grid, factor, self.spacing == "log"))

    def check(self, model: PlanarModel, p: np.ndarray, grid: np.ndarray | None = None,
              factor: int = 2, xtol_hz: float = 1e-3) -> PeakCheck:
        """Compare the grid maximum with the fine grid and a local search around its maxima.

        Parameters
        ----------
        grid : numpy.ndarray, optional
            The optimisation grid [Hz] (default :attr:`grid`; the optimiser
            passes its refined grid).
        factor : int
            Refinement of the fine grid.
        xtol_hz : float
            Frequency tolerance of the local search [Hz].
        """
        from scipy.optimize import minimize_scalar

        grid = self.grid if grid is None else np.sort(np.asarray(grid, dtype=float))
        gp = self.numeric(model, p, grid)
        fine = refined_grid(grid, factor, self.spacing == "log")
        s = self.numeric_samples(model, p, fine)
        fp = math.sqrt(float(np.max(s)))
        lo, hi = self.band
        found = []
        for i in local_maxima(s):
            a, b = fine[max(i - 1, 0)], fine[min(i + 1, fine.size - 1)]
            if b <= a:
                continue
            res = minimize_scalar(lambda x: -float(self.numeric_samples(model, p,
                                                                        np.array([x]))[0]),
                                  bounds=(max(a, lo), min(b, hi)), method="bounded",
                                  options={"xatol": xtol_hz})
            cand = [(s[i], fine[i]), (-res.fun, float(res.x))]
            val, fx = max(cand)
            found.append((math.sqrt(max(val, 0.0)), fx))
        found.sort(reverse=True)
        rp, fpk = found[0] if found else (fp, float(fine[int(np.argmax(s))]))
        rp = max(rp, fp)
        over = np.array([fx for v, fx in found if v > gp])
        return PeakCheck(grid_peak=gp, fine_peak=fp, refined_peak=rp, f_peak=fpk,
                         peak_frequencies=over)
