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

The peak over a band (or a run-up, or a time window) is not smooth;
:class:`SampledPeak` metrics expose the squared samples on their grid, and
the optimiser turns them into the epigraph form (objective) or into one row
per sample (constraint). The grid is an NLP *parameter* (``ctx.parameter``),
so the optimiser can move grid points onto peaks without rebuilding the
graph. One small subclass per axis names it and its unit: :class:`BandPeak`
(frequency [Hz]), :class:`SpeedPeak` (motor speed [rpm]), :class:`TimePeak`
(time [s]), :class:`IndexPeak` (a few exact samples).

All quantities SI; frequencies in Hz.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from mountopt.errors import NonFiniteError, ParameterError
from mountopt.physics.model import PlanarModel

DESIGN_SPEED = 20.0
"""Forward speed [m/s] of the design metrics by default (force, ride, responses, fits)."""

__all__ = ["DESIGN_SPEED",
    "GraphContext",
    "Metric",
    "SampledPeak",
    "BandPeak",
    "SpeedPeak",
    "TimePeak",
    "IndexPeak",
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
        self.derived: dict[str, tuple[str, Callable[[np.ndarray], np.ndarray]]] = {}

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

    def parameter_name(self, sym: Any) -> str | None:
        """The name of the registered NLP parameter ``sym`` (None: not one, e.g. numbers)."""
        if not isinstance(sym, ca.MX) or not sym.is_symbolic():
            return None
        return next((k for k, (s, _) in self.nlp_parameters.items()
                     if ca.is_equal(s, sym, 0)), None)

    def derived_parameter(self, name: str, source: str,
                          fn: Callable[[np.ndarray], np.ndarray]) -> ca.MX:
        """An NLP parameter (a column) whose value is ``fn`` of the value of the parameter
        ``source``: whatever sets ``source`` (a moved band-peak grid) sets it too
        (:meth:`mountopt.design.nlp.NLP.param_vector`), so a graph can take a function of
        a grid that is constant during a solve as a number instead of computing it in
        every evaluation."""
        if name not in self.nlp_parameters:
            self.derived[name] = (source, fn)
            self.parameter(name, np.ravel(fn(self.nlp_parameters[source][1])))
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

    def event_response(self, f: np.ndarray, speed: float, excitation: str = "road",
                       outputs: tuple[str, ...] | None = None) -> dict[str, ca.MX]:
        """Outputs of ``model.frf(n)`` at the numeric frequencies ``f`` [Hz] and the constant
        speed ``speed`` [m/s] of a road event (constants of the graph, not run-time
        parameters: they fix the event's record), one call for every metric of the graph
        that asks for the same (frequencies, speed, excitation), whatever its scope.

        The transients of the four mounts through one pothole then share one response
        and its derivatives (the same numbers as four calls, bit for bit). The excitation
        weights are the unscoped NLP parameter ``"excitation.event.<excitation>"``;
        ``outputs`` names the outputs the caller reads (default all): a call computes only
        them (:meth:`~mountopt.physics.model.PlanarModel.frf_outputs`), and callers that
        name the same share it.
        """
        fa = np.asarray(f, dtype=float).ravel()
        v = float(speed)
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"speed must be finite and > 0 m/s; got {speed!r}.")
        k = ("event", fa.tobytes(), v, excitation, None if outputs is None else tuple(outputs))
        if k not in self._calls:
            u = self.parameter(f"excitation.event.{excitation}",
                               PlanarModel.excitation_vector(excitation))
            fn = (self.model.frf(fa.size) if outputs is None
                  else self.model.frf_outputs(fa.size, tuple(outputs)))
            out = fn(self.p, ca.DM(fa[None, :]), ca.MX(v), u)
            self._calls[k] = dict(zip(fn.name_out(), out))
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
    """How well a sampled peak's grid resolves the maximum (values in the metric's unit).

    Attributes
    ----------
    grid_peak : float
        Max over the optimisation grid (what the epigraph sees).
    fine_peak : float
        Max over the grid ``factor`` times as fine.
    refined_peak : float
        Max after a bounded scalar search around every local maximum of the
        fine grid (the continuous maximum to the search's tolerance).
    at : float
        Where ``refined_peak`` lies on the metric's axis [``unit``].
    unit : str
        The unit of the axis (``"Hz"``, ``"rpm"``, ``"s"``).
    f_peak : float
        The frequency [Hz] of ``refined_peak``: ``at`` on a frequency axis, the
        order frequency on a motor-speed axis, NaN on a time axis.
    points : numpy.ndarray
        Grid coordinates of the refined local maxima that exceed the grid
        peak, highest first (the points to add to the grid).
    label : str
        Where ``refined_peak`` lies, in words (:meth:`SampledPeak.point_label`):
        ``"1234.5 Hz"``, ``"order 2 at 3000 rpm (100.0 Hz)"``, ``"c_xy"``; empty
        for a check read from an archive written before labels.
    """

    grid_peak: float
    fine_peak: float
    refined_peak: float
    at: float
    unit: str = "Hz"
    f_peak: float = math.nan
    points: np.ndarray = field(default_factory=lambda: np.zeros(0))
    label: str = ""

    @property
    def where(self) -> str:
        """:attr:`label`, or ``at`` with its unit when there is none."""
        return self.label or f"{self.at:.6g} {self.unit}".strip()

    @property
    def excess(self) -> float:
        """Relative excess of the continuous maximum over the grid maximum."""
        return self.refined_peak / self.grid_peak - 1.0 if self.grid_peak > 0 else math.inf

    @property
    def peak_frequencies(self) -> np.ndarray:
        """The former name of :attr:`points` (grid coordinates, not always in Hz)."""
        return self.points


class SampledPeak(Metric):
    """Max over a sampled axis of a non-negative quantity: the one peak the optimiser knows.

    The value is ``sqrt(max samples)``. The optimiser takes it in epigraph
    form (objective) or as one row per sample (constraint) on the grid
    :meth:`sample_grid`, held as an NLP parameter (:meth:`grid_parameter`), so
    it can move grid points onto missed peaks without rebuilding the graph; it
    verifies the peak with :meth:`check`: the grid maximum against a grid
    :meth:`refine_grid` times as fine and a bounded local search around every
    maximum in each of :meth:`search_intervals`. A subclass per axis names it
    (:attr:`axis`, :attr:`axis_unit`): :class:`BandPeak` (frequency [Hz]),
    :class:`SpeedPeak` (motor speed [rpm]), :class:`TimePeak` (time [s]).

    A metric implements :meth:`sample_grid`, :meth:`samples` and
    :meth:`numeric_samples`; its axis class gives :meth:`refine_grid` and
    :meth:`search_intervals`.
    """

    axis: ClassVar[str] = ""
    """The name of the sampled axis."""
    axis_unit: ClassVar[str] = ""
    """The unit of the grid's coordinates."""
    search_tol: ClassVar[float] = 1e-3
    """Tolerance of the local search [axis unit]."""
    pointwise: ClassVar[bool] = False
    """Whether sample i of :meth:`samples` depends on grid point i alone, by one expression
    for every point (then the optimiser differentiates each row on its own, in reverse:
    :mod:`mountopt.design.jacobian`)."""
    stretchwise: ClassVar[bool] = False
    """Whether sample i depends on grid point i alone within each stretch of
    :meth:`point_samples` (by one expression per stretch), so that a working set of rows,
    :meth:`working_counts` of them in each stretch, gives the same rows."""

    def sample_grid(self, model: PlanarModel) -> np.ndarray:
        """The default grid [axis unit] on ``model`` (its size is the number of rows)."""
        raise NotImplementedError

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        """Squared magnitudes (column, one per point of the grid ``f``)."""
        raise NotImplementedError

    def point_samples(self, ctx: GraphContext, n: int | None = None
                      ) -> list[tuple[slice, Any]]:
        """Stretches of the grid on which sample i depends on grid point i alone, by one
        expression: ``[(rows, sample)]`` with ``sample(f1)`` the squared magnitude at the
        one point ``f1`` (a 1×1 MX) of ``rows`` (empty: the samples are not pointwise).
        The optimiser differentiates such rows one at a time, in reverse
        (:mod:`mountopt.design.jacobian`). ``n``: on a grid of that many points (a
        working set of rows); default the metric's grid. Default: the whole grid if
        :attr:`pointwise`."""
        if not self.pointwise:
            return []
        n = int(np.size(self.sample_grid(ctx.model))) if n is None else int(n)
        return [(slice(0, n), lambda f1: self.samples(ctx, f1))]

    def check_working_rows(self) -> None:
        """Validate the metric's ``working_rows`` (if it has one): an integer >= 8 or None
        (ParameterError naming the metric)."""
        rows = getattr(self, "working_rows", None)
        if rows is not None and (isinstance(rows, bool)
                                 or not isinstance(rows, (int, np.integer)) or rows < 8):
            raise ParameterError(f"{type(self).__name__}: working_rows must be an integer "
                                 f">= 8 (rows of the epigraph at a time) or None (every grid "
                                 f"point); got {rows!r}.")

    def working_counts(self, model: PlanarModel, m: int) -> np.ndarray:
        """Grid points of each stretch of :meth:`point_samples` on a working set of ``m``
        rows (:mod:`mountopt.design.working_set`); default one stretch, ``[m]``."""
        return np.array([int(m)])

    def numeric_samples(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        """Squared magnitudes at the grid points ``f``, numerically."""
        raise NotImplementedError

    def refine_grid(self, model: PlanarModel, grid: np.ndarray, factor: int) -> np.ndarray:
        """A grid ``factor`` times as fine that contains every point of ``grid``."""
        return refined_grid(grid, factor, False)

    def point_sample(self, model: PlanarModel, p: np.ndarray, k: int
                     ) -> Callable[[float], float]:
        """``z -> `` the squared magnitude at the one point z of search interval ``k``
        (:meth:`search_intervals`) at ``p``: what :meth:`check`'s local search evaluates,
        a point at a time. Default :meth:`numeric_samples` of ``[z]``; a metric may give
        a leaner route to the same numbers."""
        return lambda z: float(self.numeric_samples(model, p, np.array([z]))[0])

    def search_intervals(self, model: PlanarModel, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        """(indices into ``fine``, lower and upper bound, tolerance) of each stretch of
        the axis in which :meth:`check` searches around the local maxima."""
        raise NotImplementedError

    def peak_frequency(self, model: PlanarModel, x: float) -> float:
        """The frequency [Hz] at the grid coordinate ``x`` (NaN: the axis has none)."""
        return math.nan

    def point_label(self, model: PlanarModel, x: float) -> str:
        """The grid coordinate ``x`` in words, with its unit (for reports)."""
        return f"{x:.6g} {self.axis_unit}".strip()

    def movable(self, model: PlanarModel, grid: np.ndarray,
                found: list[tuple[float, float, int]]) -> list[float]:
        """The coordinates of ``found`` = [(value, coordinate, interval)] that the grid can
        take (default all)."""
        return [x for _, x, _ in found]

    def grid_parameter(self, ctx: GraphContext, key: str) -> ca.MX:
        """The grid as an NLP parameter called ``key``."""
        return ctx.parameter(key, self.sample_grid(ctx.model))

    def symbolic(self, ctx: GraphContext) -> Any:
        return ca.sqrt(ca.mmax(self.samples(ctx, self.sample_grid(ctx.model))))

    def numeric(self, model: PlanarModel, p: np.ndarray, f: np.ndarray | None = None) -> float:
        f = self.sample_grid(model) if f is None else f
        return self.finite(math.sqrt(max(float(np.max(self.numeric_samples(model, p, f))), 0.0)),
                           model, p)

    def fine(self, model: PlanarModel, p: np.ndarray, factor: int = 2) -> float:
        return self.numeric(model, p, self.refine_grid(model, self.sample_grid(model), factor))

    def check(self, model: PlanarModel, p: np.ndarray, grid: np.ndarray | None = None,
              factor: int = 2, xtol: float | None = None) -> PeakCheck:
        """Compare the grid maximum with the fine grid and a local search around its maxima.

        Parameters
        ----------
        grid : numpy.ndarray, optional
            The optimisation grid [axis unit] (default :meth:`sample_grid`; the
            optimiser passes its refined grid).
        factor : int
            Refinement of the fine grid.
        xtol : float, optional
            Tolerance of the local search [axis unit] (default that of each
            search interval).
        """
        from scipy.optimize import minimize_scalar

        grid = (self.sample_grid(model) if grid is None
                else np.sort(np.asarray(grid, dtype=float)))
        fine = self.refine_grid(model, grid, factor)
        s = self.numeric_samples(model, p, fine)
        gp = self._grid_peak(model, p, grid, fine, s)
        fp = math.sqrt(max(float(np.max(s)), 0.0))
        found = []
        for k, (idx, lo, hi, tol) in enumerate(self.search_intervals(model, fine)):
            sample = None
            for i in idx[local_maxima(s[idx])]:
                a, b = fine[max(i - 1, idx[0])], fine[min(i + 1, idx[-1])]
                best = (float(s[i]), float(fine[i]))
                if b > a:
                    sample = sample or self.point_sample(model, p, k)
                    res = minimize_scalar(
                        lambda z, sample=sample: -sample(z),
                        bounds=(max(a, lo), min(b, hi)), method="bounded",
                        options={"xatol": tol if xtol is None else xtol})
                    best = max(best, (-float(res.fun), float(res.x)))
                found.append((math.sqrt(max(best[0], 0.0)), best[1], k))
        found.sort(reverse=True)
        rp, at = (found[0][0], found[0][1]) if found else (fp, float(fine[int(np.argmax(s))]))
        over = self.movable(model, grid, [f for f in found if f[0] > gp])
        return PeakCheck(grid_peak=gp, fine_peak=fp, refined_peak=max(rp, fp), at=at,
                         unit=self.axis_unit, f_peak=self.peak_frequency(model, at),
                         points=np.array(over), label=self.point_label(model, at))

    def _grid_peak(self, model: PlanarModel, p: np.ndarray, grid: np.ndarray,
                   fine: np.ndarray, s: np.ndarray) -> float:
        """:meth:`numeric` on ``grid``, from the samples ``s`` on ``fine`` when the fine
        grid holds every grid point and a sample depends on its own point alone
        (:attr:`pointwise`, :attr:`stretchwise`): the same numbers, evaluated once."""
        if (self.pointwise or self.stretchwise) and type(self).numeric is SampledPeak.numeric:
            order = np.argsort(fine, kind="stable")
            at = order[np.minimum(np.searchsorted(fine[order], grid), fine.size - 1)]
            if np.array_equal(fine[at], grid):
                return self.finite(math.sqrt(max(float(np.max(s[at])), 0.0)), model, p)
        return self.numeric(model, p, grid)


class BandPeak(SampledPeak):
    """Max over a frequency band [Hz] of a sampled non-negative quantity.

    Subclasses implement :meth:`samples` (symbolic squared magnitudes on a
    frequency grid) and :meth:`numeric_samples`; the grid is ``n_frequencies``
    points over ``band``, ``spacing`` linear or log.
    """

    axis: ClassVar[str] = "frequency"
    axis_unit: ClassVar[str] = "Hz"
    search_tol: ClassVar[float] = 1e-3

    band: tuple[float, float]
    n_frequencies: int
    spacing: str

    @property
    def grid(self) -> np.ndarray:
        """The frequency grid [Hz]."""
        lo, hi = self.band
        if self.spacing == "log":
            return np.geomspace(lo, hi, self.n_frequencies)
        return np.linspace(lo, hi, self.n_frequencies)

    def sample_grid(self, model: PlanarModel) -> np.ndarray:
        return self.grid

    def refine_grid(self, model: PlanarModel, grid: np.ndarray, factor: int) -> np.ndarray:
        return refined_grid(grid, factor, self.spacing == "log")

    def search_intervals(self, model: PlanarModel, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        return [(np.arange(fine.size), *self.band, self.search_tol)]

    def peak_frequency(self, model: PlanarModel, x: float) -> float:
        return float(x)

    def point_label(self, model: PlanarModel, x: float) -> str:
        return f"{x:.1f} Hz"


class SpeedPeak(SampledPeak):
    """Max over the motor speed [rpm] of a run-up (grid coordinates in rpm; a metric
    may lay several stretches of speed side by side,
    :class:`~mountopt.metrics.order_force.OrderForce`)."""

    axis: ClassVar[str] = "motor speed"
    axis_unit: ClassVar[str] = "rpm"


class TimePeak(SampledPeak):
    """Max over time [s] of a sampled non-negative quantity (a grid over a window
    [0, T) of a record)."""

    axis: ClassVar[str] = "time"
    axis_unit: ClassVar[str] = "s"
    search_tol: ClassVar[float] = 1e-6

    def time_range(self, model: PlanarModel) -> tuple[float, float]:
        """The first and the last time [s] a search may reach."""
        raise NotImplementedError

    def search_intervals(self, model: PlanarModel, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        return [(np.arange(fine.size), *self.time_range(model), self.search_tol)]


class IndexPeak(SampledPeak):
    """Max over a few discrete samples whose grid only indexes them (e.g. the coupling
    coefficients of :class:`~mountopt.metrics.decoupling.Decoupling`): exact, there is
    nothing between the samples to refine or search."""

    axis: ClassVar[str] = "index"
    axis_unit: ClassVar[str] = ""

    def refine_grid(self, model: PlanarModel, grid: np.ndarray, factor: int) -> np.ndarray:
        return grid

    def search_intervals(self, model: PlanarModel, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        return []

    def point_label(self, model: PlanarModel, x: float) -> str:
        return f"sample {int(round(x))}"
