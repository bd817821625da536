"""Physical laws over random valid vehicles and mount layouts (hypothesis).

For any vehicle the validation admits, with two to four mounts anywhere
around the powertrain:

* finiteness: every response of every excitation is finite;
* symmetry (Maxwell–Betti reciprocity): the y_p response to a unit F_x equals
  the x_p response to a unit F_y, and likewise for the moment and gamma;
* passivity: the power a harmonic force puts into the vehicle is >= 0, i.e.
  Im(X/F) <= 0 at the forced DOF (e^{iωt} convention, E(ω) dissipative);
* static limits: at 0.1 mHz the vehicle follows the road (y, y_f, y_r, y_p -> 1)
  and a force on the powertrain reaches the frame entirely through the mounts
  (|F_T|/F -> 1: the pin-jointed swing arm ends at an axle free in x, so it
  carries no static load);
* the response equals that of the independent dense assembly (tests/support/oracle.py).
"""

from __future__ import annotations

import math

import numpy as np
import oracle
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from mountopt import Material, Mount, Point, Vehicle
from mountopt.errors import ParameterError
from mountopt.physics.model import PlanarModel

FREQS = np.array([0.7, 3.0, 12.0, 60.0, 400.0, 2500.0])


def _f(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def materials(draw: st.DrawFn) -> Material:
    return Material(E0=draw(_f(1e6, 2e7)), E_alpha=draw(_f(0.0, 5e6)),
                    E_beta=draw(_f(0.0, 5e8)), tau=10 ** draw(_f(-10.0, -6.0)),
                    alpha=draw(_f(0.05, 0.9)), beta=draw(_f(0.05, 0.9)),
                    rho=draw(_f(900.0, 1500.0)))


@st.composite
def mounts(draw: st.DrawFn, name: str, angle: tuple[float, float]) -> Mount:
    x, y = draw(_f(-0.4, 0.4)), draw(_f(-0.15, 0.15))
    return Mount(name=name, angle=draw(_f(*angle)),
                 on_powertrain=Point(x=x, y=y),
                 on_frame=Point(x=x + draw(_f(-0.05, 0.05)), y=draw(_f(-0.05, 0.05))),
                 D=draw(_f(0.02, 0.06)), h=draw(_f(0.02, 0.06)), material=draw(materials()))


@st.composite
def vehicles(draw: st.DrawFn) -> Vehicle:
    # one mount near vertical and one near horizontal (a real load path, so the
    # lowest mode lies far above the static check's 0.1 mHz); the others anywhere
    n = draw(st.integers(2, 4))
    spans = [(math.pi / 3, 2 * math.pi / 3), (-math.pi / 6, math.pi / 6)]
    ms = [draw(mounts(f"m{i}", spans[i] if i < 2 else (-math.pi, math.pi))) for i in range(n)]
    p = draw(_f(1.2, 1.6))
    try:
        return Vehicle(p=p, b=draw(_f(0.3, 0.7)) * p, m=draw(_f(120.0, 300.0)),
                       I=draw(_f(20.0, 60.0)), m_f=draw(_f(10.0, 25.0)),
                       m_r=draw(_f(10.0, 25.0)), m_p=draw(_f(60.0, 160.0)),
                       I_p=draw(_f(3.0, 12.0)), k_f=draw(_f(1e4, 4e4)),
                       k_r=draw(_f(1e4, 4e4)), c_f=draw(_f(300.0, 3000.0)),
                       c_r=draw(_f(300.0, 3000.0)), k_pf=draw(_f(1e5, 3e5)),
                       k_pr=draw(_f(1e5, 3e5)), c_pf=draw(_f(0.0, 300.0)),
                       c_pr=draw(_f(0.0, 300.0)), x_sa=draw(_f(0.15, 0.35)),
                       y_sa=draw(_f(-0.05, 0.05)), phi=draw(_f(-0.3, 0.4)),
                       k_sa=10 ** draw(_f(7.0, 9.0)), mounts=tuple(ms))
    except ParameterError:          # a layout without a static load path: not a vehicle
        assume(False)
        raise


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(vehicles(), st.sampled_from(["chain", "spring", "rod"]))
def test_random_vehicles_obey_reciprocity_passivity_and_the_static_limits(vehicle, mm):
    model = PlanarModel(vehicle, mount_model=mm, n_elements=3)
    fx = model.frequency_response(FREQS, 20.0, "powertrain_fx")
    fy = model.frequency_response(FREQS, 20.0, "powertrain_fy")
    mz = model.frequency_response(FREQS, 20.0, "powertrain_moment")
    road = model.frequency_response(FREQS, 20.0, "road")
    for fr in (fx, fy, mz, road):
        assert all(np.all(np.isfinite(fr[d])) for d in fr.dofs)
        assert np.all(np.isfinite(fr.transmitted_force))
    # reciprocity of the receptances between the powertrain's DOFs
    for a, b in ((fx["y_p"], fy["x_p"]), (fx["gamma"], mz["x_p"]), (fy["gamma"], mz["y_p"])):
        scale = np.maximum(np.abs(a), np.abs(b)) + 1e-300
        assert np.all(np.abs(a - b) <= 1e-8 * scale + 1e-14 * np.max(scale))
    # passivity: the driving-point receptance dissipates
    for fr, dof in ((fx, "x_p"), (fy, "y_p"), (mz, "gamma")):
        h = fr[dof]
        assert np.all(h.imag <= 1e-9 * np.abs(h)), (dof, h)
    # static limits at 0.1 mHz
    low = model.frequency_response([1e-4], 20.0, "road")
    for d in ("y", "y_f", "y_r", "y_p"):
        assert abs(low[d][0] - 1.0) < 1e-3, (d, low[d][0])
    for exc in ("powertrain_fx", "powertrain_fy"):
        ft = model.frequency_response([1e-4], 20.0, exc).transmitted_force_norm[0]
        assert abs(ft - 1.0) < 1e-3, (exc, ft)
    # the independent dense assembly agrees
    ref = oracle.response(vehicle, FREQS, 20.0, "powertrain_fy", mount_model=mm, n_elements=3)
    for i, d in enumerate(oracle.DOFS):
        r = ref["x"][:, i]
        assert np.allclose(fy[d], r, rtol=1e-7, atol=1e-10 * np.max(np.abs(r))), d
    assert np.allclose(fy.transmitted_force, ref["F_T"], rtol=1e-7,
                       atol=1e-10 * np.max(np.abs(ref["F_T"])))
