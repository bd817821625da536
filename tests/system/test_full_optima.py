"""The optima of the full problems (N = 80, 500 frequencies) cross-checked three ways.

1. Multi-start: the problem's own start and two Sobol starts inside the bounds
   reach the same objective, or the reported optimum is the best of them (a
   local optimum found from the default start that another start beats would
   be a wrong answer the other tests cannot see).
2. KKT at the optimum by our own central differences of the numeric twin.
3. The grid: the optimum on 200 frequencies, started from the 500-point one,
   agrees with it (design and objective), so 500 points resolve the band.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from mountopt.problems import hf_force, ride_comfort

from mountopt.design import kkt_check, solve
from mountopt.studies import multistart

JIT = shutil.which("gcc") is not None


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hf_force", "ride_comfort"])
def test_full_optimum_is_the_best_of_three_starts_a_kkt_point_and_grid_converged(name):
    mod = {"hf_force": hf_force, "ride_comfort": ride_comfort}[name]
    problem = mod.make_problem()
    ms = multistart(problem, n_starts=3, seed=1, executor="serial", progress=False, jit=JIT)
    default = ms.results[0]                        # start 0: the problem's initial design
    assert default.success, default.message
    ok = [r for r in ms.results if not isinstance(r, str) and r.success]
    assert len(ok) >= 2, [getattr(r, "status", r) for r in ms.results]
    # no start finds a better design than the default start's optimum
    assert default.objective_after <= min(r.objective_after for r in ok) * (1 + 1e-3)
    kkt = kkt_check(default)
    assert kkt.ok, kkt
    # 200 frequencies, from the 500-point optimum: the same design and objective
    coarse = solve(mod.make_problem(n_frequencies=200), x0=default.x, quiet=True, jit=JIT)
    assert coarse.success, coarse.message
    assert coarse.fun == pytest.approx(default.fun, rel=2e-3)
    for k, v in default.x.items():
        lo, hi = next((b.var.lower, b.var.upper) for b in problem.bound if b.var.label == k)
        assert abs(coarse.x[k] - v) <= 1e-2 * (hi - lo), (k, coarse.x[k], v)
    assert np.isfinite(coarse.objective_fine)
