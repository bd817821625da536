"""The forward speed is a run-time parameter of the built NLP: ``solve(problem,
fixed={"speed": V})`` gives the optimum of the problem rebuilt with every metric at V
(``with_speed``), from one built NLP and one IPOPT solver."""

from __future__ import annotations

import pytest

from mountopt import paper_2025
from mountopt.design import DesignProblem, DesignVariable, at_most, solve
from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import instance
from mountopt.errors import DesignError
from mountopt.metrics import PeakForce, RideComfort
from mountopt.studies import sweep
from mountopt.studies.sweep_targets import with_speed


def _problem() -> DesignProblem:
    # ride comfort (speed-dependent road PSD and wheelbase delay) against a road-excited
    # force peak (speed-dependent delay): every metric has a speed
    return DesignProblem(
        paper_2025(), [DesignVariable("k_f", 8e3, 3e4), DesignVariable("c_f", 300.0, 3e3)],
        RideComfort(speeds=(15.0, 25.0), weights=(1.0, 1.0), n_frequencies=32),
        [at_most(PeakForce(band=(2.0, 20.0), n_frequencies=12, excitation="road"), 1e9,
                 name="road_force")],
        n_elements=4)


def test_a_run_time_speed_is_the_rebuilt_problem_at_that_speed():
    problem = _problem()
    nlp = build_nlp(problem)
    speed_keys = sorted(k for k in nlp.param_values if k.startswith("speed."))
    assert speed_keys == ["speed.constraint0.road_force", "speed.objective0.ride_comfort"]
    for V in (12.0, 31.0):
        r = solve(problem, fixed={"speed": V}, quiet=True)
        ref = solve(with_speed(problem, V), quiet=True)        # rebuilt, speeds baked at V
        assert r.success and ref.success
        assert r.fun == pytest.approx(ref.fun, rel=1e-6)
        assert r.x["k_f"] == pytest.approx(ref.x["k_f"], rel=1e-4)
        # the numbers reported are the metrics at V, not at the problem's own speeds
        a_w = RideComfort(speeds=V, n_frequencies=32).numeric(problem.model,
                                                               problem.parameters(r.x))
        assert r.metrics_after["ride_comfort"] == pytest.approx(a_w, rel=1e-10)
        assert r.fixed == {"speed": V}
    assert build_nlp(problem) is nlp and len(problem.cache.plain.solvers) == 1
    inst = instance(problem, {"speed": 31.0})
    assert inst.speeds["speed.objective0.ride_comfort"].tolist() == [31.0, 31.0]
    with pytest.raises(DesignError, match="speed"):
        instance(problem, {"speed": -3.0})


def test_an_optimisation_sweep_over_speed_uses_one_nlp():
    problem = _problem()
    res = sweep(problem, {"speed": [12.0, 20.0, 31.0]}, executor="serial", progress=False)
    assert res.success.all()
    assert problem.cache.nlp is not None
    # one IPOPT solver for the cold first point, one for the warm-started others (their
    # options differ: WARM_START_OPTIONS), whatever the number of speeds
    assert len(problem.cache.plain.solvers) == 2
    for V, value in zip((12.0, 20.0, 31.0), res.values("objective")):
        ref = solve(with_speed(problem, V), quiet=True)
        assert value == pytest.approx(ref.objective_after, rel=1e-6)


def test_metric_values_are_the_metrics_numbers_each_computed_once(monkeypatch):
    # the build's baselines are the instance's values at p0; a band peak's grid is taken as
    # the set of its points; a run-time speed has its own values, at that speed
    problem = _problem()
    model = problem.model
    inst = instance(problem)
    comfort, peak = problem.terms[0][1], problem.constraints[0].metric
    p0 = problem.p0
    assert inst.metric_value(model, ("term", 0), p0) == comfort.numeric(model, p0)
    assert inst.metric_value(model, ("constraint", 0), p0) == peak.numeric(model, p0)
    calls = []
    real = type(peak).numeric
    monkeypatch.setattr(type(peak), "numeric",
                        lambda self, *a, **k: calls.append(a) or real(self, *a, **k))
    grid = peak.sample_grid(model)
    assert inst.metric_value(model, ("constraint", 0), p0, grid[::-1]) == peak.numeric(
        model, p0)
    assert len(calls) == 1                       # the direct call only: the build's value
    p = p0.copy()
    p[problem.names.index("k_f")] *= 1.3
    first = inst.metric_value(model, ("constraint", 0), p)
    assert inst.metric_value(model, ("constraint", 0), p, grid) == first == real(peak, model, p)
    assert len(calls) == 2                       # computed once at the new design
    fast = instance(problem, {"speed": 31.0})
    at_31 = RideComfort(speeds=(31.0, 31.0), weights=(1.0, 1.0), n_frequencies=32)
    assert fast.metric_value(model, ("term", 0), fast.p0) == pytest.approx(
        at_31.numeric(model, fast.p0), rel=1e-12)
    assert fast.metric_value(model, ("term", 0), fast.p0) != inst.metric_value(
        model, ("term", 0), p0)
