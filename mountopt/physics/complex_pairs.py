"""Complex arithmetic on (re, im) pairs that works on floats, numpy arrays and CasADi.

CasADi has no complex type, so every complex quantity of the model is carried
as a pair ``(re, im)`` of real expressions. The same functions evaluate plain
floats or numpy arrays (handy for checks by hand) and build SX/MX graphs.
Branches are the principal ones; the functions that feed the mount elements
(:func:`expm1`, :func:`asinh`) are written to keep full relative precision for
small arguments, where the naive formulas cancel.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

__all__ = ["C", "const", "is_zero", "add", "sub", "mul", "scale", "div", "inv", "neg", "abs2",
           "sqrt", "exp", "expm1", "log", "asinh", "to_complex"]

C = tuple  # (re, im)


def _is_casadi(*xs: Any) -> bool:
    return any(isinstance(x, (ca.SX, ca.MX, ca.DM)) for x in xs)


def _lib(*xs: Any) -> Any:
    return ca if _is_casadi(*xs) else np


def const(z: complex) -> C:
    """A complex number as a pair of floats."""
    z = complex(z)
    return (z.real, z.imag)


def is_zero(z: C) -> bool:
    """Whether a pair is a structural zero (both parts the number 0, not an expression)."""
    return all(isinstance(v, (int, float)) and v == 0 for v in z)


def to_complex(z: C) -> Any:
    """Back to numpy complex (numeric pairs only)."""
    return np.asarray(z[0], dtype=float) + 1j * np.asarray(z[1], dtype=float)


def add(a: C, b: C) -> C:
    return (a[0] + b[0], a[1] + b[1])


def sub(a: C, b: C) -> C:
    return (a[0] - b[0], a[1] - b[1])


def neg(a: C) -> C:
    return (-a[0], -a[1])


def mul(a: C, b: C) -> C:
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def scale(s: Any, a: C) -> C:
    """Real scalar times complex."""
    return (s * a[0], s * a[1])


def abs2(a: C) -> Any:
    """|a|²."""
    return a[0] * a[0] + a[1] * a[1]


def inv(a: C) -> C:
    d = abs2(a)
    return (a[0] / d, -a[1] / d)


def div(a: C, b: C) -> C:
    d = abs2(b)
    return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)


def sqrt(a: C) -> C:
    """Principal square root (Re >= 0), by the half angle."""
    lib = _lib(*a)
    r = lib.sqrt(lib.sqrt(abs2(a)))
    half = 0.5 * (lib.atan2 if lib is ca else np.arctan2)(a[1], a[0])
    return (r * lib.cos(half), r * lib.sin(half))


def exp(a: C) -> C:
    lib = _lib(*a)
    m = lib.exp(a[0])
    return (m * lib.cos(a[1]), m * lib.sin(a[1]))


def expm1(a: C) -> C:
    """exp(a) − 1 without cancellation for small |a|.

    Re = expm1(x)·cos y − 2 sin²(y/2), Im = exp(x)·sin y.
    """
    lib = _lib(*a)
    x, y = a
    s = lib.sin(0.5 * y)
    return (lib.expm1(x) * lib.cos(y) - 2.0 * s * s, lib.exp(x) * lib.sin(y))


def log(a: C) -> C:
    """Principal logarithm."""
    lib = _lib(*a)
    return (0.5 * lib.log(abs2(a)), (lib.atan2 if lib is ca else np.arctan2)(a[1], a[0]))


def asinh(a: C) -> C:
    """Principal inverse hyperbolic sine, accurate for small |a|.

    asinh(z) = log1p(z + z²/(1 + sqrt(1 + z²))); the log1p of a complex
    argument w is (½·log1p(2 Re w + |w|²), atan2(Im w, 1 + Re w)).
    """
    lib = _lib(*a)
    z2 = mul(a, a)
    s = sqrt((1.0 + z2[0], z2[1]))
    w = add(a, div(z2, (1.0 + s[0], s[1])))
    re = 0.5 * lib.log1p(2.0 * w[0] + abs2(w))
    im = (lib.atan2 if lib is ca else np.arctan2)(w[1], 1.0 + w[0])
    return (re, im)
