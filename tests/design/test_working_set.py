"""The band-peak epigraph on a working set of grid points: the rows it picks and grows, and
a solve on a working set that has the optimum of the whole grid (a KKT point of the whole
NLP, checked by central differences of its numeric twin)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mountopt as mo
from mountopt.design import (
    Constraint,
    DesignProblem,
    DesignVariable,
    at_most,
    kkt_check,
    solve,
)
from mountopt.design.nlp import build_nlp
from mountopt.design.scenarios import Scenario
from mountopt.design.working_set import grown_rows, initial_rows
from mountopt.errors import ParameterError
from mountopt.metrics import PeakForce, StaticSag


def test_the_first_rows_hold_the_band_edges_and_every_peak_with_its_neighbours():
    f = np.linspace(0.0, 1.0, 101)
    s = 1.0 + np.cos(6 * np.pi * f) ** 2 * np.exp(-f)     # maxima at 0, 1/6, 2/6, ... 1
    rows = initial_rows(s, 50)
    assert rows.size == 50 and np.all(np.diff(rows) > 0)
    peaks = [i for i in range(1, 100) if s[i] >= s[i - 1] and s[i] >= s[i + 1]]
    assert len(peaks) == 5
    for i in [0, 100, *peaks, *(p - 1 for p in peaks), *(p + 1 for p in peaks)]:
        assert i in rows
    # the other 29 spread: no gap wider than twice their even spacing
    assert np.max(np.diff(rows)) <= 2 * 100 / 29
    # fewer rows: the highest peaks first, at most half the rows near peaks
    few = initial_rows(s, 12)
    assert few.size == 12 and {0, 1, 100, 16, 17, 18} <= set(few)


def test_points_above_t_enter_with_their_neighbours_in_place_of_the_lowest_rows():
    n, m = 200, 20
    s = np.full(n, 0.5)
    rows = initial_rows(s, m)
    s[rows[:3]] = [0.99, 1.0, 0.98]        # rows at t² or near it must stay
    s[rows[-1]] = 0.1                      # the lowest row: the first to go
    assert grown_rows(s, 1.0, rows, m) is None          # every point holds
    s[57 if 57 not in rows else 58] = 1.0 + 1e-7          # within GROW_RTOL: holds
    assert grown_rows(s, 1.0, rows, m) is None
    spike = 101 if 101 not in rows and 100 not in rows and 102 not in rows else 121
    s[spike - 1: spike + 2] = [1.05, 1.2, 1.1]           # a peak between the rows
    new = grown_rows(s, 1.0, rows, m)
    assert new is not None and new.size == m and np.all(np.diff(new) > 0)
    assert {spike - 1, spike, spike + 1} <= set(new)
    assert set(rows[:3]) <= set(new)
    assert rows[-1] not in new
    # with those rows in, every point holds again
    assert grown_rows(s, 1.2, new, m) is None


def test_without_working_rows_the_solver_runs_the_problems_nlp():
    prob = _problem(None)
    assert build_nlp(prob, working=True) is build_nlp(prob)
    assert build_nlp(prob).working == {}
    # as many rows as grid points or more: no working set either
    wide = dataclasses.replace(_problem(None), objective=PeakForce(n_frequencies=80,
                                                                   working_rows=80))
    assert build_nlp(wide, working=True) is build_nlp(wide)


def test_working_rows_are_validated():
    with pytest.raises(ParameterError, match="working_rows"):
        PeakForce(working_rows=3)
    with pytest.raises(ParameterError, match="working_rows"):
        PeakForce(working_rows=12.5)


def _problem(working_rows):
    return DesignProblem(
        mo.paper_2025(),
        [DesignVariable("mounts.*.material.E0", 2e6, 2e7, name="E0"),
         DesignVariable("mounts.front_vertical.D", 0.02, 0.08,
                        ties=("mounts.rear_vertical.D",), name="D_v"),
         DesignVariable("mounts.front_vertical.h", 0.02, 0.08,
                        ties=("mounts.rear_vertical.h",), name="h_v")],
        PeakForce(n_frequencies=80, working_rows=working_rows),
        [at_most(StaticSag(), 0.006)], n_elements=4, name="small_peak")


@pytest.fixture(scope="module")
def whole():
    """The small problem solved with a row at every one of its 80 grid points."""
    r = solve(_problem(None), quiet=True)
    assert r.success, r.message
    return r


def test_a_working_set_solve_has_the_optimum_of_the_whole_grid(whole):
    prob = _problem(12)
    work = build_nlp(prob, working=True)
    assert len(work.g_names) == 12 + 1 and len(build_nlp(prob).g_names) == 80 + 1
    r = solve(prob, quiet=True)
    assert r.success, r.message
    assert "12 of 80" in r.message
    assert r.fun == pytest.approx(whole.fun, rel=1e-6)
    assert r.objective_after == pytest.approx(whole.objective_after, rel=1e-6)
    for k, v in whole.x.items():
        assert r.x[k] == pytest.approx(v, rel=1e-4), k
    # the solution is that of the whole NLP: 80 epigraph rows, each holding, the
    # multipliers zero off the working rows, a KKT point by central differences
    assert r.solution["g"].size == 81 and r.g_names == whole.g_names
    assert np.max(r.solution["g"][:80]) <= 1e-6 * r.solution["x"][3] ** 2
    assert np.count_nonzero(r.solution["lam_g"][:80]) <= 12
    kkt = kkt_check(r)
    assert kkt.ok, kkt
    # a warm start from it keeps the optimum
    again = solve(prob, quiet=True, warm_start=r)
    assert again.success and again.fun == pytest.approx(r.fun, rel=1e-6)


def test_a_robust_solve_on_working_sets_has_the_optimum_of_the_whole_grids():
    def robust(rows):
        return dataclasses.replace(_problem(rows), scenarios=(
            Scenario("soft", scale={"mounts.*.material.E0": 0.85}),
            Scenario("stiff", scale={"mounts.*.material.E0": 1.15})))

    whole = solve(robust(None), quiet=True)
    assert whole.success, whole.message
    r = solve(robust(12), quiet=True)
    assert r.success, r.message
    assert "12 of 80" in r.message
    assert r.fun == pytest.approx(whole.fun, rel=1e-6)
    assert r.objective_after == pytest.approx(whole.objective_after, rel=1e-6)
    for a, b in zip(r.scenarios, whole.scenarios):
        assert a.objective == pytest.approx(b.objective, rel=1e-6), a.name
    # the robust NLP's rows: every scenario's 80 epigraph rows, a KKT point there
    assert r.g_names == whole.g_names and r.solution["g"].size == len(whole.g_names)
    kkt = kkt_check(r)
    assert kkt.ok, kkt


def test_grid_points_moved_onto_a_missed_peak_enter_the_working_set(whole):
    # 20 points (210 Hz apart) miss the resonance: the refinement moves points onto it,
    # and they become rows; the optimum is the one the 80-point grid finds
    prob = dataclasses.replace(_problem(8), objective=PeakForce(n_frequencies=20,
                                                                working_rows=8))
    r = solve(prob, quiet=True)
    assert r.success and r.refinements >= 1, r.message
    assert r.fun == pytest.approx(whole.fun, rel=1e-6)
    moved = r.grids["grid.objective0.peak_force"]
    assert not np.allclose(moved, np.linspace(1000.0, 5000.0, 20))
    assert r.objective_fine == pytest.approx(r.fun, rel=1e-3)
    kkt = kkt_check(r)
    assert kkt.ok, kkt


def _eps_problem(working_rows):
    """Least static sag with the HF peak force at most 0.8 x the preset's: the constraint
    binds (a stiffer mount sags less and passes more force)."""
    return dataclasses.replace(
        _problem(None), objective=StaticSag(),
        constraints=[Constraint(PeakForce(n_frequencies=80, working_rows=working_rows),
                                upper=0.8, relative=True, name="peak_force")],
        name="small_eps")


def test_a_band_peak_constraint_on_a_working_set_has_the_optimum_of_the_whole_grid():
    whole = solve(_eps_problem(None), quiet=True)
    assert whole.success, whole.message
    prob = _eps_problem(12)
    assert len(build_nlp(prob, working=True).g_names) == 12
    assert len(build_nlp(prob).g_names) == 80
    r = solve(prob, quiet=True)
    assert r.success, r.message
    assert "12 of 80" in r.message
    assert r.fun == pytest.approx(whole.fun, rel=1e-6)
    for k, v in whole.x.items():
        assert r.x[k] == pytest.approx(v, rel=1e-4), k
    # the constraint binds: the peak on the whole grid is the bound, 0.8 x the preset's
    peak = next(c for c in r.constraints if c.name == "peak_force")
    before = next(c for c in r.constraints_before if c.name == "peak_force")
    assert peak.value == pytest.approx(0.8 * before.value, rel=1e-6)
    assert peak.upper == pytest.approx(0.8 * before.value, rel=1e-12)
    # the whole NLP's 80 rows, each within its bound, multipliers only on working rows,
    # a KKT point of the whole NLP by central differences of its numeric twin
    assert r.solution["g"].size == 80 and r.g_names == whole.g_names
    ub = 0.8 ** 2
    assert np.max(r.solution["g"]) <= ub * (1 + 1e-6)
    assert np.count_nonzero(r.solution["lam_g"]) <= 12
    kkt = kkt_check(r)
    assert kkt.ok, kkt
    # a warm start under a tighter bound: the rows follow the new bound
    tight = solve(prob, quiet=True, warm_start=r, limits={"peak_force": 0.7})
    ref = solve(_eps_problem(None), quiet=True, limits={"peak_force": 0.7})
    assert tight.success and ref.success, (tight.message, ref.message)
    assert tight.fun == pytest.approx(ref.fun, rel=1e-6)
    assert kkt_check(tight).ok
    # with scenarios the constraint keeps a row at every point (the robust solve's working
    # sets are its objective copies')
    robust = dataclasses.replace(prob, scenarios=(
        Scenario("soft", scale={"mounts.*.material.E0": 0.85}),))
    assert build_nlp(robust, working=True) is build_nlp(robust)


def _order_problem(working_rows):
    from mountopt.metrics import OrderForce
    from mountopt.vehicle import paper_motor
    return DesignProblem(
        mo.paper_2025(),
        [DesignVariable("mounts.*.D", 0.02, 0.06, name="D"),
         DesignVariable("mounts.*.material.E0", 2e6, 15e6, name="E0"),
         DesignVariable("mounts.front_vertical.h", 0.015, 0.08, name="h_fv")],
        OrderForce(motor=paper_motor(), rpm=(2000.0, 6000.0), band=(100.0, 2000.0),
                   n_speeds=15, working_rows=working_rows),
        [at_most(StaticSag(), 5e-3)], n_elements=3, name="small_orders")


def test_order_force_working_rows_are_validated():
    from mountopt.metrics import OrderForce
    with pytest.raises(ParameterError, match="working_rows"):
        OrderForce(working_rows=4)
    with pytest.raises(ParameterError, match="aggregate"):
        OrderForce(working_rows=16, aggregate="rms")
    prob = _order_problem(16)
    metric = prob.terms[0][1]
    lay = metric.layout(prob.model)
    # each segment keeps its end points and one inside, the rest in proportion
    counts = metric.working_counts(prob.model, 3 * lay.counts.size + 5)
    assert counts.sum() == 3 * lay.counts.size + 5
    assert np.all(counts >= np.minimum(lay.counts, 3)) and np.all(counts <= lay.counts)
    with pytest.raises(ParameterError, match="working_rows"):
        metric.working_counts(prob.model, 3 * lay.counts.size - 1)


def test_an_order_force_working_set_solve_has_the_optimum_of_the_whole_grid():
    whole = solve(_order_problem(None), quiet=True)
    assert whole.success, whole.message
    prob = _order_problem(None)
    metric = prob.terms[0][1]
    lay = metric.layout(prob.model)
    n, m = int(lay.counts.sum()), 6 * int(lay.counts.size)
    prob = _order_problem(m)
    work = build_nlp(prob, working=True)
    # the working NLP's rows at one speed per segment, in the segments' order
    counts = metric.working_counts(prob.model, m)
    (stretches,) = work.points.values()
    assert [rows.stop - rows.start for *_, rows in stretches] == list(counts)
    assert len(work.g_names) == m + 1 and len(build_nlp(prob).g_names) == n + 1
    r = solve(prob, quiet=True)
    assert r.success, r.message
    assert f"{m} of {n}" in r.message
    assert r.fun == pytest.approx(whole.fun, rel=1e-6)
    assert r.objective_fine == pytest.approx(whole.objective_fine, rel=1e-6)
    # the whole NLP's rows each hold at the lifted solution, multipliers only on working
    # rows, and it is a KKT point of the whole NLP
    t = r.solution["x"][3]
    assert r.solution["g"].size == n + 1 and r.g_names == whole.g_names
    assert np.max(r.solution["g"][:n]) <= 1e-6 * t ** 2
    assert np.count_nonzero(r.solution["lam_g"][:n]) <= m
    kkt = kkt_check(r)
    assert kkt.ok, kkt
