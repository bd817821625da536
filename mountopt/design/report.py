"""The report of a solve: every number re-evaluated, the active sets, the peak checks.

:func:`report` turns IPOPT's solution into an
:class:`~mountopt.design.optimization_result.OptimizationResult`: metrics before / after /
on the fine grids through ``metric.numeric`` (PlanarModel.frequency_response,
not the NLP graph), constraint reports with a feasibility check to
:data:`FEASIBILITY_RTOL`, active bounds and constraints with their
sensitivities, and the band-peak checks of :func:`check_peaks`. Every metric
is taken at the run-time speed of the solve (the instance's metrics).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from mountopt.design.constraints import Constraint, MountSystemModeBounds, ReportEntry
from mountopt.design.limits import parameter_index
from mountopt.design.nlp import NLP, build_nlp
from mountopt.design.nlp_instance import NLPInstance, grid_key
from mountopt.design.optimization_result import Active, OptimizationResult
from mountopt.design.problem import DesignProblem
from mountopt.design.solve_steps import RunSummary
from mountopt.errors import NonFiniteError, ParameterError
from mountopt.metrics.base import PeakCheck, SampledPeak
from mountopt.modal.mount_system import mode_frequencies

__all__ = ["FEASIBILITY_RTOL", "band_peaks", "check_peaks", "failure_message", "report"]

FEASIBILITY_RTOL = 1e-6
"""A returned design must meet every constraint, re-evaluated, to this relative tolerance."""


def band_peaks(problem: DesignProblem, inst: NLPInstance) -> dict[str, SampledPeak]:
    """The band-peak metrics of the NLP (at the run-time speed) by grid key."""
    return {k: inst.metric(which) for k, which in _peak_owners(problem, inst).items()}


def _peak_owners(problem: DesignProblem, inst: NLPInstance) -> dict[str, tuple[str, int]]:
    """Whose metric each band peak's grid key is (:meth:`NLPInstance.metric`)."""
    nlp = build_nlp(problem)
    out = {}
    for k, term in enumerate(nlp.terms):
        if "grid_key" in term:
            out[term["grid_key"]] = ("term", k)
    for ci, con in enumerate(inst.constraints):
        if isinstance(con, Constraint) and isinstance(con.metric, SampledPeak):
            out[grid_key(problem, ci)] = ("constraint", ci)
    return out


def check_peaks(problem: DesignProblem, inst: NLPInstance, x: np.ndarray,
                grids: dict[str, np.ndarray], factor: int,
                clip: bool = True) -> dict[str, PeakCheck]:
    """:meth:`SampledPeak.check` of every band peak at the design of x, on its grid
    (``clip=False``: the design of x as it is, see :func:`start_point`).

    The checks of one design on one set of grids are made once per instance (the
    solve's last verification is also its report's), and each check's grid peak is the
    metric's value there (:meth:`NLPInstance.metric_value`, the report's "after")."""
    nz = len(problem.bound)
    p = problem.parameters(problem.design_values(x[:nz], clip=clip), inst.p0)
    owners = _peak_owners(problem, inst)
    key = b"\0".join([p.tobytes(), repr((factor, sorted(owners))).encode(),
                      *(np.asarray(grids[k], dtype=float).tobytes() for k in sorted(owners))])
    if key not in inst.peak_memo:
        if len(inst.peak_memo) >= 8:
            inst.peak_memo.pop(next(iter(inst.peak_memo)))
        checks = {k: inst.metric(w).check(problem.model, p, grids[k], factor)
                  for k, w in owners.items()}
        for k, w in owners.items():
            inst.remember(problem.model, w, p, grids[k], checks[k].grid_peak)
        inst.peak_memo[key] = checks
    return dict(inst.peak_memo[key])


_STATUS_TEXT = {
    "Infeasible_Problem_Detected": "IPOPT detected that the constraints cannot be satisfied "
                                   "within the bounds (locally infeasible problem).",
    "Maximum_Iterations_Exceeded": "IPOPT stopped at the iteration limit (max_iter) before "
                                   "converging.",
    "Invalid_Number_Detected": "IPOPT met a NaN or Inf in the objective, the constraints or "
                               "their derivatives.",
    "Restoration_Failed": "IPOPT's feasibility restoration failed.",
    "Maximum_CpuTime_Exceeded": "IPOPT stopped at the CPU time limit.",
    "Maximum_WallTime_Exceeded": "IPOPT stopped at the wall time limit.",
    "Search_Direction_Becomes_Too_Small": "IPOPT's search direction became too small.",
    "Diverging_Iterates": "IPOPT's iterates diverged.",
    "Error_In_Step_Computation": "IPOPT failed to compute a step.",
    "User_Requested_Stop": "The solve was stopped.",
    "NonIpopt_Exception_Thrown": "An evaluation raised an error (non-finite value?).",
}


def failure_message(status: str, stats: dict[str, Any]) -> str:
    text = _STATUS_TEXT.get(status, "IPOPT did not converge.")
    extra = ""
    if status == "Invalid_Number_Detected" or "nan" in str(stats.get("unified_return_status",
                                                                        "")).lower():
        extra = (" Check the start point: every metric must be finite there (a NaN-producing "
                 "start cannot be solved).")
    return (f"FAILED: {status}. {text}{extra} No optimised design is returned "
            "(result.vehicle is None); result.last_iterate holds IPOPT's last point.")


def _active(problem: DesignProblem, nlp: NLP, inst: NLPInstance, x: np.ndarray, g: np.ndarray,
            lam_x: np.ndarray, lam_g: np.ndarray, tol: float = 1e-6
            ) -> tuple[list[Active], list[Active]]:
    bounds, cons = [], []
    lam_scale = inst.fun_scale
    lbg, ubg = inst.lbg, inst.ubg
    for k, b in enumerate(problem.bound):
        for side, zb, vb in (("lower", nlp.lbx[k], b.var.lower), ("upper", nlp.ubx[k],
                                                                   b.var.upper)):
            if abs(x[k] - zb) <= tol * max(1.0, abs(zb)) and abs(lam_x[k]) > 1e-9:
                sens = -lam_x[k] / b.var.dv_dz(vb) * lam_scale
                bounds.append(Active(b.var.label, side, float(b.var.from_scaled(x[k])),
                                     float(vb), float(lam_x[k]), float(sens)))
    for owner, sl in nlp.blocks:
        if isinstance(owner, tuple):
            continue
        if isinstance(owner, MountSystemModeBounds):
            cons += _active_modes(problem, owner, x, lam_g[sl], lam_scale, inst)
            continue
        for i in range(sl.start, sl.stop):
            for side, gb in (("lower", lbg[i]), ("upper", ubg[i])):
                if not math.isfinite(gb) or abs(g[i] - gb) > tol * max(1.0, abs(gb)):
                    continue
                if abs(lam_g[i]) <= 1e-9:
                    continue
                name = nlp.g_names[i]
                if isinstance(owner, Constraint) and not isinstance(owner.metric, SampledPeak):
                    s = inst.row_scales[parameter_index(problem.constraints, owner)]
                    value, bound = g[i] * s, gb * s
                    sens = -lam_g[i] / s * lam_scale
                elif isinstance(owner, Constraint):
                    s = inst.row_scales[parameter_index(problem.constraints, owner)]
                    value, bound = math.sqrt(max(g[i], 0)) * s, math.sqrt(gb) * s
                    sens = -lam_g[i] * 2 * bound / s**2 * lam_scale
                else:
                    value, bound, sens = g[i], gb, math.nan
                cons.append(Active(name, side, float(value), float(bound), float(lam_g[i]),
                                   float(sens)))
    return bounds, cons


def _active_modes(problem: DesignProblem, con: MountSystemModeBounds, x: np.ndarray,
                  lam: np.ndarray,
                  lam_scale: float, inst: NLPInstance, rtol: float = 1e-5) -> list[Active]:
    """Active mode bounds; sensitivity d fun/d f_bound = λᵀ ∂g/∂f_bound (central difference)."""
    nlp = build_nlp(problem)
    p = problem.parameters(problem.design_values(x[:len(problem.bound)]), inst.p0)
    aux = x[nlp.aux_slices[parameter_index(problem.constraints, con)]]
    f = mode_frequencies(problem.model, p, con.modulus)
    out = []
    sides = [s for s, b in (("min", con.f_min), ("max", con.f_max)) if b is not None]
    for k, side in enumerate(sides):
        bound = con.f_min if side == "min" else con.f_max
        value = f[0] if side == "min" else f[-1]
        if abs(value - bound) > rtol * bound:
            continue
        rows = slice(6 * k, 6 * k + 6)
        h = 1e-6 * bound

        def g(fb: float, side: str = side, rows: slice = rows) -> np.ndarray:
            c = dataclasses.replace(con, **({"f_min": fb} if side == "min" else {"f_max": fb}))
            return c.numeric_rows(problem.model, p, 0.0, None, aux)[rows]

        dg = (g(bound + h) - g(bound - h)) / (2 * h)
        out.append(Active(f"{con.name}.{'lowest' if side == 'min' else 'highest'}",
                          "lower" if side == "min" else "upper", float(value), float(bound),
                          float(np.max(np.abs(lam[rows]))),
                          float(lam[rows] @ dg * lam_scale)))
    return out


def _reports(problem: DesignProblem, p: np.ndarray, grids: dict[str, np.ndarray],
             inst: NLPInstance) -> list[ReportEntry]:
    out = []
    for ci, con in enumerate(inst.constraints):
        grid = grids.get(grid_key(problem, ci))
        if isinstance(con, Constraint):     # its metric's value, shared with the tables
            value = inst.metric_value(problem.model, ("constraint", ci), p, grid)
            out += con.report(problem.model, p, inst.baselines[ci], grid, value=value)
        else:
            out += con.report(problem.model, p, inst.baselines[ci], grid)
    return out


def _metrics(problem: DesignProblem, inst: NLPInstance, p: np.ndarray,
             grids: dict[str, np.ndarray], fine: bool = False,
             factor: int = 2, known: dict[str, float] | None = None) -> dict[str, float]:
    """Every objective and constraint metric at p (``fine``: the objective's on grids
    ``factor`` times as fine, what ``objective_fine`` is made of; ``known``: values
    already computed, by metric name)."""
    out: dict[str, float] = dict(known or {})
    nlp = build_nlp(problem)
    items = [(("term", k), t.get("grid_key")) for k, t in enumerate(nlp.terms)]
    for ci, con in enumerate(inst.constraints):
        if isinstance(con, Constraint) and not fine:
            items.append((("constraint", ci), grid_key(problem, ci)))
    for which, key in items:
        m = inst.metric(which)
        if m.name in out:
            continue
        if fine:
            out[m.name] = m.fine(problem.model, p, factor)
        else:
            out[m.name] = inst.metric_value(problem.model, which, p, grids.get(key))
    return out


def _objective(problem: DesignProblem, values: dict[str, float], inst: NLPInstance) -> float:
    nlp = build_nlp(problem)
    if len(nlp.terms) == 1:
        return values[nlp.terms[0]["metric"].name]
    return float(sum(t["weight"] * values[t["metric"].name] / s
                     for t, s in zip(nlp.terms, inst.term_scales)))


def report(problem: DesignProblem, inst: NLPInstance, sol: dict[str, Any],
           grids: dict[str, np.ndarray], run: RunSummary,
           clip: bool = True) -> OptimizationResult:
    """The OptimizationResult of IPOPT's solution ``sol`` on the band-peak ``grids``
    (module docstring); ``run`` says how the solve went.

    ``clip=False`` takes the design of x as it is (a scenario's part tolerance,
    :mod:`mountopt.design.robust_nlp`, may leave the variables' bounds)."""
    ok, status, message = run.ok, run.status, run.message
    factor, cinfo = run.settings.verify_factor, run.cinfo
    nlp = build_nlp(problem)
    x = np.array(sol["x"]).ravel()
    g = np.array(sol["g"]).ravel()
    lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
    lam_p = np.array(sol["lam_p"]).ravel()
    if nlp.derived:     # not the multipliers of parameters set from a grid (they are last)
        lam_p = lam_p[:min(nlp.param_slices[k].start for k in nlp.derived)]
    nz = len(problem.bound)
    finite = bool(np.all(np.isfinite(x)))
    last = problem.design_values(x[:nz], clip=clip) if finite else {}
    vehicle = None
    if ok:
        try:
            vehicle = problem.vehicle_at(last, inst.p0)
        except ParameterError as err:  # e.g. an optimum that crushes a mount (plausibility)
            ok, message = False, f"FAILED: the optimum is not a valid vehicle: {err}"
    p_after = problem.parameters(last, inst.p0) if finite else inst.p0
    after: dict[str, float] = {}
    if finite:
        try:                      # a last iterate that re-evaluates to NaN has no tables
            after = _metrics(problem, inst, p_after, grids)
        except NonFiniteError as err:
            finite, ok, vehicle = False, False, None
            message = f"{message} The last iterate does not re-evaluate to finite numbers: {err}"
    reports = _reports(problem, p_after, grids, inst) if finite else []
    if ok:                        # re-evaluated, every constraint must hold
        worst = max(reports, default=None,
                    key=lambda c: c.violation / max(abs(b) for b in (c.lower, c.upper)
                                                    if b is not None))
        if worst is not None:
            bound = max(abs(b) for b in (worst.lower, worst.upper) if b is not None)
            if worst.violation > FEASIBILITY_RTOL * bound:
                ok, vehicle = False, None
                status += " (constraint violated)"
                message = (f"FAILED: IPOPT reported {status.split(' (')[0]}, but re-evaluated "
                           f"through PlanarModel.frequency_response the constraint "
                           f"{worst.name!r} = {worst.value:.6g} {worst.unit} violates its bound "
                           f"by {worst.violation:.3g} (> {FEASIBILITY_RTOL:g} relative). No "
                           "optimised design is returned.")
    default_grids = {k: v for k, v in nlp.param_values.items() if k in grids}
    before = _metrics(problem, inst, inst.p0, default_grids)
    peaks = band_peaks(problem, inst)
    peak_checks = check_peaks(problem, inst, x, grids, factor, clip) if finite else {}
    # a band peak on its default grid: the peak check's fine grid is the metric's own
    known = {peaks[k].name: pc.fine_peak for k, pc in peak_checks.items()
             if math.isfinite(pc.fine_peak) and k in default_grids
             and np.array_equal(np.sort(np.asarray(grids[k], dtype=float)), default_grids[k])}
    fine = (_metrics(problem, inst, p_after, grids, fine=True, factor=factor, known=known)
            if finite else {})
    for key, pc in peak_checks.items():       # the continuous maximum, not the fine grid's
        m = peaks[key]
        fine[m.name] = max(fine.get(m.name, 0.0), pc.refined_peak)
    ab, ac = _active(problem, nlp, inst, x, g, lam_x, lam_g) if finite else ([], [])
    fun = float(sol["f"]) * inst.fun_scale
    if cinfo:
        message += (f" Compiled NLP {'loaded from the cache' if cinfo.get('cached') else 'built'}"
                    f" ({cinfo['path']}).")
    return OptimizationResult(
        x=last if ok else {}, x_before={b.var.label: b.baseline for b in problem.bound},
        fun=fun, objective_before=_objective(problem, before, inst),
        objective_after=_objective(problem, after, inst) if after else math.nan,
        objective_fine=_objective(problem, fine, inst) if fine else math.nan,
        success=ok, status=status, message=message, nit=run.nit, wall_time=run.wall_time,
        build_time=run.build_time, solve_time=run.solve_time,
        constraints=reports,
        constraints_before=_reports(problem, inst.p0, default_grids, inst),
        active_bounds=ab, active_constraints=ac, vehicle=vehicle,
        vehicle_before=inst.vehicle, last_iterate=last, peak_checks=peak_checks,
        refinements=run.refinements, metrics_before=before, metrics_after=after, problem=problem,
        solution={"x": x, "g": g, "lam_x": lam_x, "lam_g": lam_g, "lam_p": lam_p},
        grids=grids, jit=run.settings.jit, options=dict(run.options), fixed=dict(inst.fixed),
        limits=dict(inst.limits), x_names=list(nlp.x_names), g_names=list(nlp.g_names))
