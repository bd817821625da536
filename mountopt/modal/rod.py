"""Rod mounts in the modal system: their lowest clamped modes and the exact remainder.

A ``rod`` mount (MODEL.md section 4) has infinitely many internal modes. In
:func:`mountopt.modal.system.assemble_system` it is represented exactly by its two
end DOFs, its first ``rod_modes`` clamped-clamped modes η_n (shape
sin(nπξ/h)) as internal DOFs with the consistent Ritz mass and stiffness
(:func:`add_rod_ritz`), and the exact remainder Δ(λ) = D_rod(λ) − D_Ritz(λ)
on its ends (:class:`RodRemainder`), D_rod the exact end dynamic stiffness
continued to λ = iω. Δ has no pole below the first clamped mode left out
(:func:`default_rod_modes` keeps enough of them), so the modes below it are
exact roots of the nonlinear eigenproblem (λ²M + λC + K(ω*) + Δ(λ))·φ = 0
that :func:`mountopt.modal.solver.modes` solves.

Also :func:`material_modulus_complex`, a material's complex modulus E(ω, T) as a Python
complex (:func:`~mountopt.physics.modulus_laws.material_modulus` as one number), which the
whole modal system evaluates.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from mountopt.physics.bonded_block import shear_factor
from mountopt.physics.elements import rod_2x2
from mountopt.physics.modulus_laws import material_modulus
from mountopt.physics.topology import MountData
from mountopt.vehicle.params import Material, Mount

if TYPE_CHECKING:
    from mountopt.modal.system import ModalSystem, SystemBuilder


def material_modulus_complex(mat: Material, omega: float,
                             temperature: float | None = None) -> complex:
    """E(ω, T) of ``mat`` at ``omega`` [rad/s] and ``temperature`` [K] (default its T_ref),
    as a Python complex [Pa]; either law (MODEL.md sections 3, 11)."""
    re, im = material_modulus(mat, omega, temperature)
    return complex(float(re), float(im))


def add_rod_ritz(Mb: SystemBuilder, gb: SystemBuilder, tP: dict[int, float], tS: dict[int, float],
                  idx: np.ndarray, mt: MountData) -> None:
    """Add a rod's Ritz mass (end shapes and clamped modes, to ``Mb``) and the modal
    stiffness of its clamped modes η at ``idx`` (per unit modulus, to ``gb``)."""
    me = mt.mass
    Mb.pair(tP, tS, me / 3, me / 6, me / 3)
    for j, i in enumerate(idx, start=1):
        c_P, c_S = me / (j * math.pi), me / (j * math.pi) * (-1.0) ** (j + 1)
        Mb.link({int(i): 1.0}, {}, me / 2)
        Mb.cross(tP, int(i), c_P)
        Mb.cross(tS, int(i), c_S)
        gb.link({int(i): 1.0}, {}, mt.apparent(mt.A / mt.h) * (j * math.pi) ** 2 / 2)


def exact_rod_ends(A: float, h: float, rho: float, E: complex, lam: complex
                   ) -> tuple[complex, complex]:
    """(D11, D12) of the exact rod, :func:`mountopt.physics.elements.rod_2x2`, at λ (λ = iω).

    rod_2x2(A, h, ρ, E, ω) depends on ω only through u² = −ω²h²ρ/E and is
    proportional to A·E/h. At ω = 1 with the modulus E' = −E/λ² its u² is
    λ²h²ρ/E, that of λ, and its factor A·E'/h; so D(λ) = −λ²·rod_2x2(A, h, ρ, E', 1)
    (u·coth u and u/sinh u are even in u, so the branch of u does not matter).
    """
    s = -lam * lam
    Ep = E / s
    D11, D12, _ = rod_2x2(A, h, rho, (Ep.real, Ep.imag), 1.0)
    return s * complex(D11[0], D11[1]), s * complex(D12[0], D12[1])


def default_rod_modes(rods: Iterable[Mount], f_top: float) -> int:
    """Clamped modes to keep per rod: those up to ``f_top`` [Hz], plus one (>= 1).

    Clamped-clamped rod: f_n = n/(2h)·sqrt(Re E/ρ), E at f_top; for a bonded block
    the apparent shear modulus (E/3)·c_b, its lower one (MODEL.md section 13).
    """
    n = 1
    for mt in rods:
        E = material_modulus_complex(mt.material, 2 * math.pi * f_top, mt.temperature)
        if mt.block:
            E = E * shear_factor(mt.D, mt.h, mt.material.shape_k)
        f1 = math.sqrt(E.real / mt.material.rho) / (2 * mt.h)
        n = max(n, math.ceil(f_top / f1) + 1)
    return n


class RodRemainder:
    """Δ(λ) of all rods with the moduli frozen at ω: ``self(λ)`` is its 8×8 block.

    Per rod, (Δ11, Δ12) = exact minus condensed Ritz end stiffness
    (:meth:`mountopt.modal.system.ModalSystem.rod_remainder`).
    """

    def __init__(self, sys: ModalSystem, omega: float) -> None:
        self.rods: list[dict[str, Any]] = []
        for name, mt in sys.rods.items():           # MountData of physics.topology
            tP, tS = sys.ends[name]
            re, im = mt.modulus(omega)
            E = complex(float(re), float(im))
            nk = sys.mounts[name][1]
            npi2 = (math.pi * np.arange(1, nk + 1)) ** 2
            sign = np.where(np.arange(1, nk + 1) % 2 == 1, 1.0, -1.0)
            self.rods.append(dict(
                me=mt.mass, k0=mt.A * E / mt.h, E=E, A=mt.A, h=mt.h, rho=mt.rho,
                npi2=npi2, w0=mt.mass**2 / npi2, ws=sign * mt.mass**2 / npi2,
                tP=tP[:8], tS=tS[:8]))

    @staticmethod
    def _d(r: dict[str, Any], lam: complex) -> tuple[complex, complex]:
        me, k0 = r["me"], r["k0"]
        den = 1.0 / (lam * lam * me / 2 + k0 * r["npi2"] / 2)
        l4 = lam**4
        r11 = lam * lam * me / 3 + k0 - l4 * complex(r["w0"] @ den)
        r12 = lam * lam * me / 6 - k0 - l4 * complex(r["ws"] @ den)
        d11, d12 = exact_rod_ends(r["A"], r["h"], r["rho"], r["E"], lam)
        return d11 - r11, d12 - r12

    def __call__(self, lam: complex) -> np.ndarray:
        out = np.zeros((8, 8), dtype=complex)
        for r in self.rods:
            d11, d12 = self._d(r, lam)
            tP, tS = r["tP"], r["tS"]
            out += d11 * (np.outer(tP, tP) + np.outer(tS, tS)) \
                + d12 * (np.outer(tP, tS) + np.outer(tS, tP))
        return out

    def form(self, lam: complex, x8: np.ndarray) -> complex:
        """x8ᵀ·Δ(λ)·x8 (unconjugated) from the end displacements."""
        total = 0j
        for r in self.rods:
            d11, d12 = self._d(r, lam)
            qP, qS = complex(r["tP"] @ x8), complex(r["tS"] @ x8)
            total += d11 * (qP * qP + qS * qS) + 2 * d12 * qP * qS
        return total
