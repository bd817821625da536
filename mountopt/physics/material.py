"""The two-fractional-element complex modulus of the mount elastomer (MODEL.md section 3)."""

from __future__ import annotations

import math
from typing import Any

from mountopt.physics import complex_pairs as cc

__all__ = ["complex_modulus", "loss_factor"]


def complex_modulus(E0: Any, E_alpha: Any, E_beta: Any, tau: Any, alpha: Any, beta: Any,
                    omega: Any) -> cc.C:
    """E(ω) = E0 + Eα·(iωτ)^α + Eβ·(iωτ)^β as an (re, im) pair [Pa].

    Principal branch: (iωτ)^α = (ωτ)^α·(cos(απ/2) + i·sin(απ/2)). Works on
    floats, numpy arrays and CasADi symbols alike (all arguments may be
    symbolic; ω must be > 0 where α or β are symbolic).

    Parameters
    ----------
    E0, E_alpha, E_beta : float or casadi
        Equilibrium and non-equilibrium moduli [Pa].
    tau : float or casadi
        Relaxation time [s].
    alpha, beta : float or casadi
        Fractional orders, in (0, 1).
    omega : float, array or casadi
        Angular frequency [rad/s], > 0.
    """
    lib = cc._lib(E0, E_alpha, E_beta, tau, alpha, beta, omega)
    wt = omega * tau
    ra = wt ** alpha
    rb = wt ** beta
    half_pi = 0.5 * math.pi
    re = E0 + E_alpha * ra * lib.cos(alpha * half_pi) + E_beta * rb * lib.cos(beta * half_pi)
    im = E_alpha * ra * lib.sin(alpha * half_pi) + E_beta * rb * lib.sin(beta * half_pi)
    return (re, im)


def loss_factor(material: Any, f_hz: Any) -> Any:
    """Loss factor Im E / Re E of a :class:`~mountopt.vehicle.params.Material` at ``f_hz`` [Hz]."""
    m = material
    re, im = complex_modulus(m.E0, m.E_alpha, m.E_beta, m.tau, m.alpha, m.beta,
                             2 * math.pi * f_hz)
    return im / re
