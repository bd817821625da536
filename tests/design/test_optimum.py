"""Run-time variants of one built NLP (fixed=, limits=, warm_start=) and the
sensitivities of the optimum (envelope theorem) against analytic values and
re-solves."""

from __future__ import annotations

import dataclasses
import math
import pickle
import shutil

import numpy as np
import pytest
from vehicles import decoupled

from mountopt import paper_2025
from mountopt.design import (
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    OptimumSensitivity,
    at_most,
    not_worse_than,
    optimum_sensitivity,
    solve,
)
from mountopt.errors import DesignError, ParameterError
from mountopt.metrics import MountMass, PeakForce, RideComfort, StaticSag

DV = DesignVariable


def small_problem(vehicle=None, sag=5e-3, frac=0.05, mass=0.5):
    """Band peak force over E_beta and h of all mounts, with an absolute (sag, mass)
    and a relative (ride comfort) constraint; ~1 s interpreted."""
    return DesignProblem(vehicle or paper_2025(),
                         [DV("mounts.*.material.E_beta", 5e7, 1e9, name="E_beta"),
                          DV("mounts.*.h", 0.015, 0.08, name="h")],
                         PeakForce(band=(1000.0, 2000.0), n_frequencies=20),
                         [at_most(StaticSag(), sag),
                          not_worse_than(RideComfort(n_frequencies=24), frac),
                          at_most(MountMass(), mass)], n_elements=6, name="small")


@pytest.fixture(scope="module")
def base():
    prob = small_problem()
    return prob, solve(prob, quiet=True)


def test_fixed_gives_the_optimum_of_the_rebuilt_problem(base):
    prob, r0 = base
    v = paper_2025()
    fixed = {"m_p": 1.1 * v.m_p, "k_f": 0.9 * v.k_f, "mounts.*.material.rho": 1300.0}
    r = solve(prob, fixed=fixed, quiet=True)
    mounts = tuple(dataclasses.replace(m, material=dataclasses.replace(m.material, rho=1300.0))
                   for m in v.mounts)
    v2 = dataclasses.replace(v, m_p=1.1 * v.m_p, k_f=0.9 * v.k_f, mounts=mounts)
    rb = solve(small_problem(v2), quiet=True)
    assert r.success and rb.success
    assert r.x["E_beta"] != pytest.approx(r0.x["E_beta"], rel=1e-3)     # it did move
    for k in rb.x:
        assert r.x[k] == pytest.approx(rb.x[k], rel=1e-8)
    assert r.fun == pytest.approx(rb.fun, rel=1e-8)
    assert r.vehicle_before == v2 and r.vehicle == rb.vehicle
    assert r.objective_before == pytest.approx(rb.objective_before, rel=1e-12)
    # the relative constraint refers to the overridden baseline
    assert r.constraints[1].upper == pytest.approx(rb.constraints[1].upper, rel=1e-12)
    assert r.fixed == {"m_p": 1.1 * v.m_p, "k_f": 0.9 * v.k_f,
                       **{f"mounts.{m.name}.material.rho": 1300.0 for m in v.mounts}}
    assert r0.fixed == {} and r0.limits == {"static_sag": 5e-3,
                                            "ride_comfort": pytest.approx(1.05),
                                            "mount_mass": 0.5}
    assert r.options["hessian_approximation"] == "limited-memory"


def test_limits_give_the_optimum_of_the_rebuilt_constraints(base):
    prob, r0 = base
    # a tighter relative limit (the fraction of not_worse_than), and an active absolute one
    # (from h = 40 mm IPOPT finds the mass limit locally infeasible: start at 20 mm)
    for lim, active, x0 in (({"ride_comfort": 1.03}, {"ride_comfort"}, None),
                            ({"ride_comfort": 1.1, "mount_mass": 0.0855}, {"mount_mass"},
                             {"h": 0.02})):
        r = solve(prob, limits=lim, quiet=True, x0=x0)
        rb = solve(small_problem(frac=lim["ride_comfort"] - 1, mass=lim.get("mount_mass", 0.5)),
                   quiet=True, x0=x0)
        assert r.success and rb.success
        assert {a.name for a in r.active_constraints} == active
        for k in rb.x:
            assert r.x[k] == pytest.approx(rb.x[k], rel=1e-8)
        assert r.fun == pytest.approx(rb.fun, rel=1e-8)
        assert r.limits == {"static_sag": 5e-3, "mount_mass": 0.5, **lim}
        rc = {c.name: c for c in r.constraints}
        assert rc["mount_mass"].upper == lim.get("mount_mass", 0.5)
        assert rc["ride_comfort"].upper == pytest.approx(
            lim["ride_comfort"] * r.metrics_before["ride_comfort"], rel=1e-12)
    assert r0.x["h"] != pytest.approx(r.x["h"], rel=1e-3)


def test_warm_start_reaches_the_same_optimum_in_fewer_iterations(base):
    prob, r0 = base
    fixed = {"m_p": 1.1 * paper_2025().m_p, "k_f": 0.9 * paper_2025().k_f}
    cold = solve(prob, fixed=fixed, quiet=True)
    warm = solve(prob, fixed=fixed, warm_start=r0, quiet=True)
    assert cold.success and warm.success
    assert warm.x["E_beta"] == pytest.approx(cold.x["E_beta"], rel=1e-6)
    assert warm.fun == pytest.approx(cold.fun, rel=1e-8)
    # fewer iterations, with margin for another IPOPT build (measured 9 vs 54)
    assert warm.nit <= 0.6 * cold.nit
    assert warm.options["warm_start_init_point"] == "yes"
    # the user's options override the warm-start ones
    w2 = solve(prob, fixed=fixed, warm_start=r0, quiet=True,
               options={"warm_start_bound_push": 1e-3})
    assert w2.options["warm_start_bound_push"] == 1e-3 and w2.success
    # another structure is refused
    other = DesignProblem(paper_2025(), [DV("mounts.*.h", 0.015, 0.08, name="h")],
                          PeakForce(band=(1000.0, 2000.0), n_frequencies=20), n_elements=6)
    with pytest.raises(DesignError, match="another structure"):
        solve(other, warm_start=r0, quiet=True)
    with pytest.raises(DesignError, match="not both"):
        solve(prob, warm_start=r0, x0={"h": 0.03}, quiet=True)


def test_optimum_sensitivities_agree_with_re_solves(base):
    prob, r0 = base
    S = optimum_sensitivity(r0)
    assert isinstance(S, OptimumSensitivity)
    assert S.kinds[S.names.index("ride_comfort")] == "limit"
    chk = S.check_resolve(["m_p", "k_f", "mounts.front_vertical.D", "ride_comfort"],
                          options={"tol": 1e-10})
    assert chk.success.all()
    assert chk.max_rel_error < 1e-3, chk.table()
    # the active relative constraint matters, the inactive ones do not (and re-solves agree)
    assert abs(S.elasticity_of("ride_comfort")) > 1e-3
    for name in ("static_sag", "mount_mass"):
        assert abs(S.elasticity_of(name)) < 1e-6
    inactive = S.check_resolve(["mount_mass"], options={"tol": 1e-10})
    assert abs(inactive.finite_difference[0]) * 0.5 / r0.fun < 1e-6
    # ranked table, frame and tornado plot
    assert abs(S.elasticity[0]) >= abs(S.elasticity[1])
    assert "m_p" in S.table(40) and len(S.to_frame()) == len(S.names)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ax = S.plot(n=5)
    assert len(ax.patches) == 5
    plt.close("all")
    sub = optimum_sensitivity(r0, parameters=["m_p", "mounts.*.material.E0"])
    assert sub["m_p"] == pytest.approx(S["m_p"], rel=1e-12)
    assert sum(k == "parameter" for k in sub.kinds) == 5


def test_optimum_sensitivity_of_an_analytic_optimum():
    """min (πD²/4)(ρ1 h1 + ρ2 h2) s.t. sag W/((πD²/4)(E1/h1 + E2/h2)) <= s_max:
    m* = W (ρ1 h1 + ρ2 h2)/(s_max (E1/h1 + E2/h2)); at equal mounts the elasticities
    are m_p (W = m_p g): +1, s_max: −1, E1: −1/2, ρ1: +1/2, h1: +1/2 + 1/2 = 1."""
    v = decoupled()
    prob = DesignProblem(v, [DV("mounts.fv.D", 0.01, 0.1, ties=("mounts.rv.D",), name="Dv")],
                         MountMass(mounts=("fv", "rv")), [at_most(StaticSag(), 4e-3)],
                         n_elements=2)
    r = solve(prob, quiet=True, options={"tol": 1e-12})
    S = optimum_sensitivity(r, parameters=["m_p", "mounts.fv.*", "mounts.fv.material.*",
                                           "mounts.rv.material.E0", "mounts.fh.h"])
    expect = {"m_p": 1.0, "static_sag": -1.0, "mounts.fv.material.E0": -0.5,
              "mounts.rv.material.E0": -0.5, "mounts.fv.material.rho": 0.5,
              "mounts.fv.h": 1.0, "mounts.fh.h": 0.0}
    for k, e in expect.items():
        assert S.elasticity_of(k) == pytest.approx(e, abs=1e-6), k


def test_errors_name_the_offending_entry(base):
    prob, r0 = base
    with pytest.raises(DesignError, match=r"'m_pp'.*Did you mean \['m_p'"):
        solve(prob, fixed={"m_pp": 130.0}, quiet=True)
    with pytest.raises(DesignError, match=r"mounts\.front_vertical\.h.*driven by the design "
                                          r"variable 'h'"):
        solve(prob, fixed={"mounts.front_vertical.h": 0.03}, quiet=True)
    with pytest.raises(ParameterError, match="m_p"):
        solve(prob, fixed={"m_p": -1.0}, quiet=True)
    with pytest.raises(DesignError, match=r"'sag'.*labels are \['static_sag', 'ride_comfort'"):
        solve(prob, limits={"sag": 1e-3}, quiet=True)
    with pytest.raises(DesignError, match=r"^limits: the value of 'static_sag' must be a real "
                                          r"number; got 'low'\.$"):
        solve(prob, limits={"static_sag": "low"}, quiet=True)
    with pytest.raises(DesignError, match=r"^fixed: the value of 'm_p' must be a real number "
                                          r"\[SI\]; got 'heavy'\.$"):
        solve(prob, fixed={"m_p": "heavy"}, quiet=True)
    with pytest.raises(DesignError, match="not in this sensitivity"):
        optimum_sensitivity(r0, parameters=["m_p"]).check_resolve("k_f")
    with pytest.raises(DesignError, match="design variable's field"):
        optimum_sensitivity(r0, parameters=["mounts.front_vertical.h"])
    failed = solve(prob, quiet=True, options={"max_iter": 2})
    with pytest.raises(DesignError, match="did not succeed"):
        optimum_sensitivity(failed)


def test_results_and_problems_pickle_small(base):
    prob, r0 = base
    assert prob.cache.nlp is not None
    blob = pickle.dumps(r0)
    assert len(blob) < 1_000_000
    r1 = pickle.loads(blob)
    assert r1.vehicle == r0.vehicle and r1.x == r0.x
    assert r1.problem.cache.empty and r1.problem._model is None     # rebuilt lazily
    assert r1.fixed == r0.fixed and r1.limits == r0.limits and r1.options == r0.options
    # an unpickled result warm-starts a solve of the rebuilt problem
    r2 = solve(r1.problem, warm_start=r1, quiet=True)
    # started at the optimum: far fewer iterations than the cold solve (measured 1-3 of 20+)
    assert r2.success and r2.nit <= max(10, r0.nit // 2)
    assert r2.fun == pytest.approx(r0.fun, rel=1e-8)
    assert len(pickle.dumps(small_problem())) < 100_000


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_the_compiled_nlp_does_not_depend_on_fixed_values(tmp_path):
    """Two problems on vehicles that differ in a non-design field share one library,
    and fixed= on a compiled problem reproduces the rebuilt optimum."""

    def problem(v):
        return DesignProblem(v, [DV("mounts.fv.D", 0.01, 0.1, ties=("mounts.rv.D",))],
                             MountMass(), [at_most(StaticSag(), 4e-3)], n_elements=2)

    v = decoupled()
    r1 = solve(problem(v), quiet=True, jit=True, cache_dir=tmp_path)
    v2 = dataclasses.replace(v, m_p=1.2 * v.m_p)
    r2 = solve(problem(v2), quiet=True, jit=True, cache_dir=tmp_path)
    assert "built" in r1.message and "loaded from the cache" in r2.message
    assert len(list(tmp_path.glob("*.so"))) == 1
    r3 = solve(problem(v), fixed={"m_p": 1.2 * v.m_p}, quiet=True, jit=True,
               cache_dir=tmp_path)
    assert r3.x["mounts.fv.D"] == pytest.approx(r2.x["mounts.fv.D"], rel=1e-10)
    assert r2.x["mounts.fv.D"] == pytest.approx(r1.x["mounts.fv.D"] * math.sqrt(1.2),
                                                rel=1e-7)
    assert np.isfinite(r3.fun)


def test_weighted_sum_and_mode_bound_sensitivities():
    """J = m/m0 + 3 s/s0 over one tied D has J* = 2·sqrt(3) whatever the vehicle (the
    baselines m0, s0 move with it): the objective-scale chain must cancel the direct
    terms. Mode bounds: m* ∝ f_min² (elasticity 2), split between the pitch (I_p) and
    fore-aft (m_p) mounts by their mass shares; an inactive f_max has none."""
    prob = DesignProblem(paper_2025(), [DV("mounts.*.D", 0.02, 0.08, name="D")],
                         [(1.0, MountMass()), (3.0, StaticSag())], n_elements=2)
    r = solve(prob, quiet=True, options={"tol": 1e-12})
    S = optimum_sensitivity(r)
    assert r.fun == pytest.approx(2 * math.sqrt(3), rel=1e-10)
    assert np.nanmax(np.abs(S.elasticity)) < 1e-9
    prob = DesignProblem(decoupled(a=0.2),
                         [DV("mounts.fv.D", 0.01, 0.2, ties=("mounts.rv.D",), name="Dv"),
                          DV("mounts.fh.D", 0.01, 0.2, ties=("mounts.rh.D",), name="Dh")],
                         MountMass(),
                         [MountSystemModeBounds(f_min=9.0, f_max=40.0, modulus="static")],
                         n_elements=2)
    r = solve(prob, quiet=True, options={"tol": 1e-12})
    S = optimum_sensitivity(r, parameters=["I_p", "m_p"])
    assert S.elasticity_of("mount_system_modes.f_min") == pytest.approx(2.0, rel=1e-7)
    assert S.elasticity_of("I_p") + S.elasticity_of("m_p") == pytest.approx(1.0, rel=1e-7)
    assert abs(S.elasticity_of("mount_system_modes.f_max")) < 1e-12
    chk = S.check_resolve(["mount_system_modes.f_min", "I_p"])      # f_min: a rebuilt problem
    assert chk.success.all() and chk.max_rel_error < 1e-6
    with pytest.raises(DesignError, match="MountSystemModeBounds"):
        solve(prob, limits={"mount_system_modes": 10.0}, quiet=True)
