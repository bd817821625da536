"""The numbers of one solve of a built NLP: :class:`NLPInstance`, run-time overrides.

The graph of :func:`mountopt.design.nlp.build_nlp` holds no number that can
change between solves. :func:`instance` turns overrides ``fixed={name: value}``
(non-design vehicle fields, and ``"speed"``: the forward speed of every metric)
and ``limits={label: value}`` into the numbers of one solve: the NLP parameter
values, lbg / ubg and the start point, recomputing at the overridden vehicle and
speed everything that a rebuilt problem would compute from its baseline
(relative-constraint baselines, objective scales, row scales, start values of t
and of the auxiliary variables). The NLP of a solve with overrides is then the
very NLP of the rebuilt problem, number for number, without a rebuild or a
recompile. :func:`numeric_nlp` is the numeric twin of the NLP (no MX graph),
the independent route of the KKT check.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mountopt.design.constraints import Constraint, MountSystemModeBounds
from mountopt.design.limits import (
    limit_keys,
    limit_map,
    limit_value,
    parameter_index,
    real_value,
)
from mountopt.design.nlp import NLP, build_nlp, constraint_scope, objective_scope
from mountopt.design.problem import DesignProblem
from mountopt.errors import DesignError, ParameterError
from mountopt.metrics.base import Metric, SampledPeak
from mountopt.vehicle.parameter_vector import unflatten
from mountopt.vehicle.params import Vehicle

__all__ = ["NLPInstance", "SPEED", "instance", "start_point", "numeric_nlp", "grid_key",
           "move_grid"]

_VALUES_KEPT = 64        # metric values an NLPInstance keeps (NLPInstance.metric_value)

SPEED = "speed"
"""The ``fixed=`` key of the forward speed [m/s] of every metric (a run-time NLP parameter)."""


@dataclass
class NLPInstance:
    """The numbers of one solve of a built NLP: run-time overrides applied.

    Attributes
    ----------
    fixed : dict
        Overridden parameters {name: value} [SI] (wildcards expanded).
    limits : dict
        Effective limit of every Constraint by key
        (:meth:`~mountopt.design.problem.DesignProblem.instance`).
    p0 : numpy.ndarray
        Baseline flat parameter vector with the overrides (value of NLP parameter
        ``"fixed"``).
    vehicle : Vehicle
        The overridden baseline vehicle.
    constraints : tuple
        The constraints with their effective limits (same order as the problem's).
    baselines : tuple of float
        Each constraint's metric at :attr:`vehicle` (relative bounds refer to it).
    term_scales : numpy.ndarray
        Objective scales (each term's baseline at :attr:`vehicle`; NLP parameter
        ``"objective_scale"``).
    row_scales : numpy.ndarray
        Row scale of each constraint (its baseline at :attr:`vehicle`; NLP
        parameter ``"constraint_scale"``; 1 for MountSystemModeBounds).
    fun_scale : float
        result.fun = fun_scale · (NLP objective).
    lbg, ubg : numpy.ndarray
        Row bounds.
    x0 : numpy.ndarray
        Default start point (variables' initial values; t, aux at that design).
    metrics : tuple of Metric
        The objective terms' metrics at the run-time speed (same order as the terms).
    speeds : dict
        Values of the speed NLP parameters (``"speed.<scope>"``) set by ``fixed["speed"]``
        (empty: the metrics' own speeds).
    """

    fixed: dict[str, float]
    limits: dict[str, float]
    p0: np.ndarray
    vehicle: Vehicle
    constraints: tuple[Any, ...]
    baselines: tuple[float, ...]
    term_scales: np.ndarray
    row_scales: np.ndarray
    fun_scale: float
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    metrics: tuple[Metric, ...] = ()
    speeds: dict[str, np.ndarray] = field(default_factory=dict)
    peak_memo: dict[bytes, Any] = field(default_factory=dict, repr=False, compare=False)
    """Band-peak checks already made on these numbers, by design and grids
    (:func:`~mountopt.design.report.check_peaks`: the last refinement's check is the
    report's)."""
    values: dict[tuple[Any, ...], float] = field(default_factory=dict, init=False,
                                                 repr=False, compare=False)
    """Metric values already computed on these numbers (:meth:`metric_value`; an instance
    made by ``dataclasses.replace`` starts without them)."""

    def metric(self, which: tuple[str, int]) -> Metric:
        """The metric of objective term k (``("term", k)``) or of constraint ci
        (``("constraint", ci)``, a :class:`~mountopt.design.constraints.Constraint`)."""
        kind, i = which
        return self.metrics[i] if kind == "term" else self.constraints[i].metric

    def _value_key(self, model: Any, which: tuple[str, int], p: np.ndarray,
                   grid: np.ndarray | None) -> tuple[Any, ...]:
        m = self.metric(which)
        if isinstance(m, SampledPeak):      # a band peak: the max over its grid's points
            g = m.sample_grid(model) if grid is None else grid
            return (which, np.asarray(p, dtype=float).tobytes(),
                    np.sort(np.asarray(g, dtype=float).ravel()).tobytes())
        return (which, np.asarray(p, dtype=float).tobytes(), None)

    def metric_value(self, model: Any, which: tuple[str, int], p: np.ndarray,
                     grid: np.ndarray | None = None) -> float:
        """``metric.numeric(model, p[, grid])`` of :meth:`metric` ``(which)``, computed
        once on these numbers: the build's baselines (the values at :attr:`p0`), the
        band-peak checks' grid peaks and the report's tables share them. ``grid``: a band
        peak's grid (default its own; a grid is taken as the set of its points)."""
        key = self._value_key(model, which, p, grid)
        if key not in self.values:
            m = self.metric(which)
            value = (m.numeric(model, p, grid) if isinstance(m, SampledPeak)
                     else m.numeric(model, p))
            self.remember(model, which, p, grid, value)
        return self.values[key]

    def remember(self, model: Any, which: tuple[str, int], p: np.ndarray,
                 grid: np.ndarray | None, value: float) -> None:
        """Keep ``value`` as :meth:`metric_value` ``(model, which, p, grid)`` (a value
        computed elsewhere, as that call computes it; the last 64 are kept)."""
        if len(self.values) >= _VALUES_KEPT:
            self.values.pop(next(iter(self.values)))
        self.values[self._value_key(model, which, p, grid)] = float(value)

    def parameter_values(self) -> dict[str, np.ndarray]:
        """Values of the NLP parameters ``"fixed"``, ``"objective_scale"``,
        ``"constraint_scale"`` and of the overridden speeds."""
        return {"fixed": self.p0, "objective_scale": self.term_scales,
                "constraint_scale": self.row_scales, **self.speeds}


def instance(problem: DesignProblem, fixed: Mapping[str, float] | None = None,
             limits: Mapping[str, float] | None = None) -> NLPInstance:
    """The numbers of one solve of ``problem``'s NLP with run-time overrides (no rebuild).

    Parameters
    ----------
    problem : DesignProblem
    fixed : dict, optional
        ``{parameter name: value}`` [SI] of non-design parameters
        (:meth:`DesignProblem.fixed_names`; ``*`` wildcards allowed), and
        ``"speed"``: the forward speed [m/s] of every metric that has one
        (:meth:`Metric.at_speed`; an NLP parameter, so a speed sweep builds and
        compiles once).
    limits : dict, optional
        ``{constraint label: value}``: the number given to the constraint,
        i.e. the upper bound of :func:`~mountopt.design.constraints.at_most`, the
        lower bound of ``at_least`` [metric unit]: the constraint's own
        ``upper`` / ``lower`` field. For a relative constraint that is the
        multiple r of the baseline, bound = r·baseline
        (``not_worse_than(m, 0.05)`` has r = 1.05). A two-sided constraint
        takes ``"label.lower"`` / ``"label.upper"`` (accepted for any
        constraint). :class:`~mountopt.design.constraints.MountSystemModeBounds` frequencies
        are compiled into the graph: rebuild the problem to change them.

    Raises
    ------
    DesignError
        Unknown or design-driven parameter, a speed that is not > 0 m/s, an
        unknown limit label, or a limit the constraint cannot take.
    ParameterError
        The overridden vehicle is invalid.
    """
    nlp = build_nlp(problem)
    if not fixed and not limits:
        if nlp.default is None:
            nlp.default = _assemble(problem, nlp, _Effective(
                fixed={}, given={}, p0=problem.p0, vehicle=problem.vehicle,
                cons=list(problem.constraints), bases=list(nlp.baselines),
                scales=np.array([t["scale"] for t in nlp.terms]),
                metrics=[m for _, m in problem.terms], speed=None,
                values=_build_values(problem, nlp)))
        return nlp.default
    fixed = dict(fixed or {})
    speed = _speed(fixed.pop(SPEED)) if SPEED in fixed else None
    fx, p0 = problem.fixed_vector(fixed)
    vehicle = unflatten(problem.vehicle, p0) if fx else problem.vehicle
    bad = problem.invalid_bound(p0) if fx else None
    if bad is not None:
        label, val, err = bad
        raise DesignError(f"fixed: with {fx} the vehicle is invalid at the "
                          f"bound {val!r} of {label!r}: {err}")
    metrics = [m if speed is None else m.at_speed(speed) for _, m in problem.terms]
    cons = [dataclasses.replace(c, metric=c.metric.at_speed(speed))
            if speed is not None and isinstance(c, Constraint) else c
            for c in problem.constraints]
    given = _given_limits(problem, cons, limits or {})
    model = problem.model
    changed = bool(fx) or speed is not None
    bases = [c.baseline(model, p0) if changed else nlp.baselines[ci]
             for ci, c in enumerate(cons)]
    scales = np.array([t["scale"] for t in nlp.terms])
    values = {} if changed else _build_values(problem, nlp)
    if changed:
        for k, m in enumerate(metrics):
            base = values[("term", k)] = float(m.numeric(model, p0))
            scales[k] = abs(base) if base != 0 else 1.0
        values.update({("constraint", ci): b for ci, (c, b) in enumerate(zip(cons, bases))
                       if isinstance(c, Constraint)})
    if speed is not None:
        fx[SPEED] = speed
    return _assemble(problem, nlp, _Effective(fixed=fx, given=given, p0=p0, vehicle=vehicle,
                                              cons=cons, bases=bases, scales=scales,
                                              metrics=metrics, speed=speed, values=values))


def _build_values(problem: DesignProblem, nlp: NLP) -> dict[tuple[str, int], float]:
    """The metric values at ``problem.p0`` that the build computed: each objective term's
    baseline and each Constraint's (``metric.numeric`` at p0, on its own grid)."""
    out = {("term", k): float(t["baseline"]) for k, t in enumerate(nlp.terms)}
    out.update({("constraint", ci): float(b) for ci, (c, b) in
                enumerate(zip(problem.constraints, nlp.baselines)) if isinstance(c, Constraint)})
    return out


def _speed(value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise DesignError(f"fixed: 'speed' (the forward speed of every metric) must be a "
                          f"finite number > 0 m/s; got {value!r}.")
    return v


def _given_limits(problem: DesignProblem, cons: list[Any],
                  limits: Mapping[str, float]) -> dict[tuple[int, str], float]:
    """Run-time limits by (constraint index, side), validated and applied to ``cons``."""
    lmap = limit_map(problem.constraints)
    given: dict[tuple[int, str], float] = {}
    for key, val in limits.items():
        if key not in lmap:
            mb = [c.label for c in problem.constraints if isinstance(c, MountSystemModeBounds)]
            extra = (f" MountSystemModeBounds {mb} take no run-time limits (their frequencies are "
                     "part of the graph): rebuild the problem with "
                     "dataclasses.replace(mode_bounds, f_min=...)." if mb else "")
            raise DesignError(f"limits: unknown constraint label {key!r}; labels are "
                              f"{limit_keys(problem.constraints)} (or 'label.lower' / "
                              f"'label.upper').{extra}")
        ci, side = lmap[key]
        if ci < 0:
            raise DesignError(f"limits: the label {key!r} names several constraints; give "
                              "them distinct names (name=...).")
        val = real_value("limits", key, val)
        con = cons[ci]
        if val == limit_value(con, side):
            given[(ci, side)] = val
            continue
        if isinstance(con.metric, SampledPeak) and val <= 0:
            raise DesignError(f"limits: {key!r} bounds a band peak (>= 0); its upper bound "
                              f"must be > 0; got {val!r}"
                              + (" (a multiple of the baseline)." if con.relative else "."))
        try:
            cons[ci] = dataclasses.replace(con, **{side: val})
        except ParameterError as err:
            raise DesignError(f"limits: {key!r} = {val!r} is not a valid bound: "
                              f"{err}") from None
        given[(ci, side)] = val
    return given


@dataclass(frozen=True, kw_only=True)
class _Effective:
    """The effective numbers of one solve, before they are turned into rows and scales
    (by constraint and term position, the problem's order)."""

    fixed: dict[str, float]                     # expanded fixed= overrides [SI]
    given: Mapping[tuple[int, str], float]      # run-time limits by (constraint, side)
    p0: np.ndarray                              # flat parameters with the overrides
    vehicle: Vehicle                            # the vehicle of p0
    cons: list[Any]                             # the constraints, effective limits
    bases: list[float]                          # each constraint's metric at vehicle
    scales: np.ndarray                          # objective term scales at vehicle
    metrics: list[Metric]                       # the terms' metrics at the run speed
    speed: float | None
    values: dict[tuple[str, int], float]        # metric values at p0 known (own grids)


def _assemble(problem: DesignProblem, nlp: NLP, eff: _Effective) -> NLPInstance:
    """The :class:`NLPInstance` of ``nlp`` (the built NLP of ``problem``) for the
    effective vehicle and constraints ``eff``."""
    fixed, given, p0, vehicle, cons = eff.fixed, eff.given, eff.p0, eff.vehicle, eff.cons
    bases, scales, metrics, speed = eff.bases, eff.scales, eff.metrics, eff.speed
    known = eff.values
    lbg, ubg = nlp.lbg.copy(), nlp.ubg.copy()
    row_scales = np.ones(len(cons))
    for (owner, sl) in nlp.blocks:
        if not isinstance(owner, Constraint):
            continue
        ci = parameter_index(problem.constraints, owner)
        con = cons[ci]
        s = row_scales[ci] = con.scale(bases[ci])
        lo, hi = con.bounds(bases[ci])
        if isinstance(con.metric, SampledPeak):
            ubg[sl] = (hi / s) ** 2
        else:
            lbg[sl] = -np.inf if lo is None else lo / s
            ubg[sl] = np.inf if hi is None else hi / s
    lmap = limit_map(cons)
    eff = {k: given.get(lmap[k], limit_value(cons[lmap[k][0]], lmap[k][1]))
           for k in limit_keys(cons) if lmap[k][0] >= 0}
    nz = len(problem.bound)
    z0 = np.array([float(b.var.to_scaled(b.initial)) for b in problem.bound])
    inst = NLPInstance(fixed=dict(fixed), limits=eff, p0=p0, vehicle=vehicle,
                       constraints=tuple(cons), baselines=tuple(float(b) for b in bases),
                       term_scales=np.asarray(scales, dtype=float),
                       row_scales=row_scales,
                       fun_scale=(float(scales[0]) / nlp.terms[0]["weight"]
                                  if len(nlp.terms) == 1 and nlp.terms[0]["weight"] != 0
                                  else 1.0),
                       lbg=lbg, ubg=ubg, x0=np.zeros(len(nlp.x_names)),
                       metrics=tuple(metrics),
                       speeds=_speed_values(problem, nlp, metrics, cons, speed))
    for which, value in known.items():
        inst.remember(problem.model, which, p0, None, value)
    inst.x0[:nz] = z0
    inst.x0 = start_point(problem, inst, inst.x0, margin=1.001)
    return inst


def _speed_values(problem: DesignProblem, nlp: NLP, metrics: list[Metric], cons: list[Any],
                  speed: float | None) -> dict[str, np.ndarray]:
    """The values of the ``"speed.<scope>"`` NLP parameters at the run-time speed.

    Only the scopes whose metric took the speed (:meth:`Metric.at_speed` returned a
    new metric) are set; a metric that keeps its own speed keeps its parameter.
    """
    if speed is None:
        return {}
    scopes = [objective_scope(k, m) for k, (_, m) in enumerate(problem.terms)
              if metrics[k] is not m]
    scopes += [constraint_scope(ci, c) for ci, c in enumerate(problem.constraints)
               if isinstance(c, Constraint) and cons[ci].metric is not c.metric]
    return {f"{SPEED}.{sc}": np.full(np.size(nlp.param_values[f"{SPEED}.{sc}"]), speed)
            for sc in scopes if f"{SPEED}.{sc}" in nlp.param_values}


def start_point(problem: DesignProblem, inst: NLPInstance, x: np.ndarray,
                margin: float = 1.001, grids: Mapping[str, np.ndarray] | None = None,
                aux: bool = True, clip: bool = True) -> np.ndarray:
    """x with the epigraph variables t set to ``margin``·(grid peak)/scale at its
    design (feasible), and (``aux``) the auxiliary variables to their start values.

    ``clip=False`` takes the design of x as it is (a scenario's part tolerance
    may leave the variables' bounds)."""
    nlp = build_nlp(problem)
    x = np.array(x, dtype=float)
    nz = len(problem.bound)
    p = problem.parameters(problem.design_values(x[:nz], clip=clip), inst.p0)
    for k, term in enumerate(nlp.terms):
        if "t_index" in term:
            grid = None if grids is None else grids.get(term["grid_key"])
            x[term["t_index"]] = margin * inst.metric_value(
                problem.model, ("term", k), p, grid) / inst.term_scales[k]
    if aux:
        for ci, eff in enumerate(inst.constraints):
            if ci in nlp.aux_slices:
                x[nlp.aux_slices[ci]] = eff.aux_start(problem.model, p)
    return x


def numeric_nlp(problem: DesignProblem, x: np.ndarray,
                grids: dict[str, np.ndarray] | None = None,
                inst: NLPInstance | None = None) -> tuple[float, np.ndarray]:
    """(J, g) of the NLP at x through PlanarModel.frequency_response (no MX graph).

    The independent route of the KKT check and of the verification; ``inst``
    gives the run-time overrides (default: none).
    """
    nlp = build_nlp(problem)
    inst = instance(problem) if inst is None else inst
    vals = dict(nlp.param_values)
    vals.update(grids or {})
    x = np.asarray(x, dtype=float).ravel()
    nz = len(problem.bound)
    p = problem.parameters(problem.design_values(x[:nz], clip=False), inst.p0)
    model = problem.model
    J = 0.0
    g = np.zeros(len(nlp.g_names))
    for k, term in enumerate(nlp.terms):
        m, w, s = inst.metrics[k], term["weight"], inst.term_scales[k]
        J += w * (x[term["t_index"]] if isinstance(m, SampledPeak) else m.numeric(model, p) / s)
    for owner, sl in nlp.blocks:
        if isinstance(owner, tuple):
            term = nlp.terms[owner[1]]
            m, s = inst.metrics[owner[1]], inst.term_scales[owner[1]]
            samples = m.numeric_samples(model, p, vals[term["grid_key"]])
            g[sl] = samples / s**2 - x[term["t_index"]] ** 2
        else:
            ci = parameter_index(problem.constraints, owner)
            aux = x[nlp.aux_slices[ci]] if ci in nlp.aux_slices else None
            g[sl] = inst.constraints[ci].numeric_rows(model, p, inst.baselines[ci],
                                                      vals.get(grid_key(problem, ci)), aux)
    return float(J), g


def grid_key(problem: DesignProblem, ci: int) -> str:
    """The NLP parameter name of the grid of constraint ``ci`` (if a band peak)."""
    return f"grid.{constraint_scope(ci, problem.constraints[ci])}"


def move_grid(grid: np.ndarray, targets: np.ndarray, fixed: set[int]) -> np.ndarray:
    """Move the nearest free grid point onto each target frequency (grid stays sorted)."""
    g = grid.copy()
    for t in targets:
        order = np.argsort(np.abs(g - t))
        for i in order:
            if i in fixed or i in (0, g.size - 1):
                continue
            g[i] = t
            fixed.add(int(i))
            break
        g = np.sort(g)
    return g


