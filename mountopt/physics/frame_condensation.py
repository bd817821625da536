"""The frame's elastic modes condensed out of the planar model exactly (MODEL.md section 14).

:func:`condense_frame` eliminates the modal coordinates η onto the rigid DOFs and one
force per sprung attachment, :func:`modal_weights` gives the modal weights Λ⁻¹ over a
frequency grid (the receptance H = CC·Λ⁻¹ and η = Λ⁻¹∘(C·g) are products of them), and
:class:`FrameConstants` takes the ω-independent mode-shape entries out of the
per-frequency graph. :class:`~mountopt.physics.model.PlanarModel` assembles with them.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from mountopt.physics import complex_pairs as cc
from mountopt.physics.topology import DOFS

__all__ = ["condense_frame", "modal_weights", "FrameConstants", "N_RIGID"]

N_RIGID = len(DOFS)
"""The rigid DOFs, the first N_RIGID unknowns; a frame's modal DOFs follow them."""


def condense_frame(K: list[list[cc.C]], rhs: list[cc.C], attachments: list, frame: Any,
                   receptance: Any) -> tuple[list[list[cc.C]], list[cc.C], list]:
    """The system of the rigid DOFs X and one force g_e per sprung attachment, the frame's
    modal coordinates eliminated exactly (MODEL.md section 14).

    With Λ_j = ω_j² − ω² + 2iζ_jω_jω, c_e the projection of attachment e on the η_j,
    D22_e its sprung-end stiffness and u_e = D12_e·g_other + D22_e·g_sprung,rigid its
    coupling to X, the η-rows Λη + Σ_e c_e(D22_e c_eᵀη + u_eᵀX − ℓ_e) = 0 give
    η = Λ⁻¹·Σ_e c_e·g_e with g_e = −(D22_e·c_eᵀη + u_eᵀX − ℓ_e), and

        [A − Σ u_e u_eᵀ/D22_e,  −u_e/D22_e        ] [X]   [b − Σ u_e ℓ_e/D22_e]
        [−u_eᵀ/D22_e,           −(H + D⁻¹)_{ee'}  ] [g] = [−ℓ_e/D22_e         ],

    where A − Σ u uᵀ/D22 and b − Σ u ℓ/D22 are the rigid system with each attached
    element's sprung end free, as :func:`assemble` builds it when given ``attachments``
    and a frame (a suspension drops out, a mount keeps (D11 − D12²/D22)·g_Pg_Pᵀ).

    H = Σ_j c c ᵀ/Λ_j the frame's receptance at the attachments: symmetric, of size
    8 + (number of attachments) whatever n_m, and its g-block has a definite imaginary
    part (−Im H ⪰ 0 and −Im 1/D22 > 0 for damped modes and dissipative elements), so
    the g's are eliminated first without pivoting. ``K``, ``rhs``: the system of
    :func:`assemble` with the frame and ``attachments`` (its rigid block and rigid loads
    are read).
    ``receptance(e, e')`` returns H_ee' (e' ≤ e, a pair): the model forms H outside the
    per-frequency graph, as one product of matrices over all frequencies
    (:func:`modal_weights`), and passes it in. Returns the condensed (K, rhs) and the
    attachments the modes move, each as (c_e, u_e/D22_e, 1/D22_e, ℓ_e, its index in
    ``attachments``), in the order of the unknowns g_e; η = Λ⁻¹·Cg is formed outside too.
    """
    n_m = frame.n_modes
    att, rest = [], []
    for index, (g_other, D12, D22, g_s, load) in enumerate(attachments):
        c = [g_s.get(N_RIGID + j, 0.0) for j in range(n_m)]
        dinv = cc.inv(D22)
        ratio = cc.mul(D12, dinv)
        v: dict[int, cc.C] = {}             # u_e/D22_e = (D12/D22)·g_other + g_sprung,rigid
        for i, w in g_other.items():
            v[i] = cc.scale(w, ratio)
        for i, w in g_s.items():
            if i < N_RIGID:
                v[i] = cc.add(v[i], (w, 0.0)) if i in v else (w, 0.0)
        if all(isinstance(x, (int, float)) and x == 0 for x in c):
            rest.append((v, D22, load))    # a point the modes do not move (tabulated zeros)
        else:
            att.append((c, v, dinv, load, index))
    r = len(att)
    zero = (0.0, 0.0)
    Kc = [[K[i][j] for j in range(N_RIGID)] + [zero] * r for i in range(N_RIGID)]
    Kc += [[zero] * (N_RIGID + r) for _ in range(r)]
    rc = list(rhs[:N_RIGID]) + [zero] * r
    for v, D22, load in rest:               # assemble left its sprung end free: the whole
        for i, vi in v.items():              # element again, u uᵀ/D22 and u ℓ/D22
            ui = cc.mul(vi, D22)
            for j, vj in v.items():
                Kc[i][j] = cc.add(Kc[i][j], cc.mul(ui, vj))
            rc[i] = cc.add(rc[i], cc.mul(vi, load))
    for e, (_, v, dinv, load, _) in enumerate(att):
        k = N_RIGID + e
        for i, vi in v.items():
            Kc[i][k] = Kc[k][i] = cc.neg(vi)
        rc[k] = cc.neg(cc.mul(load, dinv))
        for e2 in range(e + 1):
            h = receptance(e, e2)
            if e2 == e:
                h = cc.add(h, dinv)
            Kc[k][N_RIGID + e2] = Kc[N_RIGID + e2][k] = cc.neg(h)
    return Kc, rc, att


def modal_weights(frame: Any, f: Any) -> tuple[Any, Any]:
    """(Re, Im) of Λ_j⁻¹ = 1/(ω_j² − ω² + 2iζ_jω_jω) for every mode (rows) and every
    frequency of the row ``f`` [Hz] (columns), as matrices (CasADi MX or numbers)."""
    w = 2 * math.pi * np.asarray(frame.frequencies, dtype=float)[:, None]
    zeta = np.asarray(frame.damping, dtype=float)[:, None]
    omega = 2 * math.pi * f
    n = f.shape[1]
    lam_re = ca.repmat(ca.DM(w * w), 1, n) - ca.repmat(omega * omega, w.size, 1)
    lam_im = ca.mtimes(ca.DM(2.0 * zeta * w), omega)
    den = lam_re * lam_re + lam_im * lam_im
    return lam_re / den, -lam_im / den


class FrameConstants:
    """The ω-independent numbers of a frame's condensation taken out of the per-frequency
    graph: every p-dependent modal entry c_ej of a sprung projection (the beam's shapes at
    the mounts' points) is replaced, in place, by a symbol; :meth:`values` are their
    expressions in p."""

    def __init__(self, attachments: list, blocks: dict[str, Any]) -> None:
        self._syms: list[ca.SX] = []
        self._exprs: list[ca.SX] = []
        seen: set[int] = set()
        for g in [a[3] for a in attachments] + [b[4] for b in blocks.values()]:
            if id(g) in seen:
                continue
            seen.add(id(g))
            for i in sorted(g):
                v = g[i]
                if i >= N_RIGID and isinstance(v, ca.SX) and not v.is_constant():
                    s = ca.SX.sym(f"c_{len(self._syms)}")
                    self._syms.append(s)
                    self._exprs.append(v)
                    g[i] = s

    def symbols(self) -> ca.SX:
        """The symbols of the hoisted entries."""
        return ca.vertcat(*self._syms) if self._syms else ca.SX(0, 1)

    def values(self) -> ca.SX:
        """The hoisted entries as expressions of p."""
        return ca.vertcat(*self._exprs) if self._exprs else ca.SX(0, 1)

    def in_p(self, expr: Any) -> ca.SX:
        """``expr`` (of the symbols) as an expression of p."""
        expr = ca.SX(expr)
        return ca.substitute(expr, self.symbols(), self.values()) if self._syms else expr
