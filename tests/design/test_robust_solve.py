"""Robust design: scenarios, the one NLP over them, and the yield check.

Against closed forms (a quadratic toy whose worst-case, mean and weighted optima
are known), against the plain problem (one nominal scenario), the KKT check by
finite differences of the numeric twin, and a yield check of a design on its
constraint boundary (symmetric noise on the governing parameter: ~50 %).
"""

from __future__ import annotations

import dataclasses

import hand_formulas
import numpy as np
import pytest

from mountopt.design import (
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    at_most,
    evaluate_scenarios,
    kkt_check,
    solve,
)
from mountopt.design.scenarios import (
    Scenario,
    scenario_product,
    temperature_scenarios,
    tolerance_corners,
)
from mountopt.errors import DesignError, ParameterError
from mountopt.metrics import MountMass, ParameterExpression, StaticSag
from mountopt.studies.yield_check import Distribution, robust_check, wilson_interval

DV = DesignVariable


def toy(preset, scenarios, aggregate="worst"):
    """min (k_f - k_r)^2 over k_f, with k_r a fixed parameter that the scenarios set."""
    f = ParameterExpression(lambda P: (P["k_f"] - P["k_r"]) ** 2, name="gap", unit="N^2/m^2")
    return DesignProblem(preset, [DV("k_f", 1e4, 5e4, scale="linear")], f, n_elements=2,
                         scenarios=scenarios, aggregate=aggregate)


TWO = [Scenario("soft", values={"k_r": 2.0e4}), Scenario("stiff", values={"k_r": 3.0e4})]


@pytest.mark.parametrize("aggregate, k_opt", [("worst", 2.5e4), ("mean", 2.5e4),
                                              ([0.75, 0.25], 2.25e4)])
def test_quadratic_toy_has_the_closed_form_robust_optimum(preset, aggregate, k_opt):
    # worst: min max((k-2e4)^2, (k-3e4)^2) at the midpoint; weights w: min at Σ w_s k_r,s
    r = solve(toy(preset, TWO, aggregate), quiet=True)
    assert r.success
    assert r.x["k_f"] == pytest.approx(k_opt, rel=1e-6)
    objs = {s.name: s.objective for s in r.scenarios}
    assert objs["soft"] == pytest.approx((k_opt - 2e4) ** 2, rel=1e-5)
    assert objs["stiff"] == pytest.approx((k_opt - 3e4) ** 2, rel=1e-5)
    w = {"worst": None, "mean": [0.5, 0.5]}.get(aggregate, aggregate) if isinstance(
        aggregate, str) else aggregate
    expect = max(objs.values()) if w is None else np.dot(w, [objs["soft"], objs["stiff"]])
    assert r.objective_after == pytest.approx(expect, rel=1e-12)
    assert r.fun == pytest.approx(expect, rel=1e-6)
    if aggregate == "worst":
        assert r.active_scenarios() == ["soft", "stiff"]
        # stationarity in T: the epigraph multipliers sum to 1, equal by symmetry
        assert [s.multiplier for s in r.scenarios] == pytest.approx([0.5, 0.5], abs=1e-6)


def test_worst_case_objective_bounds_every_scenario_and_equals_the_active_ones(preset):
    three = [*TWO, Scenario("mid", values={"k_r": 2.6e4})]
    r = solve(toy(preset, three), quiet=True)
    assert r.success
    for s in r.scenarios:
        assert r.fun >= s.objective * (1 - 1e-6)     # IPOPT: T feasible to its tolerance
        if s.active:
            assert s.objective == pytest.approx(r.fun, rel=1e-4)
    assert not next(s for s in r.scenarios if s.name == "mid").active
    # the same numbers from the scenarios evaluated at the design, without a solve
    again = evaluate_scenarios(toy(preset, three), r.x)
    assert [s.objective for s in again] == pytest.approx([s.objective for s in r.scenarios],
                                                         rel=1e-12)
    assert [s.active for s in again] == [s.active for s in r.scenarios]
    assert next(s for s in r.scenarios if s.name == "mid").multiplier == pytest.approx(
        0.0, abs=1e-6)


def sag_problem(preset, scenarios=(), **kw):
    return DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                         [at_most(StaticSag(), 5e-3)], n_elements=2, scenarios=scenarios, **kw)


def test_one_nominal_scenario_gives_the_plain_optimum(preset):
    plain = solve(sag_problem(preset), quiet=True)
    robust = solve(sag_problem(preset, [Scenario("nominal")]), quiet=True)
    assert plain.success and robust.success
    assert robust.x["mounts.*.D"] == pytest.approx(plain.x["mounts.*.D"], rel=1e-10)
    assert robust.fun == pytest.approx(plain.fun, rel=1e-10)
    assert robust.nit == plain.nit


def test_a_heavier_rider_scenario_moves_the_sag_optimum_and_kkt_holds(preset):
    # the sag limit must hold with +20 kg on the powertrain: larger mounts than nominal
    plain = solve(sag_problem(preset), quiet=True)
    r = solve(sag_problem(preset, [Scenario("nominal"), Scenario("heavy", add={"m_p": 20.0})]),
              quiet=True)
    assert r.success and r.x["mounts.*.D"] > plain.x["mounts.*.D"] * 1.01
    heavy = next(s for s in r.scenarios if s.name == "heavy")
    assert heavy.constraints[0].value == pytest.approx(5e-3, rel=1e-6)   # on the limit
    nominal = next(s for s in r.scenarios if s.name == "nominal")
    assert nominal.constraints[0].value < 5e-3 * 0.99
    assert any(a.name.startswith("heavy:") for a in r.active_constraints)
    k = kkt_check(r)
    assert k.ok, k


def test_a_part_tolerance_on_a_design_field_scales_the_variable(preset):
    # E0 is designed; the scenario E0 x 0.85 is the soft part: sag limit at 0.85 E0
    e0 = ParameterExpression(lambda P: P["mounts.front_vertical.material.E0"], name="E0")
    prob = DesignProblem(preset, [DV("mounts.*.material.E0", 2e6, 15e6)], e0,
                         [at_most(StaticSag(), 5e-3)], n_elements=2)
    soft = dataclasses.replace(prob, scenarios=tolerance_corners(
        {"mounts.*.material.E0": (0.85, 1.15)}))
    r0, r = solve(prob, quiet=True), solve(soft, quiet=True)
    assert r.success
    # min E0 s.t. sag <= 5 mm: the soft corner, 0.85 E0, sits where the plain optimum was
    assert r.x["mounts.*.material.E0"] * 0.85 == pytest.approx(r0.x["mounts.*.material.E0"],
                                                             rel=2e-3)


def test_nominal_only_constraints_are_imposed_at_the_nominal_vehicle_only(preset):
    scen = [Scenario("heavy", add={"m_p": 20.0})]
    r = solve(sag_problem(preset, scen, nominal_only=["static_sag"]), quiet=True)
    plain = solve(sag_problem(preset), quiet=True)
    assert r.success
    assert r.x["mounts.*.D"] == pytest.approx(plain.x["mounts.*.D"], rel=1e-6)
    assert [s.name for s in r.scenarios] == ["heavy"]
    assert r.scenarios[0].constraints == []


def test_bad_scenarios_name_the_scenario_and_the_path(preset):
    with pytest.raises(DesignError, match=r"scenario 'x'.*'mounts\.\*\.temprature'"):
        sag_problem(preset, [Scenario("x", values={"mounts.*.temprature": 250.0})])
    with pytest.raises(ParameterError, match=r"scenario 'neg'.*k_f"):
        sag_problem(preset, [Scenario("neg", add={"k_f": -1e6})])
    with pytest.raises(ParameterError, match=r"scenario 'steel'.*E0"):
        sag_problem(preset, [Scenario("steel", scale={"mounts.*.material.E0": 1e6})])
    with pytest.raises(ParameterError, match=r"scenario 'zero'.*scale.*> 0"):
        Scenario("zero", scale={"k_f": 0.0})
    with pytest.raises(DesignError, match=r"'twice' is given twice"):
        sag_problem(preset, [Scenario("twice"), Scenario("twice", add={"m_p": 1.0})])
    with pytest.raises(DesignError, match=r"scenario 'set'.*driven by the design variable"):
        sag_problem(preset, [Scenario("set", values={"mounts.front_vertical.D": 0.03})])
    with pytest.raises(DesignError, match=r"scenario 'part'.*scaled unequally"):
        sag_problem(preset, [Scenario("part", scale={"mounts.front_vertical.D": 1.1})])
    with pytest.raises(DesignError, match="aggregate"):
        sag_problem(preset, TWO, aggregate=[1.0])


def test_scenario_helpers_build_the_product(preset):
    temps = temperature_scenarios([-20, 23, 60])
    assert [s.temperature for s in temps] == pytest.approx([253.15, 296.15, 333.15])
    assert [s.temperature for s in temperature_scenarios([250.0], unit="K")] == [250.0]
    six = scenario_product(temps, tolerance_corners({"mounts.*.material.E0": (0.85, 1.15)}))
    assert len(six) == 6 and six[0].name == "T=-20C/E0x0.85"
    assert six[5].temperature == pytest.approx(333.15)
    assert six[5].scale == {"mounts.*.material.E0": 1.15}
    with pytest.raises(DesignError, match="set the temperature"):
        scenario_product(temps, temps)


def test_mode_bounds_hold_in_every_scenario(preset):
    # a stiff-rubber scenario lifts the modes: the design must keep them in the band
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06)], MountMass(),
                         [MountSystemModeBounds(f_min=5.0, f_max=14.0)], n_elements=2,
                         scenarios=[Scenario("nominal"),
                                    Scenario("cold", temperature=253.15)])
    r = solve(prob, quiet=True)
    assert r.success
    for s in r.scenarios:
        assert all(c.violation <= 1e-6 * 14.0 for c in s.constraints)
    # the scenarios are not ignored: each scenario's modes are those of its own vehicle
    # (built here, not by the scenario machinery), and the cold one's are higher
    from mountopt.modal.mount_system import mount_system_modes
    from mountopt.physics.model import PlanarModel
    D = r.x["mounts.*.D"]
    by_name = {s.name: {c.name.split(".")[-1]: c.value for c in s.constraints}
               for s in r.scenarios}
    for name, T in (("nominal", None), ("cold", 253.15)):
        veh = dataclasses.replace(preset, mounts=tuple(
            dataclasses.replace(mt, D=D, temperature=T) for mt in preset.mounts))
        f = np.sort(mount_system_modes(PlanarModel(veh, "chain", 2), "storage").frequencies)
        assert by_name[name]["lowest"] == pytest.approx(f[0], rel=1e-6), name
        assert by_name[name]["highest"] == pytest.approx(f[-1], rel=1e-6), name
    assert by_name["cold"]["lowest"] > 1.3 * by_name["nominal"]["lowest"]
    assert by_name["nominal"]["lowest"] == pytest.approx(5.0, rel=1e-6)     # the active bound


# ------------------------------------------------------------------ the yield check

def test_wilson_interval_matches_its_closed_form():
    lo, hi = wilson_interval(50, 100)
    assert (lo + hi) / 2 == pytest.approx(0.5)
    assert hi - lo == pytest.approx(2 * 1.959963984540054 * 0.05 / (1 + 1.96**2 / 100)
                                    * np.sqrt(1 + 1.96**2 / 100), rel=1e-3)


@pytest.fixture(scope="module")
def boundary():
    from mountopt import paper_2025

    r = solve(sag_problem(paper_2025()), quiet=True)
    assert r.success and r.constraints[0].value == pytest.approx(5e-3, rel=1e-6)
    return r


def test_a_design_on_its_sag_limit_has_half_yield_under_symmetric_mass_noise(boundary):
    # the sag is linear in the powertrain mass: a symmetric ±2 % mass noise puts half
    # of the samples above the limit
    chk = robust_check(boundary, {"m_p": Distribution("normal", 1.0, 0.02)}, n=400, seed=3)
    assert abs(chk.yield_ - 0.5) < 0.08
    assert chk.interval[0] < 0.5 < chk.interval[1]
    sag = chk.metrics["static_sag"]
    assert np.array_equal(chk.feasible, sag <= 5e-3 * (1 + 1e-6))
    assert sag[chk.worst[0]] == sag.max()
    assert np.corrcoef(chk.draws[:, 0], sag)[0, 1] > 0.999


def test_the_yield_check_gives_identical_numbers_on_every_executor(boundary):
    d = {"m_p": Distribution("normal", 1.0, 0.02),
         "mounts.*.material.E0": Distribution("lognormal", 1.0, 0.05)}
    serial = robust_check(boundary, d, n=120, seed=7)
    pooled = robust_check(boundary, d, n=120, seed=7, executor=2)
    for k in serial.metrics:
        assert np.array_equal(serial.metrics[k], pooled.metrics[k])
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = robust_check(boundary, d, n=120, seed=7, executor=client)
    for k in serial.metrics:
        assert np.array_equal(serial.metrics[k], on_dask.metrics[k])
    assert serial.yield_ == pooled.yield_ == on_dask.yield_


def test_yield_check_bad_input(boundary):
    with pytest.raises(DesignError, match="matches no parameter"):
        robust_check(boundary, {"m_q": Distribution("normal", 1.0, 0.1)}, n=5)
    with pytest.raises(DesignError, match="kind"):
        Distribution("cauchy", 1.0, 0.1)
    with pytest.raises(ParameterError, match="m_p"):
        robust_check(boundary, {"m_p": Distribution("normal", 1.0, 2.0)}, n=50)
    with pytest.raises(DesignError, match="problem="):
        robust_check(boundary.vehicle, {"m_p": Distribution("normal", 1.0, 0.1)}, n=5)


def test_band_peak_worst_case_shares_one_epigraph_with_a_nominal_only_constraint(preset):
    # max over scenarios and frequencies in one epigraph: the multipliers of each
    # scenario's epigraph rows (2 t λ summed) add up to 1; the optimum's objective is the
    # worst scenario's verified peak; the sag (nominal only) is imposed in an extra copy
    from mountopt.metrics import PeakForce

    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06), DV("mounts.*.h", 0.015, 0.06)],
                         PeakForce(band=(1000.0, 3000.0), n_frequencies=40,
                                   excitation="powertrain_fy"),
                         [at_most(StaticSag(), 5e-3)], n_elements=4,
                         nominal_only=["static_sag"],
                         scenarios=[Scenario("cold", temperature=253.15),
                                    Scenario("hot", temperature=333.15)])
    r = solve(prob, quiet=True)
    assert r.success
    assert sum(s.multiplier for s in r.scenarios) == pytest.approx(1.0, abs=1e-6)
    worst = max(r.scenarios, key=lambda s: s.objective)
    assert worst.active and r.fun == pytest.approx(worst.objective, rel=1e-6)
    assert r.constraints[0].value <= 5e-3 * (1 + 1e-6)          # at the nominal vehicle
    assert kkt_check(r).ok
    # the active epigraph rows, scenario by scenario: those of the worst scenario, at its
    # peak (a scenario below the worst case has none)
    active = r.epigraph_active()
    assert set(active) == {f"{s.name}:peak_force" for s in r.scenarios if s.multiplier > 1e-6}
    assert f"{worst.name}:peak_force" in active
    f_peak = worst.result.peak_checks["grid.objective0.peak_force"].f_peak
    assert min(abs(np.array(active[f"{worst.name}:peak_force"]) - f_peak)) < 60.0
    # each scenario's peak is that of its own vehicle (mounts at -20 / 60 °C, built here):
    # with the temperatures ignored both would be the nominal peak
    from mountopt.physics.model import PlanarModel
    peak = PeakForce(band=(1000.0, 3000.0), n_frequencies=40, excitation="powertrain_fy")
    by, temps = {}, {"cold": 253.15, "hot": 333.15}
    for sc in r.scenarios:
        veh = dataclasses.replace(preset, mounts=tuple(dataclasses.replace(
            mt, D=r.x["mounts.*.D"], h=r.x["mounts.*.h"], temperature=temps[sc.name])
            for mt in preset.mounts))
        m = PlanarModel(veh, "chain", 4)
        by[sc.name] = peak.numeric(m, m.p0)
        assert sc.objective == pytest.approx(by[sc.name], rel=2e-3), sc.name
    assert abs(by["cold"] / by["hot"] - 1) > 0.05


def test_a_relative_constraint_follows_the_sample(preset):
    # "no worse than the baseline design": under a sampled powertrain mass the baseline
    # sags as much as the design itself (it is the design), so every sample meets it,
    # whereas the same noise against a fixed limit at the nominal sag fails half of them
    from mountopt.design import not_worse_than

    rel = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                        [not_worse_than(StaticSag(), 0.0)], n_elements=2)
    d = {"m_p": Distribution("normal", 1.0, 0.02)}
    chk = robust_check(preset, d, n=200, seed=5, problem=rel)
    assert chk.yield_ == 1.0
    sag0 = chk.limits["static_sag"][1]
    fixed = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                          [at_most(StaticSag(), sag0)], n_elements=2)
    assert abs(robust_check(preset, d, n=200, seed=5, problem=fixed).yield_ - 0.5) < 0.1


# ------------------------------------------------------------------ the NLP's structure

def _jacobian_problem(preset, case):
    """Scenario problems covering the robust NLP's layouts: one band peak in a shared
    epigraph with a nominal-only constraint (an extra nominal copy) and part tolerances on
    a log- and a linear-scaled variable; two objective terms (T over the copies); the
    mean."""
    from mountopt.metrics import PeakForce

    peak = PeakForce(band=(1000.0, 3000.0), n_frequencies=12, excitation="powertrain_fy")
    variables = [DV("mounts.*.material.E0", 2e6, 15e6),
                 DV("mounts.*.h", 0.015, 0.06, scale="linear")]
    scen = [Scenario("cold", temperature=253.15,
                     scale={"mounts.*.material.E0": 0.85, "mounts.*.h": 1.05}),
            Scenario("hot", temperature=333.15, add={"m_p": 10.0})]
    objective = {"shared": peak, "two_terms": [(1.0, peak), (0.5, MountMass())],
                 "mean": peak}[case]
    return DesignProblem(preset, variables, objective,
                         [at_most(StaticSag(), 5e-3), at_most(MountMass(), 0.5)],
                         n_elements=3, scenarios=scen, nominal_only=["static_sag"],
                         aggregate="mean" if case == "mean" else "worst")


@pytest.mark.parametrize("case", ["shared", "two_terms", "mean"])
def test_the_jacobian_assembled_scenario_by_scenario_is_casadis_jacobian(preset, case):
    # the compiled robust NLP takes its constraint Jacobian copy by copy (each copy's own
    # forward sweep, mapped, then the chain rule to the robust x); it must be the
    # Jacobian of the robust g, which CasADi differentiates as one graph
    import casadi as ca

    from mountopt.design.nlp import build_nlp
    from mountopt.design.robust_nlp import build_robust_nlp, parameter_vector, robust_instance

    prob = _jacobian_problem(preset, case)
    rnlp, rinst, nlp = build_robust_nlp(prob), robust_instance(prob), build_nlp(prob)
    assert [c.name for c in rnlp.copies][-1] == "(nominal)"
    assert (rnlp.shared is not None) == (case == "shared")
    assert (rnlp.t_index is not None) == (case == "two_terms")
    grids = [{k: v for k, v in nlp.param_values.items() if k.startswith("grid.")}
             for _ in rnlp.copies]
    p = parameter_vector(prob, rinst, grids)
    x = rinst.x0 + 0.05 * np.random.default_rng(11).standard_normal(rinst.x0.size)
    xs, ps = ca.MX.sym("x", x.size), ca.MX.sym("p", p.size)
    whole = ca.Function("whole", [xs, ps], [ca.jacobian(rnlp.fun(xs, ps)[1], xs)])
    g, jac = rnlp.jac_g(x, p)
    ref = np.array(ca.densify(whole(x, p)))
    assert np.array_equal(np.array(g).ravel(), np.array(rnlp.fun(x, p)[1]).ravel())
    assert np.abs(ref).max() > 0
    assert np.allclose(np.array(ca.densify(jac)), ref, rtol=1e-12, atol=1e-12 * abs(ref).max())


def test_the_compiled_robust_solve_takes_the_interpreted_path(preset):
    # the compiled library carries the assembled Jacobian instead of CasADi's: the same
    # derivatives give the same iterates and the same optimum
    import shutil

    if shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    prob = _jacobian_problem(preset, "shared")
    a = solve(prob, quiet=True)
    b = solve(dataclasses.replace(prob), quiet=True, jit=True)
    assert a.success and b.success
    assert b.nit == a.nit
    assert b.fun == pytest.approx(a.fun, rel=1e-9)
    assert b.x["mounts.*.h"] == pytest.approx(a.x["mounts.*.h"], rel=1e-8)


def test_each_scenario_is_evaluated_at_its_own_temperature_and_part_tolerance(preset):
    """evaluate_scenarios against references outside the scenario machinery: a_w of the
    cold scenario from the oracle at τ shifted by a_T (WLF by hand, −20 °C), and the sag
    of the tall part (h × 1.2 on the linearly scaled design variable h) from a vehicle
    built with h = 1.2 × 40 mm (sag 3.55 → 4.26 mm)."""
    from mountopt.design import evaluate_scenarios
    from mountopt.metrics import RideComfort
    from mountopt.physics.model import PlanarModel

    prob = DesignProblem(preset, [DV("mounts.*.h", 0.02, 0.06, scale="linear")], MountMass(),
                         [at_most(StaticSag(), 1.0),
                          at_most(RideComfort(road="C", speeds=20.0), 100.0)], n_elements=2,
                         scenarios=[Scenario("nominal"), Scenario("cold", temperature=253.15),
                                    Scenario("tall", scale={"mounts.*.h": 1.2})])
    rep = {s.name: {c.name: c.value for c in s.constraints}
           for s in evaluate_scenarios(prob, {"mounts.*.h": 0.04})}
    aT = hand_formulas.wlf(253.15)
    cold = dataclasses.replace(preset, mounts=tuple(
        dataclasses.replace(mt, material=dataclasses.replace(mt.material,
                                                             tau=aT * mt.material.tau))
        for mt in preset.mounts))
    assert rep["cold"]["ride_comfort"] == pytest.approx(hand_formulas.ride_comfort(cold), rel=5e-3)
    assert rep["nominal"]["ride_comfort"] == pytest.approx(hand_formulas.ride_comfort(preset),
                                                           rel=5e-3)
    tall = dataclasses.replace(preset, mounts=tuple(dataclasses.replace(mt, h=0.048)
                                                    for mt in preset.mounts))
    m = PlanarModel(tall, "chain", 2)
    assert rep["tall"]["static_sag"] == pytest.approx(StaticSag().numeric(m, m.p0), rel=1e-9)
    assert rep["tall"]["static_sag"] == pytest.approx(4.26e-3, abs=0.01e-3)
    assert rep["nominal"]["static_sag"] == pytest.approx(3.55e-3, abs=0.01e-3)
