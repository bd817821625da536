"""TOML vehicle files with units: the shipped preset, exact round trips, errors naming keys."""

import dataclasses
import math

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from mountopt import Material, Mount, ParameterError, Point, Vehicle, paper_2025
from mountopt.errors import ConfigError
from mountopt.io import dump_vehicle, load_vehicle, loads_vehicle, preset_path, save_vehicle
from mountopt.vehicle import flatten


@pytest.fixture(scope="module")
def preset_text() -> str:
    return preset_path("paper_2025").read_text(encoding="utf-8")


def test_shipped_preset_equals_paper_2025():
    loaded, ref = load_vehicle(preset_path("paper_2025")), paper_2025()
    names, got = flatten(loaded)
    ref_names, want = flatten(ref)
    assert names == ref_names
    assert got.tolist() == pytest.approx(want.tolist(), rel=1e-15, abs=0.0)
    assert loaded == ref          # in fact bit-exact, "10 deg" included
    assert loaded.mount_names == ref.mount_names


def test_preset_round_trip(tmp_path):
    v = paper_2025()
    text = dump_vehicle(v)
    assert loads_vehicle(text) == v
    # readable units, as a person writes them
    for s in ('x_sa = "270 mm"', 'k_f = "15 kN/m"', 'phi = "10 deg"', 'angle = "90 deg"',
              'E0 = "5.5 MPa"', 'D = "40 mm"', 'k_sa = "1e8 N/m"', "alpha = 0.1"):
        assert s in text
    f = tmp_path / "v.toml"
    save_vehicle(v, f)
    assert load_vehicle(f) == v


def test_plain_numbers_are_si(preset_text):
    text = preset_text.replace('m = "200 kg"', "m = 200").replace('x_sa = "270 mm"',
                                                                   "x_sa = 0.27")
    v = loads_vehicle(text)
    assert (v.m, v.x_sa) == (200.0, 0.27)


def test_other_unit_spellings(preset_text):
    text = (preset_text.replace('k_f = "15 kN/m"', 'k_f = "15000 newton / meter"')
            .replace('p = "1.4 m"', 'p = "1400 mm"'))
    v = loads_vehicle(text)
    assert v.k_f == 15e3
    assert v.p == pytest.approx(1.4, rel=1e-15)   # 1400 * 0.001, one rounding


# --------------------------------------------------------------------------- errors

def _raises(text, key, match=None):
    with pytest.raises(ConfigError, match=match) as info:
        loads_vehicle(text)
    assert info.value.key == key, str(info.value)
    assert key in str(info.value)
    return info.value


def _line_of(text, needle, nth=0):
    hits = [i + 1 for i, ln in enumerate(text.splitlines()) if ln.startswith(needle)]
    return hits[nth]


def test_wrong_unit_dimension(preset_text):
    # second mount's E0 given as a length
    idx = [i for i in range(len(preset_text)) if preset_text.startswith('E0 = "5.5 MPa"', i)][1]
    text = preset_text[:idx] + 'E0 = "5.5 m"' + preset_text[idx + len('E0 = "5.5 MPa"'):]
    err = _raises(text, "vehicle.mounts[1].material.E0", match="dimension")
    assert err.line == _line_of(text, 'E0 = "5.5 m"')
    assert f"line {err.line}:" in str(err)
    assert isinstance(err, ParameterError) and isinstance(err, ValueError)


def test_missing_field(preset_text):
    text = preset_text.replace('k_r = "24 kN/m"', "")
    err = _raises(text, "vehicle.k_r", match="missing")
    assert err.line == _line_of(text, "[vehicle]")          # the table it belongs to


def test_missing_material_field(preset_text):
    text = preset_text.replace('E_beta = "331 MPa"', "", 1)
    _raises(text, "vehicle.mounts[0].material.E_beta", match="missing")


def test_unknown_key(preset_text):
    text = preset_text.replace('k_sa = "1e8 N/m"', 'k_sa = "1e8 N/m"\nk_sx = "1 N/m"')
    err = _raises(text, "vehicle.k_sx", match="unknown key")
    assert err.line == _line_of(text, "k_sx")
    text = preset_text.replace('{ x = "325 mm", y = "20 mm" }',
                               '{ x = "325 mm", y = "20 mm", z = "1 mm" }', 1)
    _raises(text, "vehicle.mounts[0].on_powertrain.z", match="unknown key")


def test_negative_mass(preset_text):
    text = preset_text.replace('m = "200 kg"', 'm = "-200 kg"')
    err = _raises(text, "vehicle.m", match=r"m must be > 0 kg")
    assert err.line == _line_of(text, 'm = "-200 kg"')


def test_invalid_mount_value(preset_text):
    idx = _line_of(preset_text, "alpha = 0.1", nth=2)
    lines = preset_text.splitlines()
    lines[idx - 1] = "alpha = 1.5"
    text = "\n".join(lines)
    err = _raises(text, "vehicle.mounts[2].material.alpha", match="alpha must be")
    assert err.line == idx


@pytest.mark.parametrize("bad", ["forty mm", "40 mmm", "40 mm +", ""])
def test_bad_quantity_string(preset_text, bad):
    text = preset_text.replace('D = "40 mm"', f'D = "{bad}"', 1)
    err = _raises(text, "vehicle.mounts[0].D")
    assert err.line == _line_of(text, f'D = "{bad}"')


def test_no_vertical_mount(preset_text):
    text = preset_text.replace('"90 deg"', '"0 deg"')
    _raises(text, "vehicle.mounts", match="vertical")


def test_toml_syntax_error_and_file_name(tmp_path, preset_text):
    f = tmp_path / "broken.toml"
    f.write_text(preset_text.replace('m_f = "15 kg"', "m_f = 15 kg"), encoding="utf-8")
    with pytest.raises(ConfigError, match="invalid TOML") as info:
        load_vehicle(f)
    assert str(f) in str(info.value)
    f.write_text(preset_text.replace('m = "200 kg"', 'm = "200 m"'), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_vehicle(f)
    assert str(info.value).startswith(f"{f}:{_line_of(preset_text, 'm = ')}: vehicle.m:")


def test_unknown_preset():
    with pytest.raises(KeyError, match="paper_2025"):
        preset_path("nope")


# --------------------------------------------------------------------------- round trip

def _f(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def materials(draw):
    return Material(E0=draw(_f(1e5, 1e8)), E_alpha=draw(_f(0.0, 1e8)),
                    E_beta=draw(_f(0.0, 1e9)), tau=draw(_f(1e-12, 1e-2)),
                    alpha=draw(_f(0.01, 0.99)), beta=draw(_f(0.01, 0.99)),
                    rho=draw(_f(500.0, 3000.0)))


def _points():
    return st.builds(Point, x=_f(-0.5, 0.5), y=_f(-0.3, 0.3))


@st.composite
def vehicles(draw):
    n = draw(st.integers(2, 5))   # one mount and the swing arm cannot hold x, y and pitch
    names = draw(st.lists(st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True),
                          min_size=n, max_size=n, unique=True))
    angles = [math.pi / 2] + [draw(_f(-math.pi, math.pi)) for _ in range(n - 1)]
    mounts = tuple(
        Mount(name=nm, angle=a, on_powertrain=draw(_points()), on_frame=draw(_points()),
              D=draw(_f(0.01, 0.1)), h=draw(_f(0.01, 0.1)), material=draw(materials()))
        for nm, a in zip(names, angles))
    p = draw(_f(1.0, 2.0))
    kw = dict(p=p, b=p * draw(_f(0.05, 0.95)), m=draw(_f(50.0, 500.0)),
              I=draw(_f(5.0, 100.0)), m_f=draw(_f(5.0, 50.0)), m_r=draw(_f(5.0, 50.0)),
              m_p=draw(_f(20.0, 300.0)), I_p=draw(_f(1.0, 30.0)),
              k_f=draw(_f(1e3, 1e5)), k_r=draw(_f(1e3, 1e5)), c_f=draw(_f(0.0, 5e3)),
              c_r=draw(_f(0.0, 5e3)), k_pf=draw(_f(5e4, 5e5)), k_pr=draw(_f(5e4, 5e5)),
              c_pf=draw(_f(0.0, 1e3)), c_pr=draw(_f(0.0, 1e3)), x_sa=draw(_f(-0.5, 0.5)),
              y_sa=draw(_f(-0.3, 0.3)), phi=draw(_f(-1.5, 1.5)), k_sa=draw(_f(1e6, 1e9)))
    try:
        return Vehicle(**kw, mounts=mounts)
    except ParameterError:
        assume(False)


@settings(max_examples=30, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(vehicles())
def test_random_vehicle_round_trip(v):
    text = dump_vehicle(v)
    back = loads_vehicle(text)
    assert back == v
    _, a = flatten(back)
    _, b = flatten(v)
    assert a.tobytes() == b.tobytes() or (a == b).all()   # bit-exact up to the sign of zero


def test_round_trip_of_awkward_floats():
    v = paper_2025()
    mt = dataclasses.replace(v.mounts[0], angle=1.2345678901234567, D=0.1 + 0.2,
                             on_powertrain=Point(x=5e-324, y=-1e-300))
    v = dataclasses.replace(v, mounts=(mt, *v.mounts[1:]), phi=0.1, k_f=1 / 3,
                            x_sa=0.07 * 3)
    assert loads_vehicle(dump_vehicle(v)) == v
