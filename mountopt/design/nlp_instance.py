"""Run-time variants of one built NLP: :class:`NLPInstance` and the limit helpers.

Run-time variants without a rebuild: the non-design entries of the parameter
vector are the NLP parameter ``"fixed"`` (the whole flat vector; the
entries a design variable drives are masked out), and the objective scales
are the NLP parameter ``"objective_scale"``. :func:`instance`
(:meth:`DesignProblem.instance <mountopt.design.problem.DesignProblem.instance>`)
turns overrides ``fixed={name: value}`` and ``limits={label: value}`` into
the numbers of one solve (:class:`NLPInstance`: the parameter values, lbg /
ubg, the start point), recomputing at the overridden vehicle everything that
a rebuilt problem would compute from its baseline (relative-constraint
baselines, objective scales, start values of t and of the auxiliary
variables) and the constraint row scales (NLP parameter
``"constraint_scale"``). The NLP of a solve with overrides is then the very
NLP of the rebuilt problem, number for number, and the graph holds no number
of the vehicle but the tie offsets of the design variables: its hash (the
compiled-NLP cache key) does not depend on ``fixed`` values.

The functions take the :class:`~mountopt.design.problem.DesignProblem` as their first
argument; its methods of the same names delegate here and carry the full
documentation.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from mountopt.design.constraints import Constraint, MountSystemModeBounds
from mountopt.design.variables import DesignError, match_paths
from mountopt.metrics.base import BandPeak
from mountopt.vehicle.params import ParameterError, Vehicle, unflatten

if TYPE_CHECKING:
    from mountopt.design.problem import NLP, DesignProblem

__all__ = ["NLPInstance", "assemble_instance", "fixed_vector", "instance", "start_point"]

RUNTIME_PARAMETERS = ("fixed", "objective_scale", "constraint_scale")
"""NLP parameters set per solve from an :class:`NLPInstance` (the others are grids)."""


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

    def parameter_values(self) -> dict[str, np.ndarray]:
        """Values of the NLP parameters ``"fixed"``, ``"objective_scale"`` and
        ``"constraint_scale"``."""
        return {"fixed": self.p0, "objective_scale": self.term_scales,
                "constraint_scale": self.row_scales}


def fixed_vector(problem: DesignProblem, fixed: Mapping[str, float] | None
                 ) -> tuple[dict[str, float], np.ndarray]:
    """(expanded overrides, full parameter vector); see
    :meth:`~mountopt.design.problem.DesignProblem.fixed_vector`."""
    out: dict[str, float] = {}
    p = problem.p0.copy()
    if not fixed:
        return out, p
    driven = {problem.names[i]: b.var.label for b in problem.bound for i in b.index}
    for pat, val in fixed.items():
        hit = match_paths(str(pat), problem.names)
        if not hit:
            close = difflib.get_close_matches(str(pat), problem.names, n=3, cutoff=0.6)
            hint = f" Did you mean {close}?" if close else ""
            raise DesignError(f"fixed: {pat!r} matches no parameter of the vehicle.{hint} "
                              "Names are those of mountopt.vehicle.parameter_names(vehicle).")
        for n in hit:
            if n in driven:
                raise DesignError(f"fixed: {n!r} is driven by the design variable "
                                  f"{driven[n]!r}; fixed= overrides only non-design "
                                  "parameters (change the variable's bounds instead).")
            try:
                fv = float(val)
            except (TypeError, ValueError):
                raise DesignError(f"fixed: the value of {pat!r} must be a real number [SI]; "
                                  f"got {val!r}.") from None
            out[n] = fv
            p[problem.names.index(n)] = fv
    return out, p


def instance(problem: DesignProblem, fixed: Mapping[str, float] | None = None,
             limits: Mapping[str, float] | None = None) -> NLPInstance:
    """The numbers of one solve with run-time overrides; see
    :meth:`~mountopt.design.problem.DesignProblem.instance`."""
    nlp = problem.nlp()
    if not fixed and not limits and nlp.default is not None:
        return nlp.default
    fx, p0 = fixed_vector(problem, fixed)
    vehicle = unflatten(problem.vehicle, p0) if fx else problem.vehicle
    if fx:
        for b in problem.bound:
            for val in (b.var.lower, b.var.upper):
                try:
                    problem.vehicle_at({b.var.label: val}, p0)
                except ParameterError as err:
                    raise DesignError(f"fixed: with {fx} the vehicle is invalid at the "
                                      f"bound {val!r} of {b.var.label!r}: {err}") from None
    cons = list(problem.constraints)
    lmap = limit_map(problem.constraints)
    given: dict[tuple[int, str], float] = {}
    for key, val in (limits or {}).items():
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
        try:
            val = float(val)
        except (TypeError, ValueError):
            raise DesignError(f"limits: the value of {key!r} must be a real number; got "
                              f"{val!r}.") from None
        con = cons[ci]
        given[(ci, side)] = val
        if val == limit_value(con, side):
            continue
        if isinstance(con.metric, BandPeak) and val <= 0:
            raise DesignError(f"limits: {key!r} bounds a band peak (>= 0); its upper bound "
                              f"must be > 0; got {val!r}"
                              + (" (a multiple of the baseline)." if con.relative else "."))
        try:
            cons[ci] = dataclasses.replace(con, **{side: val})
        except ParameterError as err:
            raise DesignError(f"limits: {key!r} = {val!r} is not a valid bound: "
                              f"{err}") from None
    model = problem.model
    bases = [c.baseline(model, p0) if fx else nlp.baselines[id(c0)]
             for c, c0 in zip(cons, problem.constraints)]
    scales = np.array([t["scale"] for t in nlp.terms])
    if fx:
        for k, t in enumerate(nlp.terms):
            base = float(t["metric"].numeric(model, p0))
            scales[k] = abs(base) if base != 0 else 1.0
    return assemble_instance(problem, nlp, fx, given, p0, vehicle, cons, bases, scales)


def assemble_instance(problem: DesignProblem, nlp: NLP, fixed: dict[str, float],
                      given: Mapping[tuple[int, str], float],
                      p0: np.ndarray, vehicle: Vehicle, cons: list[Any], bases: list[float],
                      scales: np.ndarray) -> NLPInstance:
    """The :class:`NLPInstance` of ``nlp`` for the effective vehicle and constraints.

    Parameters
    ----------
    problem : DesignProblem
    nlp : NLP
        The built NLP of ``problem``.
    fixed : dict
        Expanded ``fixed=`` overrides [SI] (empty for the default instance).
    given : dict
        Limits given at run time, by (constraint index, side).
    p0 : numpy.ndarray
        Flat parameter vector with the overrides.
    vehicle : Vehicle
        The vehicle of ``p0``.
    cons : list
        The constraints with their effective limits (the problem's order).
    bases : list of float
        Each constraint's metric at ``vehicle``.
    scales : numpy.ndarray
        Objective term scales at ``vehicle``.
    """
    lbg, ubg = nlp.lbg.copy(), nlp.ubg.copy()
    row_scales = np.ones(len(cons))
    for (owner, sl) in nlp.blocks:
        if not isinstance(owner, Constraint):
            continue
        ci = parameter_index(problem.constraints, owner)
        con = cons[ci]
        s = row_scales[ci] = con.scale(bases[ci])
        lo, hi = con.bounds(bases[ci])
        if isinstance(con.metric, BandPeak):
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
                       lbg=lbg, ubg=ubg, x0=np.zeros(len(nlp.x_names)))
    inst.x0[:nz] = z0
    inst.x0 = start_point(problem, inst, inst.x0, margin=1.001)
    return inst


def start_point(problem: DesignProblem, inst: NLPInstance, x: np.ndarray,
                margin: float = 1.001, grids: Mapping[str, np.ndarray] | None = None,
                aux: bool = True) -> np.ndarray:
    """x with t and the auxiliary variables at their start values; see
    :meth:`~mountopt.design.problem.DesignProblem.start_point`."""
    nlp = problem.nlp()
    x = np.array(x, dtype=float)
    nz = len(problem.bound)
    p = problem.parameters(problem.design_values(x[:nz]), inst.p0)
    for k, term in enumerate(nlp.terms):
        if "t_index" in term:
            grid = None if grids is None else grids.get(term["grid_key"])
            x[term["t_index"]] = margin * term["metric"].numeric(
                problem.model, p, grid) / inst.term_scales[k]
    if aux:
        for con in problem.constraints:
            if id(con) in nlp.aux_slices:
                x[nlp.aux_slices[id(con)]] = con.aux_start(problem.model, p)
    return x


def parameter_index(items: Sequence[Any], obj: Any) -> int:
    """Position of ``obj`` in ``items`` by identity (equal constraints may repeat)."""
    for i, c in enumerate(items):
        if c is obj:
            return i
    raise ValueError(f"{obj!r} is not one of the problem's constraints")


def constraint_sides(con: Any) -> list[str]:
    """The sides (``"lower"``, ``"upper"``) on which ``con`` has a bound."""
    return [s for s in ("lower", "upper") if getattr(con, s) is not None]


def limit_keys(cons: Sequence[Any]) -> list[str]:
    """The keys of the effective limits: ``label`` (one-sided) or ``label.lower/upper``."""
    out = []
    for c in cons:
        if isinstance(c, Constraint):
            sides = constraint_sides(c)
            out += [c.label] if len(sides) == 1 else [f"{c.label}.{s}" for s in sides]
    return out


def limit_map(cons: Sequence[Any]) -> dict[str, tuple[int, str]]:
    """Accepted limit keys -> (constraint index or -1 if ambiguous, side)."""
    out: dict[str, tuple[int, str]] = {}
    for ci, c in enumerate(cons):
        if not isinstance(c, Constraint):
            continue
        sides = constraint_sides(c)
        keys = [(f"{c.label}.{s}", s) for s in sides]
        if len(sides) == 1:
            keys.insert(0, (c.label, sides[0]))
        for k, side in keys:
            out[k] = (-1, side) if k in out else (ci, side)
    return out


def limit_value(con: Constraint, side: str) -> float:
    """The constraint's own bound ``side`` (a multiple of the baseline if relative)."""
    return float(getattr(con, side))
