"""The mount-system modes (powertrain on its mounts, frame held) and their constraint.

:class:`MountSystemModeBounds` bounds exactly the modes of the table that
:func:`mount_system_modes` (and ``modes(...).mount_system_modes``) gives; the table
is checked against the full modal system's mount stiffness, assembled by another
route, with every DOF but the powertrain's held.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from mountopt import paper_2025
from mountopt.design.constraints import MountSystemModeBounds
from mountopt.errors import ParameterError
from mountopt.modal import assemble_system, modes, mount_system_modes
from mountopt.physics.model import PlanarModel
from mountopt.physics.topology import DOFS

_PT = [DOFS.index(d) for d in ("x_p", "y_p", "gamma")]


@pytest.fixture(scope="module")
def model():
    return PlanarModel(paper_2025(), n_elements=2)


@pytest.mark.parametrize("modulus", ["storage", "static"])
def test_constraint_reports_the_frequencies_of_the_mode_table(model, modulus):
    table = mount_system_modes(model.vehicle, modulus)
    assert len(table) == 3
    f = table.frequencies
    con = MountSystemModeBounds(f_min=0.5 * f[0], f_max=2.0 * f[-1], modulus=modulus)
    low, high = con.report(model, model.p0, 0.0)
    assert low.value == f[0] and high.value == f[-1]
    # the constraint switches exactly at the table's extreme modes
    for fb, side, holds in ((f[0] * (1 - 1e-6), "f_min", True), (f[0] * (1 + 1e-6), "f_min", False),
                            (f[-1] * (1 + 1e-6), "f_max", True),
                            (f[-1] * (1 - 1e-6), "f_max", False)):
        c = MountSystemModeBounds(**{side: fb}, modulus=modulus)
        (entry,) = c.report(model, model.p0, 0.0)
        assert (entry.violation == 0.0) == holds


def test_modes_reports_the_held_frame_table_beside_the_vehicle_modes():
    v = paper_2025()
    res = modes(v, mount_model="spring")
    table = mount_system_modes(v)
    np.testing.assert_array_equal(res.mount_system_modes.frequencies, table.frequencies)
    assert "Mount-system modes" in res.table() and "frame held" in res.table()
    # the held-frame modes are not the vehicle's powertrain modes (the frame moves in those)
    vehicle_pt = sorted(m.frequency for m in res if m.label.startswith("powertrain"))
    assert np.max(np.abs(np.array(vehicle_pt) / table.frequencies - 1)) > 0.05


@pytest.mark.parametrize("modulus", ["storage", "static"])
def test_table_is_the_full_system_with_all_but_the_powertrain_held(modulus):
    """Mounts as springs in the full modal system; keep the powertrain rows of Σ E_i·G_i
    (the swing arm, tyres and suspensions are not mounts) and M; each table mode solves
    that 3×3 problem with E at its own frequency, shape included."""
    v = paper_2025()
    msys = assemble_system(v, mount_model="spring")
    M = msys.M.toarray()[np.ix_(_PT, _PT)]
    table = mount_system_modes(v, modulus)
    for j, mode in enumerate(table):
        w = 2 * math.pi * mode.frequency
        K = np.zeros((3, 3))
        for mt in v.mounts:
            E = mt.material.E0 if modulus == "static" else _storage(mt, w)
            K += E * msys.G[mt.name].toarray()[np.ix_(_PT, _PT)]
        lam, vec = scipy.linalg.eigh(K, M)
        assert math.sqrt(lam[j]) / (2 * math.pi) == pytest.approx(mode.frequency, rel=1e-9)
        phi = vec[:, j] / vec[np.argmax(np.diag(M) * vec[:, j] ** 2), j]
        np.testing.assert_allclose(mode.shape, phi, atol=1e-8)
        assert sum(mode.energy.values()) == pytest.approx(1.0)
    assert sorted(table.labels) == sorted(["powertrain fore-aft", "powertrain bounce",
                                           "powertrain pitch"])


def _storage(mt, w):
    m = mt.material
    # two-fractional law of MODEL.md section 3, written out: Re E(ω)
    return (m.E0 + m.E_alpha * (w * m.tau) ** m.alpha * math.cos(m.alpha * math.pi / 2)
            + m.E_beta * (w * m.tau) ** m.beta * math.cos(m.beta * math.pi / 2))


def test_bad_input():
    with pytest.raises(ParameterError, match="modulus"):
        mount_system_modes(paper_2025(), "dynamic")
    with pytest.raises(ParameterError, match="Vehicle or a PlanarModel"):
        mount_system_modes("paper")
