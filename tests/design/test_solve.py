"""Tests of the design variables, the NLP and the IPOPT solve: gradients against finite
differences, problems with analytic optima, failure modes, the compiled-NLP cache."""

from __future__ import annotations

import math
import shutil

import casadi as ca
import numpy as np
import pytest
from vehicles import decoupled

from mountopt.design import (
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    at_most,
    kkt_check,
    not_worse_than,
    solve,
)
from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import numeric_nlp
from mountopt.errors import DesignError, NonFiniteError, OptionError
from mountopt.metrics import (
    BandPeak,
    MountMass,
    ParameterExpression,
    PeakForce,
    RideComfort,
    StaticSag,
)
from mountopt.modal import mode_frequencies
from mountopt.physics import GRAVITY, PlanarModel

DV = DesignVariable


# ------------------------------------------------------------------ design variables


def test_wildcards_ties_and_positions_drive_the_right_fields(preset):
    prob = DesignProblem(preset, [DV("mounts.*.material.E0", 2e6, 2e7, name="E0"),
                                  DV("mounts.front_vertical.D", 0.02, 0.08,
                                     ties=("mounts.rear_vertical.D",)),
                                  DV.position("front_horizontal", "y", -0.05, 0.07)],
                         MountMass(), n_elements=2)
    p = prob.parameters({"E0": 7e6, "mounts.front_vertical.D": 0.05,
                         "front_horizontal.y": 0.03})
    v = prob.vehicle_at({"E0": 7e6, "mounts.front_vertical.D": 0.05,
                         "front_horizontal.y": 0.03})
    assert [m.material.E0 for m in v.mounts] == [7e6] * 4
    assert v.mount("rear_vertical").D == 0.05 and v.mount("front_horizontal").D == 0.04
    fh = v.mount("front_horizontal")
    # the powertrain point moves to 30 mm, the frame point by the same +10 mm (from 0)
    assert fh.on_powertrain.y == pytest.approx(0.03) and fh.on_frame.y == pytest.approx(0.01)
    assert v.mount("front_vertical").on_powertrain.y == pytest.approx(0.02)   # untouched
    assert p.size == len(prob.names)


def test_design_variable_errors_name_the_path(preset):
    with pytest.raises(DesignError, match=r"mounts\.front_verticl\.D.*Did you mean"):
        DesignProblem(preset, [DV("mounts.front_verticl.D", 0.02, 0.08)], MountMass())
    with pytest.raises(DesignError, match=r"mounts\.front_vertical\.D.*outside the bounds"):
        DesignProblem(preset, [DV("mounts.front_vertical.D", 0.05, 0.08)], MountMass())
    with pytest.raises(DesignError, match=r"mounts\.front_vertical\.h.*outside the bounds"):
        DV("mounts.front_vertical.h", 0.01, 0.02, initial=0.03)
    with pytest.raises(DesignError, match=r"k_f.*lower > 0"):
        DV("k_f", -1.0, 1e5)
    with pytest.raises(DesignError, match=r"k_f.*lower < upper"):
        DV("k_f", 2e4, 1e4)
    with pytest.raises(DesignError, match=r"already driven"):
        DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.08),
                               DV("mounts.front_vertical.D", 0.02, 0.08)], MountMass())
    # equal tie of fields with different baselines would silently change the baseline
    with pytest.raises(DesignError, match=r"mounts\.\*\.on_powertrain\.y.*different"):
        DesignProblem(preset, [DV("mounts.*.on_powertrain.y", -0.1, 0.1, scale="linear")],
                      MountMass())
    # a bound at which the vehicle is invalid (tau must be > 0) names the variable
    with pytest.raises(DesignError, match=r"tau.*invalid"):
        DesignProblem(preset, [DV("mounts.*.material.tau", -1e-9, 1e-8, scale="linear")],
                      MountMass())


def test_scalings_round_trip():
    for scale in ("log", "linear", 0.01):
        v = DV("mounts.front_vertical.D", 0.02, 0.08, scale=scale)
        x = np.array([0.02, 0.04, 0.08])
        assert v.from_scaled(v.to_scaled(x)) == pytest.approx(x, rel=1e-14)
    lg = DV("k_f", 1e3, 1e5)
    assert lg.to_scaled(1e4) == pytest.approx(0.0)     # log about the geometric mean


# ------------------------------------------------------------------ gradients


def test_nlp_gradients_agree_with_finite_differences_of_the_numeric_twin(preset):
    """Graph derivatives (CasADi AD through model.frf) against central differences of
    the NLP re-evaluated through PlanarModel.frequency_response, all constraint kinds."""
    prob = DesignProblem(
        preset,
        [DV("mounts.front_vertical.D", 0.02, 0.08, ties=("mounts.rear_vertical.D",)),
         DV("mounts.*.h", 0.015, 0.08), DV("mounts.*.material.E_beta", 5e7, 1e9),
         DV.position("front_vertical", "x", 0.25, 0.40),
         DV.position("rear_horizontal", "y", -0.105, -0.005)],
        [(1.0, PeakForce(n_frequencies=12)), (0.5, RideComfort(n_frequencies=24))],
        [at_most(StaticSag(), 5e-3), MountSystemModeBounds(5.0, 14.0), at_most(MountMass(), 0.5),
         not_worse_than(PeakForce(band=(1e3, 2e3), n_frequencies=10,
                                  excitation="powertrain_moment"), 0.1)],
        n_elements=16)
    nlp = build_nlp(prob)
    rng = np.random.default_rng(3)
    x = nlp.x0 + 0.05 * rng.standard_normal(nlp.x0.size)
    P = nlp.param_vector()
    xs = ca.MX.sym("x", x.size)
    f, g = nlp.fun(xs, P)
    grad = np.array(ca.Function("gf", [xs], [ca.gradient(f, xs)])(x)).ravel()
    jac = np.array(ca.Function("jg", [xs], [ca.jacobian(g, xs)])(x))
    h = 1e-6
    fd_grad, fd_jac = np.zeros_like(grad), np.zeros_like(jac)
    for k in range(x.size):
        e = np.zeros(x.size)
        e[k] = h
        (Jp, gp), (Jm, gm) = numeric_nlp(prob, x + e), numeric_nlp(prob, x - e)
        fd_grad[k] = (Jp - Jm) / (2 * h)
        fd_jac[:, k] = (gp - gm) / (2 * h)
    assert grad == pytest.approx(fd_grad, rel=1e-6, abs=1e-8)
    scale = np.maximum(np.abs(jac).max(axis=1, keepdims=True), 1e-12)
    assert np.max(np.abs(jac - fd_jac) / scale) < 1e-6
    # and the values themselves
    J0, g0 = numeric_nlp(prob, x)
    fv, gv = nlp.fun(x, P)
    assert float(fv) == pytest.approx(J0, rel=1e-12)
    assert np.array(gv).ravel() == pytest.approx(g0, rel=1e-10, abs=1e-14)


# ------------------------------------------------------------------ analytic optima


def test_minimum_mount_mass_under_a_sag_limit_is_the_analytic_optimum():
    """min ρ·2(πD²/4)h over the vertical mounts' D s.t. W/(2·(πD²/4)E0/h) <= s_max:
    D* = sqrt(4·W h/(2π E0 s_max)), and d(mass*)/d(s_max) = −mass*/s_max."""
    v = decoupled()
    s_max = 4e-3
    prob = DesignProblem(v, [DV("mounts.fv.D", 0.01, 0.1, ties=("mounts.rv.D",), name="Dv")],
                         MountMass(mounts=("fv", "rv")), [at_most(StaticSag(), s_max)],
                         n_elements=2)
    r = solve(prob, quiet=True)
    W, h, E0 = v.m_p * GRAVITY, 0.04, 5.5e6
    D_star = math.sqrt(4 * W * h / (2 * math.pi * E0 * s_max))
    m_star = 1100.0 * 2 * math.pi / 4 * D_star**2 * h
    assert r.success and r.status == "Solve_Succeeded"
    assert r.x["Dv"] == pytest.approx(D_star, rel=1e-7)
    assert r.fun == pytest.approx(m_star, rel=1e-7)
    (act,) = [a for a in r.active_constraints if a.name == "static_sag"]
    assert act.sensitivity == pytest.approx(-m_star / s_max, rel=1e-5)
    assert kkt_check(r).ok


def test_mode_bounds_meeting_at_one_frequency_are_solved_exactly():
    """min mount mass over D_vertical and D_horizontal s.t. every powertrain mode >=
    f_min: the optimum puts the pitch mode (2 k_v a²/I_p) and the fore-aft mode
    (2 k_h/m_p) on f_min together, a double eigenvalue at the bound."""
    v = decoupled(a=0.2)
    f_min = 9.0
    prob = DesignProblem(v, [DV("mounts.fv.D", 0.01, 0.2, ties=("mounts.rv.D",), name="Dv"),
                             DV("mounts.fh.D", 0.01, 0.2, ties=("mounts.rh.D",), name="Dh")],
                         MountMass(), [MountSystemModeBounds(f_min=f_min, modulus="static")],
                         n_elements=2)
    r = solve(prob, quiet=True)
    w2 = (2 * math.pi * f_min) ** 2
    kv, kh = v.I_p * w2 / (2 * 0.2**2), v.m_p * w2 / 2     # pitch binds: a² < I_p/m_p
    D = {k: math.sqrt(4 * kk * 0.04 / (math.pi * 5.5e6)) for k, kk in (("Dv", kv), ("Dh", kh))}
    assert r.success
    assert r.x["Dv"] == pytest.approx(D["Dv"], rel=1e-6)
    assert r.x["Dh"] == pytest.approx(D["Dh"], rel=1e-6)
    f = mode_frequencies(PlanarModel(r.vehicle, n_elements=2),
                         PlanarModel(r.vehicle, n_elements=2).p0)
    assert f[:2] == pytest.approx([f_min, f_min], rel=1e-6)
    assert [a.name for a in r.active_constraints] == ["mount_system_modes.lowest"]
    assert kkt_check(r).ok


def test_a_weighted_combination_of_normalised_metrics_has_the_analytic_optimum(preset):
    """J = w1·m/m0 + w2·s/s0 with mass m ∝ D² and sag s ∝ 1/D² (all four D tied):
    J = w1 (D/D0)² + w2 (D0/D)², minimal at D* = D0 (w2/w1)^(1/4), J* = 2 sqrt(w1 w2)."""
    w1, w2 = 1.0, 3.0
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.08, name="D")],
                         [(w1, MountMass()), (w2, StaticSag())], n_elements=2)
    r = solve(prob, quiet=True)
    assert r.success
    assert r.x["D"] == pytest.approx(0.04 * (w2 / w1) ** 0.25, rel=1e-7)
    assert r.fun == pytest.approx(2 * math.sqrt(w1 * w2), rel=1e-9)
    assert r.objective_before == pytest.approx(w1 + w2, rel=1e-12)


class Triangle(BandPeak):
    """|s(f)| = |k_f/1e4 − f/1000| on a band: min over k_f of the max is at the
    midrange k_f = 3e4 with peak 2 (band 1-5 kHz)."""

    name, unit = "triangle", "-"

    def __init__(self, n: int) -> None:
        self.band, self.n_frequencies, self.spacing = (1000.0, 5000.0), n, "linear"

    def samples(self, ctx, f):
        return (ctx["k_f"] / 1e4 - ca.vec(f) / 1000.0) ** 2

    def numeric_samples(self, model, p, f):
        k = p[model.parameter_names.index("k_f")]
        return (k / 1e4 - np.asarray(f) / 1000.0) ** 2


class Bump(BandPeak):
    """A narrow bump at 1037 Hz of height 1 + (k_f/1.5e4 − 1.2)²: a 9-point grid over
    1-5 kHz misses it; min over k_f of its peak is 1 at k_f = 1.8e4."""

    name, unit = "bump", "-"

    def __init__(self) -> None:
        self.band, self.n_frequencies, self.spacing = (1000.0, 5000.0), 9, "linear"

    def _s(self, k, f, lib):
        return (1 + (k / 1.5e4 - 1.2) ** 2) ** 2 * lib.exp(-(((f - 1037.0) / 30.0) ** 2))

    def samples(self, ctx, f):
        return self._s(ctx["k_f"], ca.vec(f), ca)

    def numeric_samples(self, model, p, f):
        return self._s(p[model.parameter_names.index("k_f")], np.asarray(f), np)


def test_epigraph_minimax_reaches_the_analytic_optimum(preset):
    prob = DesignProblem(preset, [DV("k_f", 1e4, 6e4)], Triangle(41), n_elements=2)
    r = solve(prob, quiet=True)
    assert r.success
    assert r.x["k_f"] == pytest.approx(3e4, rel=1e-7)
    assert r.fun == pytest.approx(2.0, rel=1e-7)
    assert r.epigraph_active()["triangle"] == pytest.approx([1000.0, 5000.0])
    assert kkt_check(r).ok


def test_a_peak_between_grid_points_is_refined_and_verified(preset):
    prob = DesignProblem(preset, [DV("k_f", 1e4, 6e4)], Bump(), n_elements=2)
    r = solve(prob, quiet=True)
    assert r.success and r.refinements >= 1
    assert r.x["k_f"] == pytest.approx(1.8e4, rel=1e-4)
    assert r.fun == pytest.approx(1.0, rel=1e-6)
    pc = r.peak_checks["grid.objective0.bump"]
    assert pc.excess < 1e-3 and pc.f_peak == pytest.approx(1037.0, abs=0.01)
    # without refinement the same solve is refused, not silently returned
    r0 = solve(prob, quiet=True, refine=False)
    assert not r0.success and r0.vehicle is None and "not verified" in r0.message


# ------------------------------------------------------------------ failures


def test_an_infeasible_problem_fails_clearly(preset):
    # 0.5 mm sag needs D ≈ 106 mm vertical mounts; at most 50 mm allowed
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                         [at_most(StaticSag(), 0.5e-3)], n_elements=2)
    r = solve(prob, quiet=True)
    assert not r.success and r.status == "Infeasible_Problem_Detected"
    assert r.vehicle is None and "cannot be satisfied" in r.message


def test_a_nan_producing_start_fails_clearly(preset):
    # baseline k_f = 15 kN/m: the metric is finite there, NaN at the start 11 kN/m
    prob = DesignProblem(preset, [DV("k_f", 1e4, 5e4)],
                         ParameterExpression(lambda P: ca.sqrt(P["k_f"] - 1.2e4), name="nan"),
                         n_elements=2)
    r = solve(prob, quiet=True, x0={"k_f": 1.1e4})
    assert not r.success and r.status == "Invalid_Number_Detected"
    assert r.vehicle is None and "NaN" in r.message


def test_a_metric_that_is_nan_at_the_baseline_is_a_clear_error(preset):
    prob = DesignProblem(preset, [DV("k_f", 1e4, 5e4)],
                         ParameterExpression(lambda P: ca.sqrt(P["k_f"] - 2e4), name="nan"),
                         n_elements=2)
    with pytest.raises(NonFiniteError, match=r"nan: the value is nan"):
        solve(prob, quiet=True)


def test_the_iteration_limit_fails_clearly(preset):
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                         [at_most(StaticSag(), 5e-3)], n_elements=2)
    r = solve(prob, quiet=True, options={"max_iter": 2})
    assert not r.success and r.status == "Maximum_Iterations_Exceeded"
    assert r.nit == 2 and r.vehicle is None and "iteration limit" in r.message
    assert set(r.last_iterate) == {"mounts.*.D"}


def test_unknown_ipopt_options_are_rejected(preset):
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(), n_elements=2)
    with pytest.raises(OptionError, match=r"'max_iters'.*max_iter"):
        solve(prob, quiet=True, options={"max_iters": 5})
    with pytest.raises(DesignError, match="unknown variables"):
        solve(prob, quiet=True, x0={"D": 0.03})


def test_real_ipopt_options_with_an_integer_looking_default_take_any_number():
    # IPOPT documents mu_max's default as 100000; it is a real option all the same
    from mountopt.design.solver_options import check_option_value

    check_option_value("mu_max", 1e-3)
    check_option_value("mu_target", 1e-9)
    with pytest.raises(OptionError, match=r"'max_iter' takes an integer"):
        check_option_value("max_iter", 2.5)
    with pytest.raises(OptionError, match=r"'mu_max' must satisfy 0 < mu_max"):
        check_option_value("mu_max", -1.0)


def test_an_infeasible_start_gets_the_monotone_barrier_to_the_same_optimum(preset):
    # the preset sags 3.5 mm: a 3 mm limit makes the start infeasible. The run then uses
    # the monotone barrier from 1e-3 (unless the user chose a barrier option), and finds
    # the optimum the probing oracle finds: the lightest mounts on the sag limit
    from mountopt.design.solver_options import INFEASIBLE_START_OPTIONS

    def prob(limit):
        return DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.05)], MountMass(),
                             [at_most(StaticSag(), limit)], n_elements=2)

    tight = solve(prob(3e-3), quiet=True)
    assert tight.success
    assert {k: tight.options[k] for k in INFEASIBLE_START_OPTIONS} == INFEASIBLE_START_OPTIONS
    assert tight.constraints[0].value == pytest.approx(3e-3, rel=1e-6)
    probing = solve(prob(3e-3), quiet=True, options={"mu_oracle": "probing"})
    assert probing.options["mu_strategy"] == "adaptive"
    assert probing.x["mounts.*.D"] == pytest.approx(tight.x["mounts.*.D"], rel=1e-6)
    loose = solve(prob(5e-3), quiet=True)            # feasible start: the defaults
    assert loose.success and loose.options["mu_strategy"] == "adaptive"
    assert loose.options["mu_oracle"] == "probing"


# ------------------------------------------------------------------ the result


def test_the_optimised_vehicle_feeds_back_into_the_model_and_plots(preset, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pf = PeakForce(band=(1000.0, 2000.0), n_frequencies=40)
    prob = DesignProblem(preset, [DV("mounts.*.material.E_beta", 5e7, 1e9, name="E_beta")],
                         pf, [at_most(StaticSag(), 5e-3)], n_elements=12)
    r = solve(prob, quiet=True)
    assert r.success and r.fun < r.objective_before
    m = PlanarModel(r.vehicle, n_elements=12)
    assert pf.numeric(m, m.p0) == pytest.approx(r.objective_after, rel=1e-12)
    assert r.objective_after == pytest.approx(r.fun, rel=1e-6)     # t vs max |F_T|
    assert r.objective_fine == pytest.approx(r.fun, rel=1e-3)     # the stated tolerance
    axes = r.plot()
    assert [ln.get_label() for ln in axes[0].get_lines()] == ["before", "after"]
    plt.close("all")
    assert "E_beta" in r.table() and "before" in r.table()


# ------------------------------------------------------------------ compiled NLP


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_compiled_nlp_is_cached_on_disk_and_gives_the_same_optimum(tmp_path):
    v = decoupled()

    def problem():
        return DesignProblem(v, [DV("mounts.fv.D", 0.01, 0.1, ties=("mounts.rv.D",))],
                             MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)

    r_int = solve(problem(), quiet=True)
    r1 = solve(problem(), quiet=True, jit=True, cache_dir=tmp_path)
    r2 = solve(problem(), quiet=True, jit=True, cache_dir=tmp_path)
    assert "built" in r1.message and "loaded from the cache" in r2.message
    assert len(list(tmp_path.glob("*.so"))) == 1
    assert r2.x["mounts.fv.D"] == pytest.approx(r_int.x["mounts.fv.D"], rel=1e-10)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_problem_loads_its_compiled_nlp_once_for_every_solver(tmp_path, monkeypatch):
    # the start check evaluates the compiled NLP (loaded before the first solver is made),
    # and a solver made for other options takes the library already loaded
    import importlib
    solve_module = importlib.import_module("mountopt.design.solve")
    real, loads = solve_module.compiled_nlp, []
    monkeypatch.setattr(solve_module, "compiled_nlp",
                        lambda *a, **k: loads.append(a) or real(*a, **k))
    prob = DesignProblem(decoupled(), [DV("mounts.fv.D", 0.01, 0.1, ties=("mounts.rv.D",))],
                         MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)
    r1 = solve(prob, quiet=True, jit=True, cache_dir=tmp_path)
    r2 = solve(prob, quiet=True, jit=True, cache_dir=tmp_path,
               options={"mu_strategy": "monotone"})
    assert len(loads) == 1 and len(prob.cache.plain.solvers) == 2
    assert prob.cache.plain.compiled is prob.cache.plain.libraries[
        ("limited-memory", str(tmp_path))][0]
    assert "built" in r1.message and "loaded from the cache" in r2.message
    assert r2.x["mounts.fv.D"] == pytest.approx(r1.x["mounts.fv.D"], rel=1e-6)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_recipe_override_is_made_on_a_compile_only(tmp_path, monkeypatch):
    # the block Jacobian is handed to compiled_nlp as a recipe: a cache hit must not
    # build it (that was most of a cached solve's build time), and the library compiled
    # from the recipe must be the one a Function override gives
    import functools

    from mountopt.design import compiled_nlp
    from mountopt.design import jacobian as jacobian_module
    v = decoupled()
    prob = DesignProblem(v, [DV("mounts.fv.D", 0.02, 0.1, ties=("mounts.rv.D",))],
                         MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)
    nlp = build_nlp(prob)
    made = []

    def recipe(n):
        made.append(n)
        return jacobian_module.rows_jacobian(n)

    r = functools.partial(recipe, nlp)
    f1, info1 = compiled_nlp(nlp.fun, cache_dir=tmp_path, overrides={"nlp_jac_g": r})
    f2, info2 = compiled_nlp(nlp.fun, cache_dir=tmp_path, overrides={"nlp_jac_g": r})
    assert not info1["cached"] and info2["cached"] and made == [nlp]   # made once
    assert info1["path"] == info2["path"]
    # the same derivatives as the Function override (another key: its own library)
    f3, info3 = compiled_nlp(nlp.fun, cache_dir=tmp_path,
                             overrides={"nlp_jac_g": jacobian_module.rows_jacobian(nlp)})
    assert info3["path"] != info1["path"]
    x = nlp.x0 + 0.1
    p = nlp.param_vector()
    jac1 = ca.external("nlp_jac_g", info1["path"])(x, p)[1]
    jac3 = ca.external("nlp_jac_g", info3["path"])(x, p)[1]
    np.testing.assert_array_equal(np.array(ca.densify(jac1)), np.array(ca.densify(jac3)))
    # solve() hands over a recipe: its second solve builds no Jacobian
    calls = []
    original = jacobian_module.rows_jacobian
    monkeypatch.setattr(jacobian_module, "rows_jacobian",
                        lambda *a, **k: calls.append(1) or original(*a, **k))
    for _ in range(2):
        fresh = DesignProblem(v, [DV("mounts.fv.D", 0.02, 0.1, ties=("mounts.rv.D",))],
                              MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)
        assert solve(fresh, quiet=True, jit=True, cache_dir=tmp_path / "solve").success
    assert calls == [1]


def test_the_compiled_jacobian_assembled_block_by_block_is_casadis_jacobian(preset):
    # the compiled NLP differentiates the multi-row blocks forward and the one-row blocks
    # in reverse, each on the graph cut to its rows: it must be the Jacobian of g that
    # CasADi gives for the whole graph, here with every kind of block (epigraph, excursion
    # rows on the road response that a one-row shock VDV shares, a mode band with its
    # auxiliary variables, scalar constraints, a relative one)
    from mountopt.design import MountSystemModeBounds, not_worse_than
    from mountopt.design.jacobian import constraint_jacobian, row_groups
    from mountopt.design.nlp_instance import instance
    from mountopt.metrics import Excursion, ShockVDV
    from mountopt.physics.road_events import Bump

    bump = Bump(height=0.02, length=0.5)
    prob = DesignProblem(
        preset, [DV("mounts.*.D", 0.02, 0.06), DV("mounts.*.material.E0", 2e6, 15e6)],
        PeakForce(band=(1000.0, 3000.0), n_frequencies=10, excitation="powertrain_fy"),
        [at_most(StaticSag(), 5e-3), MountSystemModeBounds(f_min=2.0, f_max=40.0),
         at_most(Excursion(bump, 10.0, mount="front_vertical", n_times=12), 0.02),
         at_most(ShockVDV(bump, 10.0), 50.0),
         not_worse_than(RideComfort(road="average", speeds=20.0, n_frequencies=24), 0.1)],
        n_elements=3)
    nlp, inst = build_nlp(prob), instance(prob)
    groups = row_groups(nlp)
    assert groups.forward.size > 0 and groups.reverse.size >= 3
    p = nlp.param_vector(inst.parameter_values())
    x = inst.x0 + 0.03 * np.random.default_rng(5).standard_normal(inst.x0.size)
    xs, ps = ca.MX.sym("x", x.size), ca.MX.sym("p", p.size)
    whole = ca.Function("whole", [xs, ps], [ca.jacobian(nlp.fun(xs, ps)[1], xs)])
    g, jac = constraint_jacobian(nlp)(x, p)
    ref = np.array(ca.densify(whole(x, p)))
    assert np.array_equal(np.array(g).ravel(), np.array(nlp.fun(x, p)[1]).ravel())
    assert np.allclose(np.array(ca.densify(jac)), ref, rtol=1e-12, atol=1e-12 * abs(ref).max())


def test_excursion_rows_follow_a_moved_time_grid_through_their_cos_sin_parameters(preset):
    """The excursion rows take the cos/sin matrices of their time grid as NLP parameters
    set from the grid (NLP.derived): at a grid a refinement moved, the NLP's rows are the
    numeric twin's (no graph) at that grid, and not those of the grid it was built on."""
    from mountopt.design.nlp_instance import instance
    from mountopt.metrics import Excursion
    from mountopt.physics.road_events import Pothole

    exc = Excursion(Pothole(depth=0.05, length=0.5), 15.0, mount="rear_vertical", n_times=12)
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06)], MountMass(),
                         [at_most(exc, 0.02)], n_elements=3)
    nlp, inst = build_nlp(prob), instance(prob)
    (key, (source, _fn)), = [(k, v) for k, v in nlp.derived.items() if k.startswith("cos")]
    grid = nlp.param_values[source].copy()
    grid[[3, 7]] += 0.4 * (grid[1] - grid[0])          # two points moved onto "peaks"
    x = inst.x0 + 0.2
    sl = nlp.blocks[-1][1]
    for grids in ({}, {source: grid}):
        p = nlp.param_vector({**grids, **inst.parameter_values()})
        g = np.array(nlp.fun(x, p)[1]).ravel()[sl]
        ref = numeric_nlp(prob, x, grids, inst)[1][sl]
        assert np.allclose(g, ref, rtol=1e-9, atol=1e-12 * abs(ref).max())
    stale = numeric_nlp(prob, x, {}, inst)[1][sl]
    assert not np.allclose(g, stale, rtol=1e-6)


def test_a_success_claimed_under_loose_tolerances_is_refused_if_infeasible(preset):
    """IPOPT told to accept anything stops at the infeasible start (sag 3.5 mm > 3 mm);
    the re-evaluation of the constraints refuses the design."""
    prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06)], MountMass(),
                         [at_most(StaticSag(), 3e-3)], n_elements=2)
    loose = {"tol": 1e3, "constr_viol_tol": 10.0, "dual_inf_tol": 1e3, "compl_inf_tol": 1e3}
    r = solve(prob, quiet=True, options=loose)
    assert not r.success and r.vehicle is None
    assert "violated" in r.status and "static_sag" in r.message


def _assert_casadis_jacobian(nlp, x, p):
    """The NLP's block-by-block Jacobian (design.jacobian) at (x, p): g exactly the NLP's,
    dg/dx CasADi's of the whole g to 1e-12."""
    from mountopt.design.jacobian import constraint_jacobian

    xs, ps = ca.MX.sym("x", nlp.x0.size), ca.MX.sym("p", p.size)
    whole = ca.Function("whole", [xs, ps], [ca.jacobian(nlp.fun(xs, ps)[1], xs)])
    g, jac = constraint_jacobian(nlp)(x, p)
    ref = np.array(ca.densify(whole(x, p)))
    assert np.array_equal(np.array(g).ravel(), np.array(nlp.fun(x, p)[1]).ravel())
    assert np.abs(ref).max() > 0
    assert np.allclose(np.array(ca.densify(jac)), ref, rtol=1e-12, atol=1e-12 * abs(ref).max())


def test_pointwise_rows_differentiated_one_point_at_a_time_are_casadis_jacobian(preset):
    """A band-peak objective whose grid is declared in two pointwise stretches and a
    band-peak constraint (one stretch): their rows differentiated one grid point at a time,
    in reverse (design.jacobian.point_jacobian), equal CasADi's forward Jacobian of the
    whole g, also after a refinement moved grid points (the grids are NLP parameters)."""
    import dataclasses

    from mountopt.design import Constraint
    from mountopt.design.nlp_instance import instance

    @dataclasses.dataclass(frozen=True)
    class TwoStretches(PeakForce):
        def point_samples(self, ctx):
            (whole, sample), = super().point_samples(ctx)
            half = whole.stop // 2
            return [(slice(0, half), sample), (slice(half, whole.stop), sample)]

    prob = DesignProblem(
        preset, [DV("mounts.*.D", 0.02, 0.06), DV("mounts.*.material.E0", 2e6, 15e6),
                 DV("mounts.front_vertical.h", 0.015, 0.08)],
        TwoStretches(band=(1000.0, 3000.0), n_frequencies=11, excitation="powertrain_fx"),
        [at_most(StaticSag(), 5e-3),
         Constraint(PeakForce(band=(1000.0, 3000.0), n_frequencies=9), upper=2.0,
                    relative=True, name="peak")],
        n_elements=3)
    nlp, inst = build_nlp(prob), instance(prob)
    stretches = sorted(len(s) for s in nlp.points.values())
    assert stretches == [1, 2]
    rng = np.random.default_rng(3)
    values = inst.parameter_values()
    for moved in (False, True):
        if moved:                    # a refinement's grids: points moved within the band
            for key in [k for k in nlp.param_values if k.startswith("grid.")]:
                g = nlp.param_values[key].copy()
                g[1:-1] += 0.2 * np.diff(g)[1:] * rng.uniform(0, 1, g.size - 2)
                values[key] = g
        _assert_casadis_jacobian(nlp, inst.x0 + 0.03 * rng.standard_normal(inst.x0.size),
                                 nlp.param_vector(values))


def test_order_force_rows_differentiated_one_speed_at_a_time_are_casadis_jacobian(preset):
    """An order-force objective declares one pointwise stretch per order and mount: its
    rows differentiated one speed at a time, in reverse (design.jacobian.point_jacobian),
    equal CasADi's forward Jacobian of the whole g, also after a refinement moved grid
    points within their segments (the grid is an NLP parameter)."""
    from mountopt.design.nlp_instance import instance
    from mountopt.metrics import OrderForce
    from mountopt.vehicle import paper_motor

    orders = OrderForce(motor=paper_motor(), rpm=(2000.0, 6000.0), band=(100.0, 2000.0),
                        n_speeds=7)
    prob = DesignProblem(
        preset, [DV("mounts.*.D", 0.02, 0.06), DV("mounts.*.material.E0", 2e6, 15e6),
                 DV("mounts.front_vertical.h", 0.015, 0.08)],
        orders, [at_most(StaticSag(), 5e-3)], n_elements=3)
    nlp, inst = build_nlp(prob), instance(prob)
    lay = orders.layout(prob.model)
    (stretches,) = nlp.points.values()
    assert [rows.stop - rows.start for *_, rows in stretches] == list(lay.counts)
    assert len(stretches) > 1
    rng = np.random.default_rng(5)
    values = inst.parameter_values()
    (key,) = [k for k in nlp.param_values if k.startswith("grid.")]
    for moved in (False, True):
        if moved:                    # a refinement's grid: inner points moved in their gaps
            g = nlp.param_values[key].copy()
            ends = np.cumsum(np.r_[0, lay.counts])
            for a, b in zip(ends[:-1], ends[1:]):
                g[a + 1:b - 1] += 0.3 * np.diff(g[a:b])[1:] * rng.uniform(0, 1, b - a - 2)
            values[key] = g
        _assert_casadis_jacobian(nlp, inst.x0 + 0.03 * rng.standard_normal(inst.x0.size),
                                 nlp.param_vector(values))


def test_the_compiled_librarys_key_follows_the_pointwise_rows(preset):
    """The Jacobian recipe's key holds the NLP's pointwise rows: the same NLP Function
    with its band peak differentiated whole or in two stretches gets another library
    (a library compiled for one was served for the other: another Jacobian, to 1e-15)."""
    import dataclasses

    from mountopt.design.compiled import _key
    from mountopt.design.jacobian import points_key
    from mountopt.design.plain_solve import PlainSolve
    from mountopt.design.solve_steps import SolveSettings

    @dataclasses.dataclass(frozen=True)
    class TwoStretches(PeakForce):
        def point_samples(self, ctx):
            (whole, sample), = super().point_samples(ctx)
            return [(slice(0, 4), sample), (slice(4, whole.stop), sample)]

    keys, funs = [], []
    for metric in (PeakForce(n_frequencies=9), TwoStretches(n_frequencies=9)):
        prob = DesignProblem(preset, [DV("mounts.*.D", 0.02, 0.06)], metric,
                             [at_most(StaticSag(), 5e-3)], n_elements=2)
        form = PlainSolve(prob, SolveSettings(jit=True))
        recipe = form.jacobian()
        assert recipe.key == points_key(form.nlp) != b""
        funs.append(form.fun.serialize())
        keys.append(_key(form.fun, "limited-memory", "gcc", {"nlp_jac_g": recipe}))
    assert funs[0] == funs[1] and keys[0] != keys[1]


def test_an_excursion_tail_after_its_window_leaves_the_design_unverified(preset):
    """A windowed excursion constraint whose record rises above the window's peak after
    it: IPOPT converges, but the check sees the tail, no grid point can take it, and the
    solve says so (success False, the time and the window in the message) instead of
    refining in vain."""
    from mountopt.metrics import Excursion
    from mountopt.physics.road_events import Pothole

    exc = Excursion(Pothole(depth=0.05, length=0.5), 15.0, mount="rear_vertical", n_times=8,
                    window=0.02)
    prob = DesignProblem(preset, [DV("mounts.*.material.E0", 2e6, 15e6)], MountMass(),
                         [at_most(exc, 0.1), at_most(StaticSag(), 5e-3)],
                         mount_model="spring")
    res = solve(prob, jit=False, quiet=True)
    assert not res.success and "peak not resolved" in res.status
    assert "after the 0.02 s window" in res.message and res.refinements == 0
