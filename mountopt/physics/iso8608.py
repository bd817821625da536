"""ISO 8608 road roughness: spatial and temporal displacement PSDs (the road input).

The spatial power spectral density of the road profile (MODEL.md section 6) is

    G_d(n) = G_d(n0) * (n / n0) ** (-w),   n0 = 0.1 cycle/m,  w = 2,

with the ISO 8608 class means of G_d(n0) in :data:`CLASS_MEANS`. Travelling at
speed V, the temporal frequency is f = n V and the temporal PSD (one-sided)

    G(f) = G_d(f / V) / V   [m^2/Hz].

With the default waviness w = 2, G(f) = G_d(n0) n0^2 V / f^2: the road
*velocity* (2 pi f)^2 G(f) = 4 pi^2 G_d(n0) n0^2 V is white.

The PSD functions use plain arithmetic (``**``, ``*``, ``/``) so that the
speed may be a CasADi ``SX``/``MX`` symbol (a graph input); frequencies, the
road, ``n0`` and ``w`` are always numbers and are validated.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from mountopt.errors import ParameterError

__all__ = [
    "CLASS_MEANS",
    "NAMED_ROADS",
    "N0",
    "road_roughness",
    "spatial_psd",
    "psd",
]

Symbolic = ca.SX | ca.MX
"""A CasADi symbolic expression."""

CLASS_MEANS: dict[str, float] = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}
"""ISO 8608 class means of G_d(n0) at n0 = 0.1 cycle/m [m^3], classes A ... H."""

NAMED_ROADS: dict[str, str] = {"good": "B", "average": "C"}
"""The source paper's roads as ISO 8608 classes: "good" = B, "average" = C."""

N0: float = 0.1
"""ISO 8608 reference spatial frequency [cycle/m]."""


def _is_symbolic(x: Any) -> bool:
    return isinstance(x, (ca.SX, ca.MX))


def _positive_scalar(name: str, value: Any, unit: str) -> float:
    """Return ``value`` as a float, raising ParameterError unless finite and > 0."""
    if isinstance(value, ca.DM) and value.numel() == 1:
        value = float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be a real number > 0 [{unit}]; got {value!r} "
                             f"of type {type(value).__name__}.")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} must be finite and > 0 [{unit}]; got {v!r}.")
    return v


def _positive_array(name: str, value: Any, unit: str) -> np.ndarray:
    """Return ``value`` as a float array, raising ParameterError unless all finite and > 0."""
    if isinstance(value, ca.DM):
        value = np.array(value, dtype=float).squeeze()
    if isinstance(value, bool) or _is_symbolic(value):
        raise ParameterError(f"{name} must be numeric (a float or an array) [{unit}]; "
                             f"got {type(value).__name__}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number or an array of them [{unit}]; "
                             f"got {value!r}.") from None
    if arr.size == 0:
        raise ParameterError(f"{name} must not be empty [{unit}]; got an empty array.")
    bad = ~(np.isfinite(arr) & (arr > 0.0))
    if np.any(bad):
        first = arr.flat[int(np.argmax(bad))]
        raise ParameterError(f"{name} must be finite and > 0 [{unit}]; got {first!r} "
                             f"(at flat index {int(np.argmax(bad))}).")
    return arr


def _speed(speed: Any) -> Any:
    """Validate a numeric speed (> 0 m/s); pass a scalar CasADi symbol through."""
    if _is_symbolic(speed):
        if speed.numel() != 1:
            raise ParameterError(f"speed must be a scalar CasADi expression [m/s]; got shape "
                                 f"{speed.shape}.")
        return speed
    v = _positive_array("speed", speed, "m/s")
    return float(v) if v.ndim == 0 else v


def road_roughness(road: str | float = "C") -> float:
    """Return the roughness coefficient G_d(n0) of a road [m^3].

    Parameters
    ----------
    road : str or float
        ISO 8608 class letter ``"A"`` ... ``"H"`` (case-insensitive), a named road
        (``"good"`` = B, ``"average"`` = C), or a positive number G_d(n0) [m^3].

    Returns
    -------
    float
        G_d(n0) [m^3].

    Raises
    ------
    ParameterError
        For an unknown class or name, or a non-positive number.
    """
    if isinstance(road, str):
        key = road.strip()
        key = NAMED_ROADS.get(key.lower(), key).upper()
        if key not in CLASS_MEANS:
            raise ParameterError(
                f"road must be an ISO 8608 class {'/'.join(CLASS_MEANS)}, one of "
                f"{sorted(NAMED_ROADS)}, or G_d(n0) > 0 [m^3]; got {road!r}.")
        return CLASS_MEANS[key]
    return _positive_scalar("road (G_d(n0))", road, "m^3")


def spatial_psd(n: ArrayLike | Symbolic, road: str | float = "C", n0: float = N0,
                waviness: float = 2.0) -> Any:
    """ISO 8608 spatial displacement PSD G_d(n) = G_d(n0) (n/n0)^(-w) [m^3].

    Parameters
    ----------
    n : float, array_like or casadi.SX/MX
        Spatial frequency [cycle/m], > 0. A CasADi expression is passed through
        unvalidated.
    road : str or float
        Class letter, ``"good"``/``"average"``, or G_d(n0) [m^3] (see
        :func:`road_roughness`).
    n0 : float
        Reference spatial frequency [cycle/m], > 0 (ISO 8608: 0.1).
    waviness : float
        Exponent w [-], > 0 (ISO 8608: 2).

    Returns
    -------
    float, numpy.ndarray or casadi.SX/MX
        G_d(n) [m^3 = m^2/(cycle/m)], same shape as ``n``.
    """
    gd0 = road_roughness(road)
    n0 = _positive_scalar("n0", n0, "cycle/m")
    w = _positive_scalar("waviness", waviness, "-")
    if _is_symbolic(n):
        return gd0 * (n / n0) ** (-w)
    arr = _positive_array("n", n, "cycle/m")
    out = gd0 * (arr / n0) ** (-w)
    return float(out) if out.ndim == 0 else out


def psd(f_hz: ArrayLike, speed: float | ArrayLike | Symbolic, road: str | float = "C",
        n0: float = N0, waviness: float = 2.0) -> Any:
    """Temporal road displacement PSD G(f) = G_d(f/V) / V at speed V [m^2/Hz].

    Parameters
    ----------
    f_hz : float or array_like
        Temporal frequency [Hz], > 0 (always numeric).
    speed : float, array_like or casadi.SX/MX
        Forward speed V [m/s], > 0. A scalar CasADi expression makes the result
        a CasADi expression of it (one graph for every speed).
    road, n0, waviness
        As in :func:`spatial_psd`.

    Returns
    -------
    float, numpy.ndarray or casadi.SX/MX
        One-sided G(f) [m^2/Hz]. Numeric inputs broadcast numpy-style; with a
        symbolic speed the result is a CasADi column vector of ``f_hz.size``
        rows (a scalar expression for a scalar frequency).

    Notes
    -----
    Written as G(f) = G_d(n0) n0^w f^(-w) V^(w-1): the numeric part is
    evaluated in numpy, and only V^(w-1) is symbolic.

    Examples
    --------
    At 20 m/s, 2 Hz is the spatial frequency n0 = 0.1 cycle/m, where class C has
    G_d(n0) = 256e-6 m^3, so G = 256e-6 / 20:

    >>> f"{float(psd(2.0, 20.0, 'C')):.3g}"
    '1.28e-05'
    """
    gd0 = road_roughness(road)
    n0 = _positive_scalar("n0", n0, "cycle/m")
    w = _positive_scalar("waviness", waviness, "-")
    f = _positive_array("f_hz", f_hz, "Hz")
    v = _speed(speed)
    if (not _is_symbolic(v) and np.ndim(v) > 0 and np.size(v) > 1 and f.ndim > 0
            and np.shape(v) != f.shape):
        raise ParameterError(f"speed must be one speed or one per frequency ({f.size}) [m/s]; "
                             f"got {np.size(v)} speeds.")
    coef = gd0 * n0 ** w * f ** (-w)
    vfac = v if w == 2.0 else v ** (w - 1.0)
    if _is_symbolic(v):
        if coef.ndim == 0:
            return float(coef) * vfac
        return ca.DM(coef.ravel()) * vfac
    out = coef * vfac
    return float(out) if np.ndim(out) == 0 else out
