"""The mount-system mode window as smooth NLP constraints: the matrix B and its invariants.

The modes are those of the static model of :mod:`mountopt.physics.statics` (the
powertrain on its mounts, frame held);
:class:`~mountopt.design.constraints.MountSystemModeBounds` states the window with the
functions here.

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

from mountopt.errors import ParameterError
from mountopt.physics.statics import powertrain_mass, powertrain_stiffness

__all__ = ["LOWER_TRIANGLE", "mode_matrix", "mode_invariants"]


def _lib(*xs: Any) -> Any:
    return ca if any(isinstance(x, (ca.MX, ca.SX, ca.DM)) for x in xs) else math


def _det3(K: list[list[Any]]) -> Any:
    return (K[0][0] * (K[1][1] * K[2][2] - K[1][2] * K[2][1])
            - K[0][1] * (K[1][0] * K[2][2] - K[1][2] * K[2][0])
            + K[0][2] * (K[1][0] * K[2][1] - K[1][1] * K[2][0]))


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
