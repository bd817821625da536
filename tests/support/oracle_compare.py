"""PlanarModel against the dense oracle (oracle.py) at given frequencies, to a tolerance."""

import numpy as np
import oracle

from mountopt.physics import DOFS, PlanarModel


def compare_with_oracle(veh, mount_model, N, excitation, V, f, tol=1e-9):
    """PlanarModel's response against the dense oracle's, to ``tol``.

    DOFs per DOF relative, with a floor of 1 % of the largest response at that frequency
    (a DOF 1000x smaller than the rest is fixed by the rest only to round-off x cond);
    forces relative to the sum of the mount force magnitudes at each frequency, every
    mount element's force (a bonded block's compression and shear) by name.
    """
    model = PlanarModel(veh, mount_model, N)
    fr = model.frequency_response(f, speed=V, excitation=excitation)
    o = oracle.response(veh, f, V, excitation, mount_model, N)
    X = np.column_stack([fr[d] for d in DOFS])
    scale = np.maximum(np.abs(o["x"]), 1e-2 * np.abs(o["x"]).max(axis=1, keepdims=True))
    assert np.max(np.abs(X - o["x"]) / scale) < tol
    ref = sum(np.abs(v) for v in o["mount_force"].values())
    assert np.max(np.abs(fr.transmitted_force - o["F_T"]).max(axis=1) / ref) < tol
    assert set(fr.mount_forces) == set(o["mount_force"])
    for name, F in o["mount_force"].items():
        assert np.max(np.abs(fr.mount_forces[name] - F) / ref) < tol
