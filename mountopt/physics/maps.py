"""A Function mapped over columns with some inputs shared by every column.

CasADi's ``Function.map(name, "serial", n, reduce_in, reduce_out)`` wraps the mapped
Function in an MX Function that copies each shared input into n columns first
(``repmat``) on every call. With the frame's ω-independent numbers (the mode shapes
at the attachments, their products and the outputs' coefficients of η: 546 for the
beam preset's 12 modes), p (92), V and u shared by 1000 frequencies, that copy wrote
0.64 M numbers per call, about a sixth of the compiled evaluation.
:func:`map_shared` uses the map that reads a shared input in place
(``Function.map(n, reduce_in, reduce_out)``, CasADi's MapSum): the same evaluation of
each column, so the same numbers.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca

__all__ = ["map_shared"]


def map_shared(fn: ca.Function, n: int, shared: Sequence[int]) -> ca.Function:
    """``fn`` mapped serially over ``n`` columns, the inputs ``shared`` (indices) the same
    for every column (given once, n×1 as for ``fn``), the others and every output one
    column per map entry."""
    shared = set(shared)
    if not shared <= set(range(fn.n_in())):
        raise ValueError(f"map_shared: {fn.name()} has {fn.n_in()} inputs; shared must be "
                         f"indices of them, got {sorted(shared)}.")
    return fn.map(n, [i in shared for i in range(fn.n_in())], [False] * fn.n_out())
