"""A CasADi Function evaluated on numpy arrays without DM conversions.

``Function.call`` returns DM objects; turning a DM into a numpy array goes through
a Python list of its entries (``DM.full``), which costs about 0.1 µs per entry: for
the frequency response over 1000 frequencies (64 to 88 output rows) that is as much
as the evaluation itself. :func:`call_numeric` hands the Function numpy memory
instead (``Function.buffer``, CasADi ≥ 3.6): the inputs are read and the outputs
written in place, column-major as CasADi stores them. The numbers are the same
(the same compiled or interpreted evaluation).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

__all__ = ["call_numeric"]


def call_numeric(fn: ca.Function, args: Sequence[Any]) -> list[np.ndarray]:
    """``fn(*args)`` as numpy arrays, one (rows × columns) array per output.

    Parameters
    ----------
    fn : casadi.Function
        With dense inputs and outputs (else evaluated by ``fn.call``, converted).
    args : sequence
        One value per input: a number or an array that broadcasts to the input's shape.

    Returns
    -------
    list of numpy.ndarray
        The outputs, each of the shape of the Function's output (a read-write array).
    """
    if len(args) != fn.n_in():
        raise ValueError(f"call_numeric: {fn.name()} takes {fn.n_in()} inputs; "
                         f"got {len(args)}.")
    dense = (all(fn.sparsity_in(i).is_dense() for i in range(fn.n_in()))
             and all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out())))
    if not dense:
        return [np.array(o.full()) for o in fn.call([ca.DM(a) for a in args])]
    # column-major memory of an (r × c) array is the C-order memory of its (c × r) transpose
    inputs = [np.ascontiguousarray(_shaped(a, fn.size_in(i)).T) for i, a in enumerate(args)]
    outputs = [np.empty(fn.size_out(i)[::-1]) for i in range(fn.n_out())]
    buf, evaluate = fn.buffer()
    for i, a in enumerate(inputs):
        buf.set_arg(i, memoryview(a))
    for i, r in enumerate(outputs):
        buf.set_res(i, memoryview(r))
    evaluate()
    return [r.T for r in outputs]


def _shaped(a: Any, shape: tuple[int, int]) -> np.ndarray:
    """``a`` as an array of ``shape``: a vector of as many entries as a row or column
    input fills it (as CasADi reads a 1-D array), anything else is broadcast."""
    x = np.asarray(a, dtype=float)
    if x.ndim == 1 and x.size == shape[0] * shape[1] and 1 in shape:
        return x.reshape(shape)
    return np.broadcast_to(x, shape)
