"""Mount design optimisation with IPOPT on the model's CasADi graph.

>>> from mountopt.problems import hf_force             # doctest: +SKIP
>>> result = solve(hf_force.make_problem())            # doctest: +SKIP
>>> result.success, result.fun, result.objective_before  # doctest: +SKIP

:func:`solve` reads as its steps:

1. :func:`_build`: the NLP of the problem (:func:`~mountopt.design.nlp.build_nlp`,
   once per problem), the numbers of this solve
   (:func:`~mountopt.design.nlp_instance.instance`: ``fixed=`` including the
   speed, ``limits=``) and the IPOPT solver (``nlpsol("ipopt")``, compiled with
   ``jit``; kept per problem and options);
2. :func:`_start`: the start point (the variables' initial values, ``x0=``, or
   a warm start's x, multipliers and grids);
3. :func:`_ipopt`: one IPOPT run (``stats()["success"]`` and
   ``["return_status"]`` read); from a start that violates a row, with the
   monotone barrier of
   :data:`~mountopt.design.solver_options.INFEASIBLE_START_OPTIONS`;
4. :func:`_verify_peaks`: every band peak checked on a grid twice as fine plus a
   local search around its maxima; a missed peak moves grid points onto it and
   step 3 runs again (warm start, same compiled functions: the grid is an NLP
   parameter);
5. :func:`~mountopt.design.report.report`: the
   :class:`~mountopt.design.result.OptimizationResult`, every number
   re-evaluated. A failed solve has ``success=False``, a message that says why,
   and ``vehicle=None``: it never hands back a design as if it were optimal.

:func:`~mountopt.design.kkt.kkt_check` verifies a returned optimum with its own
central finite differences of the numeric twin of the NLP
(:func:`~mountopt.design.nlp_instance.numeric_nlp`).
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.compiled import compiled_nlp
from mountopt.design.jacobian import constraint_jacobian
from mountopt.design.nlp import NLP, build_nlp
from mountopt.design.nlp_instance import NLPInstance, instance, move_grid, start_point
from mountopt.design.problem import DesignProblem
from mountopt.design.report import check_peaks, failure_message, report
from mountopt.design.result import OptimizationResult
from mountopt.design.robust_solve import solve_robust
from mountopt.design.solver_options import (
    DEFAULT_IPOPT_OPTIONS,
    SUCCESS_STATUSES,
    OptionError,
    ipopt_options,
    options_for_start,
    user_option_names,
)
from mountopt.errors import DesignError

__all__ = [
    "DEFAULT_IPOPT_OPTIONS",
    "WARM_START_OPTIONS",
    "solve",
]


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
        of :func:`mountopt.vehicle.parameters.parameter_names` (``*`` wildcards allowed).
        The optimum is that of ``DesignProblem(vehicle=<vehicle with these
        fields>, ...)``: relative-constraint baselines, objective scales and
        start values are recomputed at the overridden vehicle, which is the
        result's ``vehicle_before``. Unknown or design-driven names raise
        DesignError; an invalid vehicle raises ParameterError. ``"speed"``
        sets the forward speed [m/s] of every metric (an NLP parameter: no
        rebuild, no recompile).
    limits : dict, optional
        Run-time limits of constraints ``{label: value}``: the number given to
        the constraint (upper of ``at_most``, lower of ``at_least`` [metric
        unit]: the constraint's ``upper`` / ``lower`` field; for a relative
        constraint the *multiple* r of the baseline, bound = r·baseline, e.g.
        1.05 for ``not_worse_than(m, 0.05)``);
        ``"label.lower"`` / ``"label.upper"`` for either side. See
        :func:`mountopt.design.nlp_instance.instance`.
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

    A problem with ``scenarios`` is solved over all of them in one NLP by
    :func:`mountopt.design.robust_solve.solve_robust` (a
    :class:`~mountopt.design.robust_solve.RobustResult`).

    Returns
    -------
    OptimizationResult
    """
    if problem.scenarios:
        return solve_robust(problem, fixed=fixed, limits=limits, warm_start=warm_start, x0=x0,
                            options=options, quiet=quiet, jit=jit, cache_dir=cache_dir,
                            refine=refine, max_refinements=max_refinements,
                            peak_rtol=peak_rtol, verify_factor=verify_factor)
    t_start = time.perf_counter()
    run = _build(problem, fixed, limits, warm_start, x0, options, quiet, jit, cache_dir)
    start = _start(problem, run, warm_start, x0)
    refinements, nit, solve_time = 0, 0, 0.0
    while True:
        step = _ipopt(run, start)
        nit, solve_time = nit + step.nit, solve_time + step.time
        if not step.ok:
            message = failure_message(step.status, step.stats)
            break
        message = _verify_peaks(problem, run, start, step, refinements,
                                refine and refinements < max_refinements, peak_rtol,
                                verify_factor)
        if message is not None:
            break
        refinements += 1
        if not quiet:
            print(f"mountopt: band peak missed by the grid ({', '.join(start.missed)}); moved "
                  f"grid points onto it, re-solving (refinement {refinements}).")
    message = _verified_message(step, message, start, refinements, peak_rtol, verify_factor)
    return report(problem, run.inst, step.sol, step.ok, step.status, message, nit, start.grids,
                  refinements, run.build_time, solve_time, time.perf_counter() - t_start,
                  verify_factor, jit, run.cinfo, step.opts)


# --------------------------------------------------------------------------- 1. build

@dataclass
class _Run:
    """What a solve runs: the built NLP, the numbers of this solve, and its solvers (one
    per set of IPOPT options, made on first use: compiled, cached per problem)."""

    nlp: NLP
    inst: NLPInstance
    opts: dict[str, Any]
    user: set[str]                # the IPOPT options the user set
    solver_for: Any               # opts -> (solver, compile info)
    problem_cache: dict[str, Any]     # problem.cache
    build_time: float = 0.0       # NLP, numbers, solvers and the start checks [s]
    cinfo: dict[str, Any] = field(default_factory=dict)    # the first solver's compile info


def _build(problem: DesignProblem, fixed: Any, limits: Any, warm_start: Any, x0: Any,
           options: Any, quiet: bool, jit: bool, cache_dir: Any) -> _Run:
    t0 = time.perf_counter()
    nlp = build_nlp(problem)
    inst = instance(problem, fixed, limits)
    if warm_start is not None:
        _check_warm_start(nlp, warm_start, x0)
    opts = ipopt_options(options, quiet)
    if warm_start is not None:
        user = user_option_names(options)
        opts.update({k: v for k, v in WARM_START_OPTIONS.items() if k not in user})
    return _Run(nlp, inst, opts, user_option_names(options),
                lambda o: _solver(problem, nlp, o, jit, cache_dir, quiet), problem.cache,
                time.perf_counter() - t0)


def _solver(problem: DesignProblem, nlp: NLP, opts: dict[str, Any], jit: bool,
            cache_dir: Any, quiet: bool) -> tuple[ca.Function, dict[str, Any]]:
    """The nlpsol Function, kept in ``problem.cache`` by (options, jit, cache_dir)."""
    key = (repr(sorted(opts.items())), bool(jit), str(cache_dir), bool(quiet))
    cache = problem.cache.setdefault("solvers", {})
    if key in cache:
        solver, info = cache[key]
        return solver, (dict(info, cached=True) if info else info)
    if len(cache) >= 8:
        cache.pop(next(iter(cache)))
    cache[key] = _new_solver(problem, nlp, opts, jit, cache_dir, quiet)
    return cache[key]


def _new_solver(problem: DesignProblem, nlp: NLP, opts: dict[str, Any], jit: bool,
                cache_dir: Any, quiet: bool) -> tuple[ca.Function, dict[str, Any]]:
    info: dict[str, Any] = {}
    fun = nlp.fun
    if jit:
        fun, info = compiled_nlp(nlp.fun, str(opts.get("hessian_approximation", "exact")),
                                 cache_dir=cache_dir, verbose=not quiet,
                                 overrides={"nlp_jac_g": partial(constraint_jacobian, nlp)})
        problem.cache["nlp_compiled"] = fun        # (x, p) -> (f, g), for the start check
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


def _check_warm_start(nlp: NLP, prev: Any, x0: Any) -> None:
    if not isinstance(prev, OptimizationResult):
        raise DesignError(f"solve: warm_start must be an OptimizationResult; got "
                          f"{type(prev).__name__}.")
    if x0:
        raise DesignError("solve: give x0 or warm_start, not both (a warm start starts from "
                          "the previous result's x).")
    xn = prev.x_names or build_nlp(prev.problem).x_names
    gn = prev.g_names or build_nlp(prev.problem).g_names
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


# --------------------------------------------------------------------------- 2. start point

@dataclass
class _Start:
    """The point IPOPT starts from, updated by every refinement."""

    x: np.ndarray
    grids: dict[str, np.ndarray]
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None
    moved: dict[str, set[int]] = field(default_factory=dict)
    missed: dict[str, Any] = field(default_factory=dict)


def _start(problem: DesignProblem, run: _Run, warm_start: Any, x0: Any) -> _Start:
    nlp, inst = run.nlp, run.inst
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
        x_init = start_point(problem, inst, x_init)
    grids = {k: v.copy() for k, v in nlp.param_values.items() if k.startswith("grid.")}
    start = _Start(x=x_init, grids=grids, moved={k: set() for k in grids})
    if warm_start is not None:
        grids.update({k: np.array(v, dtype=float) for k, v in warm_start.grids.items()
                      if k in grids and np.size(v) == np.size(grids[k])})
        x_ws = np.clip(np.array(warm_start.solution["x"], dtype=float), nlp.lbx, nlp.ubx)
        # the epigraph t on the grid peak of the start design: feasible under the new
        # fixed / limits (the multipliers are kept)
        start.x = start_point(problem, inst, x_ws, margin=1.0, grids=grids, aux=False)
        start.lam_x = np.array(warm_start.solution["lam_x"], dtype=float)
        start.lam_g = np.array(warm_start.solution["lam_g"], dtype=float)
    return start


# --------------------------------------------------------------------------- 3. IPOPT

@dataclass
class _Step:
    """One IPOPT run."""

    sol: dict[str, Any]
    stats: dict[str, Any]
    status: str
    ok: bool
    nit: int
    time: float
    opts: dict[str, Any] = field(default_factory=dict)   # the IPOPT options of this run


def _ipopt(run: _Run, start: _Start) -> _Step:
    """One IPOPT run from ``start`` (an infeasible start gets the monotone barrier of
    :data:`~mountopt.design.solver_options.INFEASIBLE_START_OPTIONS`). Choosing and
    making the solver counts as build time, the run as solve time."""
    t_build = time.perf_counter()
    args = dict(x0=start.x, lbx=run.nlp.lbx, ubx=run.nlp.ubx, lbg=run.inst.lbg,
                ubg=run.inst.ubg,
                p=run.nlp.param_vector({**start.grids, **run.inst.parameter_values()}))
    if start.lam_x is not None:
        args.update(lam_x0=start.lam_x, lam_g0=start.lam_g)
    opts = options_for_start(run.opts, run.user,
                             run.problem_cache.get("nlp_compiled", run.nlp.fun), start.x,
                             args["p"], run.nlp.lbx, run.nlp.ubx, run.inst.lbg, run.inst.ubg)
    solver, info = run.solver_for(opts)
    run.cinfo = run.cinfo or info
    t0 = time.perf_counter()
    run.build_time += t0 - t_build
    sol = solver(**args)
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    ok = bool(stats.get("success", False)) and status in SUCCESS_STATUSES
    return _Step(sol, stats, status, ok, int(stats.get("iter_count", 0)),
                 time.perf_counter() - t0, opts)


# --------------------------------------------------------------------------- 4. verify peaks

def _verify_peaks(problem: DesignProblem, run: _Run, start: _Start, step: _Step,
                  refinements: int, may_refine: bool, peak_rtol: float,
                  factor: int) -> str | None:
    """None after moving grid points onto missed peaks (re-solve); else the verdict:
    ``""`` (every peak resolved) or a failure message (``step`` marked failed)."""
    x_sol = np.array(step.sol["x"]).ravel()
    checks = check_peaks(problem, run.inst, x_sol, start.grids, factor)
    start.missed = {k: c for k, c in checks.items() if c.excess > peak_rtol}
    if not start.missed:
        return ""
    if not may_refine:
        worst = max(start.missed.items(), key=lambda kv: kv[1].excess)
        step.ok = False
        step.status += " (peak not resolved)"
        return (f"IPOPT converged ({step.stats['return_status']}), but the band peak "
                f"{worst[0]!r} between grid points exceeds the grid maximum by "
                f"{100 * worst[1].excess:.3f} % (> {100 * peak_rtol:.3f} %) after "
                f"{refinements} refinement(s): the design is not verified. Increase "
                "n_frequencies or max_refinements.")
    for k, c in start.missed.items():
        start.grids[k] = move_grid(start.grids[k], c.peak_frequencies[:8], start.moved[k])
    start.x = x_sol.copy()
    for ti, term in enumerate(run.nlp.terms):   # keep the epigraph feasible on the new grid
        if "t_index" in term and term["grid_key"] in start.missed:
            start.x[term["t_index"]] = max(start.x[term["t_index"]],
                                           1.001 * start.missed[term["grid_key"]].refined_peak
                                           / run.inst.term_scales[ti])
    start.lam_x = np.array(step.sol["lam_x"]).ravel()
    start.lam_g = np.array(step.sol["lam_g"]).ravel()
    return None


def _verified_message(step: _Step, message: str, start: _Start, refinements: int,
                      peak_rtol: float, factor: int) -> str:
    if not step.ok or message:
        return message
    return (f"IPOPT: {step.status}." + (f" Band peaks verified on grids {factor}x as fine "
                                        f"within {peak_rtol:.1e} after {refinements} grid "
                                        "refinement(s)." if start.grids else ""))
