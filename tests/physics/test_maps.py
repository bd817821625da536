"""map_shared: the mapped Function equals the Function evaluated column by column.

The reference is a Python loop over the columns calling the unmapped Function, the
shared inputs passed to every call; the gradient of a sum over the columns with respect
to a shared input is the sum of the columns' gradients (each from the unmapped
Function's own Jacobian).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mountopt.physics.maps import map_shared


def _function():
    x = ca.SX.sym("x")
    s = ca.SX.sym("s", 3)
    y = ca.SX.sym("y", 2)
    return ca.Function("g", [s, x, y],
                       [ca.sin(x * s[0]) + s[1] * y[0], ca.vertcat(x * y[1], s[2] ** 2 * x)],
                       ["s", "x", "y"], ["a", "b"])


def test_columns_equal_the_unmapped_function_with_the_shared_input_given_once():
    g = _function()
    n = 5
    rng = np.random.default_rng(7)
    s, x, y = rng.normal(size=3), rng.normal(size=(1, n)), rng.normal(size=(2, n))
    a, b = map_shared(g, n, [0])(s, x, y)
    for k in range(n):
        ak, bk = g(s, x[0, k], y[:, k])
        assert float(a[0, k]) == float(ak)
        np.testing.assert_array_equal(np.array(b[:, k]).ravel(), np.array(bk).ravel())


def test_gradient_in_a_shared_input_is_the_sum_over_the_columns():
    g = _function()
    n = 4
    rng = np.random.default_rng(8)
    x, y = rng.normal(size=(1, n)), rng.normal(size=(2, n))
    s0 = rng.normal(size=3)
    s = ca.MX.sym("s", 3)
    a, b = map_shared(g, n, [0])(s, ca.DM(x), ca.DM(y))
    J = ca.sum2(a) + ca.sum2(ca.sum1(b))
    grad = np.array(ca.Function("grad", [s], [ca.gradient(J, s)])(s0)).ravel()
    sx, xx, yx = ca.SX.sym("s", 3), ca.SX.sym("x"), ca.SX.sym("y", 2)
    one = g(sx, xx, yx)
    column_gradient = ca.Function("column_gradient", [sx, xx, yx],
                                  [ca.gradient(one[0] + ca.sum1(one[1]), sx)])
    expected = sum(np.array(column_gradient(s0, x[0, k], y[:, k])).ravel() for k in range(n))
    np.testing.assert_allclose(grad, expected, rtol=1e-14, atol=1e-14)


def test_shared_indices_outside_the_inputs_are_refused():
    with pytest.raises(ValueError, match="has 3 inputs; shared must be indices"):
        map_shared(_function(), 3, [0, 3])
