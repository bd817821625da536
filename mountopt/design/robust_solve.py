"""Solve a design problem over its scenarios: one IPOPT run on the robust NLP.

:func:`solve_robust` (called by :func:`mountopt.design.solve.solve` for a
problem with scenarios) runs the steps of the plain solve on the NLP of
:mod:`mountopt.design.robust_nlp`: build (and compile) once, start point,
IPOPT, verification of every band peak *per scenario* (a missed peak moves
grid points of that scenario's grid and re-solves), report. The result is a
:class:`RobustResult`: the plain report at the nominal vehicle, plus one
:class:`ScenarioReport` per scenario (its objective, constraints, margins,
active constraints with multipliers, and whether it is active in the
aggregate objective).
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.compiled import compiled_nlp
from mountopt.design.constraints import ReportEntry
from mountopt.design.limits import parameter_index
from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import grid_key, move_grid, numeric_nlp, start_point
from mountopt.design.problem import DesignProblem
from mountopt.design.report import FEASIBILITY_RTOL, check_peaks, failure_message, report
from mountopt.design.result import OptimizationResult
from mountopt.design.robust_nlp import (
    NOMINAL,
    RobustInstance,
    build_robust_nlp,
    copy_x,
    parameter_vector,
    robust_instance,
)
from mountopt.design.solver_options import (
    SUCCESS_STATUSES,
    ipopt_options,
    options_for_start,
    user_option_names,
)
from mountopt.errors import DesignError

__all__ = ["ScenarioReport", "RobustResult", "solve_robust", "ACTIVE_RTOL", "ROBUST_MAX_ITER",
           "margin",
           "evaluate_scenarios", "scenario_table"]

ROBUST_MAX_ITER = 2000
"""IPOPT's iteration limit of a robust solve unless the options give one (the plain
default is 300). The six-scenario ``robust_hf`` takes 109 iterations; under the probing
oracle from its infeasible start it took 626, see
:data:`~mountopt.design.solver_options.INFEASIBLE_START_OPTIONS`."""

ACTIVE_RTOL = 1e-4
"""A scenario is active in the worst case when its objective is within this of the maximum."""


@dataclass
class ScenarioReport:
    """One scenario at the robust optimum.

    Attributes
    ----------
    name : str
    objective : float
        Its objective [the objective's unit; the nominal scale for a weighted sum].
    active : bool
        It attains the worst case ("worst"), or it has a weight > 0 (mean / weights).
    multiplier : float
        The multiplier of its epigraph row f_s <= T (they sum to 1 at a worst-case
        optimum), or its weight.
    constraints : list of ReportEntry
        The constraints imposed in this scenario.
    result : OptimizationResult or None
        The plain report of this scenario: constraints, margins, active
        constraints and their multipliers, metrics, peak checks. An attribute,
        not a field: a result archive stores the fields above only.
    """

    name: str
    objective: float
    active: bool
    multiplier: float
    constraints: list[ReportEntry] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.result: OptimizationResult | None = None

    @property
    def feasible(self) -> bool:
        return all(c.violation <= FEASIBILITY_RTOL * _bound(c) for c in self.constraints)


def _bound(c: ReportEntry) -> float:
    return max([abs(b) for b in (c.lower, c.upper) if b is not None] + [1e-300])


def margin(c: ReportEntry) -> float:
    """Relative distance of a constraint to its nearest bound (< 0: violated)."""
    out = math.inf
    if c.upper is not None:
        out = min(out, (c.upper - c.value) / max(abs(c.upper), 1e-300))
    if c.lower is not None:
        out = min(out, (c.value - c.lower) / max(abs(c.lower), 1e-300))
    return out


@dataclass
class RobustResult(OptimizationResult):
    """:class:`OptimizationResult` of a problem with scenarios.

    ``fun`` is the aggregate (worst-case, mean or weighted) objective as IPOPT
    reported it; ``objective_after`` / ``objective_fine`` the largest
    scenario objective re-evaluated (on the final grids / twice as fine and by
    the local search); ``objective_nominal`` the objective at the nominal
    vehicle. The other plain fields (``constraints``, ``metrics_after``, ...)
    are at the nominal vehicle; ``vehicle`` is the one design (at the nominal
    vehicle).
    ``scenarios`` has one :class:`ScenarioReport` per scenario;
    ``scenario_grids`` are the band-peak grids of every copy of the NLP.
    """

    scenarios: list[ScenarioReport] = field(default_factory=list)
    aggregate: Any = "worst"
    scenario_grids: list[dict[str, np.ndarray]] = field(default_factory=list, repr=False)
    objective_nominal: float = math.nan

    def active_scenarios(self) -> list[str]:
        return [s.name for s in self.scenarios if s.active]

    def epigraph_active(self, rtol: float = 1e-3) -> dict[str, list[float]]:
        """Active epigraph frequencies [Hz] per scenario (``"<scenario>:<metric>"``): the
        rows whose multiplier is above ``rtol`` times the largest of any scenario (each
        scenario's plain report holds its own rows; none after loading from an archive,
        which keeps the scenario tables only)."""
        nlp = build_nlp(self.problem)
        blocks = [(nlp.terms[o[1]], sl) for o, sl in nlp.blocks if isinstance(o, tuple)]
        reports = [s for s in self.scenarios if s.result is not None]
        top = max([float(np.max(s.result.solution["lam_g"][sl], initial=0.0))
                   for s in reports for _t, sl in blocks], default=0.0)
        out: dict[str, list[float]] = {}
        for s in reports:
            for term, sl in blocks:
                lam = s.result.solution["lam_g"][sl]
                on = lam > rtol * top
                if top > 0 and on.any():
                    grid = s.result.grids[term["grid_key"]]
                    out[f"{s.name}:{term['metric'].name}"] = sorted(float(f) for f in grid[on])
        return out

    def scenario_table(self) -> str:
        """Per scenario: objective, multiplier, every imposed constraint and its margin."""
        return scenario_table(self.scenarios)

    def table(self) -> str:
        return super().table() + "\n\nScenarios (" + str(self.aggregate) + "):\n" + \
            self.scenario_table()


def _solver(problem: DesignProblem, fun: ca.Function, opts: dict[str, Any], jit: bool,
            cache_dir: Any, quiet: bool) -> tuple[ca.Function, dict[str, Any]]:
    key = (repr(sorted(opts.items())), bool(jit), str(cache_dir), bool(quiet))
    cache = problem.cache.setdefault("robust_solvers", {})
    if key in cache:
        solver, info = cache[key]
        return solver, (dict(info, cached=True) if info else info)
    info: dict[str, Any] = {}
    if jit:
        rnlp = build_robust_nlp(problem)
        over = {"nlp_jac_g": rnlp.jac_g} if rnlp.jac_g is not None else {}
        fun, info = compiled_nlp(fun, str(opts.get("hessian_approximation", "exact")),
                                 cache_dir=cache_dir, verbose=not quiet, overrides=over)
        problem.cache["robust_nlp_compiled"] = fun  # (x, p) -> (f, g), for the start check
    sopts = {"ipopt." + k: v for k, v in opts.items()}
    sopts["print_time"] = not quiet
    name = "mountopt_robust_" + "_".join(w for w in re.split(r"[^A-Za-z0-9]+", problem.name)
                                         if w)
    cache[key] = (ca.nlpsol(name, "ipopt", fun, sopts), info)
    return cache[key]


def _start_design(problem: DesignProblem, x0: Mapping[str, float] | None,
                  warm_start: Any) -> np.ndarray | None:
    if warm_start is not None:
        if not isinstance(warm_start, RobustResult):
            raise DesignError("solve: a problem with scenarios takes a warm start from a "
                              "result of a problem with scenarios (RobustResult).")
        return np.asarray(warm_start.solution["x"], dtype=float)[:len(problem.bound)]
    if not x0:
        return None
    unknown = set(x0) - set(problem.variable_names)
    if unknown:
        raise DesignError(f"solve: x0 names unknown variables {sorted(unknown)}; variables "
                          f"are {problem.variable_names}.")
    z = []
    for b in problem.bound:
        v = float(x0.get(b.var.label, b.initial))
        if not b.var.lower <= v <= b.var.upper:
            raise DesignError(f"solve: x0 of {b.var.label!r} = {v!r} is outside its bounds "
                              f"[{b.var.lower!r}, {b.var.upper!r}].")
        z.append(float(b.var.to_scaled(v)))
    return np.array(z)


def solve_robust(problem: DesignProblem, *, fixed: Mapping[str, float] | None = None,
                 limits: Mapping[str, float] | None = None, warm_start: Any = None,
                 x0: Mapping[str, float] | None = None,
                 options: Mapping[str, Any] | None = None, quiet: bool = False,
                 jit: bool = False, cache_dir: Any = None, refine: bool = True,
                 max_refinements: int = 3, peak_rtol: float = 1e-3,
                 verify_factor: int = 2) -> RobustResult:
    """Solve ``problem`` over its scenarios (arguments as :func:`mountopt.design.solve.solve`;
    ``fixed`` / ``limits`` apply to every scenario, a scenario's own values win)."""
    t_start = time.perf_counter()
    rnlp = build_robust_nlp(problem)
    nlp = build_nlp(problem)
    rinst = robust_instance(problem, fixed, limits, _start_design(problem, x0, warm_start))
    opts = ipopt_options(options, quiet)
    user = user_option_names(options)
    if "max_iter" not in user:
        opts["max_iter"] = max(int(opts.get("max_iter", 0)), ROBUST_MAX_ITER)
    cinfo: dict[str, Any] = {}
    build_time = time.perf_counter() - t_start
    default = {k: v.copy() for k, v in nlp.param_values.items() if k.startswith("grid.")}
    grids = [{k: v.copy() for k, v in default.items()} for _ in rnlp.copies]
    x, lam_x, lam_g = rinst.x0.copy(), None, None
    if warm_start is not None and list(warm_start.x_names) == rnlp.x_names:
        grids = [{k: np.array(v) for k, v in g.items()} for g in warm_start.scenario_grids]
        x = np.clip(np.asarray(warm_start.solution["x"], dtype=float), rinst.lbx, rinst.ubx)
        lam_x = np.asarray(warm_start.solution["lam_x"], dtype=float)
        lam_g = np.asarray(warm_start.solution["lam_g"], dtype=float)
        x = _feasible_epigraph(problem, rinst, x, grids, 1.0)
    moved = [{k: set() for k in default} for _ in rnlp.copies]
    nit, solve_time, refinements = 0, 0.0, 0
    while True:
        t_build = time.perf_counter()     # choosing and making the solver: build time
        args = dict(x0=x, lbx=rinst.lbx, ubx=rinst.ubx, lbg=rinst.lbg, ubg=rinst.ubg,
                    p=parameter_vector(problem, rinst, grids))
        if lam_x is not None:
            args.update(lam_x0=lam_x, lam_g0=lam_g)
        run_opts = options_for_start(opts, user,
                                     problem.cache.get("robust_nlp_compiled", rnlp.fun), x,
                                     args["p"], rinst.lbx, rinst.ubx, rinst.lbg, rinst.ubg)
        run_solver, info = _solver(problem, rnlp.fun, run_opts, jit, cache_dir, quiet)
        cinfo = cinfo or info
        t0 = time.perf_counter()
        build_time += t0 - t_build
        sol = run_solver(**args)
        stats = run_solver.stats()
        solve_time += time.perf_counter() - t0
        nit += int(stats.get("iter_count", 0))
        status = str(stats.get("return_status", "unknown"))
        ok = bool(stats.get("success", False)) and status in SUCCESS_STATUSES
        if not ok:
            message = failure_message(status, stats)
            break
        xs = np.array(sol["x"]).ravel()
        missed = []
        for j, inst in enumerate(rinst.insts):
            checks = check_peaks(problem, inst, copy_x(problem, rnlp, j, xs), grids[j],
                                 verify_factor, clip=False)
            missed += [(j, k, c) for k, c in checks.items() if c.excess > peak_rtol]
        if not missed:
            message = (f"IPOPT: {status}. {len(rnlp.copies)} scenario copies; band peaks "
                       f"verified per scenario on grids {verify_factor}x as fine within "
                       f"{peak_rtol:.1e} after {refinements} grid refinement(s).")
            break
        if not refine or refinements >= max_refinements:
            j, k, c = max(missed, key=lambda m: m[2].excess)
            ok, status = False, status + " (peak not resolved)"
            message = (f"IPOPT converged, but in scenario {rnlp.copies[j].name!r} the band "
                       f"peak {k!r} exceeds the grid maximum by {100 * c.excess:.3f} % after "
                       f"{refinements} refinement(s): the design is not verified.")
            break
        for j, k, c in missed:
            grids[j][k] = move_grid(grids[j][k], c.peak_frequencies[:8], moved[j][k])
        refinements += 1
        x = _feasible_epigraph(problem, rinst, xs, grids, 1.001)
        lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
        if not quiet:
            print(f"mountopt: band peak missed by a scenario's grid; moved grid points, "
                  f"re-solving (refinement {refinements}).")
    return _result(problem, rinst, sol, ok, status, message, nit, grids, refinements,
                   build_time, solve_time, time.perf_counter() - t_start, verify_factor, jit,
                   cinfo, run_opts)


def _feasible_epigraph(problem: DesignProblem, rinst: RobustInstance, x: np.ndarray,
                       grids: list[dict[str, np.ndarray]], margin_: float) -> np.ndarray:
    """x with every copy's epigraph variables (and T) at least on its grid peak."""
    rnlp = build_robust_nlp(problem)
    nz, x = rnlp.nz, x.copy()
    fs = []
    for j, (c, inst) in enumerate(zip(rnlp.copies, rinst.insts)):
        xj = copy_x(problem, rnlp, j, x)
        new = start_point(problem, inst, xj, margin=margin_, grids=grids[j], aux=False,
                          clip=False)
        xj = np.maximum(xj, new) if c.objective else xj
        x[c.x_index] = xj[nz:]
        if c.objective:
            fs.append(numeric_nlp(problem, xj, grids[j], inst)[0])
    if rnlp.t_index is not None:
        x[rnlp.t_index] = max(x[rnlp.t_index], margin_ * max(fs))
    return x


def _result(problem: DesignProblem, rinst: RobustInstance, sol: dict[str, Any], ok: bool,
            status: str, message: str, nit: int, grids: list[dict[str, np.ndarray]],
            refinements: int, build_time: float, solve_time: float, wall: float,
            factor: int, jit: bool, cinfo: dict[str, Any], opts: dict[str, Any]
            ) -> RobustResult:
    rnlp = build_robust_nlp(problem)
    nlp = build_nlp(problem)
    nz = rnlp.nz
    x = np.array(sol["x"]).ravel()
    lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
    common = (nit, build_time, solve_time, wall, factor, jit, cinfo, opts)
    scen: list[ScenarioReport] = []
    epi = list(lam_g[rnlp.epigraph_rows])
    k_obj = 0
    fs = []
    for j, (c, inst) in enumerate(zip(rnlp.copies, rinst.insts)):
        xj = copy_x(problem, rnlp, j, x)
        fj, gj = numeric_nlp(problem, xj, grids[j], inst)
        lgj = np.zeros(len(nlp.g_names))
        lgj[c.rows] = lam_g[c.g_slice]
        lxj = np.zeros(len(nlp.x_names))
        lxj[:nz] = lam_x[:nz]
        lxj[nz:] = lam_x[c.x_index]
        sj = {"x": xj, "g": gj, "lam_x": lxj, "lam_g": lgj, "lam_p": np.zeros(0), "f": fj}
        rj = report(problem, inst, sj, ok, status, message, *common[:1], grids[j],
                    refinements, *common[1:], clip=False)
        imposed = _imposed(problem, c, inst, rj)
        feasible = all(e.violation <= FEASIBILITY_RTOL * _bound(e) for e in imposed)
        rj = dataclasses.replace(rj, success=ok and feasible)
        if not c.objective:                      # the extra nominal copy
            nominal_extra = (rj, imposed, feasible)
            continue
        if c.objective:
            fs.append(fj)
            if rnlp.shared is not None:       # d(t)/d(row) of its epigraph rows: 2 t λ
                mult = float(sum(2 * x[rnlp.shared] * lgj[sl].sum() for o, sl in nlp.blocks
                                 if isinstance(o, tuple)))
            elif rnlp.t_index is not None:
                mult = float(epi[k_obj])
            elif rnlp.weights is None:
                mult = 1.0
            else:
                mult = float(rnlp.weights[k_obj])
            k_obj += 1
        scen.append(ScenarioReport(name=c.name, objective=rj.objective_after, active=False,
                                   multiplier=mult, constraints=imposed))
        scen[-1].result = rj
    worst = max(s.objective for s in scen)
    for s in scen:
        s.active = (s.objective >= worst - ACTIVE_RTOL * abs(worst) if rnlp.weights is None
                    else s.multiplier > 0)
    all_feasible = all(s.feasible for s in scen)
    if "nominal_extra" in locals():
        all_feasible = all_feasible and nominal_extra[2]
    if ok and not all_feasible:
        bad = [s.name for s in scen if not s.feasible]
        ok, status = False, status + " (constraint violated)"
        message = (f"FAILED: IPOPT reported success, but re-evaluated the constraints of the "
                   f"scenarios {bad or [NOMINAL]} are violated. No optimised design is "
                   "returned.")
    # the plain report at the nominal vehicle of the one design
    nominal = rinst.nominal
    g_nom = next((grids[j] for j, c in enumerate(rnlp.copies) if not c.objective),
                 {k: v for k, v in nlp.param_values.items() if k.startswith("grid.")})
    xn = start_point(problem, nominal, np.r_[x[:nz], np.zeros(len(nlp.x_names) - nz)],
                     margin=1.0, grids=g_nom)
    fn, gn = numeric_nlp(problem, xn, g_nom, nominal)
    lxn = np.zeros(len(nlp.x_names))
    lxn[:nz] = lam_x[:nz]
    sn = {"x": xn, "g": gn, "lam_x": lxn, "lam_g": np.zeros(len(nlp.g_names)),
          "lam_p": np.zeros(0), "f": fn}
    base = report(problem, nominal, sn, ok, status, message, nit, g_nom, refinements,
                  build_time, solve_time, wall, factor, jit, cinfo, opts)
    fields = {f.name: getattr(base, f.name) for f in dataclasses.fields(OptimizationResult)}
    actives = [dataclasses.replace(a, name=f"{s.name}:{a.name}")
               for s in scen for a in (s.result.active_constraints if s.result else [])]
    objs = np.array([s.objective for s in scen])
    fines = np.array([_objective_fine(s.result) for s in scen])
    if rnlp.weights is None:
        worst_after, worst_fine = float(objs.max()), float(fines.max())
    else:
        worst_after = float(rnlp.weights @ objs)
        worst_fine = float(rnlp.weights @ fines)
    fields.update(success=ok, status=status, message=message,
                  objective_after=worst_after, objective_fine=worst_fine,
                  fun=float(sol["f"]) * rinst.fun_scale, active_constraints=actives,
                  vehicle=problem.vehicle_at(problem.design_values(x[:nz]), nominal.p0)
                  if ok else None,
                  x=problem.design_values(x[:nz]) if ok else {},
                  solution={"x": x, "g": np.array(sol["g"]).ravel(), "lam_x": lam_x,
                            "lam_g": lam_g, "lam_p": np.zeros(0)},
                  x_names=list(rnlp.x_names), g_names=list(rnlp.g_names))
    return RobustResult(**fields, scenarios=scen, aggregate=problem.aggregate,
                        scenario_grids=grids, objective_nominal=base.objective_after)


def _objective_fine(r: OptimizationResult | None) -> float:
    return math.nan if r is None else float(r.objective_fine)


def _imposed(problem: DesignProblem, c: Any, inst: Any, rj: OptimizationResult
             ) -> list[ReportEntry]:
    """The report entries of the constraints this copy imposes."""
    p = problem.parameters(problem.design_values(rj.solution["x"][:len(problem.bound)],
                                                 clip=False), inst.p0)
    nlp = build_nlp(problem)
    rows = set(int(r) for r in c.rows)
    out = []
    for owner, sl in nlp.blocks:
        if isinstance(owner, tuple) or sl.start not in rows:
            continue
        k = parameter_index(problem.constraints, owner)
        out += inst.constraints[k].report(problem.model, p, inst.baselines[k],
                                          rj.grids.get(grid_key(problem, k)))
    return out


def evaluate_scenarios(problem: DesignProblem, values: Mapping[str, float]
                       ) -> list[ScenarioReport]:
    """Every scenario of ``problem`` at a given design (no solve): objective and constraints.

    For comparing designs (e.g. the nominal optimum) scenario by scenario, on the
    problem's own band-peak grids (``multiplier`` is NaN, ``active`` marks the worst).
    """
    rnlp = build_robust_nlp(problem)
    rinst = robust_instance(problem)
    nlp = build_nlp(problem)
    grid = {k: v for k, v in nlp.param_values.items() if k.startswith("grid.")}
    z = np.array([float(b.var.to_scaled(values[b.var.label])) for b in problem.bound])
    x = np.r_[z, np.zeros(len(rnlp.x_names) - rnlp.nz)]
    out = []
    for j, (c, inst) in enumerate(zip(rnlp.copies, rinst.insts)):
        if not c.objective:
            continue
        xj = copy_x(problem, rnlp, j, x)
        p = problem.parameters(problem.design_values(xj[:rnlp.nz], clip=False), inst.p0)
        objective = float(sum(w * m.numeric(problem.model, p) / s for (w, _), m, s in
                              zip(problem.terms, inst.metrics, inst.term_scales))
                          * inst.fun_scale)
        cons = []
        for owner, sl in nlp.blocks:
            if isinstance(owner, tuple) or sl.start not in set(int(r) for r in c.rows):
                continue
            k = parameter_index(problem.constraints, owner)
            cons += inst.constraints[k].report(problem.model, p, inst.baselines[k],
                                               grid.get(grid_key(problem, k)))
        out.append(ScenarioReport(name=c.name, objective=objective, active=False,
                                  multiplier=math.nan, constraints=cons))
    worst = max(s.objective for s in out)
    for s in out:
        s.active = s.objective >= worst * (1 - ACTIVE_RTOL)
    return out


def scenario_table(reports: list[ScenarioReport]) -> str:
    """The table of :meth:`RobustResult.scenario_table` for any list of scenario reports."""
    names: list[str] = []
    for s in reports:
        names += [c.name for c in s.constraints if c.name not in names]
    head = f"{'scenario':<18} {'objective':>11} {'active':>6} {'mult':>7}"
    head += "".join(f" {n[:22]:>22}" for n in names)
    lines = [head]
    for s in reports:
        row = (f"{s.name:<18} {s.objective:>11.5g} {'yes' if s.active else '':>6} "
               f"{s.multiplier:>7.3f}")
        by = {c.name: c for c in s.constraints}
        for n in names:
            c = by.get(n)
            row += (f" {'-':>22}" if c is None else
                    f" {c.value:>11.4g} ({100 * margin(c):>6.2f}%)")
        lines.append(row)
    lines.append("(constraint value, its margin to the nearest bound in % of the bound)")
    return "\n".join(lines)
