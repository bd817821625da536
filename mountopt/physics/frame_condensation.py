"""The frame's elastic modes condensed out of the planar model exactly (MODEL.md section 14).

:func:`condense_frame` eliminates the modal coordinates η onto the rigid DOFs and one
force (or, in its support form, one combination z of forces) per sprung attachment,
:func:`modal_weights` gives the modal weights Λ⁻¹ over a frequency grid (the receptance
H = CC·Λ⁻¹ and η = Λ⁻¹∘(C·z) are products of them), and
:class:`FrameConstants` takes the ω-independent mode-shape entries out of the
per-frequency graph. :class:`~mountopt.physics.model.PlanarModel` assembles with them.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import casadi as ca
import numpy as np

from mountopt.physics import complex_pairs as cc
from mountopt.physics.topology import DOF_INDEX, DOFS

__all__ = ["condense_frame", "Condensed", "modal_weights", "FrameConstants", "N_RIGID"]

N_RIGID = len(DOFS)
"""The rigid DOFs, the first N_RIGID unknowns; a frame's modal DOFs follow them."""


@dataclasses.dataclass(frozen=True)
class Condensed:
    """The frame's condensed system (:func:`condense_frame`).

    Attributes
    ----------
    K, rhs : list
        The system of the rigid DOFs and one unknown z_e per moved attachment, as pairs.
    att : list
        The moved attachments in the order of their unknowns, each as (c_e, ṽ_e, 1/D22_e,
        ℓ_e, its index in ``attachments``, its kind): c_e its modal projections (of the
        combination z_e stands for), so that η = Λ⁻¹·Σ_e c_e·z_e.
    order : list of int
        The elimination order for :func:`~mountopt.physics.linsolve.solve_symmetric`.
    n_map : dict, optional
        N of the support form (None without it): the force of support a is
        g_a = z_a − Σ_b N_ab·z_b over the others, and g_b = z_b (:meth:`forces`).
    """

    K: list
    rhs: list
    att: list
    order: list
    n_map: Any = None

    @property
    def supports(self) -> list[tuple[cc.C, list[Any]]]:
        """Each support's compliance 1/D22_a (a pair) and its column q_a of Q (reals, in
        ``att`` order); the support form's receptance includes Σ_a q_a q_aᵀ/D22_a (empty
        without the support form)."""
        if self.n_map is None:
            return []
        return [(self.att[a][2], [1.0 if e == a else -row.get(e, 0.0)
                                  for e in range(len(self.att))])
                for a, row in self.n_map.items()]

    def matrices(self, pairs: list[tuple[int, int]], n_m: int) -> tuple[Any, Any, Any, list]:
        """The ω-independent matrices of the modal stage, for the receptance's ``pairs``
        (e, e') in the order ``receptance`` was asked for them: CC (pairs × n_m) with
        H = CC·Λ⁻¹ + SC·D, C (n_m × unknowns) with η = Λ⁻¹∘(C·z), SC (pairs × supports)
        and D = [Re, Im] of the supports' compliances 1/D22_a (column vectors, of ω)."""
        CC = ca.SX(len(pairs), n_m)
        SC = ca.SX(len(pairs), len(self.supports))
        for row, (e, e2) in enumerate(pairs):
            for j in range(n_m):
                CC[row, j] = self.att[e][0][j] * self.att[e2][0][j]
            for k, (_, q) in enumerate(self.supports):
                if not (cc.is_zero((q[e], 0)) or cc.is_zero((q[e2], 0))):
                    SC[row, k] = q[e] * q[e2]
        C = ca.SX(n_m, len(self.att))
        for e, a_e in enumerate(self.att):
            for j in range(n_m):
                C[j, e] = a_e[0][j]
        D = [ca.vertcat(*[d[k] for d, _ in self.supports]) if self.supports else ca.SX(0, 1)
             for k in (0, 1)]
        return CC, C, SC, D

    def forces(self, z: list[cc.C]) -> list[cc.C]:
        """The attachments' forces g_e from the unknowns z_e (pairs, in ``att`` order)."""
        if self.n_map is None:
            return list(z)
        g = list(z)
        for e, row in self.n_map.items():
            for b, nb in row.items():
                g[e] = cc.sub(g[e], cc.scale(nb, z[b]))
        return g


def _is_real(z: Any) -> bool:
    return isinstance(z[1], (int, float)) and z[1] == 0


def condense_frame(K: list[list[cc.C]], rhs: list[cc.C], attachments: list, frame: Any,
                   receptance: Any, rigid_order: list[int]) -> Condensed:
    """The system of the rigid DOFs X and one force per sprung attachment, the frame's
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
    H = Σ_j c cᵀ/Λ_j is the frame's receptance at the attachments, symmetric; its
    g-block has a definite imaginary part (−Im H ⪰ 0 and −Im 1/D22 > 0 for damped modes
    and dissipative elements), so every g may be eliminated before the rigid DOFs
    without pivoting (the order without the support form).

    The support form. The sprung body's rigid DOFs S = (y, θ) carry only its inertia
    −ω²M and couple only to the g's, through the real kinematics T (2 × r) of the
    attachments. Taking the two suspensions as supports a (T_a invertible: two distinct
    lines of action) and N = T_a⁻¹T_b over the others b, the unknowns z with g_b = z_b,
    g_a = z_a − N z_b (a real, ω-independent congruence g = Qz) leave S coupled to z_a
    alone: the b's are the self-equilibrated combinations of the attachment forces, as
    in inertia relief. S is then eliminated first, for the cost of two pivots on z_a
    instead of fill over every g, and stably: the
    large term T_aᵀM⁻¹T_a/ω² it adds at low ω lands in the 2×2 block of z_a alone, whose
    inverse (≈ ω²(T_aᵀM⁻¹T_a)⁻¹) keeps its relative precision, the z-block keeps a
    definite imaginary part (Q is real) and every leading block is non-singular (if a
    vector in the kernel of a leading block had a component on z, the definite imaginary
    part would vanish on it; then T_a x_S = 0 gives x_S = 0). The back-substitution
    x_S = (r_S + T_a z_a)/(−ω²M) divides two O(ω²) numbers, as the sprung body's only
    load is the inertia of the road's shift (test_frame: 1e-9 at 0.1 mHz; S first
    without the support form loses 7 digits there). Each suspension's wheel (the one
    other DOF it moves, coupled to its support by a real number) comes after the
    supports: a leading block holding S and z_a is non-singular with undamped tyres too,
    as its imaginary part vanishes only where z = 0, and there the S rows give x_S = 0 and
    the supports' rows leave the wheels at rest (test_frame: at each wheel's hop on its
    tyre alone). A wheel coupled to no other rigid DOF (the front) follows the supports
    at once; the rear, which the swing arm couples to the powertrain and x_r, follows the
    b's (before them it would fill x_r's row with every z_b). The preset's per-frequency
    graph: 5887 operations in the plain order, 4188 so. Without two suspensions
    moved by the modes, or with an element on the sprung mass the modes do not move
    (which couples S to the other rigid DOFs), the plain order is kept.

    ``K``, ``rhs``: the system of :func:`assemble` with the frame and ``attachments`` (its
    rigid block and rigid loads are read). ``receptance(e, e')`` returns H_ee' (e' ≤ e,
    a pair) of the unknowns' modal projections (``att``), plus, in the support form, the
    supports' compliances Σ_a q_a q_aᵀ/D22_a (``Condensed.supports``): the model forms it
    outside the per-frequency graph, as products of matrices over all frequencies
    (:func:`modal_weights`), and passes it in. ``rigid_order`` is the elimination order
    of the rigid DOFs (the damped first). η = Λ⁻¹·Σ c_e z_e is formed outside too.
    """
    n_m = frame.n_modes
    att, rest = [], []
    for index, (g_other, D12, D22, g_s, load, kind) in enumerate(attachments):
        c = [g_s.get(N_RIGID + j, 0.0) for j in range(n_m)]
        dinv = cc.inv(D22)
        # u_e/D22_e = (D12/D22)·g_other + g_sprung,rigid; a suspension is massless, D12 = −D22
        ratio = (-1.0, 0.0) if kind == "suspension" else cc.mul(D12, dinv)
        v: dict[int, cc.C] = {}
        for i, w in g_other.items():
            v[i] = cc.scale(w, ratio)
        for i, w in g_s.items():
            if i < N_RIGID:
                v[i] = cc.add(v[i], (w, 0.0)) if i in v else (w, 0.0)
        if all(isinstance(x, (int, float)) and x == 0 for x in c):
            rest.append((v, D22, load))    # a point the modes do not move (tabulated zeros)
        else:
            att.append((c, v, dinv, load, index, kind))
    r = len(att)
    sprung = [DOF_INDEX["y"], DOF_INDEX["theta"]]
    supports = [e for e, a_e in enumerate(att) if a_e[5] == "suspension"]
    n_map = None
    order = [*range(N_RIGID, N_RIGID + r), *rigid_order]
    if (len(supports) == 2 and not rest
            and all(cc.is_zero(K[i][j]) for i in sprung for j in range(N_RIGID) if j != i)
            and all(_is_real(a_e[1][i]) for a_e in att for i in sprung if i in a_e[1])):
        att, n_map = _support_form(att, supports, sprung)
        others = [e for e in range(r) if e not in supports]
        # each support's wheel (the one other DOF its suspension moves, real coupling)
        wheels = [[i for i in att[a][1] if i not in sprung] for a in supports]
        if not (all(len(w) == 1 and _is_real(att[a][1][w[0]]) for a, w in zip(supports, wheels))
                and wheels[0] != wheels[1]):
            wheels = [[], []]
        # a wheel no rigid element couples to another rigid DOF (the front: tyre only)
        # follows the supports; one the swing arm couples to the powertrain and x_r waits
        # for the b's, which it is coupled to anyway (early, it fills x_r with every z_b)
        free = [i for w in wheels for i in w
                if all(cc.is_zero(K[i][j]) for j in range(N_RIGID) if j != i)]
        early = [*sprung, *free]
        order = [*sprung, *(N_RIGID + e for e in supports), *free,
                 *(N_RIGID + e for e in others), *(i for i in rigid_order if i not in early)]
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
    # QᵀD⁻¹Q = diag(1/D22_b) + Σ_a q_a q_aᵀ/D22_a with q_a = Q's column of support a (Q = I
    # without the support form); the supports' part is the receptance's, and Qᵀ(−ℓ/D22)
    ell = [cc.neg(cc.mul(a_e[3], a_e[2])) for a_e in att]
    if n_map is not None:
        ell0 = list(ell)
        for a, row in n_map.items():
            for b, nb in row.items():
                ell[b] = cc.sub(ell[b], cc.scale(nb, ell0[a]))
    for e, a_e in enumerate(att):
        k = N_RIGID + e
        for i, vi in a_e[1].items():
            Kc[i][k] = Kc[k][i] = cc.neg(vi)
        rc[k] = ell[e]
        for e2 in range(e + 1):
            h = receptance(e, e2)
            if e2 == e and (n_map is None or e not in n_map):
                h = cc.add(h, a_e[2])
            Kc[k][N_RIGID + e2] = Kc[N_RIGID + e2][k] = cc.neg(h)
    return Condensed(Kc, rc, att, order, n_map)


def _support_form(att: list, supports: list[int], sprung: list[int]) -> tuple[list, dict]:
    """The attachments in the unknowns z of the support form (:func:`condense_frame`):
    c̃_b = c_b − Σ_a N_ab c_a and ṽ_b = v_b − Σ_a N_ab v_a (its S part exactly zero), and
    N as {a: {b: N_ab}}."""
    (t00, t01), (t10, t11) = [[att[a][1].get(s, (0.0, 0.0))[0] for a in supports]
                              for s in sprung]
    det = t00 * t11 - t01 * t10
    inv = ((t11 / det, -t01 / det), (-t10 / det, t00 / det))
    n_map: dict[int, dict[int, Any]] = {a: {} for a in supports}
    out = list(att)
    for b, (c, v, dinv, load, index, kind) in enumerate(att):
        if b in supports:
            continue
        tb = [v.get(s, (0.0, 0.0))[0] for s in sprung]
        c_new, v_new = list(c), {i: z for i, z in v.items() if i not in sprung}
        for k, a in enumerate(supports):
            nab = inv[k][0] * tb[0] + inv[k][1] * tb[1]
            n_map[a][b] = nab
            c_new = [x - nab * y for x, y in zip(c_new, att[a][0])]
            for i, z in att[a][1].items():
                if i not in sprung:
                    w = cc.scale(-nab, z)
                    v_new[i] = cc.add(v_new[i], w) if i in v_new else w
        out[b] = (c_new, v_new, dinv, load, index, kind)
    return out, n_map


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
