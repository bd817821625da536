"""The plain design problem as :func:`mountopt.design.solve.solve` runs it.

:class:`PlainSolve` is the :class:`~mountopt.design.solve_steps.Formulation` of
a problem without scenarios: the NLP of :func:`~mountopt.design.nlp.build_nlp`,
the numbers of this solve (:func:`~mountopt.design.nlp_instance.instance` of
``fixed`` / ``limits``), one set of band-peak grids, and the report of
:func:`~mountopt.design.report.report`. A band-peak objective with ``working_rows``
is solved on a working set of its grid points
(:class:`~mountopt.design.working_set.WorkingSet`: IPOPT runs the working NLP, the
solution is lifted onto the NLP before the report).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from mountopt.design.jacobian import constraint_jacobian, points_key
from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import instance, start_point
from mountopt.design.optimization_result import OptimizationResult
from mountopt.design.problem import DesignProblem
from mountopt.design.report import check_peaks, report
from mountopt.design.solve_steps import Miss, RunSummary, SolveSettings, Start
from mountopt.design.working_set import WorkingSet

__all__ = ["PlainSolve"]


class PlainSolve:
    """A problem without scenarios: its NLP, start, band-peak checks and report."""

    label = "mountopt_"
    result_type = OptimizationResult
    max_iter = 0                       # the options' own (DEFAULT_IPOPT_OPTIONS)

    def __init__(self, problem: DesignProblem, settings: SolveSettings) -> None:
        self.problem = problem
        self.nlp = nlp = build_nlp(problem)
        self.inst = inst = instance(problem, settings.fixed, settings.limits)
        self.ws = WorkingSet.of(problem, inst)
        self.work = nlp if self.ws is None else self.ws.work     # the NLP IPOPT runs
        self.fun = self.work.fun
        self.lbx, self.ubx, self.lbg, self.ubg = nlp.lbx, nlp.ubx, inst.lbg, inst.ubg
        self.x_names, self.g_names = nlp.x_names, nlp.g_names
        self.solvers = problem.cache.plain

    def jacobian(self) -> Any:
        """A recipe (made only when the library is compiled, not on a cache hit), keyed by
        the NLP's pointwise rows (the Jacobian differentiates them one point at a time)."""
        recipe = partial(constraint_jacobian, self.work)
        recipe.key = points_key(self.work)            # type: ignore[attr-defined]
        return recipe

    def _rows_changed(self) -> None:
        if self.ws is not None:
            self.lbg, self.ubg = self.ws.bounds(self.inst.lbg, self.inst.ubg)

    def structure(self, result: Any) -> tuple[list[str], list[str]]:
        nlp = None if result.x_names and result.g_names else build_nlp(result.problem)
        return (list(result.x_names or nlp.x_names),      # type: ignore[union-attr]
                list(result.g_names or nlp.g_names))      # type: ignore[union-attr]

    def start(self, z0: np.ndarray | None, warm_start: Any) -> Start:
        problem, nlp, inst = self.problem, self.nlp, self.inst
        x = inst.x0.copy()
        if z0 is not None:
            x[:len(z0)] = z0
            x = start_point(problem, inst, x)
        grids = {k: v.copy() for k, v in nlp.param_values.items() if k.startswith("grid.")}
        start = Start(x=x, grids=[grids])
        if warm_start is not None:
            grids.update({k: np.array(v, dtype=float) for k, v in warm_start.grids.items()
                          if k in grids and np.size(v) == np.size(grids[k])})
            x_ws = np.clip(np.array(warm_start.solution["x"], dtype=float), nlp.lbx, nlp.ubx)
            # the epigraph t on the grid peak of the start design: feasible under the new
            # fixed / limits (the multipliers are kept)
            start.x = start_point(problem, inst, x_ws, margin=1.0, grids=grids, aux=False)
            start.lam_x = np.array(warm_start.solution["lam_x"], dtype=float)
            start.lam_g = np.array(warm_start.solution["lam_g"], dtype=float)
        if self.ws is not None:
            self.ws.choose(start.x, grids, start.lam_g)
            if start.lam_g is not None:
                start.lam_g = self.ws.reduce(start.lam_g)
            self._rows_changed()
        return start

    def parameters(self, grids: list[dict[str, np.ndarray]]) -> np.ndarray:
        g = grids[0] if self.ws is None else self.ws.grids(grids[0])
        return self.work.param_vector({**g, **self.inst.parameter_values()})

    def grow(self, x: np.ndarray, grids: list[dict[str, np.ndarray]], lam_g: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray] | None:
        """After an optimum of the working NLP: the grid points above t² enter the working
        set; (the start x, its t feasible on the new rows, and the multipliers carried
        over), or None when every point holds (or there is no working set)."""
        if self.ws is None:
            return None
        lam = self.ws.grow(x, grids[0], lam_g)
        if lam is None:
            return None
        self._rows_changed()
        x = start_point(self.problem, self.inst, x, margin=1.001,
                        grids=self.ws.grids(grids[0]), aux=False)
        return x, lam

    def carry(self, x: np.ndarray, lam_g: np.ndarray,
              before: list[dict[str, np.ndarray]], grids: list[dict[str, np.ndarray]]
              ) -> np.ndarray:
        """The multipliers after the refinement moved grid points (``before``: the grids
        as they were); the moved points enter the working set."""
        if self.ws is None:
            return lam_g
        lam = self.ws.moved(x, grids[0], before[0], lam_g)
        self._rows_changed()
        return lam

    def rows_note(self) -> str:
        """The working set in words ("" without one)."""
        if self.ws is None:
            return ""
        sizes = ", ".join(f"{r.size} of {self.ws.work.working[k]}"
                          for k, r in self.ws.rows.items())
        return (f" Epigraph rows: {sizes} grid points at a time, every point verified at "
                f"the optimum ({self.ws.rounds} working-set round(s)).")

    def peak_checks(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                    factor: int) -> list[Miss]:
        checks = check_peaks(self.problem, self.inst, x, grids[0], factor)
        return [Miss(0, k, c) for k, c in checks.items()]

    def restart(self, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                missed: list[Miss]) -> np.ndarray:
        """x with each missed objective peak's t above its refined peak."""
        x = x.copy()
        peak = {m.key: m.check.refined_peak for m in missed}
        for ti, term in enumerate(self.nlp.terms):
            if "t_index" in term and term["grid_key"] in peak:
                x[term["t_index"]] = max(x[term["t_index"]], 1.001 * peak[term["grid_key"]]
                                         / self.inst.term_scales[ti])
        return x

    def report(self, sol: dict[str, Any], grids: list[dict[str, np.ndarray]],
               run: RunSummary) -> OptimizationResult:
        if self.ws is not None:
            sol = self.ws.lift(sol, grids[0])
        return report(self.problem, self.inst, sol, grids[0], run)
