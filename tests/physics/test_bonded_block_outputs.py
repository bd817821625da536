"""A bonded block's outputs: compression and shear components and their norm (MODEL.md 13).

The components come from the independent oracle (tests/support/oracle.py); the norm,
the order outputs (M_T by the cross products on the frame points) and the metrics'
component choice are checked against them.
"""

import dataclasses

import numpy as np
import oracle
import pytest

from mountopt import ParameterError, paper_2025
from mountopt.metrics import OrderForce
from mountopt.metrics.transient_metrics import Excursion
from mountopt.physics import PlanarModel


def blocks(v, which=None):
    return dataclasses.replace(v, mounts=tuple(
        dataclasses.replace(mt, block=True) if which is None or mt.name in which else mt
        for mt in v.mounts))


def test_frequency_response_norm_and_components_against_oracle():
    v = blocks(paper_2025(), ("front_vertical", "rear_horizontal"))
    f = np.array([80.0, 700.0, 2600.0])
    fr = PlanarModel(v, n_elements=6).frequency_response(f, 20.0, "powertrain_fy")
    o = oracle.response(v, f, 20.0, "powertrain_fy", "chain", 6)["mount_force"]
    for m in v.mount_names:
        shear = o.get(m + ".shear", 0.0)
        ref = np.sqrt(np.abs(o[m]) ** 2 + np.abs(shear) ** 2)
        np.testing.assert_allclose(fr.mount_force_norm(m), ref, rtol=1e-9)
        np.testing.assert_allclose(fr.mount_force_norm(m, "shear"), np.abs(shear) + 0 * ref,
                                   rtol=1e-9, atol=1e-12 * ref.max())
        np.testing.assert_allclose(fr.mount_force_norm(m, "compression"), np.abs(o[m]),
                                   rtol=1e-9)
    assert set(fr.mount_force_norm()) == set(v.mount_names)
    with pytest.raises(ParameterError, match="component"):
        fr.mount_force_norm("front_vertical", "torsion")
    with pytest.raises(ParameterError, match="no mount"):
        fr.mount_force_norm("front_vertical.shear")


def test_order_outputs_carry_both_components():
    """A moment-only order: each element's force is H(f_k)·a_k, so ratios between elements
    are the oracle's; M_T sums S × d over both elements of each block."""
    v = blocks(paper_2025())
    model = PlanarModel(v, n_elements=5)
    r = model.order_response(rpm=[3000.0], orders=[24.0])
    f = np.array([24.0 * 3000.0 / 60.0])
    o = oracle.response(v, f, 20.0, "powertrain_moment", "chain", 5)["mount_force"]
    ref = o["front_vertical"][0]
    got = r.mount_forces["front_vertical"][0, 0]
    moment = 0.0
    for name, F in o.items():
        assert r.mount_forces[name][0, 0] / got == pytest.approx(F[0] / ref, rel=1e-9)
        mt = v.mount(name.removesuffix(".shear"))
        ex, ey = np.cos(mt.angle), np.sin(mt.angle)
        dx, dy = (-ey, ex) if name.endswith(".shear") else (ex, ey)
        moment += (mt.on_frame.x * dy - mt.on_frame.y * dx) * F[0]
    assert r.net_moment[0, 0] / got == pytest.approx(moment / ref, rel=1e-9)
    norms = [np.hypot(abs(o[m][0]), abs(o[m + ".shear"][0])) for m in v.mount_names]
    assert r.level("mount")[0, 0] / abs(got) == pytest.approx(max(norms) / abs(ref), rel=1e-9)
    assert r.level("rear_vertical.shear")[0, 0] / abs(got) == pytest.approx(
        abs(o["rear_vertical.shear"][0]) / abs(ref), rel=1e-9)


def test_metrics_components():
    """The norm is at least each component, and the squares add (one order, one speed)."""
    v = blocks(paper_2025())
    model = PlanarModel(v, n_elements=5)
    kw = dict(rpm=(2990.0, 3000.0), orders=(24.0,), n_speeds=3, band=(1000.0, 1300.0))
    val = {c: OrderForce(component=c, **kw).numeric(model, model.p0)
           for c in ("norm", "compression", "shear")}
    assert val["norm"] >= max(val["compression"], val["shear"])
    r = model.order_response(rpm=np.linspace(2990.0, 3000.0, 3), orders=[24.0])
    assert val["norm"] == pytest.approx(r.level("mount").max(), rel=1e-9)
    ex = {c: Excursion(mount="front_vertical", component=c, n_times=16, height=0.03,
                       length=0.3) for c in ("norm", "compression", "shear")}
    t = ex["norm"].time_grid(model)
    s = {c: e.numeric_samples(model, model.p0, t) for c, e in ex.items()}
    np.testing.assert_allclose(s["norm"], s["compression"] + s["shear"], rtol=1e-12)
    pads = PlanarModel(paper_2025(), n_elements=5)
    with pytest.raises(ParameterError, match="needs bonded blocks"):
        OrderForce(component="shear", **kw).numeric(pads, pads.p0)
    with pytest.raises(ParameterError, match="is a pad"):
        Excursion(mount="front_vertical", component="shear", height=0.03,
                  length=0.3).numeric(pads, pads.p0)
    with pytest.raises(ParameterError, match="component"):
        OrderForce(component="axial")


def test_block_mass_is_counted_once():
    from mountopt.metrics import MountMass
    pads = PlanarModel(paper_2025(), n_elements=4)
    blk = PlanarModel(blocks(paper_2025()), n_elements=4)
    m = MountMass().numeric(blk, blk.p0)
    assert m == MountMass().numeric(pads, pads.p0) == pytest.approx(
        sum(mt.mass for mt in paper_2025().mounts), rel=1e-15)


def test_a_block_needs_a_solid_law(monkeypatch):
    """Both laws of today are solids; a law outside SOLID_LAWS (a measured stiffness, say)
    cannot make a block."""
    import mountopt.vehicle.params as params
    mt = paper_2025().mounts[0]
    monkeypatch.setattr(params, "SOLID_LAWS", ("fractional_zener",))
    with pytest.raises(ParameterError, match="solid's modulus law"):
        dataclasses.replace(mt, block=True)
    dataclasses.replace(mt, block=False)
