"""Mount design optimisation with IPOPT on the model's CasADi graph.

>>> from mountopt.problems import hf_force             # doctest: +SKIP
>>> result = solve(hf_force.make_problem())            # doctest: +SKIP
>>> result.success, result.fun, result.objective_before  # doctest: +SKIP

:func:`solve` runs the same steps on a plain problem
(:class:`~mountopt.design.plain_solve.PlainSolve`) and on a problem with
scenarios (:class:`~mountopt.design.robust_solve.RobustSolve`), the one
interface of :class:`~mountopt.design.solve_steps.Formulation`:

1. :func:`_build`: the formulation (its NLP built once per problem, the
   numbers of this solve: ``fixed=`` including the speed, ``limits=``), the
   warm start checked, the IPOPT options merged;
2. ``form.start``: the start point (the variables' initial values, ``x0=``,
   or a warm start's x, multipliers and grids);
3. :func:`_ipopt`: one IPOPT run on the solver made for its options
   (``nlpsol("ipopt")``, compiled with ``jit``; kept in ``problem.cache``);
   from a start that violates a row, with the monotone barrier of
   :data:`~mountopt.design.solver_options.INFEASIBLE_START_OPTIONS`;
4. ``form.peak_checks``: every band peak checked on a grid twice as fine plus
   a local search around its maxima (per scenario); a missed peak moves grid
   points onto it (:func:`_move_grids`, ``form.restart``) and step 3 runs
   again (warm start, same compiled functions: the grid is an NLP parameter);
5. ``form.report``: the :class:`~mountopt.design.optimization_result.OptimizationResult`
   (:func:`~mountopt.design.report.report`), every number re-evaluated. A
   failed solve has ``success=False``, a message that says why, and
   ``vehicle=None``: it never hands back a design as if it were optimal.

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
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.compiled import compiled_nlp
from mountopt.design.nlp_instance import move_grid
from mountopt.design.optimization_result import OptimizationResult
from mountopt.design.plain_solve import PlainSolve
from mountopt.design.problem import DesignProblem
from mountopt.design.report import failure_message
from mountopt.design.robust_solve import RobustSolve
from mountopt.design.solve_steps import (
    Formulation,
    Miss,
    RunSummary,
    SolveSettings,
    Start,
    Timing,
    check_warm_start,
    start_design,
    unresolved_message,
    verified_message,
)
from mountopt.design.solver_options import (
    SUCCESS_STATUSES,
    ipopt_options,
    options_for_start,
    user_option_names,
)
from mountopt.design.working_set import MAX_ROUNDS
from mountopt.errors import OptionError

__all__ = [
    "WARM_START_OPTIONS",
    "solve",
]


WARM_START_OPTIONS: dict[str, Any] = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-6,
    "warm_start_slack_bound_push": 1e-6,
    "warm_start_mult_bound_push": 1e-6,
}
"""IPOPT options of ``warm_start=result``: its x and multipliers, 1e-6 from its active bounds."""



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
        of :func:`mountopt.vehicle.parameter_vector.parameter_names` (``*`` wildcards allowed).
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

    A problem with ``scenarios`` is solved over all of them in one NLP
    (:class:`~mountopt.design.robust_solve.RobustSolve`; the result a
    :class:`~mountopt.design.robust_solve.RobustResult`): the same steps, on
    the robust NLP, with the band peaks verified per scenario.

    Returns
    -------
    OptimizationResult
    """
    settings = SolveSettings(fixed=fixed, limits=limits, options=options, quiet=quiet,
                             jit=jit, cache_dir=cache_dir, refine=refine,
                             max_refinements=max_refinements, peak_rtol=peak_rtol,
                             verify_factor=verify_factor)
    run = _build(problem, settings, warm_start, x0)
    start = run.form.start(start_design(problem, x0), warm_start)
    run.timing.build = run.timing.wall()
    refinements, nit, rounds = 0, 0, 0
    while True:
        step = _ipopt(run, start)
        nit += step.nit
        if not step.ok:
            message = failure_message(step.status, step.stats)
            break
        grown = run.form.grow(step.x, start.grids, np.array(step.sol["lam_g"]).ravel())
        if grown is not None:               # grid points above t entered the working set
            if rounds >= MAX_ROUNDS:
                message = (f"IPOPT converged ({step.status}), but after {rounds} working-set "
                           "rounds grid points outside the epigraph's working rows still "
                           "exceed its peak: the design is not verified. Raise "
                           "working_rows.")
                step.ok, step.status = False, step.status + " (working set not settled)"
                break
            rounds += 1
            start.x, start.lam_g = grown
            start.lam_x = np.array(step.sol["lam_x"]).ravel()
            start.warm = True
            continue
        missed = [m for m in run.form.peak_checks(step.x, start.grids, verify_factor)
                  if m.check.excess > peak_rtol]
        if not missed:
            message = verified_message(step.status, run.scenario_copies, any(start.grids),
                                       refinements, settings)
            break
        if not (refine and refinements < max_refinements
                and any(m.check.points.size for m in missed)):   # none to move: unresolved
            worst = max(missed, key=lambda m: m.check.excess)
            message = unresolved_message(step.status, worst, refinements, peak_rtol)
            step.ok, step.status = False, step.status + " (peak not resolved)"
            break
        before = [dict(g) for g in start.grids]
        _move_grids(start, missed)
        start.x = run.form.restart(step.x, start.grids, missed)
        start.lam_x = np.array(step.sol["lam_x"]).ravel()
        start.lam_g = run.form.carry(step.x, np.array(step.sol["lam_g"]).ravel(), before,
                                     start.grids)
        refinements += 1
        if not quiet:
            names = ", ".join(f"{m.scenario}:{m.key}" if m.scenario else m.key for m in missed)
            print(f"mountopt: band peak missed by the grid ({names}); moved grid points onto "
                  f"it, re-solving (refinement {refinements}).")
    message += run.form.rows_note()
    summary = RunSummary(ok=step.ok, status=step.status, message=message, nit=nit,
                         refinements=refinements, settings=settings,
                         build_time=run.timing.build, solve_time=run.timing.solve,
                         wall_time=run.timing.wall(), options=step.opts, cinfo=run.cinfo)
    return run.form.report(step.sol, start.grids, summary)


# --------------------------------------------------------------------------- 1. build

@dataclass
class _Run:
    """What a solve runs: the problem's formulation, the settings and timings, the IPOPT
    options (the solvers are made on first use, one per set of options)."""

    form: Formulation
    settings: SolveSettings
    opts: dict[str, Any]
    user: set[str]                # the IPOPT options the user set
    timing: Timing
    cinfo: dict[str, Any] = field(default_factory=dict)    # the first solver's compile info

    @property
    def scenario_copies(self) -> int:
        """Copies of the plain NLP in a problem with scenarios (0: a plain problem)."""
        return len(self.form.rnlp.copies) if isinstance(self.form, RobustSolve) else 0


def _build(problem: DesignProblem, settings: SolveSettings, warm_start: Any,
           x0: Any) -> _Run:
    """The formulation of ``problem`` (its NLP built once, the numbers of this solve),
    the warm start checked, and the IPOPT options merged."""
    timing = Timing()
    form: Formulation = (RobustSolve if problem.scenarios else PlainSolve)(problem, settings)
    if warm_start is not None:
        check_warm_start(form, warm_start, x0)
    opts = ipopt_options(settings.options, settings.quiet)
    user = user_option_names(settings.options)
    if warm_start is not None:
        opts.update({k: v for k, v in WARM_START_OPTIONS.items() if k not in user})
    if form.max_iter and "max_iter" not in user:
        opts["max_iter"] = max(int(opts.get("max_iter", 0)), form.max_iter)
    return _Run(form, settings, opts, user, timing)


def _solver(run: _Run, opts: dict[str, Any]) -> tuple[ca.Function, dict[str, Any]]:
    """The nlpsol Function of the formulation for ``opts``, made on first use and kept in
    its :class:`~mountopt.design.problem_cache.SolverCache`."""
    return run.form.solvers.get(run.settings.solver_key(opts),
                                lambda: _new_solver(run.form, opts, run.settings))


def _library(form: Formulation, opts: dict[str, Any], settings: SolveSettings
             ) -> tuple[ca.Function, dict[str, Any]]:
    """The compiled NLP of the formulation for the Hessian approximation of ``opts``,
    loaded (or compiled) once per problem: the start check evaluates it, and every solver
    made for other options (barrier, warm start) takes it. A library loaded by an earlier
    solve reports ``cached=True``."""
    hessian = str(opts.get("hessian_approximation", "exact"))
    key = (hessian, None if settings.cache_dir is None else str(settings.cache_dir))
    libs = form.solvers.libraries
    if key in libs:
        fun, info = libs[key]
        info = dict(info, cached=True)
    else:
        jac = form.jacobian()
        fun, info = libs[key] = compiled_nlp(
            form.fun, hessian, cache_dir=settings.cache_dir, verbose=not settings.quiet,
            overrides={"nlp_jac_g": jac} if jac is not None else {})
    form.solvers.compiled = fun        # (x, p) -> (f, g), for the start check
    return fun, info


def _new_solver(form: Formulation, opts: dict[str, Any], settings: SolveSettings
                ) -> tuple[ca.Function, dict[str, Any]]:
    info: dict[str, Any] = {}
    fun = form.fun
    if settings.jit:
        fun, info = _library(form, opts, settings)
    sopts = {"ipopt." + k: v for k, v in opts.items()}
    sopts["print_time"] = not settings.quiet
    if not settings.jit:
        # the interpreted solver takes the same constraint Jacobian as the compiled one
        # (nlpsol's function cache): CasADi's own differentiates every row forward,
        # 3.6x the time on hf_force's band peak
        jac = form.jacobian()
        if jac is not None:
            sopts["cache"] = {"nlp_jac_g": jac if isinstance(jac, ca.Function) else jac()}
    name = form.label + "_".join(w for w in re.split(r"[^A-Za-z0-9]+", form.problem.name)
                                 if w)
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


# --------------------------------------------------------------------------- 2. IPOPT

@dataclass
class _Step:
    """One IPOPT run."""

    sol: dict[str, Any]
    stats: dict[str, Any]
    status: str
    ok: bool
    nit: int
    opts: dict[str, Any] = field(default_factory=dict)   # the IPOPT options of this run

    @property
    def x(self) -> np.ndarray:
        return np.array(self.sol["x"]).ravel()


def _ipopt(run: _Run, start: Start) -> _Step:
    """One IPOPT run from ``start`` (an infeasible start gets the monotone barrier of
    :data:`~mountopt.design.solver_options.INFEASIBLE_START_OPTIONS`). Choosing and
    making the solver counts as build time, the run as solve time."""
    t_build = time.perf_counter()
    form = run.form
    bounds = (form.lbx, form.ubx, form.lbg, form.ubg)
    args = dict(x0=start.x, lbx=form.lbx, ubx=form.ubx, lbg=form.lbg, ubg=form.ubg,
                p=form.parameters(start.grids))
    if start.lam_x is not None:
        args.update(lam_x0=start.lam_x, lam_g0=start.lam_g)
    if run.settings.jit and form.solvers.compiled is None:    # check the start compiled
        run.cinfo = run.cinfo or _library(form, run.opts, run.settings)[1]
    check = form.solvers.compiled if form.solvers.compiled is not None else form.fun
    base = run.opts
    if start.warm:                     # a working-set round: from the optimum and its duals
        base = {**run.opts, **{k: v for k, v in WARM_START_OPTIONS.items()
                               if k not in run.user}}
    opts = options_for_start(base, run.user, check, start.x, args["p"], bounds)
    solver, info = _solver(run, opts)
    run.cinfo = run.cinfo or info
    t0 = time.perf_counter()
    run.timing.build += t0 - t_build
    sol = solver(**args)
    run.timing.solve += time.perf_counter() - t0
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    ok = bool(stats.get("success", False)) and status in SUCCESS_STATUSES
    return _Step(sol, stats, status, ok, int(stats.get("iter_count", 0)), opts)


# --------------------------------------------------------------------------- 3. refine

def _move_grids(start: Start, missed: list[Miss]) -> None:
    """Move grid points of each missed peak's grid onto its local maxima (at most 8)."""
    for m in missed:
        start.grids[m.copy][m.key] = move_grid(start.grids[m.copy][m.key],
                                               m.check.peak_frequencies[:8],
                                               start.moved[m.copy][m.key])
