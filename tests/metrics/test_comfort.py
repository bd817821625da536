"""Tests of mountopt.metrics.comfort: ISO 2631-1 weightings, quadrature, RMS, CasADi path.

ISO 2631-1:1997 Table 3 weighting factors (x 1000) at the one-third-octave
bands 0.5 ... 80 Hz, Wk (vertical) and Wd (horizontal), as transcribed in a
public ISO 2631 analysis script; the Wk factors agree with the MODEL.md spot
values (0.48 at 1 Hz, 1.05 at 6.3 Hz, 0.77 at 16 Hz).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from iso2631_tables import ANNEX_C, NOMINAL, TABLE3_WD, TABLE3_WK
from scipy import linalg, signal

from mountopt import comfort, road
from mountopt.errors import ParameterError

# Band n has the exact mid-band frequency 10^(n/10) Hz: n = -3 (0.5 Hz) ... 19 (80 Hz).
BANDS = np.arange(-3, 20)


# ---------------------------------------------------------------- weightings


@pytest.mark.parametrize("name, table", [("Wk", TABLE3_WK), ("Wd", TABLE3_WD)])
def test_weighting_against_iso_2631_table_3(name, table):
    f = 10.0 ** (BANDS / 10.0)
    assert np.allclose(f, NOMINAL, rtol=0.03)           # the nominal labels
    db = 20.0 * np.log10(np.abs(comfort.weighting(name, f)) / (np.array(table) / 1000.0))
    tol = np.full(f.size, 0.2)                          # dB; the standard allows ±1 dB
    if name == "Wd":
        # The transcribed Table 3 gives 212 at 10 Hz; the filter (and the 1/f trend of the
        # neighbouring entries, 253 at 8 Hz, 161 at 12.5 Hz) gives 202: 0.43 dB.
        tol[NOMINAL.index(10)] = 0.5
    assert np.all(np.abs(db) < tol), dict(zip(NOMINAL, np.round(db, 3), strict=True))


def test_wk_spot_values_of_model_md():
    w = np.abs(comfort.weighting("Wk", [1.0, 6.3, 16.0]))
    assert w == pytest.approx([0.48, 1.05, 0.77], abs=0.006)


def test_weighting_limits_and_structure():
    # band limiting: both weightings vanish far outside 0.4 ... 100 Hz
    for name in ("Wk", "Wd"):
        lo, hi = np.abs(comfort.weighting(name, [1e-3, 1e4]))
        assert lo < 1e-4 and hi < 1e-3
    # Wd is an acceleration weighting below 2 Hz and a velocity weighting above:
    # |Wd| f tends to f4 = 2 Hz (times the low-pass 100 Hz roll-off, ~1 at 20 Hz)
    assert abs(comfort.weighting("Wd", 20.0)) * 20.0 == pytest.approx(2.0, rel=0.02)
    # complex output, case-insensitive names, scalar in scalar out
    assert isinstance(comfort.weighting("wk", 4.0), complex)
    assert comfort.weighting("wk", 4.0) == comfort.weighting("Wk", 4.0)
    # MODEL.md formula written out independently at one frequency
    p = 2j * np.pi * 5.0
    w = [2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35)]
    h = (1 / (1 + math.sqrt(2) * w[0] / p + (w[0] / p) ** 2)
         / (1 + math.sqrt(2) * p / w[1] + (p / w[1]) ** 2)
         * (1 + p / w[2]) / (1 + p / (0.63 * w[3]) + (p / w[3]) ** 2)
         * (1 + p / (0.91 * w[4]) + (p / w[4]) ** 2) / (1 + p / (0.91 * w[5]) + (p / w[5]) ** 2)
         * (w[4] / w[5]) ** 2)
    assert comfort.weighting("Wk", 5.0) == pytest.approx(h, rel=1e-14)


# ---------------------------------------------------------------- quadrature


def _power_law_errors(grid, ns, a, method, lo=0.5, hi=80.0):
    exact = (hi ** (a + 1) - lo ** (a + 1)) / (a + 1)
    return np.array([abs(comfort.quadrature_weights(grid(lo, hi, n), method)
                         @ grid(lo, hi, n) ** a - exact) / exact for n in ns])


def _order(errors, ns):
    """Observed order: slope of log(error) against log(points), least squares."""
    return -np.polyfit(np.log(ns), np.log(errors), 1)[0]


@pytest.mark.parametrize("a", [-2.0, -3.5, 1.5])
def test_quadrature_order_on_log_grids_power_law(a):
    ns = np.array([40, 80, 160, 320])
    lin = _power_law_errors(np.geomspace, ns, a, "linear")
    quad = _power_law_errors(np.geomspace, ns, a, "quadratic")
    assert 1.95 < _order(lin, ns) < 2.05
    assert 3.9 < _order(quad, ns) < 4.1
    assert quad[-1] < 1e-7 and lin[-1] < 1e-3


def test_quadrature_order_on_linear_grid():
    ns = np.array([640, 1280, 2560])
    lin = _power_law_errors(np.linspace, ns, -2.0, "linear")
    quad = _power_law_errors(np.linspace, ns, -2.0, "quadratic")
    assert 1.9 < _order(lin, ns) < 2.1
    assert _order(quad, ns) > 3.5
    assert quad[-1] < 1e-6


def _lorentzian(f, f0=10.0, gamma=0.3):
    return gamma / ((f - f0) ** 2 + gamma ** 2)


def _lorentzian_integral(lo, hi, f0=10.0, gamma=0.3):
    return math.atan((hi - f0) / gamma) - math.atan((lo - f0) / gamma)


def test_quadrature_order_lorentzian_peak():
    """A resonance peak (half-power width 0.6 Hz at 10 Hz), cut by the interval ends."""
    lo, hi = 9.7, 10.9
    exact = _lorentzian_integral(lo, hi)
    ns = np.array([20, 40, 80, 160, 320, 640])
    orders = {}
    for method in ("linear", "quadratic"):
        err = np.array([abs(comfort.quadrature_weights(np.geomspace(lo, hi, n), method)
                            @ _lorentzian(np.geomspace(lo, hi, n)) - exact) / exact
                        for n in ns])
        # the same band inside a wide log grid whose points miss the band edges
        err_band = np.array([
            abs(comfort.band_weights(np.geomspace(1.0, 100.0, 20 * n), (lo, hi), method)
                @ _lorentzian(np.geomspace(1.0, 100.0, 20 * n)) - exact) / exact
            for n in ns])
        orders[method] = (_order(err, ns), _order(err_band, ns))
    assert 1.9 < orders["linear"][0] < 2.1 and 1.9 < orders["linear"][1] < 2.1
    assert orders["quadratic"][0] > 3.5 and orders["quadratic"][1] > 3.5


def test_resolved_lorentzian_over_the_iso_band():
    f = np.geomspace(0.5, 80.0, 400)        # ~18 points per half-power bandwidth
    exact = _lorentzian_integral(0.5, 80.0)
    for method, tol in (("quadratic", 1e-6), ("linear", 1e-5)):
        got = comfort.quadrature_weights(f, method) @ _lorentzian(f)
        assert got == pytest.approx(exact, rel=tol)


def test_quadrature_exactness_on_arbitrary_grids():
    rng = np.random.default_rng(7)
    u = np.sort(np.concatenate([[0.0, 3.0], rng.uniform(0.0, 3.0, 40)]))
    f = np.exp(u)                           # an irregular grid, 1 ... e^3 Hz
    # S(f) f polynomial in ln f: exact to rounding
    lin = comfort.quadrature_weights(f, "linear")
    quad = comfort.quadrature_weights(f, "quadratic")
    assert lin @ ((2.0 + 5.0 * u) / f) == pytest.approx(2 * 3 + 2.5 * 9, rel=1e-13)
    assert quad @ ((2.0 + 5.0 * u - 3.0 * u ** 2) / f) == pytest.approx(6 + 22.5 - 27,
                                                                         rel=1e-12)
    # on a uniform grid in ln f the quadratic rule is also exact for cubics
    fu = np.geomspace(1.0, math.e ** 3, 17)
    uu = np.log(fu)
    assert (comfort.quadrature_weights(fu) @ (uu ** 3 / fu)) == pytest.approx(81 / 4, rel=1e-13)
    # positive weights on log- and linear-spaced grids
    for grid in (np.geomspace(0.5, 80, 50), np.linspace(0.5, 80, 50), np.geomspace(1, 2, 3)):
        assert np.all(comfort.quadrature_weights(grid) > 0)
    # two points: the trapezoid in ln f
    two = comfort.quadrature_weights([1.0, 4.0])
    assert two == pytest.approx([0.5 * math.log(4.0), 2.0 * math.log(4.0)], rel=1e-14)


# ---------------------------------------------------------------- bands and RMS


def test_band_split_invariance():
    f = np.geomspace(0.1, 200.0, 300)
    s = 3e-3 / f ** 1.3 + 0.2 * _lorentzian(f, 4.2, 0.4)
    for method in ("quadratic", "linear"):
        whole = comfort.rms(s, f, band=(0.5, 80.0), method=method)
        for cuts in ([7.3], [f[137]], [1.1, 9.99, 33.3]):
            edges = [0.5, *cuts, 80.0]
            parts = [comfort.rms(s, f, band=(a, b), method=method) ** 2
                     for a, b in zip(edges[:-1], edges[1:], strict=True)]
            assert math.sqrt(sum(parts)) == pytest.approx(whole, rel=1e-13)
        # the band equal to the grid is the plain quadrature
        assert np.allclose(comfort.band_weights(f, (f[0], f[-1]), method),
                           comfort.quadrature_weights(f, method), rtol=1e-13, atol=0)
        assert comfort.rms(s, f, method=method) == pytest.approx(
            math.sqrt(comfort.quadrature_weights(f, method) @ s), rel=1e-14)


def test_rms_of_a_flat_spectrum():
    f = np.geomspace(0.2, 150.0, 500)
    # S = 2e-4 (m/s^2)^2/Hz over 0.5 ... 80 Hz: RMS = sqrt(2e-4 * 79.5)
    assert comfort.rms(np.full(f.size, 2e-4), f, band=(0.5, 80.0)) == pytest.approx(
        math.sqrt(2e-4 * 79.5), rel=1e-9)


def test_response_psd():
    h = np.array([1 + 2j, -3j, 0.5])
    g = np.array([2.0, 1.0, 4.0])
    assert np.allclose(comfort.response_psd(h, g), [10.0, 9.0, 1.0], rtol=1e-15)
    assert np.allclose(comfort.response_psd_pair(h.real, h.imag, g), [10.0, 9.0, 1.0])


# ---------------------------------------------------------------- quarter car


MS, MU, KS, CS, KT = 260.0, 38.0, 18e3, 1.2e3, 1.8e5     # kg, kg, N/m, N s/m, N/m


def _quarter_car_acc_frf(f):
    """Sprung-mass acceleration per unit road displacement [m/s^2 / m]."""
    s = 2j * np.pi * f
    zs = np.empty(f.size, dtype=complex)
    for i, si in enumerate(s):
        k = np.array([[MS * si ** 2 + CS * si + KS, -(CS * si + KS)],
                      [-(CS * si + KS), MU * si ** 2 + CS * si + KS + KT]])
        zs[i] = np.linalg.solve(k, np.array([0.0, KT]))[0]
    return s ** 2 * zs


def _quarter_car_state_space():
    """x = [zs - zu, zs', zu - zr, zu'], input road velocity, output zs''."""
    a = np.array([[0.0, 1.0, 0.0, -1.0],
                  [-KS / MS, -CS / MS, 0.0, CS / MS],
                  [0.0, 0.0, 0.0, 1.0],
                  [KS / MU, CS / MU, -KT / MU, -CS / MU]])
    b = np.array([[0.0], [0.0], [-1.0], [0.0]])
    c = a[1:2, :].copy()                     # zs'' = row 2 of A (no feedthrough)
    return a, b, c


def _wk_state_space():
    """Wk (MODEL.md section 6) as a cascade of second-order sections, state space."""
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    sections = [([1.0, 0.0, 0.0], [1.0, math.sqrt(2) * w1, w1 ** 2]),
                ([w2 ** 2], [1.0, math.sqrt(2) * w2, w2 ** 2]),
                ([w4 ** 2 / w3, w4 ** 2], [1.0, w4 / 0.63, w4 ** 2]),
                ([1.0, w5 / 0.91, w5 ** 2], [1.0, w6 / 0.91, w6 ** 2])]
    a = np.zeros((0, 0))
    b = np.zeros((0, 1))
    c = np.zeros((1, 0))
    d = np.ones((1, 1))
    for num, den in sections:
        ai, bi, ci, di = signal.tf2ss(num, den)
        # series: new section driven by the output (c x + d u) of the chain so far
        a = np.block([[a, np.zeros((a.shape[0], ai.shape[0]))], [bi @ c, ai]])
        b = np.vstack([b, bi @ d])
        c = np.hstack([di @ c, ci])
        d = di @ d
    return a, b, c, d


def _lyapunov_variance(a, b, c, q):
    """Stationary variance of y = c x for x' = a x + b w, E[w(t) w(t+τ)] = q δ(τ)."""
    p = linalg.solve_continuous_lyapunov(a, -q * b @ b.T)
    return (c @ p @ c.T).item()


def test_quarter_car_rms_against_lyapunov():
    v = 20.0
    f = np.geomspace(1e-3, 1e4, 700)      # 100 points per decade
    g = road.psd(f, v, "C")
    acc = _quarter_car_acc_frf(f)
    numeric = comfort.rms(comfort.response_psd(acc, g), f)
    # ISO 8608 with w = 2: road velocity is white, one-sided PSD 4π² G_d(n0) n0² V
    # [(m/s)^2/Hz], i.e. a two-sided white noise of intensity q = half of it.
    gv = 4 * np.pi ** 2 * 256e-6 * 0.1 ** 2 * v
    a, b, c = _quarter_car_state_space()
    reference = math.sqrt(_lyapunov_variance(a, b, c, gv / 2))
    # measured: 5e-11, the truncation of the grid at 1 mHz and 10 kHz
    assert numeric == pytest.approx(reference, rel=1e-9)
    # the same through the pair helper with unit weighting over the whole grid
    pair = comfort.rms_from_pair(acc.real, acc.imag, g, comfort.quadrature_weights(f))
    assert pair == pytest.approx(numeric, rel=1e-14)
    # the trapezoid rule too: a smooth integrand decaying at both ends of the
    # grid in ln f makes both rules converge faster than algebraically
    assert comfort.rms(comfort.response_psd(acc, g), f, method="linear") == pytest.approx(
        reference, rel=1e-9)


def test_quarter_car_wk_weighted_rms_against_lyapunov():
    v = 20.0
    f = np.geomspace(1e-3, 1e4, 700)
    g = road.psd(f, v, "C")
    acc = _quarter_car_acc_frf(f)
    numeric = comfort.weighted_rms_acceleration(acc, f, g, "Wk", band=None)
    aq, bq, cq = _quarter_car_state_space()
    aw, bw, cw, dw = _wk_state_space()
    assert np.allclose(dw, 0.0)                # Wk is strictly proper
    a = np.block([[aq, np.zeros((4, aw.shape[0]))], [bw @ cq, aw]])
    b = np.vstack([bq, np.zeros((aw.shape[0], 1))])
    c = np.hstack([dw @ cq, cw])
    gv = 4 * np.pi ** 2 * 256e-6 * 0.1 ** 2 * v
    reference = math.sqrt(_lyapunov_variance(a, b, c, gv / 2))
    assert numeric == pytest.approx(reference, rel=1e-10)      # measured: 1e-13
    # the ISO band 0.5 ... 80 Hz drops a little of the weighted power, not much
    iso = comfort.weighted_rms_acceleration(acc, f, g)
    assert 0.99 * reference < iso < reference
    assert "uncomfortable" in comfort.comfort_label(iso)


# ---------------------------------------------------------------- CasADi path


@pytest.mark.parametrize("sym", [ca.SX, ca.MX])
def test_symbolic_speed_and_frf_match_numeric(sym):
    f = np.geomspace(0.3, 120.0, 250)
    acc = _quarter_car_acc_frf(f)
    v = sym.sym("V")
    expr = comfort.weighted_rms_from_pair(acc.real, acc.imag, f, road.psd(f, v, "C"))
    fun = ca.Function("a_w", [v], [expr, ca.jacobian(expr, v)])
    for speed in (10.0, 33.0):
        value, grad = (float(x) for x in fun(speed))
        numeric = comfort.weighted_rms_acceleration(acc, f, road.psd(f, speed, "C"))
        assert value == pytest.approx(numeric, rel=1e-13)
        # waviness 2: G ∝ V, so a_w ∝ sqrt(V) and d a_w / dV = a_w / (2 V)
        assert grad == pytest.approx(numeric / (2 * speed), rel=1e-12)
    # a symbolic FRF given as row vectors (the layout of a mapped Function's output)
    re, im = sym.sym("re", 1, f.size), sym.sym("im", 1, f.size)
    w = comfort.weighted_rms_weights(f, "Wd", band=(1.0, 80.0))
    fun2 = ca.Function("a", [re, im, v], [comfort.rms_from_pair(re, im, road.psd(f, v), w)])
    value = float(fun2(acc.real[None, :], acc.imag[None, :], 25.0))
    numeric = comfort.weighted_rms_acceleration(acc, f, road.psd(f, 25.0), "Wd", (1.0, 80.0))
    assert value == pytest.approx(numeric, rel=1e-13)
    # rms of a symbolic PSD
    s = sym.sym("S", f.size)
    fun3 = ca.Function("r", [s], [comfort.rms(s, f, band=(0.5, 80.0))])
    psd_values = comfort.response_psd(acc, road.psd(f, 25.0))
    assert float(fun3(psd_values)) == pytest.approx(
        comfort.rms(psd_values, f, band=(0.5, 80.0)), rel=1e-13)


# ---------------------------------------------------------------- comfort label



@pytest.mark.parametrize("a_w", [0.0, 0.2, 0.3149, 0.315, 0.4, 0.5, 0.55, 0.63, 0.7, 0.8,
                                 0.9, 0.99, 1.0, 1.2, 1.25, 1.4, 1.6, 1.9, 2.0, 2.2, 2.49,
                                 2.5, 3.0, 40.0])
def test_comfort_label_names_every_annex_c_range_that_holds_it(a_w):
    label = comfort.comfort_label(a_w)
    holding = [adv for lo, hi, adv in ANNEX_C if lo <= a_w < hi]
    assert holding, a_w
    parts = [p.removesuffix("uncomfortable").strip() for p in label.split(" or ")]
    assert parts == holding, (a_w, label)


@pytest.mark.parametrize("a_w, label", [
    (0.2, "not uncomfortable"), (0.55, "a little or fairly uncomfortable"),
    (0.9, "fairly uncomfortable or uncomfortable"), (1.0, "uncomfortable"),
    (1.4, "uncomfortable or very uncomfortable"), (2.2, "very or extremely uncomfortable"),
    (3.0, "extremely uncomfortable"),
])
def test_comfort_label_text(a_w, label):
    assert comfort.comfort_label(a_w) == label


# ---------------------------------------------------------------- errors


GRID = np.geomspace(0.5, 80.0, 100)


@pytest.mark.parametrize("call, name", [
    (lambda: comfort.weighting("Wx", 1.0), "weighting name"),
    (lambda: comfort.weighting(None, 1.0), "weighting name"),
    (lambda: comfort.weighting("Wk", 0.0), "f_hz"),
    (lambda: comfort.weighting("Wk", [1.0, math.nan]), "f_hz"),
    (lambda: comfort.quadrature_weights([1.0, 1.0, 2.0]), "f_hz must be strictly increasing"),
    (lambda: comfort.quadrature_weights([3.0, 2.0, 1.0]), "f_hz must be strictly increasing"),
    (lambda: comfort.quadrature_weights([1.0]), "f_hz"),
    (lambda: comfort.quadrature_weights([0.0, 1.0, 2.0]), "f_hz"),
    (lambda: comfort.quadrature_weights(np.ones((3, 3))), "f_hz"),
    (lambda: comfort.quadrature_weights(GRID, method="simpson"), "method"),
    (lambda: comfort.band_weights(GRID, (0.1, 80.0)), "band"),
    (lambda: comfort.band_weights(GRID, (0.5, 100.0)), "band"),
    (lambda: comfort.band_weights(GRID, (10.0, 10.5)), "band"),
    (lambda: comfort.band_weights(GRID, (80.0, 0.5)), "band"),
    (lambda: comfort.band_weights(GRID, "wide"), "band"),
    (lambda: comfort.rms(-np.ones(100), GRID), "S must"),
    (lambda: comfort.rms(np.ones(99), GRID), "S must"),
    (lambda: comfort.response_psd(np.ones(3), [1.0, -1.0, 1.0]), "G must"),
    (lambda: comfort.rms_from_pair(np.ones(99), np.ones(99), np.ones(99), np.ones(100)),
     "weight"),
    (lambda: comfort.rms_from_pair(ca.SX.sym("r", 99), np.ones(99), np.ones(99),
                                   np.ones(100)), "re must"),
    (lambda: comfort.weighted_rms_acceleration(np.ones(100), GRID, np.ones(100), "Wz"),
     "weighting name"),
    (lambda: comfort.comfort_label(-0.1), "a_w"),
    (lambda: comfort.comfort_label(math.nan), "a_w"),
    (lambda: comfort.comfort_label("high"), "a_w"),
])
def test_bad_inputs_raise_parameter_error_naming_the_parameter(call, name):
    with pytest.raises(ParameterError, match=name) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert "got" in str(info.value)


def test_band_edges_within_rounding_of_the_grid_are_accepted():
    f = np.geomspace(0.5 * (1 + 1e-12), 80.0 * (1 - 1e-12), 200)
    assert comfort.band_weights(f, (0.5, 80.0)).sum() == pytest.approx(79.5, rel=1e-6)
