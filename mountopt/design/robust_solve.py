"""Solve a design problem over its scenarios: one IPOPT run on the robust NLP.

:class:`RobustSolve` is the :class:`~mountopt.design.solve_steps.Formulation`
that :func:`mountopt.design.solve.solve` runs for a problem with scenarios:
the NLP of :mod:`mountopt.design.robust_nlp` (built and compiled once), its
start point, the verification of every band peak *per scenario* (a missed
peak moves grid points of that scenario's grid and re-solves) and the report.
The result is a :class:`RobustResult`: the plain report at the nominal
vehicle, plus one :class:`ScenarioReport` per scenario (its objective,
constraints, margins, active constraints with multipliers, and whether it is
active in the aggregate objective).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mountopt.design.constraints import ReportEntry
from mountopt.design.limits import parameter_index
from mountopt.design.nlp import NLP, build_nlp
from mountopt.design.nlp_instance import NLPInstance, grid_key, numeric_nlp, start_point
from mountopt.design.optimization_result import OptimizationResult
from mountopt.design.problem import DesignProblem
from mountopt.design.report import FEASIBILITY_RTOL, check_peaks, report
from mountopt.design.robust_nlp import (
    NOMINAL,
    Copy,
    RobustInstance,
    build_robust_nlp,
    copy_x,
    parameter_vector,
    robust_instance,
)
from mountopt.design.solve_steps import Miss, RunSummary, SolveSettings, Start
from mountopt.design.working_set import WorkingSet
from mountopt.errors import DesignError

__all__ = ["ScenarioReport", "RobustResult", "YieldRound", "RobustSolve", "ACTIVE_RTOL",
           "ROBUST_MAX_ITER", "margin", "evaluate_scenarios", "scenario_table"]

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
class YieldRound:
    """One round of a yield-driven design (:func:`mountopt.studies.yield_design.solve_for_yield`).

    Attributes
    ----------
    index : int
        0 for the problem's own scenarios, then 1, 2, ...
    scenarios : int
        Scenarios of the solve (the problem's plus those added so far).
    added : list of str
        Names of the scenarios added before this round's solve.
    success : bool
        The solve succeeded (False: no design; the loop stopped before it).
    objective : float
        The worst-case objective of the solve [the objective's unit].
    price : float
        ``objective`` minus the previous round's (NaN in round 0). More scenarios cannot
        lower a global optimum, so < 0 means the solve found a better local optimum of
        the non-convex NLP (the loop notes it in ``stop``).
    yield_ : float
        Share of the judging samples meeting every constraint (NaN without a design).
    interval : (float, float)
        Its 95 % Wilson score interval.
    n : int
        Judging samples: fresh draws of a stream the scenarios were never drawn from.
    spawn_key : tuple of int
        The ``SeedSequence`` spawn key of those samples.
    active : list of str
        The active scenarios of the solve (worst case attained or a constraint held).
    pass_rates : dict of str to float
        Share of the judging samples meeting each constraint.
    seconds : float
        Wall time of the round (solve and judgement).
    """

    index: int
    scenarios: int
    added: list[str]
    success: bool
    objective: float
    price: float
    yield_: float = math.nan
    interval: tuple[float, float] = (math.nan, math.nan)
    n: int = 0
    spawn_key: tuple[int, ...] = ()
    active: list[str] = field(default_factory=list)
    pass_rates: dict[str, float] = field(default_factory=dict)
    seconds: float = math.nan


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

    A yield-driven design (:func:`mountopt.studies.yield_design.solve_for_yield`) also
    fills ``rounds`` (one :class:`YieldRound` each), ``final_scenarios`` (the scenario
    set of the returned design), ``support`` (its support scenarios: those whose removal
    changes the optimum), ``violation_bound`` (the wait-and-judge bound of
    :func:`mountopt.design.uncertainty.wait_and_judge` for ``len(support)`` support
    scenarios among ``bound_samples`` draws, at confidence ``bound_confidence``; NaN
    where it does not apply, ``bound_note`` says why), ``yield_`` / ``interval``
    (the Monte-Carlo yield on fresh samples), ``yield_target``, ``stop`` (why the loop
    ended), ``stop_constraint`` and ``stop_region`` (the constraint failed most often and
    where in the distribution its failures lie).
    """

    scenarios: list[ScenarioReport] = field(default_factory=list)
    aggregate: Any = "worst"
    scenario_grids: list[dict[str, np.ndarray]] = field(default_factory=list, repr=False)
    objective_nominal: float = math.nan
    rounds: list[YieldRound] = field(default_factory=list)
    final_scenarios: list[Any] = field(default_factory=list, repr=False)
    support: list[str] = field(default_factory=list)
    violation_bound: float = math.nan
    bound_confidence: float = math.nan
    bound_samples: int = 0
    bound_note: str = ""
    yield_: float = math.nan
    interval: tuple[float, float] = (math.nan, math.nan)
    yield_target: float | None = None
    stop: str = ""
    stop_constraint: str | None = None
    stop_region: dict[str, tuple[float, float]] = field(default_factory=dict)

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

    def rounds_table(self) -> str:
        """Per round of a yield-driven design: scenarios, objective, its price, the yield
        with its Wilson interval, the active scenarios; then the support and the bound."""
        lines = [f"{'round':>5} {'scen':>5} {'added':>5} {'objective':>11} {'price':>10} "
                 f"{'yield':>7} {'95% Wilson':>13} {'time':>7}  active"]
        for r in self.rounds:
            lo, hi = r.interval
            y = (f"{100 * r.yield_:>6.1f}% {100 * lo:>5.1f}-{100 * hi:<5.1f}%"
                 if r.success and r.n else f"{'-':>7} {'-':>13}")
            lines.append(f"{r.index:>5} {r.scenarios:>5} {len(r.added):>5} "
                         f"{r.objective:>11.5g} {r.price:>10.3g} {y} {r.seconds:>6.1f}s  "
                         + ", ".join(r.active[:6]) + (" ..." if len(r.active) > 6 else ""))
        lo, hi = self.interval
        lines.append(f"stop: {self.stop}")
        if self.stop_constraint:
            region = ", ".join(f"{k} in [{a:.4g}, {b:.4g}]"
                               for k, (a, b) in self.stop_region.items())
            lines.append(f"fails most on: {self.stop_constraint}" + (f" ({region})"
                                                                     if region else ""))
        lines.append(f"yield {100 * self.yield_:.1f} % (95 % Wilson {100 * lo:.1f}-"
                     f"{100 * hi:.1f} %), target "
                     + ("-" if self.yield_target is None else f"{100 * self.yield_target:g} %"))
        if math.isfinite(self.violation_bound):
            lines.append(f"support scenarios {len(self.support)} {self.support}: "
                         f"wait-and-judge violation <= {100 * self.violation_bound:.2f} % "
                         f"with confidence {100 * self.bound_confidence:g} % "
                         f"(N = {self.bound_samples} draws)")
        else:
            lines.append(f"support scenarios {len(self.support)} {self.support}; "
                         f"no scenario bound: {self.bound_note}")
        return "\n".join(lines)

    def table(self) -> str:
        out = super().table() + "\n\nScenarios (" + str(self.aggregate) + "):\n" + \
            self.scenario_table()
        if self.rounds:
            out += "\n\nYield-driven rounds:\n" + self.rounds_table()
        return out

    def plot(self, axes: Any = None) -> Any:
        """A yield-driven design: yield (with its interval) and objective per round
        (:func:`mountopt.plotting.robust.yield_rounds`); otherwise the before/after
        curves of :meth:`OptimizationResult.plot`."""
        if not self.rounds:
            return super().plot(axes)
        from mountopt.plotting.robust import yield_rounds
        return yield_rounds(self.rounds, self.yield_target, axes=axes)


class RobustSolve:
    """A problem over its scenarios: the robust NLP, its start, the band peaks checked
    per scenario, and the :class:`RobustResult`."""

    label = "mountopt_robust_"
    result_type = RobustResult
    max_iter = ROBUST_MAX_ITER

    def __init__(self, problem: DesignProblem, settings: SolveSettings) -> None:
        self.problem, self.settings = problem, settings
        self.rnlp = rnlp = build_robust_nlp(problem)
        self.nlp = build_nlp(problem)
        # the robust NLP IPOPT runs: on the working plain NLP when a band-peak objective
        # takes a working set of rows (one per copy, :mod:`mountopt.design.working_set`)
        self.work = build_robust_nlp(problem, working=True)
        self.fun = self.work.fun
        self.x_names, self.g_names = rnlp.x_names, rnlp.g_names
        self.solvers = problem.cache.robust
        self.rinst: RobustInstance | None = None
        self.ws: list[WorkingSet] = []

    def jacobian(self) -> Any:
        return self.work.jac_g

    # ---------------------------------------------------------------- working sets
    def _row_map(self) -> np.ndarray:
        """The row of the robust NLP of every row of the working robust NLP."""
        parts = [np.arange(self.rnlp.epigraph_rows.stop)]
        for cw, cf, ws in zip(self.work.copies, self.rnlp.copies, self.ws):
            full_rows = ws.row_map()[cw.rows]
            parts.append(cf.g_slice.start + np.searchsorted(cf.rows, full_rows))
        return np.concatenate(parts).astype(int)

    def _rows_changed(self) -> None:
        if self.ws:
            rm = self._row_map()
            self.lbg, self.ubg = self._rinst.lbg[rm], self._rinst.ubg[rm]

    def _choose(self, x: np.ndarray, grids: list[dict[str, np.ndarray]]) -> None:
        """Every copy's working rows at the robust x."""
        if self.work is self.rnlp:
            return
        self.ws = []
        for j, inst in enumerate(self._rinst.insts):
            ws = WorkingSet.of(self.problem, inst, clip=False)
            assert ws is not None
            ws.choose(copy_x(self.problem, self.rnlp, j, x), grids[j])
            self.ws.append(ws)
        self._rows_changed()

    def _carry(self, lam: np.ndarray, old: np.ndarray) -> np.ndarray:
        full = np.zeros(len(self.rnlp.g_names))
        full[old] = lam
        return full[self._row_map()]

    def grow(self, x: np.ndarray, grids: list[dict[str, np.ndarray]], lam_g: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray] | None:
        """The grid points above t in each objective copy enter its working set (the next
        start: x with every copy's t feasible, the multipliers carried over), or None."""
        if not self.ws:
            return None
        old = self._row_map()
        changed = [ws.update(copy_x(self.problem, self.rnlp, j, x), grids[j])
                   for j, (c, ws) in enumerate(zip(self.rnlp.copies, self.ws)) if c.objective]
        if not any(changed):
            return None
        self._rows_changed()
        return self._feasible_epigraph(x, grids, 1.001), self._carry(lam_g, old)

    def carry(self, x: np.ndarray, lam_g: np.ndarray,
              before: list[dict[str, np.ndarray]], grids: list[dict[str, np.ndarray]]
              ) -> np.ndarray:
        if not self.ws:
            return lam_g
        old = self._row_map()
        for j, ws in enumerate(self.ws):
            ws.follow(copy_x(self.problem, self.rnlp, j, x), grids[j], before[j])
        self._rows_changed()
        return self._carry(lam_g, old)

    def rows_note(self) -> str:
        if not self.ws:
            return ""
        ws = self.ws[0]
        sizes = ", ".join(f"{r.size} of {ws.work.working[k]}" for k, r in ws.rows.items())
        return (f" Epigraph rows: {sizes} grid points at a time per scenario, every point "
                f"verified at the optimum ({max(w.rounds for w in self.ws)} working-set "
                "round(s)).")

    def _lift(self, sol: dict[str, Any], grids: list[dict[str, np.ndarray]]
              ) -> dict[str, Any]:
        """IPOPT's solution of the working robust NLP on the rows of the robust NLP (each
        objective copy's epigraph rows re-evaluated on its whole grid, multipliers zero
        off the working rows)."""
        rm = self._row_map()
        g = np.zeros(len(self.rnlp.g_names))
        g[rm] = np.array(sol["g"]).ravel()
        lam_g = np.zeros(g.size)
        lam_g[rm] = np.array(sol["lam_g"]).ravel()
        x = np.array(sol["x"]).ravel()
        for j, (cf, ws) in enumerate(zip(self.rnlp.copies, self.ws)):
            if not cf.objective:
                continue
            for key, (smp, t2) in ws.samples(copy_x(self.problem, self.rnlp, j, x),
                                              grids[j]).items():
                sl = ws.block(self.nlp, key)
                at = np.searchsorted(cf.rows, np.arange(sl.start, sl.stop))
                g[cf.g_slice.start + at] = smp - t2
        return {**sol, "g": g, "lam_g": lam_g}

    def structure(self, result: Any) -> tuple[list[str], list[str]]:
        return list(result.x_names), list(result.g_names)

    def _numbers(self, z0: np.ndarray | None) -> RobustInstance:
        """The numbers of this solve: every copy's instance, the bounds (``fixed`` /
        ``limits`` apply to every scenario, a scenario's own values win)."""
        s = self.settings
        self.rinst = rinst = robust_instance(self.problem, s.fixed, s.limits, z0)
        self.lbx, self.ubx, self.lbg, self.ubg = rinst.lbx, rinst.ubx, rinst.lbg, rinst.ubg
        return rinst

    def start(self, z0: np.ndarray | None, warm_start: Any) -> Start:
        if warm_start is not None:
            z0 = np.asarray(warm_start.solution["x"], dtype=float)[:len(self.problem.bound)]
        rinst = self._numbers(z0)
        default = {k: v.copy() for k, v in self.nlp.param_values.items()
                   if k.startswith("grid.")}
        if warm_start is None:
            grids = [{k: v.copy() for k, v in default.items()} for _ in self.rnlp.copies]
            self._choose(rinst.x0, grids)
            return Start(x=rinst.x0.copy(), grids=grids,
                         moved=[{k: set() for k in default} for _ in grids])
        grids = [{k: np.array(v) for k, v in g.items()} for g in warm_start.scenario_grids]
        x = np.clip(np.asarray(warm_start.solution["x"], dtype=float), rinst.lbx, rinst.ubx)
        lam_g = np.asarray(warm_start.solution["lam_g"], dtype=float)
        self._choose(x, grids)
        if self.ws:
            lam_g = lam_g[self._row_map()]
        return Start(x=self._feasible_epigraph(x, grids, 1.0), grids=grids,
                     lam_x=np.asarray(warm_start.solution["lam_x"], dtype=float),
                     lam_g=lam_g, moved=[{k: set() for k in default} for _ in grids])

    def parameters(self, grids: list[dict[str, np.ndarray]]) -> np.ndarray:
        if not self.ws:
            return parameter_vector(self.problem, self._rinst, grids)
        work = self.ws[0].work
        return np.concatenate([work.param_vector({**ws.grids(g), **inst.parameter_values()})
                               for g, inst, ws in zip(grids, self._rinst.insts, self.ws)])

    @property
    def _rinst(self) -> RobustInstance:
        if self.rinst is None:
            raise DesignError("RobustSolve: the numbers of the solve are made by start().")
        return self.rinst

    def peak_checks(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                    factor: int) -> list[Miss]:
        out = []
        for j, (c, inst) in enumerate(zip(self.rnlp.copies, self._rinst.insts)):
            checks = check_peaks(self.problem, inst, copy_x(self.problem, self.rnlp, j, x),
                                 grids[j], factor, clip=False)
            out += [Miss(j, k, chk, c.name) for k, chk in checks.items()]
        return out

    def restart(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                missed: list[Miss]) -> np.ndarray:
        return self._feasible_epigraph(x, grids, 1.001)


    def _feasible_epigraph(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                           margin_: float) -> np.ndarray:
        """x with every copy's epigraph variables (and T) at least on its grid peak."""
        problem, rnlp = self.problem, self.rnlp
        nz, x = rnlp.nz, x.copy()
        fs = []
        for j, (c, inst) in enumerate(zip(rnlp.copies, self._rinst.insts)):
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

    # ---------------------------------------------------------------- report
    def report(self, sol: dict[str, Any], grids: list[dict[str, np.ndarray]],
               run: RunSummary) -> RobustResult:
        """The plain report of every scenario (each copy's x, multipliers and grids), the
        one design's report at the nominal vehicle, and the aggregate."""
        problem, rnlp, rinst = self.problem, self.rnlp, self._rinst
        nz = rnlp.nz
        if self.ws:
            sol = self._lift(sol, grids)
        x = np.array(sol["x"]).ravel()
        lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
        scen, extra_ok = self._scenario_reports(x, lam_x, lam_g, grids, run)
        if run.ok and not (all(s.feasible for s in scen) and extra_ok):
            bad = [s.name for s in scen if not s.feasible]
            run = dataclasses.replace(
                run, ok=False, status=run.status + " (constraint violated)",
                message=(f"FAILED: IPOPT reported success, but re-evaluated the constraints "
                         f"of the scenarios {bad or [NOMINAL]} are violated. No optimised "
                         "design is returned."))
        ok = run.ok
        base = self._nominal_report(x, lam_x, grids, run)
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
        fields.update(success=ok, status=run.status, message=run.message,
                      objective_after=worst_after, objective_fine=worst_fine,
                      fun=float(sol["f"]) * rinst.fun_scale, active_constraints=actives,
                      vehicle=problem.vehicle_at(problem.design_values(x[:nz]),
                                                 rinst.nominal.p0) if ok else None,
                      x=problem.design_values(x[:nz]) if ok else {},
                      solution={"x": x, "g": np.array(sol["g"]).ravel(), "lam_x": lam_x,
                                "lam_g": lam_g, "lam_p": np.zeros(0)},
                      x_names=list(rnlp.x_names), g_names=list(rnlp.g_names))
        return RobustResult(**fields, scenarios=scen, aggregate=problem.aggregate,
                            scenario_grids=grids, objective_nominal=base.objective_after)

    def _scenario_reports(self, x: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray,
                          grids: list[dict[str, np.ndarray]], run: RunSummary
                          ) -> tuple[list[ScenarioReport], bool]:
        """One ScenarioReport per objective copy, and whether the extra nominal copy (if
        any) meets its constraints."""
        rnlp = self.rnlp
        epi = list(lam_g[rnlp.epigraph_rows])
        scen: list[ScenarioReport] = []
        extra_ok = True
        for j, c in enumerate(rnlp.copies):
            rj, imposed, feasible = self._copy_report(j, (x, lam_x, lam_g), grids[j], run)
            if not c.objective:                      # the extra nominal copy
                extra_ok = feasible
                continue
            mult = self._multiplier(x, rj.solution["lam_g"], epi, len(scen))
            scen.append(ScenarioReport(name=c.name, objective=rj.objective_after,
                                       active=False, multiplier=mult, constraints=imposed))
            scen[-1].result = rj
        worst = max(s.objective for s in scen)
        for s in scen:
            s.active = (s.objective >= worst - ACTIVE_RTOL * abs(worst)
                        if rnlp.weights is None else s.multiplier > 0)
        return scen, extra_ok

    def _copy_report(self, j: int, point: tuple[np.ndarray, np.ndarray, np.ndarray],
                     grids: dict[str, np.ndarray], run: RunSummary
                     ) -> tuple[OptimizationResult, list[ReportEntry], bool]:
        """Copy ``j``'s plain report at the robust ``point = (x, lam_x, lam_g)``, the
        constraints it imposes, and whether they hold."""
        problem, rnlp, nlp = self.problem, self.rnlp, self.nlp
        x, lam_x, lam_g = point
        c, inst, nz = rnlp.copies[j], self._rinst.insts[j], rnlp.nz
        xj = copy_x(problem, rnlp, j, x)
        fj, gj = numeric_nlp(problem, xj, grids, inst)
        lgj = np.zeros(len(nlp.g_names))
        lgj[c.rows] = lam_g[c.g_slice]
        lxj = np.zeros(len(nlp.x_names))
        lxj[:nz] = lam_x[:nz]
        lxj[nz:] = lam_x[c.x_index]
        sj = {"x": xj, "g": gj, "lam_x": lxj, "lam_g": lgj, "lam_p": np.zeros(0), "f": fj}
        rj = report(problem, inst, sj, grids, run, clip=False)
        p = problem.parameters(problem.design_values(xj[:nz], clip=False), inst.p0)
        imposed = _copy_constraints(problem, nlp, c, inst, p, rj.grids)
        feasible = all(e.violation <= FEASIBILITY_RTOL * _bound(e) for e in imposed)
        return dataclasses.replace(rj, success=run.ok and feasible), imposed, feasible

    def _multiplier(self, x: np.ndarray, lam_g: np.ndarray, epi: list[float], k: int
                    ) -> float:
        """The multiplier of objective copy ``k`` in the aggregate (or its weight)."""
        rnlp = self.rnlp
        if rnlp.shared is not None:       # d(t)/d(row) of its epigraph rows: 2 t λ
            return float(sum(2 * x[rnlp.shared] * lam_g[sl].sum()
                             for o, sl in self.nlp.blocks if isinstance(o, tuple)))
        if rnlp.t_index is not None:
            return float(epi[k])
        return 1.0 if rnlp.weights is None else float(rnlp.weights[k])

    def _nominal_report(self, x: np.ndarray, lam_x: np.ndarray,
                        grids: list[dict[str, np.ndarray]], run: RunSummary
                        ) -> OptimizationResult:
        """The plain report of the one design at the nominal vehicle."""
        problem, rnlp, nlp = self.problem, self.rnlp, self.nlp
        nz, nominal = rnlp.nz, self._rinst.nominal
        g_nom = next((grids[j] for j, c in enumerate(rnlp.copies) if not c.objective),
                     {k: v for k, v in nlp.param_values.items() if k.startswith("grid.")})
        xn = start_point(problem, nominal, np.r_[x[:nz], np.zeros(len(nlp.x_names) - nz)],
                         margin=1.0, grids=g_nom)
        fn, gn = numeric_nlp(problem, xn, g_nom, nominal)
        lxn = np.zeros(len(nlp.x_names))
        lxn[:nz] = lam_x[:nz]
        sn = {"x": xn, "g": gn, "lam_x": lxn, "lam_g": np.zeros(len(nlp.g_names)),
              "lam_p": np.zeros(0), "f": fn}
        return report(problem, nominal, sn, g_nom, run)


def _objective_fine(r: OptimizationResult | None) -> float:
    return math.nan if r is None else float(r.objective_fine)


def _copy_constraints(problem: DesignProblem, nlp: NLP, c: Copy, inst: NLPInstance,
                      p: np.ndarray, grids: Mapping[str, np.ndarray]) -> list[ReportEntry]:
    """The report entries of the constraints copy ``c`` of ``problem``'s ``nlp`` imposes,
    at the parameters ``p``."""
    rows = set(int(r) for r in c.rows)
    out = []
    for owner, sl in nlp.blocks:
        if isinstance(owner, tuple) or sl.start not in rows:
            continue
        k = parameter_index(problem.constraints, owner)
        out += inst.constraints[k].report(problem.model, p, inst.baselines[k],
                                          grids.get(grid_key(problem, k)))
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
        out.append(ScenarioReport(name=c.name, objective=objective, active=False,
                                  multiplier=math.nan,
                                  constraints=_copy_constraints(problem, nlp, c, inst, p,
                                                              grid)))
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
