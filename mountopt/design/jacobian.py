"""The constraint Jacobian of a compiled NLP, assembled block by block.

CasADi differentiates g as one output, in one AD mode for all its rows. With a
band peak's hundreds of epigraph rows that is forward mode, one sweep per
design variable, and a one-row constraint such as the ride comfort pays those
ten sweeps over its 240 frequency responses too, although one reverse sweep
gives its gradient. Here the rows are split into two groups, each
differentiated on a Function cut to its rows (:func:`rows_function`), in the
mode CasADi picks for it:

- the rows of the blocks with more than one row (epigraphs, band-peak and
  excursion constraints, the mode band): forward, together, so that blocks
  on the same frequency responses keep sharing them;
- the one-row blocks (sag, comfort, mass, spacing, a shock VDV) and the
  objective: reverse, a sweep per row.

A one-row block on the same frequency responses as a multi-row one (a shock
VDV beside excursion rows) has them evaluated once more in its reverse sweep.
The result equals CasADi's Jacobian of the whole g (tested to 1e-12); the
compiled NLPs use it (:func:`~mountopt.design.compiled.compiled_nlp`
``overrides``). At ``hf_force``'s full size (N = 80, 500 frequencies) it takes
12.6 ms against 18 ms for CasADi's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.physics.maps import map_shared

__all__ = ["RowGroups", "rows_function", "row_groups", "group_jacobians", "point_jacobian",
           "merge_groups", "rows_jacobian", "constraint_jacobian", "points_key"]


def rows_function(nlp: Any, rows: np.ndarray) -> ca.Function:
    """``(x, p) -> (f, g[rows])`` of a plain NLP, holding only what f and those rows need.

    The NLP's Function is inlined and its g (a ``vertcat``) taken apart into the
    expressions it concatenates, so the parts without a selected row, and what
    only they need, are left out.
    """
    fun = nlp.fun
    ng = int(fun.size1_out(1))
    rows = np.asarray(rows, dtype=int)
    if rows.size == ng:
        return fun
    x = ca.MX.sym("x", fun.sparsity_in(0))
    p = ca.MX.sym("p", fun.sparsity_in(1))
    f, g = fun.call([x, p], True, False)
    parts = [g.dep(i) for i in range(g.n_dep())] if g.op() == ca.OP_VERTCAT else [g]
    if any(not q.is_column() or not q.is_dense() for q in parts):
        parts = [g]
    offsets = np.cumsum([0] + [int(q.numel()) for q in parts])
    picked = []
    for part, a, b in zip(parts, offsets[:-1], offsets[1:]):
        inside = rows[(rows >= a) & (rows < b)] - a
        if inside.size == b - a:
            picked.append(part)
        elif inside.size:
            picked.append(part[[int(r) for r in inside]])
    g_out = ca.vertcat(*picked) if picked else ca.MX(0, 1)
    return ca.Function("nlp_rows", [x, p], [f, g_out], ["x", "p"], ["f", "g"])


@dataclass(frozen=True)
class RowGroups:
    """A set of NLP rows split for differentiation.

    Attributes
    ----------
    rows : numpy.ndarray
        The rows (sorted), in the order of the assembled g.
    forward, reverse : numpy.ndarray
        Positions into ``rows`` of the multi-row blocks' rows and of the one-row
        blocks' rows.
    """

    rows: np.ndarray
    forward: np.ndarray
    reverse: np.ndarray


def row_groups(nlp: Any, rows: np.ndarray | None = None) -> RowGroups:
    """Split ``rows`` (default all) by the size of the block each row belongs to."""
    ng = int(nlp.fun.size1_out(1))
    rows = np.arange(ng) if rows is None else np.unique(np.asarray(rows, dtype=int))
    size = np.ones(ng, dtype=int)
    for _owner, sl in nlp.blocks:
        size[sl] = sl.stop - sl.start
    multi = size[rows] > 1
    return RowGroups(rows=rows, forward=np.flatnonzero(multi), reverse=np.flatnonzero(~multi))


def group_jacobians(nlp: Any, groups: RowGroups) -> tuple[ca.Function, ca.Function]:
    """The two Functions of a row split: ``(x, p) -> (g_fwd, dg_fwd/dx)`` for the
    multi-row blocks, and ``(x, p) -> (f, g_rev, df/dx, dg_rev/dx)`` for the
    objective and the one-row blocks.

    The rows of a pointwise band peak (``nlp.points``) are differentiated one grid point
    at a time (:func:`point_jacobian`), the other multi-row blocks forward together."""
    forward = groups.rows[groups.forward]
    inside = {b: np.flatnonzero((forward >= sl.start) & (forward < sl.stop))
              for b, (_owner, sl) in enumerate(nlp.blocks) if b in nlp.points}
    inside = {b: i for b, i in inside.items() if i.size}
    rest = np.setdiff1d(np.arange(forward.size), np.concatenate([np.zeros(0, int),
                                                                 *inside.values()]))
    fwd = rows_function(nlp, forward[rest])
    rev = rows_function(nlp, groups.rows[groups.reverse])
    j_rest = fwd.factory("jacobian_rows_forward", ["x", "p"], ["g", "jac:g:x"])
    j_rev = rev.factory("jacobian_rows_reverse", ["x", "p"], ["f", "g", "jac:f:x", "jac:g:x"])
    if not inside:
        return j_rest, j_rev
    x = ca.MX.sym("x", nlp.fun.sparsity_in(0))
    p = ca.MX.sym("p", nlp.fun.sparsity_in(1))
    g_parts, j_parts, order = [], [], []
    if rest.size:
        g_r, j_r = j_rest(x, p)
        g_parts.append(g_r)
        j_parts.append(j_r)
        order.append(rest)
    for b, pos in inside.items():
        sl = nlp.blocks[b][1]
        g_s, j_s = [], []
        for row, key, rows in nlp.points[b]:        # the block's stretches, in order
            grid = p[nlp.param_slices[key]][rows.start:rows.stop]
            n_p = int(row.numel_in(1))              # p's leading entries (NLP.points)
            g_b, j_b = point_jacobian(row, rows.stop - rows.start)(
                x, p if n_p == p.numel() else p[:n_p], ca.reshape(grid, 1, -1))
            g_s.append(g_b)
            j_s.append(j_b)
        g_b, j_b = ca.vertcat(*g_s), ca.vertcat(*j_s)
        sel = [int(r) for r in forward[pos] - sl.start]
        if sel != list(range(sl.stop - sl.start)):
            g_b, j_b = g_b[sel], j_b[sel, :]
        g_parts.append(g_b)
        j_parts.append(j_b)
        order.append(pos)
    idx = [int(i) for i in np.argsort(np.concatenate(order), kind="stable")]
    g, jac = ca.vertcat(*g_parts), ca.vertcat(*j_parts)
    if idx != list(range(len(idx))):
        g, jac = g[idx], jac[idx, :]
    j_fwd = ca.Function("jacobian_rows_forward", [x, p], [g, jac], ["x", "p"],
                        ["g", "jac_g_x"])
    return j_fwd, j_rev


def point_jacobian(row: ca.Function, n: int) -> ca.Function:
    """``(x, p, grid) -> (e, de/dx)`` of the ``n`` rows ``e_i = row(x, p, grid_i)`` of a
    pointwise band peak: each row's gradient by one reverse sweep through its own grid
    point (a forward sweep per variable through all the points costs several times more:
    ``hf_force``, ten design variables, 500 frequencies), mapped over the grid."""
    one = row.factory("row_jacobian", ["x", "p", "f"], ["e", "jac:e:x"])
    x = ca.MX.sym("x", row.sparsity_in(0))
    p = ca.MX.sym("p", row.sparsity_in(1))
    f = ca.MX.sym("f", 1, n)
    e, jac = map_shared(one, n, [0, 1])(x, p, f)
    nx = int(x.numel())
    # jac is 1 × (n·nx): row i's gradient in columns i·nx .. (i+1)·nx
    return ca.Function("point_jacobian", [x, p, f],
                       [ca.reshape(e, n, 1), ca.reshape(jac, nx, n).T],
                       ["x", "p", "f"], ["e", "jac"])


def merge_groups(groups: RowGroups, g_fwd: Any, j_fwd: Any, g_rev: Any, j_rev: Any
             ) -> tuple[Any, Any]:
    """(g, dg/dx) over ``groups.rows`` from the two groups' parts (MX)."""
    order = np.argsort(np.r_[groups.forward, groups.reverse], kind="stable")
    idx = [int(i) for i in order]
    g = ca.vertcat(g_fwd, g_rev)
    jac = ca.vertcat(j_fwd, j_rev)
    if idx != list(range(len(idx))):
        g, jac = g[idx], jac[idx, :]
    return g, jac


def rows_jacobian(nlp: Any, rows: np.ndarray | None = None, name: str = "nlp_jac_g"
                  ) -> ca.Function:
    """``(x, p) -> (g[rows], d g[rows] / dx)`` of a plain NLP, block by block (default all
    rows: the signature of IPOPT's ``nlp_jac_g``)."""
    groups = row_groups(nlp, rows)
    j_fwd, j_rev = group_jacobians(nlp, groups)
    x = ca.MX.sym("x", nlp.fun.sparsity_in(0))
    p = ca.MX.sym("p", nlp.fun.sparsity_in(1))
    g_fwd, jac_fwd = j_fwd(x, p)
    _f, g_rev, _jf, jac_rev = j_rev(x, p)
    g, jac = merge_groups(groups, g_fwd, jac_fwd, g_rev, jac_rev)
    return ca.Function(name, [x, p], [g, jac], ["x", "p"], ["g", "jac_g_x"])


def constraint_jacobian(nlp: Any) -> ca.Function:
    """``nlp_jac_g(x, p) -> (g, jac_g_x)`` of a plain NLP, block by block (kept on ``nlp``)."""
    if getattr(nlp, "jac_g", None) is None:
        nlp.jac_g = rows_jacobian(nlp)
    return nlp.jac_g


def points_key(nlp: Any) -> bytes:
    """What :func:`constraint_jacobian` takes from ``nlp`` besides its Function: the
    pointwise rows (each stretch's row Function serialised, its rows and grid), for the key
    of a compiled library (:func:`~mountopt.design.compiled.compiled_nlp`)."""
    parts, stream = [], ca.StringSerializer()
    for b in sorted(nlp.points):
        for row, key, rows in nlp.points[b]:
            parts.append(f"{b}:{key}:{rows.start}:{rows.stop}".encode())
            stream.pack(row)
    if not parts:
        return b""
    # one stream: the model's Function, which every stretch's row calls, serialised once
    # (twelve order-force segments: 0.45 MB instead of 3.8 MB, a fifth of the time)
    return b"\0".join([*parts, stream.encode().encode()])
