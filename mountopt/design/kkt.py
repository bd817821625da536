"""First-order optimality check of a returned design by the project's own finite
differences of the NLP's numeric twin (not by IPOPT's word)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import numeric_nlp
from mountopt.design.optimization_result import OptimizationResult
from mountopt.design.robust_nlp import robust_instance, robust_numeric

__all__ = ["KKTReport", "kkt_check"]


@dataclass(frozen=True)
class KKTReport:
    """First-order optimality of a returned point, by central finite differences.

    All on the scaled NLP (the one IPOPT solved), with IPOPT's multipliers.

    Attributes
    ----------
    stationarity : float
        ‖∇J + J_gᵀ λ_g + λ_x‖∞ with ∇J, J_g from finite differences.
    gradient_norm : float
        ‖∇J‖∞ (for scale).
    feasibility : float
        Largest violation of a constraint row or bound.
    complementarity : float
        Largest |λ_i|·(distance of row i to the bound its multiplier's sign points at).
    sign : float
        Largest multiplier of the wrong sign for its side.
    tol : float
        The tolerance of :attr:`ok`.
    """

    stationarity: float
    gradient_norm: float
    feasibility: float
    complementarity: float
    sign: float
    tol: float

    @property
    def ok(self) -> bool:
        return max(self.stationarity, self.feasibility, self.complementarity,
                   self.sign) <= self.tol


def kkt_check(result: OptimizationResult, step: float = 1e-5, tol: float = 1e-5) -> KKTReport:
    """Check the KKT conditions at ``result`` with central finite differences.

    The NLP is re-evaluated through its numeric twin
    (:func:`~mountopt.design.nlp_instance.numeric_nlp`, i.e. ``PlanarModel.frequency_response``
    and numpy), on the final grids, not through the graph IPOPT used.

    Parameters
    ----------
    step : float
        Central-difference step in the scaled variables.
    tol : float
        Tolerance of :attr:`KKTReport.ok` (IPOPT's default ``tol`` is 1e-8 on
        its scaled error; the finite differences and the acceptable-level
        termination need a looser one).
    """
    problem = result.problem
    x = result.solution["x"]
    lam_x, lam_g = result.solution["lam_x"], result.solution["lam_g"]
    if problem.scenarios:              # the robust NLP over the scenarios
        rinst = robust_instance(problem, result.fixed or None, result.limits or None)
        held = rinst.lbx == rinst.ubx  # variables held fixed in the solve (at their value)
        lbx, ubx = np.where(held, x, rinst.lbx), np.where(held, x, rinst.ubx)
        lbg, ubg = rinst.lbg, rinst.ubg
        grids = result.scenario_grids  # type: ignore[attr-defined]

        def evaluate(xx: np.ndarray) -> tuple[float, np.ndarray]:
            return robust_numeric(problem, xx, grids, rinst)
    else:
        nlp = build_nlp(problem)
        inst = result.instance()       # the fixed= / limits= of the solve
        lbx, ubx, lbg, ubg = nlp.lbx, nlp.ubx, inst.lbg, inst.ubg

        def evaluate(xx: np.ndarray) -> tuple[float, np.ndarray]:
            return numeric_nlp(problem, xx, result.grids, inst)
    J0, g0 = evaluate(x)
    n = x.size
    dJ = np.zeros(n)
    Jg = np.zeros((g0.size, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = step
        Jp, gp = evaluate(x + e)
        Jm, gm = evaluate(x - e)
        dJ[k] = (Jp - Jm) / (2 * step)
        Jg[:, k] = (gp - gm) / (2 * step)
    r = dJ + Jg.T @ lam_g + lam_x
    viol = np.r_[np.maximum(lbg - g0, 0), np.maximum(g0 - ubg, 0),
                 np.maximum(lbx - x, 0), np.maximum(x - ubx, 0)]
    viol = viol[np.isfinite(viol)]

    def comp(val: np.ndarray, lam: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        # a multiplier towards an infinite bound is a sign error (below), not counted here
        d_up = np.where(np.isfinite(ub), ub - val, 0.0)
        d_lo = np.where(np.isfinite(lb), val - lb, 0.0)
        return np.abs(np.where(lam > 0, lam * d_up, -lam * d_lo))

    c = np.r_[comp(g0, lam_g, lbg, ubg), comp(x, lam_x, lbx, ubx)]
    sign = np.r_[np.where(~np.isfinite(ubg), np.maximum(lam_g, 0), 0),
                 np.where(~np.isfinite(lbg), np.maximum(-lam_g, 0), 0),
                 np.where(~np.isfinite(ubx), np.maximum(lam_x, 0), 0),
                 np.where(~np.isfinite(lbx), np.maximum(-lam_x, 0), 0)]
    return KKTReport(stationarity=float(np.max(np.abs(r))),
                     gradient_norm=float(np.max(np.abs(dJ))),
                     feasibility=float(np.max(viol)) if viol.size else 0.0,
                     complementarity=float(np.max(c)) if c.size else 0.0,
                     sign=float(np.max(sign)) if sign.size else 0.0, tol=tol)
