"""Temperature (WLF shift) and the fractional Zener law (MODEL.md sections 3 and 11).

References: the WLF formula by hand; the identity E(ω, T) = E_law(a_T·ω), i.e. the
model at T equals the model at T_ref with τ replaced by a_T·τ, checked against the
independent oracle (tests/support/oracle.py) given the shifted τ; closed forms of the
laws at their limits; passivity (Re E > 0, Im E >= 0).
"""

import dataclasses
import math

import casadi as ca
import hand_formulas
import numpy as np
import oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mountopt import ParameterError, paper_2025
from mountopt.physics import PlanarModel
from mountopt.physics.modulus_laws import (
    complex_modulus,
    material_modulus,
    wlf_shift,
    zener_modulus,
)
from mountopt.vehicle.parameter_vector import flatten, unflatten
from mountopt.vehicle.params import Material

T_REF, C1, C2 = 296.15, 6.2, 145.0


def zener(E0=5.5e6, E_inf=400e6, tau=2e-7, alpha=0.45, **kw):
    return Material(law="fractional_zener", E0=E0, E_inf=E_inf, tau=tau, alpha=alpha,
                    rho=1100.0, **kw)


def with_materials(veh, material=None, temperature=None, tau_factor=1.0):
    """The vehicle with every mount's material replaced / τ scaled / temperature set."""
    mounts = []
    for mt in veh.mounts:
        mat = material or mt.material
        mat = dataclasses.replace(mat, tau=mat.tau * tau_factor)
        mounts.append(dataclasses.replace(mt, material=mat, temperature=temperature))
    return dataclasses.replace(veh, mounts=tuple(mounts))


# --------------------------------------------------------------------------- WLF

def test_wlf_is_one_at_reference_exactly():
    assert wlf_shift(T_REF, T_REF, C1, C2) == 1.0
    T = ca.SX.sym("T")
    f = ca.Function("a", [T], [wlf_shift(T, T_REF, C1, C2)])
    assert float(f(T_REF)) == 1.0


@pytest.mark.parametrize("T_c,log10_aT", [
    (-20.0, 6.2 * 43.0 / 102.0),         # 2.6137...: a_T ≈ 411 (MODEL.md: ≈ 400)
    (60.0, -6.2 * 37.0 / 182.0),         # −1.2604...: a_T ≈ 0.055 (MODEL.md: ≈ 0.05)
    (0.0, 6.2 * 23.0 / 122.0),
])
def test_wlf_hand_values(T_c, log10_aT):
    aT = wlf_shift(273.15 + T_c, T_REF, C1, C2)
    assert math.log10(aT) == pytest.approx(log10_aT, rel=1e-12)


def test_temperature_at_or_below_the_pole_is_an_error():
    veh = paper_2025()
    mt = veh.mounts[0]
    with pytest.raises(ParameterError, match=r"temperature must be > T_ref − C2 = 151.15 K"):
        dataclasses.replace(mt, temperature=T_REF - C2)
    with pytest.raises(ParameterError, match="pole of the WLF shift"):
        wlf_shift(100.0, T_REF, C1, C2)
    model = PlanarModel(veh, "spring")
    with pytest.raises(ParameterError, match=r"front_vertical.*temperature must be > T_ref"):
        model.parameters({"mounts.*.temperature": 150.0})


def test_params_wildcard_sets_every_mount_temperature():
    veh = paper_2025()
    model = PlanarModel(veh, "spring")
    p = model.parameters({"mounts.*.temperature": 253.15})
    names = model.parameter_names
    temps = [p[names.index(f"mounts.{n}.temperature")] for n in veh.mount_names]
    assert temps == [253.15] * 4
    v = unflatten(veh, p)
    assert all(mt.temperature == 253.15 for mt in v.mounts)
    with pytest.raises(KeyError, match="unknown parameter"):
        model.parameters({"mounts.*.temprature": 253.15})


# --------------------------------------------------------------------------- the identity

@pytest.mark.parametrize("law", ["two_fractional", "fractional_zener"])
@pytest.mark.parametrize("T_c", [-20.0, 60.0])
def test_model_at_T_is_model_with_shifted_tau_against_oracle(law, T_c):
    base = paper_2025()
    mat = None if law == "two_fractional" else zener()
    T = 273.15 + T_c
    aT = wlf_shift(T, T_REF, C1, C2)
    hot = with_materials(base, mat, temperature=T)
    shifted = with_materials(base, mat, tau_factor=aT)       # at T_ref, τ → a_T·τ
    f = np.logspace(0, np.log10(5000.0), 17)
    for mm, N in (("chain", 6), ("rod", 0)):
        model = PlanarModel(hot, mm, N)
        fr = model.frequency_response(f, 20.0, "powertrain_fy")
        o = oracle.response(shifted, f, 20.0, "powertrain_fy", mm, N)
        ref = sum(np.abs(v) for v in o["mount_force"].values())
        assert np.max(np.abs(fr.transmitted_force - o["F_T"]).max(axis=1) / ref) < 1e-9
        # the same built model, temperature given at run time (no rebuild)
        cold = PlanarModel(with_materials(base, mat), mm, N)
        fr2 = cold.frequency_response(f, 20.0, "powertrain_fy",
                                      params={"mounts.*.temperature": T})
        assert np.allclose(fr2.transmitted_force, fr.transmitted_force, rtol=1e-12, atol=0)


def test_reference_temperature_reproduces_the_numbers_exactly():
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 10)
    f = np.array([3.0, 150.0, 2500.0])
    a = model.frequency_response(f, 20.0, "road").transmitted_force
    b = model.frequency_response(f, 20.0, "road",
                                 params={"mounts.*.temperature": T_REF}).transmitted_force
    assert np.array_equal(a, b)
    m = veh.mounts[0].material
    w = 2 * np.pi * f
    assert np.array_equal(np.array(material_modulus(m, w, T_REF)),
                          np.array(complex_modulus(m.E0, m.E_alpha, m.E_beta, m.tau,
                                                   m.alpha, m.beta, w)))


# --------------------------------------------------------------------------- laws

def test_zener_limits_and_oracle():
    m = zener()
    lo = complex(*material_modulus(m, 1e-20))      # (ωτ)^α ≈ 1e-12
    hi = complex(*material_modulus(m, 1e40))
    assert lo.real == pytest.approx(m.E0, rel=1e-6) and abs(lo.imag) < 1e-5 * m.E0
    assert hi.real == pytest.approx(m.E_inf, rel=1e-6) and abs(hi.imag) < 1e-5 * m.E_inf
    f = np.logspace(-2, 6, 40)
    re, im = material_modulus(m, 2 * np.pi * f)
    assert np.allclose(re + 1j * im, oracle.modulus(m, f), rtol=1e-13)


def test_zener_with_alpha_one_is_the_standard_linear_solid():
    E0, Ei, tau = 2e6, 50e6, 1e-4
    w = np.logspace(1, 6, 9)
    re, im = zener_modulus(E0, Ei, tau, 1.0, w)
    z = 1j * w * tau
    assert np.allclose(re + 1j * im, (E0 + Ei * z) / (1 + z), rtol=1e-12)


def test_two_fractional_with_orders_one_is_kelvin_voigt():
    E0, Eb, tau = 3e6, 40e6, 1e-6
    w = np.logspace(0, 5, 7)
    m = Material(E0=E0, E_alpha=0.0, E_beta=Eb, tau=tau, alpha=0.5, beta=1.0, rho=1000.0)
    re, im = material_modulus(m, w)
    # spring E0 and a viscous dashpot of coefficient Eβ·τ: E = E0 + i·ω·Eβ·τ
    assert np.allclose(re, E0, rtol=1e-12) and np.allclose(im, w * Eb * tau, rtol=1e-12)
    re, im = complex_modulus(E0, 7e6, 0.0, tau, 1.0, 0.3, w)
    assert np.allclose(re, E0, rtol=1e-12) and np.allclose(im, 7e6 * w * tau, rtol=1e-12)


@settings(max_examples=200, deadline=None)
@given(E0=st.floats(1e4, 1e9), ratio=st.floats(1.0 + 1e-6, 100.0), tau=st.floats(1e-12, 1e3),
       alpha=st.floats(1e-3, 1.0), Ea=st.floats(0.0, 1e9), Eb=st.floats(0.0, 1e9),
       beta=st.floats(1e-3, 1.0), logw=st.floats(-6.0, 9.0), T=st.floats(160.0, 420.0))
def test_both_laws_are_passive(E0, ratio, tau, alpha, Ea, Eb, beta, logw, T):
    w = 10.0 ** logw
    for m in (zener(E0=E0, E_inf=E0 * ratio, tau=tau, alpha=alpha),
              Material(E0=E0, E_alpha=Ea, E_beta=Eb, tau=tau, alpha=alpha, beta=beta,
                       rho=1000.0)):
        re, im = material_modulus(m, w, T)
        assert re > 0 and im >= 0


def test_zener_validation():
    with pytest.raises(ParameterError, match=r"E_inf must be > E0"):
        zener(E_inf=1e6)
    with pytest.raises(ParameterError, match=r"E_beta is not a field of law 'fractional_zener'"):
        zener(E_beta=1e6)
    with pytest.raises(ParameterError, match=r"E_inf is required by law 'fractional_zener'"):
        Material(law="fractional_zener", E0=1e6, tau=1e-6, alpha=0.5, rho=1000.0)


def test_zener_flat_vector_holds_only_its_fields():
    veh = with_materials(paper_2025(), zener())
    names, x = flatten(veh)
    fv = [n for n in names if n.startswith("mounts.front_vertical.material.")]
    assert [n.rsplit(".", 1)[1] for n in fv] == ["E0", "E_inf", "tau", "alpha", "rho",
                                                 "T_ref", "C1", "C2"]
    assert unflatten(veh, x) == veh


# --------------------------------------------------------------------------- studies

@pytest.mark.parametrize("law", ["two_fractional", "fractional_zener"])
def test_metrics_sag_and_modes_respond_as_the_shifted_modulus_predicts(law):
    from mountopt.metrics import PeakForce, RideComfort, StaticSag
    from mountopt.modal.mount_system import mount_system_modes
    from mountopt.modal.solver import modes

    base = paper_2025() if law == "two_fractional" else with_materials(paper_2025(), zener())
    T = 253.15
    aT = wlf_shift(T, T_REF, C1, C2)
    cold = with_materials(base, temperature=T)
    shifted = with_materials(base, tau_factor=aT)
    m_cold, m_shift = PlanarModel(cold, "chain", 8), PlanarModel(shifted, "chain", 8)
    for metric in (PeakForce(band=(1000.0, 5000.0), n_frequencies=300),
                   RideComfort(road="C", speeds=20.0), StaticSag()):
        a = metric.numeric(m_cold, m_cold.p0)
        assert a == pytest.approx(metric.numeric(m_shift, m_shift.p0), rel=1e-10)
    # static sag: E at ω → 0 is E0 whatever the temperature
    assert StaticSag().numeric(m_cold, m_cold.p0) == StaticSag().numeric(
        PlanarModel(base, "spring"), PlanarModel(base, "spring").p0)
    f1 = mount_system_modes(m_cold, "storage").frequencies
    assert np.allclose(f1, mount_system_modes(m_shift, "storage").frequencies, rtol=1e-10)
    assert np.all(f1 > mount_system_modes(base, "storage").frequencies)   # cold is stiffer
    r_cold, r_shift = modes(m_cold, f_max=3000.0), modes(m_shift, f_max=3000.0)
    assert np.allclose(r_cold.frequencies, r_shift.frequencies, rtol=1e-8)
    assert np.allclose(r_cold.damping_ratios, r_shift.damping_ratios, rtol=1e-6, atol=1e-12)


def test_temperature_axis_of_a_sweep_and_the_table():
    from mountopt.metrics import StaticSag
    from mountopt.metrics.force import PeakForce
    from mountopt.studies.sweep import sweep
    from mountopt.studies.sweep_targets import Evaluate
    from mountopt.studies.temperature import first_internal_resonance

    base = paper_2025()
    peak = PeakForce(band=(1000.0, 5000.0), n_frequencies=200)
    temps = [253.15, 296.15, 333.15]
    res = sweep(Evaluate(base, {"peak": peak, "sag": StaticSag()}, "chain", 6),
                {"mounts.*.temperature": temps}, executor="serial", progress=False)
    model = PlanarModel(base, "chain", 6)
    tab = res.frame
    for T, v in zip(temps, tab["peak"]):
        p = model.parameters({"mounts.*.temperature": T})
        assert v == pytest.approx(peak.numeric(model, p), rel=1e-12)
    assert np.ptp(tab["sag"]) == 0.0
    assert res.vehicle(0).mounts[2].temperature == 253.15
    # first internal resonance: clamped rod, f = sqrt(Re E(f)/ρ)/(2h), by hand at 23 °C
    f = first_internal_resonance(base)
    mt = base.mounts[0]
    re, _ = material_modulus(mt.material, 2 * np.pi * f)
    assert f == pytest.approx(math.sqrt(re / mt.material.rho) / (2 * mt.h), rel=1e-9)
    assert 1.3e3 < f < 1.5e3                                     # MODEL.md: ≈ 1.4 kHz


def test_vehicle_file_round_trip_with_zener_and_celsius():
    from mountopt import ConfigError
    from mountopt.io.vehicle_file import dump_vehicle, load_vehicle, loads_vehicle, preset_path

    assert load_vehicle(preset_path("paper_2025")) == paper_2025()    # T_ref = "23 degC"
    base = paper_2025()
    mt0 = dataclasses.replace(base.mounts[0], material=zener(C1=8.0), temperature=253.15)
    veh = dataclasses.replace(base, mounts=(mt0, *base.mounts[1:]))
    text = dump_vehicle(veh)
    assert loads_vehicle(text) == veh
    cold = text.replace('temperature = "253.15 K"', 'temperature = "-20 degC"', 1)
    assert loads_vehicle(cold).mounts[0].temperature == 253.15          # exactly
    with pytest.raises(ConfigError, match=r"mounts\[0\].temperature: .*T_ref − C2 = 151.15 K"):
        loads_vehicle(text.replace('temperature = "253.15 K"', 'temperature = "-122.5 degC"', 1))
    with pytest.raises(ConfigError, match=r"mounts\[0\].temperature: .*did you give °C"):
        loads_vehicle(text.replace('temperature = "253.15 K"', 'temperature = "-150 degC"', 1))
    with pytest.raises(ConfigError, match=r"mounts\[0\].material.E_inf: missing field"):
        loads_vehicle(text.replace('E_inf = "400 MPa"\n', "", 1))


def test_laws_per_mount_against_oracle():
    """One Zener mount among two-fractional ones, each mount at its own temperature."""
    base = paper_2025()
    temps = (253.15, 296.15, 313.15, 333.15)
    mounts = []
    for i, (mt, T) in enumerate(zip(base.mounts, temps)):
        mat = zener() if i == 1 else mt.material
        mounts.append(dataclasses.replace(mt, material=mat, temperature=T))
    veh = dataclasses.replace(base, mounts=tuple(mounts))
    shifted = dataclasses.replace(base, mounts=tuple(
        dataclasses.replace(mt, material=dataclasses.replace(
            mt.material, tau=mt.material.tau * wlf_shift(mt.temperature, T_REF, C1, C2)),
            temperature=None) for mt in mounts))
    f = np.logspace(0, np.log10(5000.0), 13)
    fr = PlanarModel(veh, "chain", 5).frequency_response(f, 20.0, "powertrain_fy")
    o = oracle.response(shifted, f, 20.0, "powertrain_fy", "chain", 5)
    ref = sum(np.abs(v) for v in o["mount_force"].values())
    assert np.max(np.abs(fr.transmitted_force - o["F_T"]).max(axis=1) / ref) < 1e-9


@pytest.mark.parametrize("T_c", [-20.0, 60.0])
def test_mount_internal_resonances_at_temperature_against_an_independent_root(T_c):
    """The Campbell diagram's mount-resonance lines (physics.mount_resonances.internal_resonances):
    the first root of Re(κ)·h = π, κ = ω·sqrt(ρ/E(a_T·ω)), found by scipy's brentq on the
    oracle's modulus with a_T by hand from MODEL.md section 11 (−20 °C: ≈ 3.59 kHz)."""
    from scipy.optimize import brentq

    from mountopt.physics.order_run_up import internal_resonances
    T = 273.15 + T_c
    veh = with_materials(paper_2025(), temperature=T)
    model = PlanarModel(veh, "chain", 4)
    got = internal_resonances(model, model.p0)
    aT = hand_formulas.wlf(T)                    # by hand, not the package's
    mt = paper_2025().mounts[0]
    mat = dataclasses.replace(mt.material, tau=aT * mt.material.tau)

    def phase(f):
        E = complex(oracle.modulus(mat, f))
        return (2 * np.pi * f * mt.h * np.sqrt(mt.material.rho / E)).real / np.pi - 1.0

    f1 = brentq(phase, 100.0, 2e4, xtol=1e-6)
    for name in veh.mount_names:
        assert got[name][0] == pytest.approx(f1, rel=1e-4), name
    if T_c == -20.0:
        assert f1 == pytest.approx(3589.0, rel=2e-3)        # the number

