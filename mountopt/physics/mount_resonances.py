"""The standing-wave resonances of each mount's rod (MODEL.md section 4), both ends held.

A motor run-up (:func:`~mountopt.physics.order_run_up.order_response`) reports them
beside its orders: where an order line crosses one, the mount's own mass matters.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.physics.modulus_laws import mount_modulus
from mountopt.physics.topology import mount_data, shear_name
from mountopt.vehicle.parameter_vector import NumericParameters

__all__ = ["internal_resonances"]


def internal_resonances(model: Any, p: np.ndarray, f_max: float = 2e4,
                        n_modes: int = 3) -> dict[str, tuple[float, ...]]:
    """Clamped-clamped standing-wave resonances of each mount [Hz], up to ``f_max``.

    Solutions of Re(κ(ω))·h = jπ, κ = ω·sqrt(ρ/E(ω)) (the rod of MODEL.md
    section 4 with both ends held; a chain of N = 80 lies within a fraction of
    a percent of it for the lowest modes), located on a log grid of 2000
    frequencies and interpolated linearly (relative error below 1e-5). Massless
    ``spring`` mounts have none.
    """
    P = NumericParameters(model.parameter_names, p)
    f = np.geomspace(1.0, f_max, 2000)
    w = 2 * np.pi * f
    out: dict[str, tuple[float, ...]] = {}
    elements = [(name, name, None) for name in model.mounts]
    elements += [(shear_name(b), b, "shear") for b in getattr(model, "blocks", ())]
    for name, mount, part in elements:
        rep, N = model.mounts[mount]
        if rep == "spring" or (rep == "chain" and N == 0):
            out[name] = ()
            continue
        pre = f"mounts.{mount}."
        h, rho = float(P[pre + "h"]), float(P[pre + "material.rho"])
        # the element's modulus at its temperature (a block's apparent E_c or G_a)
        re, im = (mount_modulus(P, mount, w) if mount not in getattr(model, "blocks", ())
                  else mount_data(P, mount, part).modulus(w))
        phase = (w * h * np.sqrt(rho / (np.asarray(re) + 1j * np.asarray(im)))).real / np.pi
        found = []
        for j in range(1, n_modes + 1):
            k = np.flatnonzero((phase[:-1] < j) & (phase[1:] >= j))
            if k.size == 0:
                break
            i = int(k[0])
            t = (j - phase[i]) / (phase[i + 1] - phase[i])
            found.append(float(f[i] * (f[i + 1] / f[i]) ** t))
        out[name] = tuple(found)
    return out
