"""What the steps of a solve share: its settings, its timings, its start and the summary
of its run, and the one interface of a plain and a robust problem.

:func:`mountopt.design.solve.solve` runs the same steps on a
:class:`Formulation`, the plain problem
(:class:`~mountopt.design.plain_solve.PlainSolve`) or the problem over its
scenarios (:class:`~mountopt.design.robust_solve.RobustSolve`): its NLP
(``fun``, bounds, solvers), its start (:meth:`Formulation.start`), its
verification of band peaks (:meth:`Formulation.peak_checks`, one grid set
per copy of the plain NLP: one for a plain problem), the start after a
refinement (:meth:`Formulation.restart`) and its report
(:meth:`Formulation.report`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from mountopt.design.problem import DesignProblem
from mountopt.design.problem_cache import SolverCache
from mountopt.errors import DesignError
from mountopt.metrics.base import PeakCheck

__all__ = ["SolveSettings", "Timing", "RunSummary", "Start", "Miss", "Formulation",
           "start_design", "check_warm_start", "unresolved_message", "verified_message"]


@dataclass(frozen=True, kw_only=True)
class SolveSettings:
    """The keyword options of :func:`mountopt.design.solve.solve` (its docstring)."""

    fixed: Mapping[str, float] | None = None
    limits: Mapping[str, float] | None = None
    options: Mapping[str, Any] | None = None
    quiet: bool = False
    jit: bool = False
    cache_dir: Any = None
    refine: bool = True
    max_refinements: int = 3
    peak_rtol: float = 1e-3
    verify_factor: int = 2

    def solver_key(self, opts: Mapping[str, Any]) -> tuple[Any, ...]:
        """The key of a solver made for the IPOPT options ``opts``."""
        return (repr(sorted(opts.items())), bool(self.jit), str(self.cache_dir),
                bool(self.quiet))


@dataclass
class Timing:
    """Times of a solve [s]: building (NLP, numbers, solvers, start checks) and IPOPT."""

    start: float = field(default_factory=time.perf_counter)
    build: float = 0.0
    solve: float = 0.0

    def wall(self) -> float:
        """Wall time since the solve began [s]."""
        return time.perf_counter() - self.start


@dataclass(frozen=True, kw_only=True)
class RunSummary:
    """What the steps hand the report besides IPOPT's solution."""

    ok: bool
    status: str
    message: str
    nit: int
    refinements: int
    settings: SolveSettings
    build_time: float
    solve_time: float
    wall_time: float
    options: dict[str, Any] = field(default_factory=dict)   # the IPOPT options of the run
    cinfo: dict[str, Any] = field(default_factory=dict)     # the first solver's compile info


@dataclass
class Start:
    """The point IPOPT starts from, updated by every refinement: x, multipliers, and the
    band-peak grids of every copy of the plain NLP (with the grid points moved so far)."""

    x: np.ndarray
    grids: list[dict[str, np.ndarray]]
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None
    moved: list[dict[str, set[int]]] = field(default_factory=list)
    warm: bool = False            # from a working-set round's optimum (IPOPT's warm start)

    def __post_init__(self) -> None:
        if not self.moved:
            self.moved = [{k: set() for k in g} for g in self.grids]


@dataclass(frozen=True)
class Miss:
    """A band peak that its grid missed: copy ``copy``'s grid ``key``, its check."""

    copy: int
    key: str
    check: PeakCheck
    scenario: str = ""            # the copy's scenario ("" for a plain problem)


class Formulation(Protocol):
    """The instance interface of a problem that :func:`~mountopt.design.solve.solve`
    runs: its NLP, its start, its verification of band peaks and its report."""

    problem: DesignProblem
    label: str                   # solver name prefix
    result_type: type            # what report() returns, and a warm start must be
    max_iter: int                # IPOPT's iteration limit unless the options give one
    fun: Any                     # (x, p) -> (f, g)
    solvers: SolverCache         # its IPOPT solvers and compiled NLP
    x_names: list[str]
    g_names: list[str]
    lbx: np.ndarray              # bounds of x and g (set by start())
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray

    def jacobian(self) -> Any:
        """The constraint Jacobian the compiled NLP takes (``nlp_jac_g``: a Function or a
        recipe making it, :func:`~mountopt.design.compiled.compiled_nlp`), or None."""

    def structure(self, result: Any) -> tuple[list[str], list[str]]:
        """The variable and row names of the NLP ``result`` was solved on."""

    def start(self, z0: np.ndarray | None, warm_start: Any) -> Start:
        """The start: the design z0 (scaled; None: the variables' initial values) or a
        warm start's x, multipliers and grids."""

    def parameters(self, grids: list[dict[str, np.ndarray]]) -> np.ndarray:
        """The NLP parameter vector for these grids."""

    def peak_checks(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                    factor: int) -> list[Miss]:
        """Every band peak at x checked on its grid ``factor`` times as fine."""

    def restart(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                missed: list[Miss]) -> np.ndarray:
        """x with its epigraph variables feasible on the moved grids."""

    def grow(self, x: np.ndarray, grids: list[dict[str, np.ndarray]], lam_g: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray] | None:
        """After an optimum: grid points above an epigraph's t that enter its working set
        (:mod:`mountopt.design.working_set`): the next start's x and multipliers, or
        None."""

    def carry(self, x: np.ndarray, lam_g: np.ndarray,
              before: list[dict[str, np.ndarray]], grids: list[dict[str, np.ndarray]]
              ) -> np.ndarray:
        """The row multipliers of the next start after grid points moved."""

    def rows_note(self) -> str:
        """What the result's message says of a working set ("" without one)."""

    def report(self, sol: dict[str, Any], grids: list[dict[str, np.ndarray]],
               run: RunSummary) -> Any:
        """The result of IPOPT's solution ``sol``."""


def start_design(problem: DesignProblem, x0: Mapping[str, float] | None
                 ) -> np.ndarray | None:
    """The scaled start design of ``x0={label: value}`` (the variables' initial values
    where it names none), checked against the bounds; None without ``x0``."""
    if not x0:
        return None
    unknown = set(x0) - set(problem.variable_names)
    if unknown:
        raise DesignError(f"solve: x0 names unknown variables {sorted(unknown)}; variables "
                          f"are {problem.variable_names}.")
    z = []
    for b in problem.bound:
        v = float(x0.get(b.var.label, b.initial))
        b.var._check_initial(v)
        z.append(float(b.var.to_scaled(v)))
    return np.array(z)


def check_warm_start(form: Formulation, prev: Any, x0: Any) -> None:
    """A warm start must be a result of the same kind and structure, with a finite x."""
    kind = form.result_type
    if not isinstance(prev, kind):
        raise DesignError(f"solve: warm_start must be {'a' if kind.__name__[0] != 'O' else 'an'}"
                          f" {kind.__name__}"
                          + (" (a problem with scenarios takes a warm start from a problem "
                             "with scenarios)" if kind.__name__ != "OptimizationResult" else "")
                          + f"; got {type(prev).__name__}.")
    if x0:
        raise DesignError("solve: give x0 or warm_start, not both (a warm start starts from "
                          "the previous result's x).")
    xn, gn = form.structure(prev)
    if xn != list(form.x_names) or gn != list(form.g_names):
        diff = sorted(set(xn) ^ set(form.x_names))[:5]
        raise DesignError(f"solve: warm_start comes from a problem of another structure "
                          f"({len(xn)} variables / {len(gn)} rows, this one "
                          f"{len(form.x_names)} / {len(form.g_names)}"
                          + (f"; variables differ: {diff}" if diff else "")
                          + "). Warm starts need the same variables, objective and "
                          "constraints.")
    x = prev.solution.get("x")
    if x is None or not np.all(np.isfinite(x)):
        raise DesignError("solve: warm_start has no finite solution vector to start from.")


def unresolved_message(status: str, worst: Miss, refinements: int, peak_rtol: float) -> str:
    """The message of a converged solve whose band peak stays unresolved."""
    where = f" in scenario {worst.scenario!r}" if worst.scenario else ""
    if not worst.check.points.size:         # a peak no grid point can take
        return (f"IPOPT converged ({status}), but{where} the peak of {worst.key!r} at "
                f"{worst.check.where}, outside its grid, exceeds the grid maximum by "
                f"{100 * worst.check.excess:.3f} % (> {100 * peak_rtol:.3f} %): the design "
                "is not verified. Widen the grid (e.g. an Excursion's window).")
    return (f"IPOPT converged ({status}), but{where} the band peak {worst.key!r} between "
            f"grid points exceeds the grid maximum by {100 * worst.check.excess:.3f} % "
            f"(> {100 * peak_rtol:.3f} %) after {refinements} refinement(s): the design is "
            "not verified. Increase n_frequencies or max_refinements.")


def verified_message(status: str, scenario_copies: int, has_grids: bool, refinements: int,
                     settings: SolveSettings) -> str:
    """The message of a converged solve whose band peaks are verified (``scenario_copies``:
    the copies of a problem with scenarios, 0 for a plain problem)."""
    copies = f" {scenario_copies} scenario copies;" if scenario_copies else ""
    per = " per scenario" if scenario_copies else ""
    if not has_grids:
        return f"IPOPT: {status}." + copies
    return (f"IPOPT: {status}.{copies} Band peaks verified{per} on grids "
            f"{settings.verify_factor}x as fine within {settings.peak_rtol:.1e} after "
            f"{refinements} grid refinement(s).")
