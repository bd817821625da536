"""The element declaration of physics.topology against MODEL.md sections 1 and 2.

Each end projection g·X must be the displacement of the element's attachment
point along its direction, from the rigid-body kinematics of section 1
(powertrain: u = (x_p − b·γ, y_p + a·γ); sprung mass: u = (−b·θ, y + a·θ)),
for any X; the element list is the table of section 2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from vehicles import perturbed_vehicle

from mountopt import paper_2025
from mountopt.physics.topology import DOFS, elements, masses
from mountopt.vehicle.parameter_vector import NumericParameters, flatten


def _dot(g, X):
    return sum(c * X[i] for i, c in g.items())


@pytest.mark.parametrize("seed", [0, 3])
def test_end_projections_are_the_point_motions_of_model_md(seed):
    v = perturbed_vehicle(seed)
    P = NumericParameters(*flatten(v))
    els = {e.name: e for e in elements(P, v.mount_names)}
    assert sorted(e.kind for e in els.values()) == sorted(
        ["suspension"] * 2 + ["tyre"] * 2 + ["swing_arm"] + ["mount"] * len(v.mounts))
    X = dict(zip(DOFS, np.random.default_rng(seed).normal(size=8), strict=True))
    Xv = [X[d] for d in DOFS]

    def sprung(a, b):
        return np.array([-b * X["theta"], X["y"] + a * X["theta"]])

    def powertrain(a, b):
        return np.array([X["x_p"] - b * X["gamma"], X["y_p"] + a * X["gamma"]])

    up = np.array([0.0, 1.0])
    for side, x, axle in (("front", v.p - v.b, "y_f"), ("rear", -v.b, "y_r")):
        s = els[f"{side}_suspension"]
        assert _dot(s.g1, Xv) == pytest.approx(sprung(x, 0.0) @ up, abs=1e-15)
        assert _dot(s.g2, Xv) == X[axle]
        t = els[f"{side}_tyre"]
        assert _dot(t.g1, Xv) == X[axle] and t.g2 == {}
    assert els["rear_tyre"].road_lag == v.p and els["front_tyre"].road_lag == 0.0
    e_sa = np.array([math.cos(v.phi), math.sin(v.phi)])
    sa = els["swing_arm"]
    assert _dot(sa.g1, Xv) == pytest.approx(np.array([X["x_r"], X["y_r"]]) @ e_sa, abs=1e-15)
    assert _dot(sa.g2, Xv) == pytest.approx(powertrain(-v.x_sa, -v.y_sa) @ e_sa, abs=1e-15)
    assert not sa.damped and sa.k == v.k_sa
    for mt in v.mounts:
        el = els[mt.name]
        e = np.array(mt.direction)
        assert _dot(el.g1, Xv) == pytest.approx(
            powertrain(mt.on_powertrain.x, mt.on_powertrain.y) @ e, abs=1e-15)
        assert _dot(el.g2, Xv) == pytest.approx(
            sprung(mt.on_frame.x, mt.on_frame.y) @ e, abs=1e-15)
        assert el.mount.A == pytest.approx(math.pi * mt.D**2 / 4, rel=1e-15)
        assert el.mount.mass == pytest.approx(mt.material.rho * mt.area * mt.h, rel=1e-15)


def test_masses_per_dof():
    v = paper_2025()
    P = NumericParameters(*flatten(v))
    assert masses(P) == (v.m, v.I, v.m_f, v.m_r, v.m_r, v.m_p, v.m_p, v.I_p)
