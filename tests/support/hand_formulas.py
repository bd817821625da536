"""Reference formulas written from MODEL.md for the tests, sharing no code with mountopt.

The tests that check a number of the package against an independent route (issue 28)
take the standard's formulas from here, once: the ISO 2631-1 weighting W_k (MODEL.md
section 6, complex, magnitude and phase), the ISO 8608 road PSD (section 6), the WLF
shift (section 11), and the Wk-weighted RMS acceleration on a road from the oracle's
response (tests/support/oracle.py).
"""

from __future__ import annotations

import math

import numpy as np
import oracle

T_REF, C1, C2 = 296.15, 6.2, 145.0
"""The preset's WLF constants (MODEL.md section 11) [K, -, K]."""
CLASS_C = 256e-6
"""ISO 8608 class C ("average" road) mean G_d(n0) [m³]."""


def wk(f_hz):
    """W_k(i2πf) of ISO 2631-1 with its band limiting (MODEL.md section 6), complex [-]."""
    p = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    h_h = 1 / (1 + math.sqrt(2) * w1 / p + (w1 / p) ** 2)
    h_l = 1 / (1 + math.sqrt(2) * p / w2 + (p / w2) ** 2)
    h_t = (1 + p / w3) / (1 + p / (0.63 * w4) + (p / w4) ** 2)
    h_s = ((1 + p / (0.91 * w5) + (p / w5) ** 2) / (1 + p / (0.91 * w6) + (p / w6) ** 2)
           * (w5 / w6) ** 2)
    return h_h * h_l * h_t * h_s


def wlf(T):
    """a_T = 10^(−C1 (T − T_ref)/(C2 + T − T_ref)) at T [K] with the preset's constants."""
    dT = T - T_REF
    return 10.0 ** (-C1 * dT / (C2 + dT))


def road_psd(f_hz, speed, G0=CLASS_C):
    """ISO 8608 temporal PSD G(f) = G_d(f/V)/V, G_d(n) = G0 (n/0.1)^−2 [m²/Hz]."""
    return G0 * (np.asarray(f_hz, dtype=float) / speed / 0.1) ** -2.0 / speed


def ride_comfort(vehicle, speed=20.0, G0=CLASS_C, n=800):
    """a_w [m/s²] of the sprung mass's bounce on an ISO 8608 road, Wk-weighted, 0.5–80 Hz:
    sqrt(∫ |W_k|² |ω² Y/Y_road|² G df) from the oracle's rod (trapezoid on n log points)."""
    f = np.geomspace(0.5, 80.0, n)
    x = oracle.response(vehicle, f, speed, "road", "rod")["x"][:, 0]
    integrand = np.abs(wk(f) * (2 * np.pi * f) ** 2 * x) ** 2 * road_psd(f, speed, G0)
    return math.sqrt(np.trapezoid(integrand, f))
