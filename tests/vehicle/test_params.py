"""Validation of the parameter dataclasses and the flat parameter vector."""

import dataclasses
import math

import numpy as np
import pytest

from mountopt import Material, Mount, ParameterError, Point, Vehicle, paper_2025
from mountopt.vehicle import flatten, parameter_names, unflatten


@pytest.fixture
def veh() -> Vehicle:
    return paper_2025()


def test_preset_matches_model_md(veh):
    assert (veh.p, veh.b, veh.m, veh.I) == (1.4, 0.7, 200.0, 38.0)
    assert (veh.k_f, veh.k_r, veh.k_pf, veh.k_pr) == (15e3, 24e3, 180e3, 180e3)
    assert (veh.m_f, veh.m_r, veh.m_p, veh.I_p) == (15.0, 18.0, 125.0, 8.0)
    assert veh.phi == pytest.approx(math.radians(10))
    fv = veh.mount("front_vertical")
    assert fv.static_stiffness == pytest.approx(172.8e3, rel=1e-3)   # MODEL.md: 173 kN/m
    # 3.5 mm static sag of 125 kg on the two vertical mounts (MODEL.md section 7)
    assert veh.m_p * 9.81 / (2 * fv.static_stiffness) == pytest.approx(3.5e-3, rel=0.02)
    assert veh.mount("rear_horizontal").on_powertrain == Point(x=-0.320, y=-0.055)
    assert fv.material.E0 == 5.5e6 and fv.material.E_beta == 331e6


def test_replace_revalidates(veh):
    mt = veh.mounts[0]
    assert dataclasses.replace(mt, D=0.045).D == 0.045
    with pytest.raises(ParameterError, match=r"Mount 'front_vertical': D must be > 0 m; got -0.04"):
        dataclasses.replace(mt, D=-0.04)


def test_frozen(veh):
    with pytest.raises(dataclasses.FrozenInstanceError):
        veh.m = 3.0


@pytest.mark.parametrize("field,value,pattern", [
    ("m", 0.0, r"Vehicle: m must be > 0 kg; got 0.0"),
    ("m_p", -125.0, r"Vehicle: m_p must be > 0 kg"),
    ("I", float("nan"), r"Vehicle: I must be finite"),
    ("k_f", -1.0, r"Vehicle: k_f must be > 0 N/m"),
    ("k_sa", 0.0, r"Vehicle: k_sa must be > 0 N/m"),
    ("c_r", -5.0, r"Vehicle: c_r must be >= 0 N s/m"),
    ("b", 2.0, r"Vehicle: b must be < p"),
    ("phi", 2.0, r"Vehicle: phi must be > -1.5708 and < 1.5708 rad"),
    ("p", float("inf"), r"Vehicle: p must be finite"),
    ("m_f", "15", r"Vehicle: m_f must be a real number"),
])
def test_vehicle_rejects(veh, field, value, pattern):
    with pytest.raises(ParameterError, match=pattern):
        dataclasses.replace(veh, **{field: value})


@pytest.mark.parametrize("field,value,pattern", [
    ("E0", 0.0, r"Material: E0 must be > 0 Pa"),
    ("E_alpha", -1.0, r"Material: E_alpha must be >= 0 Pa"),
    ("tau", 0.0, r"Material: tau must be > 0 s"),
    ("alpha", 1.0 + 1e-12, r"Material: alpha must be > 0 and <= 1"),   # 1 is admitted
    ("beta", 0.0, r"Material: beta must be > 0 and <= 1"),
    ("C2", 0.0, r"Material: C2 must be > 0 K"),
    ("law", "zener", r"Material: law must be one of"),
    ("E_inf", 1e9, r"Material: E_inf is not a field of law 'two_fractional'"),
    ("rho", -1100.0, r"Material: rho must be > 0 kg/m\^3"),
])
def test_material_rejects(veh, field, value, pattern):
    with pytest.raises(ParameterError, match=pattern):
        dataclasses.replace(veh.mounts[0].material, **{field: value})


def test_mount_rejects(veh):
    mt = veh.mounts[0]
    with pytest.raises(ParameterError, match=r"h must be > 0 m"):
        dataclasses.replace(mt, h=0.0)
    with pytest.raises(ParameterError, match=r"on_powertrain must be a Point"):
        dataclasses.replace(mt, on_powertrain=3.0)
    with pytest.raises(ParameterError, match=r"name must be a non-empty identifier"):
        dataclasses.replace(mt, name="")
    # a tuple is accepted and converted
    assert dataclasses.replace(mt, on_frame=(0.1, 0.0)).on_frame == Point(x=0.1, y=0.0)


def test_duplicate_mount_names(veh):
    mounts = (veh.mounts[0], dataclasses.replace(veh.mounts[1], name="front_vertical"),
              veh.mounts[2])
    with pytest.raises(ParameterError, match=r"mount names must be unique.*front_vertical"):
        dataclasses.replace(veh, mounts=mounts)


def test_no_vertical_load_path(veh):
    horizontal = tuple(m for m in veh.mounts if "horizontal" in m.name)
    with pytest.raises(ParameterError, match=r"no vertical load path for the powertrain"):
        dataclasses.replace(veh, mounts=horizontal)


def test_unrestrained_pitch(veh):
    # one vertical mount only: x_p by the swing arm, y_p by the mount, gamma... a single
    # vertical mount at the centre of mass and a swing arm cannot hold all three DOFs.
    mt = dataclasses.replace(veh.mounts[0], on_powertrain=Point(x=0.0, y=0.0))
    with pytest.raises(ParameterError, match=r"do not restrain the powertrain"):
        dataclasses.replace(veh, mounts=(mt,), x_sa=0.0, y_sa=0.0)


def test_flatten_roundtrip(veh):
    names, x = flatten(veh)
    assert names == parameter_names(veh)
    assert len(names) == len(set(names)) == 20 + 18 * 4   # 7 geometry, 10 material, T
    assert unflatten(veh, x) == veh
    i = names.index("mounts.rear_vertical.material.E0")
    x2 = x.copy()
    x2[i] = 7e6
    v2 = unflatten(veh, x2)
    assert v2.mount("rear_vertical").material.E0 == 7e6
    assert v2.mount("front_vertical").material.E0 == 5.5e6
    assert unflatten(veh, {"k_f": 16e3}).k_f == 16e3
    with pytest.raises(KeyError, match="unknown parameter"):
        unflatten(veh, {"k_x": 1.0})
    with pytest.raises(ParameterError, match="must be > 0 kg"):
        unflatten(veh, {"m": -1.0})
    assert np.all(np.isfinite(x))


def test_material_ok():
    Material(E0=1e6, E_alpha=0.0, E_beta=0.0, tau=1e-6, alpha=0.5, beta=0.5, rho=1000.0)
    assert Mount(name="a", angle=0.0, on_powertrain=(0, 0), on_frame=(0, 0), D=0.01, h=0.01,
                 material=paper_2025().mounts[0].material).mass == pytest.approx(
        1100 * math.pi * 1e-4 / 4 * 0.01)


def test_close_names_hint_suggests_near_paths_only():
    from mountopt.vehicle.parameter_vector import close_names_hint, parameter_names
    names = parameter_names(paper_2025())
    assert "'m_p'" in close_names_hint("m_pp", names)
    assert close_names_hint("zzzzzz", names) == ""
