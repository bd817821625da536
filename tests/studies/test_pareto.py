"""Optimisation studies: Pareto fronts, optimisation sweeps and multi-starts against
independently built and solved problems, and the same numbers on every executor."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from small_problems import tradeoff

import mountopt as mo
from mountopt.design import Constraint, DesignProblem, at_most, solve
from mountopt.errors import ParetoError
from mountopt.metrics import PeakForce, RideComfort, StaticSag
from mountopt.physics import PlanarModel
from mountopt.studies import load_front, multistart, pareto_front, sweep

LEVELS = [1.0, 0.6, 0.4]


@pytest.fixture(scope="module")
def front():
    return pareto_front(tradeoff(), levels=LEVELS, executor="serial", chain_length=2,
                        progress=False, jit=False)


def test_front_points_are_the_optima_of_independently_built_problems(front):
    for i, level in enumerate(LEVELS):
        ref = solve(tradeoff(level), quiet=True)
        assert ref.success and front.records[i]["success"]
        assert front.records[i]["objective"] == pytest.approx(ref.objective_after, rel=2e-4)


def test_front_obeys_the_epsilon_constraint_and_is_monotone(front):
    f = front.frame
    base = front.baseline[0]
    assert np.all(f["peak_force"] <= f["level"] * base * (1 + 1e-6))
    # a tighter ε is a smaller feasible set: the optimum cannot improve
    assert np.all(np.diff(f["objective"]) >= -1e-9)
    assert not f["dominated"].any()
    assert front.results[0].fixed == {} and front.results[2].limits["peak_force"] == 0.4


def test_each_design_is_recoverable(front):
    for i in range(len(LEVELS)):
        v = front.vehicle(i)
        model = PlanarModel(v, n_elements=4)
        a_w = RideComfort(n_frequencies=40).numeric(model, model.p0)
        assert a_w == pytest.approx(front.records[i]["ride_comfort"], rel=1e-10)


def test_front_saves_and_loads(front, tmp_path):
    front.save(tmp_path / "front")
    back = load_front(tmp_path / "front")
    assert np.array_equal(back.frame["objective"].to_numpy(),
                          front.frame["objective"].to_numpy())
    assert back.vehicle(2) == front.vehicle(2)
    assert back.results[1].x == front.results[1].x


def test_front_is_the_same_in_a_process_pool_and_on_dask(front):
    pooled = pareto_front(tradeoff(), levels=LEVELS, executor=2, chain_length=2,
                          progress=False, jit=False)
    assert np.array_equal(pooled.frame["objective"].to_numpy(),
                          front.frame["objective"].to_numpy())
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = pareto_front(tradeoff(), levels=LEVELS, executor=client, chain_length=2,
                               progress=False, jit=False)
    assert np.array_equal(on_dask.frame["objective"].to_numpy(),
                          front.frame["objective"].to_numpy())


def test_anchors_bracket_the_front():
    fr = pareto_front(tradeoff(), n_points=3, executor="serial", progress=False, jit=False)
    loose, tight = fr.anchors["loose"], fr.anchors["tight"]
    # the loosest level is the peak at the comfort optimum: that point is the comfort optimum
    assert fr.records[0]["objective"] == pytest.approx(loose.objective_after, rel=1e-4)
    # the tightest level sits 2 % above the least peak the constraints allow
    assert fr.records[-1]["peak_force"] == pytest.approx(1.02 * tight.objective_after,
                                                         rel=1e-4)
    assert fr.success.all()
    # traced from both ends: the tightest level from the tight anchor's design, the
    # others loose to tight from the loose anchor's optimum (the loosest point's, which
    # IPOPT confirms in fewer iterations than the anchor took)
    assert fr.records[0]["nit"] < loose.nit
    assert [r["start"] for r in fr.records] == ["the loose anchor's optimum",
                                                "warm start from the previous level",
                                                "the tight anchor's design"]


def test_pareto_errors_name_the_problem():
    with pytest.raises(ParetoError, match="peak_force"):
        pareto_front(tradeoff(), constraint="peak", levels=[1.0], executor="serial", jit=False)
    with pytest.raises(ParetoError, match="levels"):
        pareto_front(tradeoff(), levels=[0.5, -1.0], executor="serial", jit=False)


# ------------------------------------------------------------------ optimisation sweeps

def test_optimisation_sweep_equals_solving_each_vehicle():
    m_p = [110.0, 125.0, 140.0]
    res = sweep(tradeoff(0.6), {"m_p": m_p}, executor="serial", progress=False, jit=False)
    assert res.kind == "optimisation" and res.success.all()
    for i, m in enumerate(m_p):
        ref = solve(tradeoff(0.6, dataclasses.replace(mo.paper_2025(), m_p=m)), quiet=True)
        assert res.records[i]["objective"] == pytest.approx(ref.objective_after, rel=2e-4)
        assert res.vehicle(i).m_p == m
    # warm starts along the chain: the neighbours need fewer iterations than the first point
    nit = np.asarray(res.frame["nit"], dtype=float)
    assert np.mean(nit[1:]) < 0.8 * nit[0]


def test_failed_optimisation_points_are_kept_with_ipopt_status():
    res = sweep(tradeoff(0.6), {"m_p": [110.0, 140.0]}, executor="serial", progress=False,
                warm_start=False, options={"max_iter": 2}, jit=False)
    assert not res.success.any()
    assert set(res.frame["status"]) == {"Maximum_Iterations_Exceeded"}
    assert len(res.frame) == 2 and np.isnan(res.values("objective")).all()


def test_speed_sweep_of_an_optimisation_changes_the_comfort_optimum():
    # the preset breaks the 0.6 force bound: both the sweep's first point and the reference
    # start infeasible. With the monotone barrier such a start gets, the sweep's warm start
    # from 10 m/s reaches a neighbouring local optimum at 30 m/s (0.03 % lower); with the
    # probing barrier on both routes they meet
    probing = {"mu_oracle": "probing"}
    res = sweep(tradeoff(0.6), {"speed": [10.0, 30.0]}, executor="serial", progress=False,
                jit=False, options=probing)
    default = sweep(tradeoff(0.6), {"speed": [10.0, 30.0]}, executor="serial", progress=False,
                    jit=False)
    base = tradeoff()
    at_30 = DesignProblem(base.vehicle, base.variables, RideComfort(n_frequencies=40,
                                                                    speeds=30.0),
                          [at_most(StaticSag(), 0.006),
                           Constraint(PeakForce(n_frequencies=40, speed=30.0), upper=0.6,
                                      relative=True, name="peak_force")], n_elements=4)
    ref = solve(at_30, quiet=True, options=probing)
    assert res.records[1]["objective"] == pytest.approx(ref.objective_after, rel=2e-4)
    assert default.records[1]["objective"] == pytest.approx(ref.objective_after, rel=1e-3)
    assert res.records[0]["objective"] != pytest.approx(res.records[1]["objective"], rel=1e-2)


def test_multistart_same_on_every_executor_and_keeps_the_best():
    serial = multistart(tradeoff(0.4), 4, executor="serial", progress=False, jit=False)
    pooled = multistart(tradeoff(0.4), 4, executor=2, progress=False, jit=False)
    a = [r.objective_after for r in serial.results]
    assert a == [r.objective_after for r in pooled.results]
    ok = [r.objective_after for r in serial.results if r.success]
    assert serial.best.objective_after == min(ok)
    assert serial.starts[0] == tradeoff(0.4).initial_values()
