"""Symmetric elimination of the complex dynamic stiffness, on (re, im) pairs.

The dynamic stiffness K = K' + iK'' is complex symmetric (reciprocity). Its
real block form [[K', −K''], [K'', K']] is solved here by block Gaussian
elimination with 2×2 pivot blocks [[a, −b], [b, a]] (the real image of a
complex pivot a + ib), i.e. an LDLᵀ factorisation carried out in (re, im)
pairs. It uses the symmetry and the sparsity of K and needs about a tenth of
the operations of a general QR of the 16×16 real block matrix, which is what
makes the interpreted Function fast.

No numerical pivoting is possible in a symbolic graph, so the elimination
order is chosen from the physics: a leading block of K whose imaginary part
is positive definite is non-singular for every ω (x^H K x has imaginary part
x^H K'' x > 0), so every DOF that carries damping is eliminated before the one
that does not (the rear axle's x_r, held only by the undamped swing arm and
its mass). Symmetric diagonal scaling by |K_ii|^(−1/2) evens out the decades
between tyre, mount and swing-arm stiffness first.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from mountopt.physics import complex_pairs as cc

__all__ = ["solve_symmetric"]


def solve_symmetric(K: list[list[cc.C]], rhs: list[cc.C],
                    order: list[int], scale: bool = True) -> tuple[list[Any], list[Any]]:
    """Solve K x = rhs for complex symmetric K given as pairs.

    Parameters
    ----------
    K : list of lists of (re, im)
        Symmetric matrix (only the entries of one triangle are read).
    rhs : list of (re, im)
    order : list of int
        Elimination order (a permutation of range(n)); the undamped DOFs last.
    scale : bool
        Scale symmetrically by |K_ii|^(−1/2) first. Without pivoting the scaling changes
        neither the order nor the relative size of the pivots, only the rounding; the
        frame's condensed system (entries from compliances to stiffnesses, no overflow
        in double) is solved unscaled, which saves about 300 operations per frequency,
        and the rigid model keeps its scaled graph (and its numbers) unchanged.

    Returns
    -------
    (re, im) : tuple of lists
        The solution, in the original DOF order.
    """
    n = len(K)
    s = [1.0 / ca.sqrt(ca.sqrt(cc.abs2(K[i][i]))) if scale else 1.0 for i in range(n)]
    pos = {dof: k for k, dof in enumerate(order)}
    # Lower triangle in elimination order, scaled; None marks a structural zero.
    S: dict[tuple[int, int], cc.C | None] = {}
    for a in range(n):
        for b in range(a + 1):
            i, j = order[a], order[b]
            z = K[i][j]
            S[a, b] = None if cc.is_zero(z) else cc.scale(s[i] * s[j], z)
    y: list[cc.C | None] = [None if cc.is_zero(rhs[order[a]]) else
                            cc.scale(s[order[a]], rhs[order[a]]) for a in range(n)]
    d: list[cc.C] = []
    L: dict[tuple[int, int], cc.C] = {}
    for k in range(n):
        dk = S[k, k]
        d.append(dk)
        dinv = cc.inv(dk)
        for i in range(k + 1, n):
            if S[i, k] is not None:
                L[i, k] = cc.mul(S[i, k], dinv)
        for i in range(k + 1, n):
            if (i, k) not in L:
                continue
            for j in range(k + 1, i + 1):
                if S[j, k] is None:
                    continue
                upd = cc.mul(L[i, k], S[j, k])
                S[i, j] = cc.neg(upd) if S[i, j] is None else cc.sub(S[i, j], upd)
            if y[k] is not None:
                upd = cc.mul(L[i, k], y[k])
                y[i] = cc.neg(upd) if y[i] is None else cc.sub(y[i], upd)
    x: list[cc.C] = [(0.0, 0.0)] * n
    for k in reversed(range(n)):
        xk = (0.0, 0.0) if y[k] is None else cc.div(y[k], d[k])
        for j in range(k + 1, n):
            if (j, k) in L:
                xk = cc.sub(xk, cc.mul(L[j, k], x[j]))
        x[k] = xk
    re = [0.0] * n
    im = [0.0] * n
    for dof in range(n):
        z = x[pos[dof]]
        re[dof] = s[dof] * z[0]
        im[dof] = s[dof] * z[1]
    return re, im
