"""The one solve: the plain and the robust problem through the same steps.

The optima are compared against numbers recorded from the two separate solve loops
before they became one (main at 419fe0a, same problems, ``quiet=True``): the merge
must not move an optimum. The warm start, x0 and structure checks, the solver cache
and the failure messages are now one code path for both kinds of problem.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from mountopt.design import DesignProblem, DesignVariable, OptimizationResult, at_most, solve
from mountopt.design.problem_cache import MAX_SOLVERS, SolverCache
from mountopt.design.robust_solve import RobustResult
from mountopt.design.scenarios import Scenario
from mountopt.errors import DesignError
from mountopt.metrics import PeakForce, StaticSag

DV = DesignVariable
PEAK = PeakForce(band=(1000.0, 3000.0), n_frequencies=40, excitation="powertrain_fy")


def _plain(preset, **kw):
    return DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06), DV("mounts.*.h", 0.015, 0.06)],
                         PEAK, [at_most(StaticSag(), 5e-3)], n_elements=4, **kw)


def _robust(preset):
    return _plain(preset, nominal_only=["static_sag"],
                  scenarios=[Scenario("cold", temperature=253.15),
                             Scenario("hot", temperature=333.15)])


def test_plain_and_robust_optima_are_those_of_the_two_loops_before(preset):
    plain = solve(_plain(preset), quiet=True)
    assert plain.success and type(plain) is OptimizationResult
    assert plain.fun == pytest.approx(1.478845485830872e-4, rel=1e-8)
    assert plain.x["mounts.*.D"] == pytest.approx(0.02063229594346111, rel=1e-8)
    assert plain.x["mounts.*.h"] == pytest.approx(0.015, rel=1e-8)
    robust = solve(_robust(preset), quiet=True)
    assert robust.success and isinstance(robust, RobustResult)
    assert robust.fun == pytest.approx(5.633892467129707e-4, rel=1e-8)
    assert robust.x["mounts.*.D"] == pytest.approx(0.020632295943500027, rel=1e-8)
    # two scenarios and the copy that carries the nominal-only sag
    assert "3 scenario copies" in robust.message and "per scenario" in robust.message


def test_a_robust_warm_start_takes_the_warm_start_options_and_the_same_optimum(preset):
    # before, the robust loop handed IPOPT the multipliers without warm_start_init_point
    # (IPOPT ignores them then); the optimum is the one recorded from that cold-like run
    prob = _robust(preset)
    first = solve(prob, quiet=True)
    warm = solve(prob, quiet=True, warm_start=first, fixed={"m_p": 60.0})
    assert warm.success and warm.options["warm_start_init_point"] == "yes"
    assert warm.fun == pytest.approx(6.140491782142454e-4, rel=1e-8)
    assert warm.x["mounts.*.h"] == pytest.approx(0.029363977523822863, rel=1e-8)
    # the checks of a warm start are those of the plain solve
    with pytest.raises(DesignError, match="not both"):
        solve(prob, quiet=True, warm_start=first, x0={"mounts.*.D": 0.03})
    plain = solve(_plain(preset), quiet=True)
    with pytest.raises(DesignError, match="RobustResult"):
        solve(prob, quiet=True, warm_start=plain)
    other = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06)], PEAK,
                          [at_most(StaticSag(), 5e-3)], n_elements=4,
                          scenarios=[Scenario("cold", temperature=253.15)])
    with pytest.raises(DesignError, match="another structure"):
        solve(other, quiet=True, warm_start=first)


def test_x0_is_checked_alike_for_plain_and_robust_problems(preset):
    for prob in (_plain(preset), _robust(preset)):
        with pytest.raises(DesignError, match="unknown variables"):
            solve(prob, quiet=True, x0={"nope": 1.0})
        with pytest.raises(DesignError, match="outside the bounds"):
            solve(prob, quiet=True, x0={"mounts.*.D": 0.5})
        with pytest.raises(DesignError, match="outside the bounds"):
            solve(prob, quiet=True, x0={"mounts.*.D": float("nan")})


def test_the_solver_cache_keeps_at_most_eight_solvers_and_drops_the_oldest():
    cache, made = SolverCache(), []

    def make(k):
        made.append(k)
        return (f"solver{k}", {"path": "lib"} if k == 0 else {})

    for k in range(MAX_SOLVERS + 1):
        assert cache.get(k, lambda k=k: make(k))[0] == f"solver{k}"
    assert len(cache) == MAX_SOLVERS and 0 not in cache.solvers and made == list(range(9))
    assert cache.get(5, lambda: make(99)) == ("solver5", {}) and made[-1] == 8
    cache.get(0, lambda: make(0))                        # dropped: made again
    assert made[-1] == 0 and cache.get(0, lambda: make(0))[1] == {"path": "lib",
                                                                 "cached": True}


def test_the_problem_cache_holds_objects_not_string_keys(preset):
    prob = _robust(preset)
    solve(prob, quiet=True)
    assert prob.cache.nlp is not None and prob.cache.robust_nlp is not None
    assert len(prob.cache.robust.solvers) == 1 and len(prob.cache.plain.solvers) == 0


def test_no_internal_design_function_takes_more_than_eight_parameters():
    root = Path(__import__("mountopt.design", fromlist=["x"]).__file__).parent
    wide = []
    for path in sorted(root.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name != "solve":
                a = node.args
                n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
                n -= bool(a.args) and a.args[0].arg in ("self", "cls")
                if n > 8:
                    wide.append(f"{path.name}:{node.lineno} {node.name} ({n})")
    assert not wide, wide


def test_every_axis_names_its_unit_and_no_peak_depends_on_what_was_evaluated_before(preset):
    from mountopt.metrics import Decoupling, Excursion, OrderForce
    from mountopt.metrics.base import SampledPeak
    from mountopt.physics.model import PlanarModel
    from mountopt.physics.road_events import Pothole
    from mountopt.vehicle.motor import paper_motor

    model = PlanarModel(preset, n_elements=3)
    band = PEAK.check(model, model.p0)
    assert band.unit == "Hz" and band.at == band.f_peak and 1000.0 <= band.at <= 3000.0
    exc = Excursion(Pothole(depth=0.05, length=0.5), 15.0, mount="front_vertical", n_times=40)
    assert not hasattr(exc, "band") and not hasattr(exc, "n_frequencies")
    chk = exc.check(model, model.p0)           # no earlier evaluation needed
    lo, hi = exc.time_range(model)
    assert chk.unit == "s" and np.isnan(chk.f_peak) and lo <= chk.at <= hi
    assert chk.refined_peak >= chk.grid_peak
    orders = OrderForce(motor=paper_motor(), rpm=(2000.0, 6000.0), band=(100.0, 2000.0),
                        n_speeds=9)
    grid = orders.sample_grid(model)           # before: .grid raised before a layout
    och = orders.check(model, model.p0)
    lay = orders.layout(model)
    seg = int(np.floor(och.at / 1e7 + 1e-9))
    rpm = och.at - seg * 1e7
    assert och.unit == "rpm" and lay.lo[seg] <= rpm <= lay.hi[seg]
    assert och.f_peak == pytest.approx(lay.orders[seg] * rpm / 60.0, rel=1e-12)
    assert grid.size == lay.n_samples
    for m in (PEAK, exc, orders):
        assert isinstance(m, SampledPeak) and m.axis and m.axis_unit
    coupling = Decoupling()                    # three exact samples, indexed
    dch = coupling.check(model, model.p0)
    c = coupling.coefficient_values(model, model.p0)
    assert dch.unit == "" and np.isnan(dch.f_peak) and dch.points.size == 0
    assert dch.refined_peak == dch.grid_peak == pytest.approx(max(abs(v) for v in c.values()),
                                                              rel=1e-12)
    assert list(c)[int(dch.at)] == max(c, key=lambda k: abs(c[k]))
