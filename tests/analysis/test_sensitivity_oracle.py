"""Elasticities (AD through the CasADi graph) against central differences of an
independent route: the dense oracle (tests/support/oracle.py) for responses and forces, and
the 3x3 static stiffness written out here for the sag (the WLF shift of the mount
temperature written out here too, as the oracle's tau). A parameter that the graph
did not wire in would show as 0 against a non-zero difference."""

from __future__ import annotations

import math

import numpy as np
import oracle
import pytest

from mountopt import paper_2025, unflatten
from mountopt.analysis import sensitivity as sens
from mountopt.metrics import PeakForce, StaticSag
from mountopt.metrics.point_response import ResponseMagnitude
from mountopt.physics import PlanarModel

N = 20


@pytest.fixture(scope="module")
def model() -> PlanarModel:
    return PlanarModel(paper_2025(), n_elements=N)


def shifted(vehicle):
    """The vehicle with each mount's tau times its WLF shift a_T (the oracle knows no
    temperature): log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref), MODEL.md section 11."""
    import dataclasses
    mounts = []
    for mt in vehicle.mounts:
        mat = mt.material
        x = mt.temperature - mat.T_ref
        a_t = 10.0 ** (-mat.C1 * x / (mat.C2 + x))
        mounts.append(dataclasses.replace(mt, material=dataclasses.replace(
            mat, tau=mat.tau * a_t)))
    return dataclasses.replace(vehicle, mounts=tuple(mounts))


def _fd_elasticity(fun, model, name, rel=1e-4):
    i = model.parameter_names.index(name)
    p0 = model.p0
    h = rel * abs(p0[i])
    pp, pm = p0.copy(), p0.copy()
    pp[i] += h
    pm[i] -= h
    return (math.log(fun(pp)) - math.log(fun(pm))) / (math.log(pp[i]) - math.log(pm[i]))


def _check(model, metric, fun, n=6):
    res = sens.elasticities(model, metric)
    assert res.value == pytest.approx(fun(model.p0), rel=1e-8)
    top = [k for k, nm in enumerate(res.names) if res.values[k] != 0][:n]
    for k in top:
        fd = _fd_elasticity(fun, model, res.names[k])
        assert res.elasticity[k] == pytest.approx(fd, rel=1e-4, abs=1e-5), res.names[k]


def test_response_elasticities_against_the_oracle(model):
    metric = ResponseMagnitude("y_p", 10.0, "powertrain_fy", 30.0)
    v = paper_2025()

    def fun(p):
        x = oracle.response(shifted(unflatten(v, p)), [10.0], 30.0, "powertrain_fy",
                            n_elements=N)["x"]
        return abs(x[0, oracle.DOFS.index("y_p")])
    _check(model, metric, fun)


def test_peak_force_elasticities_against_the_oracle(model):
    metric = PeakForce(n_frequencies=40)
    v = paper_2025()

    def fun(p):
        ft = oracle.response(shifted(unflatten(v, p)), metric.grid, 20.0, "powertrain_fy",
                             n_elements=N)["F_T"]
        return float(np.max(np.linalg.norm(np.abs(ft), axis=1)))
    _check(model, metric, fun)


def test_static_sag_elasticities_against_the_statics_written_out(model):
    v = paper_2025()

    def fun(p):
        veh = unflatten(v, p)
        K = np.zeros((3, 3))
        for mt in veh.mounts:
            ex, ey = mt.direction
            g = np.array([ex, ey, mt.on_powertrain.x * ey - mt.on_powertrain.y * ex])
            K += mt.static_stiffness * np.outer(g, g)
        d = np.linalg.solve(K, [0.0, -veh.m_p * 9.80665, 0.0])
        return -d[1]
    _check(model, StaticSag(), fun)
