"""Tests of the runnable problems: structure, reduced solves with the KKT check and
the fine-grid verification, and (slow) the full problems as the CLI runs them."""

from __future__ import annotations

import shutil

import pytest
from mountopt.problems import hf_force, ride_comfort, tradeoff

from mountopt.cli import available_problems, run_problem
from mountopt.design import DesignProblem, kkt_check, solve
from mountopt.metrics import PeakForce, RideComfort

JIT = shutil.which("gcc") is not None


def check_optimum(result, objective_rtol):
    """Success, KKT by our own finite differences, constraints met, and the objective
    re-evaluated through PlanarModel.frequency_response on grids twice as fine."""
    assert result.success, result.message
    kkt = kkt_check(result)
    assert kkt.ok, kkt
    for c in result.constraints:      # feasible to 1e-6 relative to the bound
        bound = max(abs(b) for b in (c.lower, c.upper) if b is not None)
        assert c.violation <= 1e-6 * bound, c
    assert result.objective_after == pytest.approx(result.fun, rel=1e-6)
    assert result.objective_fine == pytest.approx(result.fun, rel=objective_rtol)
    return kkt


def test_the_problems_are_listed_and_share_the_design():
    assert {"hf_force", "ride_comfort", "tradeoff"} <= set(available_problems())
    for mod in (hf_force, ride_comfort, tradeoff):
        prob = mod.make_problem()
        assert isinstance(prob, DesignProblem) and len(prob.variables) == 10
        assert prob.variable_names[:6] == ["D_vertical", "h_vertical", "D_horizontal",
                                           "h_horizontal", "E0", "E_beta"]
    assert isinstance(hf_force.make_problem().objective, PeakForce)
    assert isinstance(ride_comfort.make_problem().objective, RideComfort)
    assert hf_force.make_problem().objective.n_frequencies >= 500


def test_reduced_hf_force_reaches_a_verified_kkt_point():
    r = solve(hf_force.make_problem(n_frequencies=60), quiet=True)
    check_optimum(r, objective_rtol=1e-3)
    assert r.fun < 0.5 * r.objective_before                # a large reduction of the peak
    comfort = next(c for c in r.constraints if c.name == "ride_comfort")
    assert comfort.value <= 1.05 * r.metrics_before["ride_comfort"] * (1 + 1e-6)


def test_reduced_ride_comfort_main_prints_the_table_and_writes_the_plot(tmp_path, capsys):
    code = run_problem("ride_comfort", ["--quiet", "--no-jit", "--n-frequencies", "40",
                                        "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "objective: ride_comfort" in out and "-> OK" in out
    assert (tmp_path / "ride_comfort_before_after.png").stat().st_size > 10_000
    # the result archive too, as for a problem file (what mountopt robust-check reads)
    from mountopt.io import load_result

    saved = load_result(tmp_path / "result.json")
    assert saved.success and saved.problem.name == "ride_comfort"
    assert f"result: {tmp_path / 'result.json'}" in out


def test_reduced_tradeoff_front_is_monotone():
    rs = tradeoff.front(levels=(1.0, 0.3), n_frequencies=40, jit=False).results
    for r in rs:
        check_optimum(r, objective_rtol=1e-3)
    loose, tight = rs
    assert tight.metrics_after["peak_force"] <= 0.3 * tight.metrics_before["peak_force"] \
        * (1 + 1e-6)
    # both improve the preset's comfort, and the tighter force limit (a smaller feasible
    # set of the same problem) gives the worse comfort
    assert loose.metrics_after["ride_comfort"] < loose.metrics_before["ride_comfort"]
    assert tight.metrics_after["ride_comfort"] < tight.metrics_before["ride_comfort"]
    assert loose.metrics_after["ride_comfort"] <= tight.metrics_after["ride_comfort"]


@pytest.mark.slow
@pytest.mark.parametrize("name, min_reduction", [("hf_force", 0.8), ("ride_comfort", 0.5)])
def test_full_problem_optimum(name, min_reduction):
    mod = {"hf_force": hf_force, "ride_comfort": ride_comfort}[name]
    r = solve(mod.make_problem(), quiet=True, jit=JIT)
    check_optimum(r, objective_rtol=1e-3)
    assert r.fun <= (1 - min_reduction) * r.objective_before
    options = getattr(mod, "IPOPT_OPTIONS", None)
    if options:        # the script's IPOPT options (fewer iterations): the same optimum
        rs = solve(mod.make_problem(), quiet=True, jit=JIT, options=options)
        check_optimum(rs, objective_rtol=1e-3)
        assert rs.fun == pytest.approx(r.fun, rel=1e-6)
        assert rs.objective_fine == pytest.approx(r.objective_fine, rel=1e-6)
        # the design to 1e-4: two IPOPT paths to tol 1e-8 leave its weakly determined
        # directions (h_horizontal, the vertical mounts' x) 1e-5 apart (measured)
        for k, v in r.x.items():
            assert rs.x[k] == pytest.approx(v, rel=1e-4, abs=1e-9), k


@pytest.mark.slow
def test_full_tradeoff_cli(tmp_path, capsys):
    code = run_problem("tradeoff", ["--quiet", "--out", str(tmp_path)]
                       + ([] if JIT else ["--no-jit"]))
    out = capsys.readouterr().out
    assert code == 0 and out.count("Solve_Succeeded") >= len(tradeoff.LEVELS)
    assert (tmp_path / "tradeoff_front.png").exists()
