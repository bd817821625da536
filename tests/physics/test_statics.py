"""Tests of the design metrics and constraints against hand calculations,
independent quadrature, numpy eigenvalues and the full model's static limit."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from mountopt import Material, Mount, Point, comfort, paper_2025, road
from mountopt.design import Constraint, MountSystemModeBounds, not_worse_than
from mountopt.design.mode_window import mode_invariants
from mountopt.errors import ParameterError
from mountopt.metrics import (
    GraphContext,
    MountMass,
    NumericParameters,
    ParameterCombination,
    PeakForce,
    RideComfort,
    StaticSag,
)
from mountopt.modal import mode_frequencies
from mountopt.physics import GRAVITY, PlanarModel, static_deflection


def decoupled_vehicle(a_front=0.3, a_rear=0.2, Dv=(0.04, 0.05), Dh=0.04, E0=5.5e6,
                      hv=(0.04, 0.05)):
    """Vertical mounts at (a_front, 0) and (−a_rear, 0), horizontal mounts at y = 0:
    vertical and horizontal load paths uncoupled, statically determinate in y and γ."""
    v = paper_2025()
    mat = Material(E0=E0, E_alpha=0.0, E_beta=0.0, tau=1e-9, alpha=0.1, beta=0.3, rho=1100.0)
    P1, P2 = Point(x=a_front, y=0.0), Point(x=-a_rear, y=0.0)
    mounts = (
        Mount(name="fv", angle=math.pi / 2, on_powertrain=P1, on_frame=P1, D=Dv[0], h=hv[0],
              material=mat),
        Mount(name="rv", angle=math.pi / 2, on_powertrain=P2, on_frame=P2, D=Dv[1], h=hv[1],
              material=mat),
        Mount(name="fh", angle=0.0, on_powertrain=P1, on_frame=P1, D=Dh, h=0.04, material=mat),
        Mount(name="rh", angle=0.0, on_powertrain=P2, on_frame=P2, D=Dh, h=0.04, material=mat),
    )
    return dataclasses.replace(v, mounts=mounts)


def k_axial(mt):
    return math.pi / 4 * mt.D**2 * mt.material.E0 / mt.h


# ------------------------------------------------------------------ static sag


def test_static_sag_matches_the_statically_determinate_hand_calculation():
    v = decoupled_vehicle()
    model = PlanarModel(v, n_elements=2)
    W = v.m_p * 9.80665                                  # standard gravity (CGPM 1901)
    a1, a2 = 0.3, 0.2
    F1, F2 = W * a2 / (a1 + a2), W * a1 / (a1 + a2)      # lever rule
    d1, d2 = F1 / k_axial(v.mount("fv")), F2 / k_axial(v.mount("rv"))
    sag_cm = (d1 * a2 + d2 * a1) / (a1 + a2)              # linear between the two mounts
    assert StaticSag().numeric(model, model.p0) == pytest.approx(sag_cm, rel=1e-12)
    assert StaticSag(point=(a1, 0.0)).numeric(model, model.p0) == pytest.approx(d1, rel=1e-12)
    assert StaticSag(point=(-a2, 0.0)).numeric(model, model.p0) == pytest.approx(d2, rel=1e-12)


def test_preset_sag_is_weight_over_vertical_stiffness():
    # MODEL.md section 7: 173 kN/m per mount, 3.5 mm static sag
    v = paper_2025()
    model = PlanarModel(v, n_elements=2)
    k = v.mounts[0].static_stiffness
    assert k == pytest.approx(172.8e3, rel=1e-3)
    # the horizontal mounts' y offsets couple x and γ; the sag stays within 1 % of W/(2k)
    sag = StaticSag().numeric(model, model.p0)
    assert sag == pytest.approx(v.m_p * GRAVITY / (2 * k), rel=1e-2)
    assert 3.5e-3 < sag < 3.6e-3


def _full_model_deflections(v):
    """Axial deflection q_P − q_S of every mount under a unit upward force on the
    powertrain, from the full 8-DOF model at 1e-4 Hz, and from the static model."""
    model = PlanarModel(v, n_elements=4)
    o = model._evaluate(np.array([1e-4]), 20.0, "powertrain_fy", None)
    full = (o["qP_re"] - o["qS_re"]).ravel()
    d = static_deflection(NumericParameters(model.parameter_names, model.p0),
                          list(model.mounts), gravity=1.0 / v.m_p)   # a weight of 1 N
    static = []
    for m in v.mounts:
        ex, ey = m.direction
        a, b = m.on_powertrain.x, m.on_powertrain.y
        static.append(-(ex * d[0] + ey * d[1] + (a * ey - b * ex) * d[2]))
    return full, np.array(static)


def test_static_model_agrees_with_the_full_model_at_low_frequency():
    """The modelling choice (frame held, swing arm carrying no static load because the
    rear axle is free horizontally) against the full 8-DOF model at 1e-4 Hz, swing arm,
    suspension and tyres included. With the attachment points P = S in one frame, the
    frame's own motion is a rigid motion of the mount ends and drops out exactly."""
    v = dataclasses.replace(decoupled_vehicle(), phi=0.3, x_sa=0.3, y_sa=0.05)
    full, static = _full_model_deflections(v)
    assert full == pytest.approx(static, rel=1e-6)


def test_static_model_and_full_model_on_the_preset_differ_by_the_frame_pitch(preset):
    """On the preset the horizontal mounts' P and S heights differ (MODEL.md section 7),
    so the frame's pitch on the suspension adds a little deflection: within 2 %."""
    mounts = tuple(dataclasses.replace(m, material=dataclasses.replace(
        m.material, E_alpha=0.0, E_beta=0.0)) for m in preset.mounts)
    full, static = _full_model_deflections(dataclasses.replace(preset, mounts=mounts))
    vert = [0, 1]                                   # the two vertical mounts carry the weight
    assert full[vert] == pytest.approx(static[vert], rel=2e-2)


# ------------------------------------------------------------------ modes


def test_mode_frequencies_match_numpy_eig_of_a_hand_assembled_problem():
    v = paper_2025()
    model = PlanarModel(v, n_elements=2)
    K = np.zeros((3, 3))
    for m in v.mounts:
        ex, ey = m.direction
        g = np.array([ex, ey, m.on_powertrain.x * ey - m.on_powertrain.y * ex])
        K += m.static_stiffness * np.outer(g, g)
    M = np.diag([v.m_p, v.m_p, v.I_p])
    ref = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    assert mode_frequencies(model, model.p0, "static") == pytest.approx(ref, rel=1e-12)
    # decoupled layout: the three modes in closed form
    d = decoupled_vehicle(a_front=0.25, a_rear=0.25, Dv=(0.04, 0.04), hv=(0.04, 0.04))
    md = PlanarModel(d, n_elements=2)
    kv, kh = k_axial(d.mount("fv")), k_axial(d.mount("fh"))
    closed = np.sort([math.sqrt(2 * kh / d.m_p), math.sqrt(2 * kv / d.m_p),
                      math.sqrt(2 * kv * 0.25**2 / d.I_p)]) / (2 * np.pi)
    assert mode_frequencies(md, md.p0, "static") == pytest.approx(closed, rel=1e-12)


def test_storage_modulus_modes_are_fixed_points_of_the_frequency_dependent_problem(preset):
    model = PlanarModel(preset, n_elements=2)
    f = mode_frequencies(model, model.p0, "storage")
    f_static = mode_frequencies(model, model.p0, "static")
    assert np.all(f > f_static)                       # Re E(ω) > E0: stiffer
    from mountopt.physics import complex_modulus
    M = np.diag([preset.m_p, preset.m_p, preset.I_p])
    for j in range(3):
        K = np.zeros((3, 3))
        for m in preset.mounts:
            mt = m.material
            E = complex_modulus(mt.E0, mt.E_alpha, mt.E_beta, mt.tau, mt.alpha, mt.beta,
                                2 * np.pi * f[j])[0]
            ex, ey = m.direction
            g = np.array([ex, ey, m.on_powertrain.x * ey - m.on_powertrain.y * ex])
            K += m.area * E / m.h * np.outer(g, g)
        fj = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
        assert fj[j] == pytest.approx(f[j], rel=1e-9)


@pytest.mark.parametrize("modulus", ["static", "storage"])
def test_mode_bound_formulations_switch_exactly_at_the_mode_frequency(preset, modulus):
    model = PlanarModel(preset, n_elements=2)
    P = NumericParameters(model.parameter_names, model.p0)
    f = mode_frequencies(model, model.p0, modulus)
    for side, fb in (("min", f[0]), ("max", f[-1])):
        inside = fb * (1 - 1e-6) if side == "min" else fb * (1 + 1e-6)
        outside = fb * (1 + 1e-6) if side == "min" else fb * (1 - 1e-6)
        e_in = mode_invariants(P, P.mount_names, inside, side, modulus)
        e_out = mode_invariants(P, P.mount_names, outside, side, modulus)
        assert min(e_in) > 0 and e_out[2] < 0             # det B changes sign at the mode
        # factor form B − L Lᵀ = 0: solvable 1e-4 inside the bound, not 1e-4 outside
        for rel, solvable in ((-1e-4, True), (1e-4, False)):
            fb_ = fb * (1 + rel) if side == "min" else fb * (1 - rel)
            mb = MountSystemModeBounds(modulus=modulus, **({"f_min": fb_} if side == "min"
                                                else {"f_max": fb_}))
            res = scipy.optimize.least_squares(
                lambda L, mb=mb: mb.numeric_rows(model, model.p0, 0.0, None, L),
                mb.aux_start(model, model.p0), xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if solvable:
                assert np.max(np.abs(res.fun)) < 1e-10
            else:       # the residual is the negative eigenvalue ≈ 2e-4 of B
                assert np.max(np.abs(res.fun)) > 1e-5


def test_mode_bounds_validation():
    with pytest.raises(ParameterError, match="f_min"):
        MountSystemModeBounds()
    with pytest.raises(ParameterError, match="must be < f_max"):
        MountSystemModeBounds(f_min=10.0, f_max=5.0)
    with pytest.raises(ParameterError, match="modulus"):
        MountSystemModeBounds(f_min=5.0, modulus="dynamic")


# ------------------------------------------------------------------ mass, packaging


def test_mount_mass_and_parameter_combination(preset):
    model = PlanarModel(preset, n_elements=2)
    assert MountMass().numeric(model, model.p0) == pytest.approx(
        sum(1100.0 * math.pi / 4 * 0.04**2 * 0.04 for _ in range(4)), rel=1e-12)
    sp = ParameterCombination({"mounts.front_vertical.on_powertrain.x": 1.0,
                               "mounts.rear_vertical.on_powertrain.x": -1.0})
    assert sp.numeric(model, model.p0) == pytest.approx(0.645, rel=1e-12)
    with pytest.raises(ParameterError, match="mounts.nope.D"):
        ParameterCombination({"mounts.nope.D": 1.0}).numeric(model, model.p0)


# ------------------------------------------------------------------ ride comfort


def test_ride_comfort_agrees_with_an_independent_dense_trapezoid_integral(preset):
    model = PlanarModel(preset, n_elements=10)
    rc = RideComfort(road="C", speeds=20.0, seat_x=-0.2, n_frequencies=240)
    value = rc.numeric(model, model.p0)
    f = np.geomspace(0.5, 80.0, 40001)
    fr = model.frequency_response(f, 20.0, "road")
    acc = -(2 * np.pi * f) ** 2 * (fr["y"] - 0.2 * fr["theta"])   # seat 0.2 m behind the CoM
    integrand = np.abs(comfort.weighting("Wk", f) * acc) ** 2 * road.psd(f, 20.0, "C")
    ref = math.sqrt(scipy.integrate.trapezoid(integrand, f))
    assert value == pytest.approx(ref, rel=2e-4)
    # twice as fine agrees with the default grid to the same tolerance
    assert rc.fine(model, model.p0) == pytest.approx(ref, rel=2e-4)


def test_ride_comfort_averages_speeds_and_the_graph_equals_the_numbers(preset):
    model = PlanarModel(preset, n_elements=10)
    rc = RideComfort(speeds=(10.0, 30.0), weights=(1.0, 3.0), n_frequencies=64)
    a10 = RideComfort(speeds=10.0, n_frequencies=64).numeric(model, model.p0)
    a30 = RideComfort(speeds=30.0, n_frequencies=64).numeric(model, model.p0)
    assert rc.numeric(model, model.p0) == pytest.approx(0.25 * a10 + 0.75 * a30, rel=1e-12)
    p = ca.MX.sym("p", len(model.parameter_names))
    ctx = GraphContext(model, p)
    J = rc.symbolic(ctx)
    q, q0 = ctx.parameter_column()                 # the speeds are NLP parameters
    sym = ca.Function("rc", [p, q], [J])
    assert float(sym(model.p0, q0)) == pytest.approx(rc.numeric(model, model.p0), rel=1e-12)
    # the same graph at another speed: set the parameter, no rebuild
    assert list(ctx.nlp_parameters["speed"][1]) == [10.0, 30.0]
    q25 = q0.copy()
    q25[:2] = 25.0
    a25 = RideComfort(speeds=25.0, n_frequencies=64).numeric(model, model.p0)
    assert float(sym(model.p0, q25)) == pytest.approx(a25, rel=1e-12)
    assert rc.at_speed(25.0).numeric(model, model.p0) == pytest.approx(a25, rel=1e-12)
    # a seat ahead of the centre of mass (the pitch term; its numbers are checked against an
    # independent integral above): the graph gives the same number
    seat = RideComfort(speeds=20.0, seat_x=0.4, n_frequencies=64)
    ctx2 = GraphContext(model, p)
    Js = seat.symbolic(ctx2)
    q2, q20 = ctx2.parameter_column()
    val = float(ca.Function("rs", [p, q2], [Js])(model.p0, q20))
    assert val == pytest.approx(seat.numeric(model, model.p0), rel=1e-12)
    assert seat.numeric(model, model.p0) != pytest.approx(
        RideComfort(speeds=20.0, n_frequencies=64).numeric(model, model.p0), rel=1e-3)


def test_ride_comfort_validation():
    with pytest.raises(ParameterError, match="speeds"):
        RideComfort(speeds=-1.0)
    with pytest.raises(ParameterError, match="road"):
        RideComfort(road="Z")
    with pytest.raises(ParameterError, match="weights"):
        RideComfort(speeds=(10.0, 20.0), weights=(1.0,))


# ------------------------------------------------------------------ band peak


def test_peak_check_finds_the_peak_between_coarse_grid_points(preset):
    model = PlanarModel(preset, n_elements=40)
    pf = PeakForce(n_frequencies=5)                # 1, 2, 3, 4, 5 kHz: misses 1.39 kHz
    dense = np.linspace(1000.0, 5000.0, 40001)
    true = float(np.max(model.frequency_response(dense, 20.0,
                                                 "powertrain_fy").transmitted_force_norm))
    chk = pf.check(model, model.p0)
    assert chk.grid_peak < 0.9 * true               # the grid misses it
    assert chk.refined_peak == pytest.approx(true, rel=1e-6)
    assert chk.excess > 0.1
    assert 1300.0 < chk.f_peak < 1500.0
    assert chk.peak_frequencies.size >= 1


@pytest.mark.parametrize("excitation", ["powertrain_fx", "road"])
def test_peak_force_graph_equals_frequency_response_and_validation(preset, excitation):
    model = PlanarModel(preset, n_elements=20)
    pf = PeakForce(n_frequencies=50, excitation=excitation, speed=12.0)
    assert pf.unit == ("N/m" if excitation == "road" else "N/N")
    p = ca.MX.sym("p", len(model.parameter_names))
    ctx = GraphContext(model, p)
    e = pf.samples(ctx, pf.grid)
    q, q0 = ctx.parameter_column()             # speed and excitation weights: parameters
    s = ca.Function("s", [p, q], [e])
    fr = model.frequency_response(pf.grid, 12.0, excitation)
    assert np.array(s(model.p0, q0)).ravel() == pytest.approx(fr.transmitted_force_norm**2,
                                                              rel=1e-12)
    q31 = q0.copy()
    q31[list(ctx.nlp_parameters).index("speed")] = 31.0     # speed first, then u
    fr31 = model.frequency_response(pf.grid, 31.0, excitation)
    assert np.array(s(model.p0, q31)).ravel() == pytest.approx(
        fr31.transmitted_force_norm**2, rel=1e-12)
    with pytest.raises(ParameterError, match="band"):
        PeakForce(band=(5000.0, 1000.0))
    with pytest.raises(ParameterError, match="excitation"):
        PeakForce(excitation="motor")
    with pytest.raises(ParameterError, match="upper bound"):
        Constraint(pf, lower=1.0)


def test_constraint_bounds_relative_to_the_baseline():
    c = not_worse_than(MountMass(), 0.05)
    assert c.bounds(2.0) == (None, pytest.approx(2.1))
    two = Constraint(MountMass(), lower=0.9, upper=1.2, relative=True)
    assert two.bounds(2.0) == (pytest.approx(1.8), pytest.approx(2.4))
    assert Constraint(MountMass(), lower=0.9, upper=1.2).bounds(2.0) == (0.9, 1.2)
    with pytest.raises(ParameterError, match="lower"):
        Constraint(MountMass(), lower=2.0, upper=1.0)
    with pytest.raises(ParameterError, match="give a lower or an upper"):
        Constraint(MountMass())


def test_the_stiffness_of_given_elements_is_the_stiffness_of_the_mounts(preset):
    # mode_frequencies builds the mounts' elements once for its frequency search: the
    # stiffness from them is the stiffness from the mounts, number for number, for pads
    # and for bonded blocks (two elements a mount)
    from mountopt.physics.statics import powertrain_stiffness
    from mountopt.physics.topology import mount_elements
    blocks = dataclasses.replace(preset, mounts=tuple(
        dataclasses.replace(mt, block=True) for mt in preset.mounts))
    for veh in (preset, blocks):
        model = PlanarModel(veh, n_elements=2)
        P = NumericParameters(model.parameter_names, model.p0)
        els = [el for name in P.mount_names for el in mount_elements(P, name)]
        assert len(els) == (8 if veh is blocks else 4)
        for modulus, f in (("static", None), ("storage", 11.0)):
            assert (powertrain_stiffness(P, P.mount_names, modulus, f, elements=els)
                    == powertrain_stiffness(P, P.mount_names, modulus, f))
