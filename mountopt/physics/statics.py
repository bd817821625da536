"""Statics of the powertrain on its mounts: stiffness, sag and the rigid-body mount modes.

Static model (a modelling choice, stated here once)
---------------------------------------------------
The powertrain is a rigid body with the three DOFs (x_p, y_p, γ) on its
mounts, the sprung mass (frame) held. Each mount element is an axial spring of
stiffness k_i = A_i·E/h_i along its direction (e_i; a bonded block adds its
shear element along t_i, each with its apparent modulus, MODEL.md section 13),
E = E0 (static) or Re E(ω) (storage modulus at a frequency); the mounts' own
mass (≈ 0.06 kg each in the preset) is neglected. The swing arm is left out:
it is a pin-jointed two-force link whose other end, the rear axle, has no
horizontal restraint but the link itself (MODEL.md section 2), so it carries
no static force and adds no static stiffness. The 3×3 stiffness is

    K = Σ_i k_i g_i g_iᵀ,   g_i = (e_x, e_y, a_i e_y − b_i e_x),

with (a_i, b_i) the powertrain attachment point from its centre of mass, and
the mass matrix M = diag(m_p, m_p, I_p).

- Static sag: K d = (0, −m_p g, 0); the sag at a powertrain point (a, b) is
  −(d_y + a d_γ) [m], positive downward (the centre of mass by default).
- Rigid-body modes of the powertrain on its mounts: K φ = ω² M φ, the
  "mount-system modes" (frame held): their frequencies are
  :func:`mountopt.modal.mount_system.mode_frequencies`, the window constraint's
  formulation is :mod:`mountopt.design.mode_window`; not modes of the whole vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import casadi as ca

from mountopt.errors import ParameterError
from mountopt.physics.topology import (
    DOF_INDEX,
    POWERTRAIN_DOFS,
    Element,
    MountData,
    masses,
    mount_elements,
    projection,
)
from mountopt.vehicle.validation import check_choice

__all__ = [
    "GRAVITY",
    "element_stiffness",
    "powertrain_stiffness",
    "powertrain_mass",
    "static_deflection",
    "COUPLINGS",
    "coupling_coefficients",
    "elastic_centre",
]

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""


def _lib(*xs: Any) -> Any:
    return ca if any(isinstance(x, (ca.MX, ca.SX, ca.DM)) for x in xs) else math


def element_stiffness(mount: MountData, modulus: str, f_hz: float | None) -> Any:
    """Stiffness A·E/h of a mount element [N/m]: E = E0 (``"static"``) or Re E(2π f_hz),
    times a block element's apparent-modulus factor (MODEL.md section 13)."""
    check_choice("modulus", modulus, ("static", "storage"))
    if modulus == "static":
        E = mount.static_modulus                # E0 (pad), E0 times a block's factor
    else:
        if f_hz is None or not f_hz > 0:
            raise ParameterError("modulus='storage' needs a frequency f_hz > 0 [Hz].")
        E = mount.modulus(2.0 * math.pi * f_hz)[0]
    return mount.axial_stiffness(E)


def powertrain_stiffness(P: Any, mounts: Sequence[str], modulus: str = "static",
                         f_hz: float | None = None,
                         elements: Sequence[Element] | None = None) -> list[list[Any]]:
    """3×3 stiffness of the powertrain (x_p, y_p, γ) on its mounts, frame held.

    The mount elements of :func:`mountopt.physics.topology.elements`, their
    powertrain ends g_P restricted to (x_p, y_p, γ), the frame ends held.

    Parameters
    ----------
    P : GraphContext or NumericParameters
        Parameter entries by name (MX or float).
    mounts : sequence of str
        Mount names.
    modulus : {"static", "storage"}
        E0, or the storage modulus Re E(2π f_hz).
    f_hz : float, optional
        Frequency of the storage modulus [Hz].
    elements : sequence of Element, optional
        The mounts' elements (:func:`~mountopt.physics.topology.mount_elements` of each
        of ``mounts``, in order), when the caller has them: a search over the frequency
        (:func:`~mountopt.modal.mount_system.mode_frequencies`) builds them once.

    Returns
    -------
    list of lists
        K [N/m, N/rad, N m/rad], entries MX or float.
    """
    K: list[list[Any]] = [[0.0] * 3 for _ in range(3)]
    if elements is None:
        elements = [el for name in mounts for el in mount_elements(P, name)]
    for el in elements:
        g = projection(el.g1, POWERTRAIN_DOFS)
        k = element_stiffness(el.mount, modulus, f_hz)
        for i in range(3):
            for j in range(3):
                K[i][j] = K[i][j] + k * g[i] * g[j]
    return K


COUPLINGS = ("xy", "xgamma", "ygamma")
"""The coupling coefficients of the mount system (MODEL.md section 16), by DOF pair."""
_PAIRS = {"xy": (0, 1), "xgamma": (0, 2), "ygamma": (1, 2)}


def coupling_coefficients(P: Any, mounts: Sequence[str]) -> dict[str, Any]:
    """c_ab = K_ab/sqrt(K_aa·K_bb) of the static K_p (E0), each in (−1, 1) (MODEL.md 16).

    ``"xy"``, ``"xgamma"``, ``"ygamma"`` (:data:`COUPLINGS`); all zero when the mount
    system is decoupled (the torque then moves γ alone). Smooth in the design: floats or
    casadi scalars, no eigenvectors.
    """
    K = powertrain_stiffness(P, mounts, "static")
    lib = _lib(*(K[i][i] for i in range(3)))
    return {c: K[i][j] / lib.sqrt(K[i][i] * K[j][j]) for c, (i, j) in _PAIRS.items()}


def elastic_centre(P: Any, mounts: Sequence[str]) -> tuple[Any, Any]:
    """(a_e, b_e) = (K_yγ/K_yy, −K_xγ/K_xx) [m] from the powertrain's centre of mass.

    With K_xy = 0 the point where a force causes no rotation (MODEL.md section 16).
    """
    K = powertrain_stiffness(P, mounts, "static")
    return K[1][2] / K[1][1], -K[0][2] / K[0][0]


def powertrain_mass(P: Any) -> list[Any]:
    """Diagonal of the powertrain's mass matrix (m_p, m_p, I_p) [kg, kg, kg m²]."""
    mass = masses(P)
    return [mass[DOF_INDEX[d]] for d in POWERTRAIN_DOFS]


def _det3(K: list[list[Any]]) -> Any:
    return (K[0][0] * (K[1][1] * K[2][2] - K[1][2] * K[2][1])
            - K[0][1] * (K[1][0] * K[2][2] - K[1][2] * K[2][0])
            + K[0][2] * (K[1][0] * K[2][1] - K[1][1] * K[2][0]))


def _solve3(K: list[list[Any]], r: Sequence[Any]) -> list[Any]:
    """K x = r by Cramer's rule (floats or MX scalars; K non-singular)."""
    det = _det3(K)
    out = []
    for c in range(3):
        Kc = [[r[i] if j == c else K[i][j] for j in range(3)] for i in range(3)]
        out.append(_det3(Kc) / det)
    return out


def static_deflection(P: Any, mounts: Sequence[str], gravity: float = GRAVITY) -> list[Any]:
    """Static displacement (d_x [m], d_y [m], d_γ [rad]) of the powertrain under m_p·g."""
    K = powertrain_stiffness(P, mounts, "static")
    return _solve3(K, (0.0, -P["m_p"] * gravity, 0.0))
