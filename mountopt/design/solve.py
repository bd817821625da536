"""Mount design optimisation with IPOPT on the model's CasADi graph.

>>> from mountopt.problems import hf_force             # doctest: +SKIP
>>> result = solve(hf_force.make_problem())            # doctest: +SKIP
>>> result.success, result.fun, result.objective_before  # doctest: +SKIP

:func:`solve` builds the NLP of a :class:`~mountopt.design.problem.DesignProblem`
(``model.frf(n)`` called with an MX parameter vector), solves it with
``nlpsol("ipopt")`` (``hessian_approximation="limited-memory"`` by default,
MUMPS), reads ``stats()["success"]`` and ``["return_status"]``, verifies every
band peak on a grid twice as fine plus a local search around its maxima, moves
grid points onto any peak the grid missed and re-solves (warm start, same
compiled functions: the grid is an NLP parameter), and returns an
:class:`OptimizationResult`. A failed solve has ``success=False``, a message
that says why, and ``vehicle=None``: it never hands back a design as if it
were optimal. :func:`kkt_check` verifies a returned optimum with its own
central finite differences of the numeric twin of the NLP
(:meth:`DesignProblem.numeric_nlp`, through
:meth:`PlanarModel.frequency_response`).
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.compiled import compiled_nlp
from mountopt.design.constraints import Constraint, MountSystemModeBounds, ReportEntry
from mountopt.design.problem import (
    RUNTIME_PARAMETERS,
    DesignError,
    DesignProblem,
    NLPInstance,
)
from mountopt.design.result import Active, OptimizationResult
from mountopt.design.solver_options import (
    DEFAULT_IPOPT_OPTIONS,
    SUCCESS_STATUSES,
    OptionError,
    ipopt_options,
)
from mountopt.errors import NonFiniteError
from mountopt.metrics.base import BandPeak, PeakCheck
from mountopt.physics.statics import mode_frequencies
from mountopt.vehicle.params import ParameterError

__all__ = [
    "DEFAULT_IPOPT_OPTIONS",
    "WARM_START_OPTIONS",
    "solve",
]


FEASIBILITY_RTOL = 1e-6
"""A returned design must meet every constraint, re-evaluated, to this relative tolerance."""


WARM_START_OPTIONS: dict[str, Any] = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
}
"""IPOPT options added by ``solve(..., warm_start=result)`` (the user's ``options``
override them). ``warm_start_init_point`` makes IPOPT start from the given x *and*
multipliers; the ``*_bound_push`` values (default 1e-3 / 1e-2 for a cold start)
keep the previous optimum, which sits on its active bounds, within 1e-6 of them
instead of pushing it back into the interior. Measured (PeakForce, 20
frequencies, 3 constraints, 2 variables; cold 54-65 iterations): warm starts
at m_p +2 % / +10 % & k_f −10 % / +30 % took 5 / 9 / 10 iterations; pushes of
1e-9 took 4 / 12 / 26, of 1e-3 6 / 8 / 9; ``mu_init`` (1e-6 ... 0.1) made no
difference with the adaptive barrier strategy of the defaults."""


def _solver(problem: DesignProblem, opts: dict[str, Any], jit: bool, cache_dir: Any,
            quiet: bool) -> tuple[ca.Function, dict[str, Any]]:
    """The nlpsol Function, cached on the problem by (options, jit, cache_dir)."""
    key = (repr(sorted(opts.items())), bool(jit), str(cache_dir), bool(quiet))
    cache = problem.__dict__.setdefault("_solvers", {})
    if key in cache:
        solver, info = cache[key]
        return solver, (dict(info, cached=True) if info else info)
    if len(cache) >= 8:
        cache.pop(next(iter(cache)))
    cache[key] = _new_solver(problem, opts, jit, cache_dir, quiet)
    return cache[key]


def _new_solver(problem: DesignProblem, opts: dict[str, Any], jit: bool, cache_dir: Any,
                quiet: bool) -> tuple[ca.Function, dict[str, Any]]:
    nlp = problem.nlp()
    info: dict[str, Any] = {}
    fun = nlp.fun
    if jit:
        fun, info = compiled_nlp(nlp.fun, str(opts.get("hessian_approximation", "exact")),
                                 cache_dir=cache_dir, verbose=not quiet)
    sopts = {"ipopt." + k: v for k, v in opts.items()}
    sopts["print_time"] = not quiet
    name = "mountopt_" + "_".join(w for w in re.split(r"[^A-Za-z0-9]+", problem.name) if w)
    try:
        return ca.nlpsol(name, "ipopt", fun, sopts), info
    except RuntimeError as err:
        msg = str(err)
        m = re.search(r"No such IPOPT option: (\S+)", msg)
        if m:
            raise OptionError(f"unknown IPOPT option {m.group(1)!r}.") from None
        if "option" in msg.lower():
            raise OptionError(f"IPOPT rejected the options {opts}: "
                              f"{msg.strip().splitlines()[-1]}") from None
        raise


def _move_grid(grid: np.ndarray, targets: np.ndarray, fixed: set[int]) -> np.ndarray:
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


def solve(problem: DesignProblem, *, fixed: Mapping[str, float] | None = None,
          limits: Mapping[str, float] | None = None,
          warm_start: OptimizationResult | None = None,
          x0: Mapping[str, float] | None = None,
          options: Mapping[str, Any] | None = None, quiet: bool = False, jit: bool = False,
          cache_dir: str | os.PathLike | None = None, refine: bool = True,
          max_refinements: int = 3, peak_rtol: float = 1e-3,
          verify_factor: int = 2) -> OptimizationResult:
    """Solve a design problem with IPOPT.

    One built (and, with ``jit``, compiled) NLP serves every ``fixed`` /
    ``limits`` variant: they change only NLP parameter values and row bounds.

    Parameters
    ----------
    problem : DesignProblem
    fixed : dict, optional
        Run-time values of non-design parameters ``{name: value}`` [SI], names
        of :func:`mountopt.vehicle.params.parameter_names` (``*`` wildcards allowed).
        The optimum is that of ``DesignProblem(vehicle=<vehicle with these
        fields>, ...)``: relative-constraint baselines, objective scales and
        start values are recomputed at the overridden vehicle, which is the
        result's ``vehicle_before``. Unknown or design-driven names raise
        DesignError; an invalid vehicle raises ParameterError.
    limits : dict, optional
        Run-time limits of constraints ``{label: value}``: the number given to
        the constraint (upper of ``at_most``, lower of ``at_least`` [metric
        unit]: the constraint's ``upper`` / ``lower`` field; for a relative
        constraint the *multiple* r of the baseline, bound = r·baseline, e.g.
        1.05 for ``not_worse_than(m, 0.05)``);
        ``"label.lower"`` / ``"label.upper"`` for either side. See
        :meth:`DesignProblem.instance`.
    warm_start : OptimizationResult, optional
        Start from a previous result of a problem with the same NLP structure
        (same variable and row names, else DesignError): its x (design,
        epigraph t, auxiliary), multipliers and band-peak grids, with
        :data:`WARM_START_OPTIONS`. The epigraph variables are reset to the
        grid peak at the start design, so the start is feasible for them
        under the new ``fixed`` / ``limits``.
    x0 : dict, optional
        Start values by variable name (default each variable's ``initial``);
        not together with ``warm_start``.
    options : dict, optional
        IPOPT options merged over :data:`DEFAULT_IPOPT_OPTIONS` (and
        :data:`WARM_START_OPTIONS`; names with or without the ``"ipopt."``
        prefix); unknown names raise OptionError.
    quiet : bool
        Suppress IPOPT's iteration log and timing.
    jit : bool
        Compile the NLP to C (cached on disk across runs, see
        :mod:`mountopt.design.compiled`); otherwise CasADi's interpreted virtual machine.
    cache_dir : path, optional
        Cache directory of compiled NLPs.
    refine : bool
        After a successful solve, check every band peak on a grid
        ``verify_factor`` times as fine and by a local search; if the true
        peak exceeds the grid peak by more than ``peak_rtol``, move grid
        points onto the missed peaks and re-solve (at most ``max_refinements``
        times). A peak still unresolved then makes ``success`` False.
    max_refinements : int
    peak_rtol : float
        Relative tolerance of the peak verification.
    verify_factor : int
        Refinement factor of the verification grids.

    Returns
    -------
    OptimizationResult
    """
    t_start = time.perf_counter()
    nlp = problem.nlp()
    inst = problem.instance(fixed, limits)
    if warm_start is not None:
        _check_warm_start(problem, nlp, warm_start, x0)
    opts = ipopt_options(options, quiet)
    if warm_start is not None:
        user = {k[len("ipopt."):] if k.startswith("ipopt.") else k for k in (options or {})}
        opts.update({k: v for k, v in WARM_START_OPTIONS.items() if k not in user})
    solver, cinfo = _solver(problem, opts, jit, cache_dir, quiet)
    build_time = time.perf_counter() - t_start
    x_init = inst.x0.copy()
    if x0:
        unknown = set(x0) - set(problem.variable_names)
        if unknown:
            raise DesignError(f"solve: x0 names unknown variables {sorted(unknown)}; variables "
                              f"are {problem.variable_names}.")
        for k, b in enumerate(problem.bound):
            if b.var.label in x0:
                b.var._check_initial(float(x0[b.var.label]))
                x_init[k] = float(b.var.to_scaled(float(x0[b.var.label])))
        x_init = problem.start_point(inst, x_init)
    grids = {k: v.copy() for k, v in nlp.param_values.items() if k.startswith("grid.")}
    lam_x0 = lam_g0 = None
    if warm_start is not None:
        grids.update({k: np.array(v, dtype=float) for k, v in warm_start.grids.items()
                      if k in grids and np.size(v) == np.size(grids[k])})
        x_init = np.clip(np.array(warm_start.solution["x"], dtype=float), nlp.lbx, nlp.ubx)
        # the epigraph t on the grid peak of the start design: feasible under the new
        # fixed / limits (the multipliers are kept)
        x_init = problem.start_point(inst, x_init, margin=1.0, grids=grids, aux=False)
        lam_x0 = np.array(warm_start.solution["lam_x"], dtype=float)
        lam_g0 = np.array(warm_start.solution["lam_g"], dtype=float)
    moved: dict[str, set[int]] = {k: set() for k in grids}
    peaks = _band_peaks(problem)
    nit, refinements, solve_time = 0, 0, 0.0
    message = ""
    pvals = inst.parameter_values()
    while True:
        t0 = time.perf_counter()
        args = dict(x0=x_init, lbx=nlp.lbx, ubx=nlp.ubx, lbg=inst.lbg, ubg=inst.ubg,
                    p=nlp.param_vector({**grids, **pvals}))
        if lam_x0 is not None:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        sol = solver(**args)
        solve_time += time.perf_counter() - t0
        stats = solver.stats()
        nit += int(stats.get("iter_count", 0))
        status = str(stats.get("return_status", "unknown"))
        ok = bool(stats.get("success", False)) and status in SUCCESS_STATUSES
        x_sol = np.array(sol["x"]).ravel()
        if not ok:
            message = _failure_message(status, stats)
            break
        checks = _check_peaks(problem, peaks, x_sol, grids, verify_factor, inst)
        missed = {k: c for k, c in checks.items() if c.excess > peak_rtol}
        if not missed:
            message = (f"IPOPT: {status}." + (f" Band peaks verified on grids {verify_factor}x "
                                              f"as fine within {peak_rtol:.1e}"
                                              f" after {refinements} grid refinement(s)."
                                              if peaks else ""))
            break
        if not refine or refinements >= max_refinements:
            ok = False
            worst = max(missed.items(), key=lambda kv: kv[1].excess)
            status = status + " (peak not resolved)"
            message = (f"IPOPT converged ({stats['return_status']}), but the band peak "
                       f"{worst[0]!r} between grid points exceeds the grid maximum by "
                       f"{100 * worst[1].excess:.3f} % (> {100 * peak_rtol:.3f} %) after "
                       f"{refinements} refinement(s): the design is not verified. Increase "
                       "n_frequencies or max_refinements.")
            break
        for k, c in missed.items():
            grids[k] = _move_grid(grids[k], c.peak_frequencies[:8], moved[k])
        refinements += 1
        x_init = x_sol.copy()
        for ti, term in enumerate(nlp.terms):   # keep the epigraph feasible on the new grid
            if "t_index" in term and term["grid_key"] in missed:
                x_init[term["t_index"]] = max(x_init[term["t_index"]],
                                              1.001 * missed[term["grid_key"]].refined_peak
                                              / inst.term_scales[ti])
        lam_x0, lam_g0 = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
        if not quiet:
            print(f"mountopt: band peak missed by the grid ({', '.join(missed)}); moved grid "
                  f"points onto it, re-solving (refinement {refinements}).")
    return _result(problem, nlp, inst, sol, ok, status, message, nit, grids, refinements,
                   build_time, solve_time, time.perf_counter() - t_start, verify_factor, jit,
                   cinfo, opts)


def _check_warm_start(problem: DesignProblem, nlp: Any, prev: Any, x0: Any) -> None:
    if not isinstance(prev, OptimizationResult):
        raise DesignError(f"solve: warm_start must be an OptimizationResult; got "
                          f"{type(prev).__name__}.")
    if x0:
        raise DesignError("solve: give x0 or warm_start, not both (a warm start starts from "
                          "the previous result's x).")
    xn = prev.x_names or prev.problem.nlp().x_names
    gn = prev.g_names or prev.problem.nlp().g_names
    if list(xn) != list(nlp.x_names) or list(gn) != list(nlp.g_names):
        diff = [a for a in (set(xn) ^ set(nlp.x_names))][:5]
        raise DesignError(f"solve: warm_start comes from a problem of another structure "
                          f"({len(xn)} variables / {len(gn)} rows, this one "
                          f"{len(nlp.x_names)} / {len(nlp.g_names)}"
                          + (f"; variables differ: {sorted(diff)}" if diff else "")
                          + "). Warm starts need the same variables, objective and "
                          "constraints.")
    x = prev.solution.get("x")
    if x is None or not np.all(np.isfinite(x)):
        raise DesignError("solve: warm_start has no finite solution vector to start from.")


def _band_peaks(problem: DesignProblem) -> dict[str, BandPeak]:
    nlp = problem.nlp()
    out = {}
    for term in nlp.terms:
        if "grid_key" in term:
            out[term["grid_key"]] = term["metric"]
    for ci, con in enumerate(problem.constraints):
        if isinstance(con, Constraint) and isinstance(con.metric, BandPeak):
            out[f"grid.constraint{ci}.{con.label}"] = con.metric
    return out


def _check_peaks(problem: DesignProblem, peaks: dict[str, BandPeak], x: np.ndarray,
                 grids: dict[str, np.ndarray], factor: int,
                 inst: NLPInstance | None = None) -> dict[str, PeakCheck]:
    base = None if inst is None else inst.p0
    p = problem.parameters(problem.design_values(x[:len(problem.bound)]), base)
    return {k: m.check(problem.model, p, grids[k], factor) for k, m in peaks.items()}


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


def _failure_message(status: str, stats: dict[str, Any]) -> str:
    text = _STATUS_TEXT.get(status, "IPOPT did not converge.")
    extra = ""
    if status == "Invalid_Number_Detected" or "nan" in str(stats.get("unified_return_status",
                                                                        "")).lower():
        extra = (" Check the start point: every metric must be finite there (a NaN-producing "
                 "start cannot be solved).")
    return (f"FAILED: {status}. {text}{extra} No optimised design is returned "
            "(result.vehicle is None); result.last_iterate holds IPOPT's last point.")


def _active(problem: DesignProblem, nlp: Any, inst: NLPInstance, x: np.ndarray, g: np.ndarray,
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
                if isinstance(owner, Constraint) and not isinstance(owner.metric, BandPeak):
                    s = inst.row_scales[_ci(problem, owner)]
                    value, bound = g[i] * s, gb * s
                    sens = -lam_g[i] / s * lam_scale
                elif isinstance(owner, Constraint):
                    s = inst.row_scales[_ci(problem, owner)]
                    value, bound = math.sqrt(max(g[i], 0)) * s, math.sqrt(gb) * s
                    sens = -lam_g[i] * 2 * bound / s**2 * lam_scale
                else:
                    value, bound, sens = g[i], gb, math.nan
                cons.append(Active(name, side, float(value), float(bound), float(lam_g[i]),
                                   float(sens)))
    return bounds, cons


def _ci(problem: DesignProblem, con: Any) -> int:
    return next(i for i, c in enumerate(problem.constraints) if c is con)


def _active_modes(problem: DesignProblem, con: MountSystemModeBounds, x: np.ndarray,
                  lam: np.ndarray, lam_scale: float, inst: NLPInstance,
                  rtol: float = 1e-5) -> list[Active]:
    """Active mode bounds; sensitivity d fun/d f_bound = λᵀ ∂g/∂f_bound (central difference)."""
    import dataclasses
    nlp = problem.nlp()
    p = problem.parameters(problem.design_values(x[:len(problem.bound)]), inst.p0)
    aux = x[nlp.aux_slices[id(con)]]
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
    for ci, con in enumerate(problem.constraints):
        grid = grids.get(f"grid.constraint{ci}.{con.label}")
        out += inst.constraints[ci].report(problem.model, p, inst.baselines[ci], grid)
    return out


def _metrics(problem: DesignProblem, p: np.ndarray, grids: dict[str, np.ndarray],
             fine: bool = False, factor: int = 2) -> dict[str, float]:
    out: dict[str, float] = {}
    nlp = problem.nlp()
    items = [(t["metric"], t.get("grid_key")) for t in nlp.terms]
    for ci, con in enumerate(problem.constraints):
        if isinstance(con, Constraint):
            items.append((con.metric, f"grid.constraint{ci}.{con.label}"))
    for m, key in items:
        if m.name in out:
            continue
        if fine:
            out[m.name] = m.fine(problem.model, p, factor)
        elif isinstance(m, BandPeak):
            out[m.name] = m.numeric(problem.model, p, grids.get(key))
        else:
            out[m.name] = m.numeric(problem.model, p)
    return out


def _objective(problem: DesignProblem, values: dict[str, float], inst: NLPInstance) -> float:
    nlp = problem.nlp()
    if len(nlp.terms) == 1:
        return values[nlp.terms[0]["metric"].name]
    return float(sum(t["weight"] * values[t["metric"].name] / s
                     for t, s in zip(nlp.terms, inst.term_scales)))


def _result(problem: DesignProblem, nlp: Any, inst: NLPInstance, sol: dict[str, Any], ok: bool,
            status: str, message: str, nit: int, grids: dict[str, np.ndarray],
            refinements: int, build_time: float, solve_time: float, wall: float, factor: int,
            jit: bool, cinfo: dict[str, Any], opts: dict[str, Any]) -> OptimizationResult:
    x = np.array(sol["x"]).ravel()
    g = np.array(sol["g"]).ravel()
    lam_x, lam_g = np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
    lam_p = np.array(sol["lam_p"]).ravel()
    nz = len(problem.bound)
    finite = bool(np.all(np.isfinite(x)))
    last = problem.design_values(x[:nz]) if finite else {}
    vehicle = None
    if ok:
        try:
            vehicle = problem.vehicle_at(last, inst.p0)
        except ParameterError as err:  # pragma: no cover - bounds are checked up front
            ok, message = False, f"FAILED: the optimum is not a valid vehicle: {err}"
    p_after = problem.parameters(last, inst.p0) if finite else inst.p0
    if finite:
        try:                      # a last iterate that re-evaluates to NaN has no tables
            _metrics(problem, p_after, grids)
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
    before = _metrics(problem, inst.p0, default_grids)
    after = _metrics(problem, p_after, grids) if finite else {}
    fine = _metrics(problem, p_after, grids, fine=True, factor=factor) if finite else {}
    peak_checks = _check_peaks(problem, _band_peaks(problem), x, grids, factor, inst) \
        if finite else {}
    for key, pc in peak_checks.items():       # the continuous maximum, not the fine grid's
        m = _band_peaks(problem)[key]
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
        success=ok, status=status, message=message, nit=nit, wall_time=wall,
        build_time=build_time, solve_time=solve_time,
        constraints=reports,
        constraints_before=_reports(problem, inst.p0, default_grids, inst),
        active_bounds=ab, active_constraints=ac, vehicle=vehicle,
        vehicle_before=inst.vehicle, last_iterate=last, peak_checks=peak_checks,
        refinements=refinements, metrics_before=before, metrics_after=after, problem=problem,
        solution={"x": x, "g": g, "lam_x": lam_x, "lam_g": lam_g, "lam_p": lam_p},
        grids=grids, jit=jit, options=dict(opts), fixed=dict(inst.fixed),
        limits=dict(inst.limits), x_names=list(nlp.x_names), g_names=list(nlp.g_names))
