"""call_numeric: a Function evaluated on numpy memory gives Function.call's numbers.

The reference is CasADi's own ``Function.call`` with DM arguments, converted entry by
entry (``DM.full``): the buffer route must reproduce it exactly, in the right
(column-major) layout, for matrix, row and column inputs, broadcast scalars, and a
sparse output (the fallback).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mountopt.physics.model import PlanarModel
from mountopt.physics.numeric_call import call_numeric
from mountopt.vehicle import paper_2025


def _reference(fn, args):
    return [np.array(o.full()) for o in fn.call([ca.DM(np.atleast_1d(a)) if np.ndim(a) < 2
                                                 else ca.DM(a) for a in args])]


def test_matrix_row_and_column_inputs_and_outputs_in_their_layout():
    A = ca.SX.sym("A", 3, 4)
    r = ca.SX.sym("r", 1, 4)
    c = ca.SX.sym("c", 3)
    s = ca.SX.sym("s")
    fn = ca.Function("f", [A, r, c, s],
                     [ca.mtimes(A, r.T) * s, A * ca.repmat(r, 3, 1) + ca.repmat(c, 1, 4),
                      ca.sin(A).T])
    rng = np.random.default_rng(3)
    args = [rng.normal(size=(3, 4)), rng.normal(size=4), rng.normal(size=3), 2.5]
    got = call_numeric(fn, args)
    ref = _reference(fn, [args[0], args[1][None, :], args[2], args[3]])
    assert [g.shape for g in got] == [(3, 1), (3, 4), (4, 3)]
    for g, e in zip(got, ref):
        np.testing.assert_array_equal(g, e)


def test_a_broadcast_scalar_and_a_sparse_output_fall_back_to_the_same_numbers():
    x = ca.SX.sym("x", 2, 3)
    sparse = ca.SX(3, 3)
    sparse[0, 2] = x[1, 1] ** 2
    fn = ca.Function("g", [x], [sparse, x + 1])
    got = call_numeric(fn, [0.5])
    np.testing.assert_array_equal(got[0], [[0, 0, 0.25], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_array_equal(got[1], np.full((2, 3), 1.5))
    with pytest.raises(ValueError, match="takes 1 inputs; got 2"):
        call_numeric(fn, [1.0, 2.0])


def test_frequency_response_equals_the_dm_route_of_the_same_function():
    model = PlanarModel(paper_2025(), "chain", 8)
    f = np.array([0.5, 12.0, 900.0, 4100.0])
    fun = model.frf(f.size)
    ref = dict(zip(model.frf_1.name_out(),
                   (np.array(o.full()) for o in fun.call([model.p0, f[None, :], 30.0,
                                                          [1.0, 0, 0, 0]]))))
    res = model.frequency_response(f)
    np.testing.assert_array_equal(res.transmitted_force, ref["FT_re"].T + 1j * ref["FT_im"].T)
    np.testing.assert_array_equal(res.responses["theta"],
                                  ref["X_re"][1] + 1j * ref["X_im"][1])
