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
  "mount-system modes" (frame held) that
  :class:`~mountopt.design.constraints.MountSystemModeBounds` bounds and
  :func:`mountopt.modes.mount_system.mount_system_modes` tabulates; not modes
  of the whole vehicle.

Mode bounds as smooth constraints
---------------------------------
All modes lie at or above ω_min exactly when B = M^(−½) K M^(−½)/ω_min² − I is
positive semi-definite (below ω_max: B = I − M^(−½) K M^(−½)/ω_max²). The NLP
states this exactly and smoothly with an auxiliary lower-triangular factor,

    B(x) − L Lᵀ = 0,   L lower triangular (6 extra variables, free),

since a real symmetric matrix is PSD exactly when it has such a (Cholesky)
factor. Unlike the leading principal minors (whose non-negativity does not
imply PSD on the boundary) or the invariants tr B, Σ minors, det B ≥ 0
(exact, but their gradients vanish when two modes meet at a bound, which is
where a comfort optimum puts them), the factor form keeps regular gradients
when several modes coalesce at the bound. :func:`mode_invariants` gives the
invariants for checks.

With ``modulus="storage"`` the stiffness at a bound uses Re E(ω_bound): the
undamped modal frequencies with the frequency-dependent storage modulus solve
det(K(ω) − ω² M) = 0, and because Re E grows far slower than ω² (as ω^0.3 for
the preset), λ_j(ω) − ω² changes sign once, so the test at ω_bound is exact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg

from mountopt.errors import ParameterError
from mountopt.physics.topology import (
    DOF_INDEX,
    POWERTRAIN_DOFS,
    MountData,
    masses,
    mount_elements,
    projection,
)
from mountopt.vehicle.parameters import NumericParameters

__all__ = [
    "GRAVITY",
    "LOWER_TRIANGLE",
    "mount_stiffness",
    "powertrain_stiffness",
    "powertrain_mass",
    "static_deflection",
    "mode_matrix",
    "mode_frequencies",
    "mode_invariants",
    "COUPLINGS",
    "coupling_coefficients",
    "elastic_centre",
]

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""


def _lib(*xs: Any) -> Any:
    return ca if any(isinstance(x, (ca.MX, ca.SX, ca.DM)) for x in xs) else math


def mount_stiffness(mount: MountData, modulus: str, f_hz: float | None) -> Any:
    """Stiffness A·E/h of a mount element [N/m]: E = E0 (``"static"``) or Re E(2π f_hz),
    times a block element's apparent-modulus factor (MODEL.md section 13)."""
    if modulus == "static":
        E = mount.static_modulus                # E0 (pad), E0 times a block's factor
    elif modulus == "storage":
        if f_hz is None or not f_hz > 0:
            raise ParameterError("modulus='storage' needs a frequency f_hz > 0 [Hz].")
        E = mount.modulus(2.0 * math.pi * f_hz)[0]
    else:
        raise ParameterError(f"modulus must be 'static' or 'storage'; got {modulus!r}.")
    return mount.axial_stiffness(E)


def powertrain_stiffness(P: Any, mounts: Sequence[str], modulus: str = "static",
                         f_hz: float | None = None) -> list[list[Any]]:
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

    Returns
    -------
    list of lists
        K [N/m, N/rad, N m/rad], entries MX or float.
    """
    K: list[list[Any]] = [[0.0] * 3 for _ in range(3)]
    for el in (el for name in mounts for el in mount_elements(P, name)):
        g = projection(el.g1, POWERTRAIN_DOFS)
        k = mount_stiffness(el.mount, modulus, f_hz)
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


def _scaled_stiffness(P: Any, mounts: Sequence[str], modulus: str,
                      f_hz: float | None) -> list[list[Any]]:
    """M^(−½) K M^(−½) [1/s²]."""
    K = powertrain_stiffness(P, mounts, modulus, f_hz)
    M = powertrain_mass(P)
    lib = _lib(*M)
    s = [1.0 / lib.sqrt(m) for m in M]
    return [[s[i] * K[i][j] * s[j] for j in range(3)] for i in range(3)]


LOWER_TRIANGLE = ((0, 0), (1, 0), (1, 1), (2, 0), (2, 1), (2, 2))


def mode_matrix(P: Any, mounts: Sequence[str], f_bound: float, side: str,
                 modulus: str) -> list[list[Any]]:
    """B of the module docstring for one bound (PSD iff the bound holds)."""
    if side not in ("min", "max"):
        raise ParameterError(f"side must be 'min' or 'max'; got {side!r}.")
    w2 = (2.0 * math.pi * f_bound) ** 2
    A = _scaled_stiffness(P, mounts, modulus, f_bound)
    sign = 1.0 if side == "min" else -1.0
    return [[sign * (A[i][j] / w2 - (1.0 if i == j else 0.0)) for j in range(3)]
            for i in range(3)]


def mode_invariants(P: Any, mounts: Sequence[str], f_bound: float, side: str,
                    modulus: str = "storage") -> list[Any]:
    """(tr B, Σ principal 2×2 minors, det B): all >= 0 iff every mode is on the right side.

    Parameters
    ----------
    f_bound : float
        The bound [Hz], > 0.
    side : {"min", "max"}
        ``"min"``: every mode >= f_bound; ``"max"``: every mode <= f_bound.
    """
    B = mode_matrix(P, mounts, f_bound, side, modulus)
    e1 = B[0][0] + B[1][1] + B[2][2]
    e2 = (B[0][0] * B[1][1] - B[0][1] * B[1][0] + B[0][0] * B[2][2] - B[0][2] * B[2][0]
          + B[1][1] * B[2][2] - B[1][2] * B[2][1])
    return [e1, e2, _det3(B)]


def mode_frequencies(model_or_names: Any, p: Any, modulus: str = "static",
                     iterations: int = 60, rtol: float = 1e-12) -> np.ndarray:
    """Mount-system mode frequencies [Hz] (powertrain on its mounts, frame held), ascending.

    Parameters
    ----------
    model_or_names : PlanarModel or sequence of str
        A model (for its parameter names) or the parameter names.
    p : array_like
        Numeric flat parameter vector.
    modulus : {"static", "storage"}
        ``"storage"`` solves f = eig(K(Re E(2πf)), M) by fixed-point iteration
        for each mode.
    """
    names = getattr(model_or_names, "parameter_names", model_or_names)
    P = NumericParameters(names, p)
    M = np.diag(powertrain_mass(P))

    def eig(modulus_: str, f: float | None) -> np.ndarray:
        K = np.array(powertrain_stiffness(P, P.mount_names, modulus_, f), dtype=float)
        return np.sqrt(np.maximum(scipy.linalg.eigh(K, M, eigvals_only=True), 0.0)) / (2 * np.pi)

    f0 = eig("static", None)
    if modulus == "static":
        return f0
    out = []
    for j in range(3):
        f = f0[j]
        for _ in range(iterations):
            f_new = eig("storage", f)[j]
            if abs(f_new - f) <= rtol * f:
                f = f_new
                break
            f = f_new
        out.append(f)
    return np.array(out)


