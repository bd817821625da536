"""Tests of mountopt.physics.iso8608: ISO 8608 classes, temporal PSD, CasADi path."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from mountopt import comfort, road
from mountopt.errors import ParameterError

# ---------------------------------------------------------------- ISO 8608 classes


def test_class_means_are_the_iso_8608_values():
    expected = dict(zip("ABCDEFGH", (16, 64, 256, 1024, 4096, 16384, 65536, 262144),
                        strict=True))
    assert set(road.CLASS_MEANS) == set(expected)
    for cls, value in expected.items():
        assert road.CLASS_MEANS[cls] == pytest.approx(value * 1e-6, rel=1e-15)
        # at the reference spatial frequency the PSD is the class mean
        assert road.spatial_psd(0.1, cls) == pytest.approx(value * 1e-6, rel=1e-14)
    # consecutive classes differ by a factor 4 in G_d (a factor 2 in RMS)
    means = [road.CLASS_MEANS[c] for c in "ABCDEFGH"]
    assert np.allclose(np.array(means[1:]) / means[:-1], 4.0, rtol=1e-14)


def test_named_roads_and_case_and_numeric_road():
    assert road.road_roughness("good") == road.CLASS_MEANS["B"]
    assert road.road_roughness("average") == road.CLASS_MEANS["C"]
    assert road.road_roughness("Average") == road.CLASS_MEANS["C"]
    assert road.road_roughness("c") == road.CLASS_MEANS["C"]
    assert road.road_roughness(3.0e-4) == 3.0e-4
    assert road.spatial_psd(0.5, "good") == road.spatial_psd(0.5, "B")


def test_inverse_square_law():
    n = np.geomspace(0.011, 2.83, 25)
    g = road.spatial_psd(n, "D")
    # G_d(n) n^2 = G_d(n0) n0^2 at every n ...
    assert np.allclose(g * n ** 2, 1024e-6 * 0.1 ** 2, rtol=1e-13)
    # ... i.e. slope -2 on log-log axes; other waviness gives other slopes
    assert np.polyfit(np.log(n), np.log(g), 1)[0] == pytest.approx(-2.0, abs=1e-12)
    g25 = road.spatial_psd(n, "D", waviness=2.5)
    assert np.polyfit(np.log(n), np.log(g25), 1)[0] == pytest.approx(-2.5, abs=1e-12)
    # doubling n divides G_d by exactly 4
    assert road.spatial_psd(0.4, "A") / road.spatial_psd(0.2, "A") == pytest.approx(0.25)
    # a different reference frequency rescales the curve through (n0, G_d(n0))
    assert road.spatial_psd(0.5, 1e-4, n0=0.5) == pytest.approx(1e-4, rel=1e-14)


def test_scalar_in_scalar_out_and_array_shape():
    assert isinstance(road.spatial_psd(0.2), float)
    assert isinstance(road.psd(3.0, 20.0), float)
    assert road.psd(np.ones((3, 2)), 20.0).shape == (3, 2)


# ---------------------------------------------------------------- temporal PSD


def test_temporal_psd_is_spatial_psd_over_speed():
    f = np.geomspace(0.3, 300.0, 40)
    for v in (5.0, 22.2, 41.0):
        assert np.allclose(road.psd(f, v, "C"), road.spatial_psd(f / v, "C") / v, rtol=1e-13)
    # with waviness 2, G(f) grows linearly with speed at a fixed frequency
    assert road.psd(4.0, 30.0) / road.psd(4.0, 10.0) == pytest.approx(3.0, rel=1e-14)
    # and the road velocity (2 pi f)^2 G(f) is white: 4 pi^2 G_d(n0) n0^2 V
    white = (2 * np.pi * f) ** 2 * road.psd(f, 20.0, "C")
    assert np.allclose(white, 4 * np.pi ** 2 * 256e-6 * 0.01 * 20.0, rtol=1e-13)


@pytest.mark.parametrize("waviness", [2.0, 2.5, 1.5])
def test_band_power_in_spatial_terms_is_speed_invariant(waviness):
    """∫ G df over f in [n1 V, n2 V] equals ∫ G_d dn over [n1, n2] for every V."""
    n1, n2, gd0, n0 = 0.05, 3.0, 256e-6, 0.1
    w = waviness
    exact = gd0 * n0 ** w * (n1 ** (1 - w) - n2 ** (1 - w)) / (w - 1)
    values = []
    for v in (5.0, 20.0, 45.0):
        f = np.geomspace(0.5 * n1 * v, 2.0 * n2 * v, 300)
        values.append(comfort.rms(road.psd(f, v, "C", waviness=w), f,
                                  band=(n1 * v, n2 * v)) ** 2)
    assert np.allclose(values, exact, rtol=1e-7)


def test_parseval_random_phase_time_history():
    """Mean square of a random-phase synthesis of G(f) equals ∫ G df."""
    v, f_lo, f_hi = 20.0, 0.5, 20.0
    t_len = 200.0                       # s: record length, frequency step 1/T
    df = 1.0 / t_len
    k = np.arange(round(f_lo / df), round(f_hi / df) + 1)
    fk = k * df
    share = np.ones(k.size)
    share[[0, -1]] = 0.5                # trapezoid end shares
    amp = np.sqrt(2.0 * road.psd(fk, v, "C") * df * share)
    n_samples = 2 ** 15                 # 163.8 Hz sampling > 2 f_hi
    reference = comfort.rms(road.psd(np.geomspace(0.4, 25.0, 600), v, "C"),
                            np.geomspace(0.4, 25.0, 600), band=(f_lo, f_hi)) ** 2
    analytic = 256e-6 * 0.01 * v * (1 / f_lo - 1 / f_hi)
    assert reference == pytest.approx(analytic, rel=1e-8)
    for seed in (1, 2):
        phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, k.size)
        spectrum = np.zeros(n_samples // 2 + 1, dtype=complex)
        spectrum[k] = 0.5 * n_samples * amp * np.exp(1j * phase)
        z = np.fft.irfft(spectrum, n_samples)      # z(t) = Σ a_k cos(2π f_k t + φ_k)
        # spot check of the synthesis at one instant, straight from the cosine sum
        t3 = 3 * t_len / n_samples
        assert z[3] == pytest.approx(np.sum(amp * np.cos(2 * np.pi * fk * t3 + phase)),
                                     rel=1e-9)
        assert np.mean(z ** 2) == pytest.approx(reference, rel=1e-4)


# ---------------------------------------------------------------- CasADi path


@pytest.mark.parametrize("sym", [ca.SX, ca.MX])
@pytest.mark.parametrize("waviness", [2.0, 2.3])
def test_symbolic_speed_matches_numeric(sym, waviness):
    f = np.geomspace(0.5, 80.0, 30)
    v = sym.sym("V")
    g = road.psd(f, v, "average", waviness=waviness)
    assert g.shape == (30, 1)
    fun = ca.Function("G", [v], [g, ca.jacobian(g, v)])
    for speed in (8.0, 27.5):
        value, dvalue = fun(speed)
        numeric = road.psd(f, speed, "C", waviness=waviness)
        assert np.allclose(np.array(value).ravel(), numeric, rtol=1e-13, atol=0)
        # dG/dV = (w - 1) G / V
        assert np.allclose(np.array(dvalue).ravel(), (waviness - 1) * numeric / speed,
                           rtol=1e-12, atol=0)
    # scalar frequency with a symbolic speed stays scalar
    g1 = road.psd(2.0, v)
    assert g1.shape == (1, 1)
    assert float(ca.Function("g1", [v], [g1])(12.0)) == pytest.approx(road.psd(2.0, 12.0))


def test_symbolic_spatial_frequency():
    n = ca.SX.sym("n")
    fun = ca.Function("Gd", [n], [road.spatial_psd(n, "E")])
    assert float(fun(0.37)) == pytest.approx(road.spatial_psd(0.37, "E"), rel=1e-14)


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize("call, name", [
    (lambda: road.spatial_psd(0.1, road="Z"), "road"),
    (lambda: road.spatial_psd(0.1, road=""), "road"),
    (lambda: road.spatial_psd(0.1, road=-1e-4), "road"),
    (lambda: road.spatial_psd(0.1, road=None), "road"),
    (lambda: road.spatial_psd(0.0), "n must"),
    (lambda: road.spatial_psd([0.1, -0.2]), "n must"),
    (lambda: road.spatial_psd(0.1, n0=0.0), "n0"),
    (lambda: road.spatial_psd(0.1, waviness=-2.0), "waviness"),
    (lambda: road.spatial_psd(0.1, waviness=math.nan), "waviness"),
    (lambda: road.psd(1.0, 0.0), "speed"),
    (lambda: road.psd(1.0, -12.0), "speed"),
    (lambda: road.psd(1.0, math.nan), "speed"),
    (lambda: road.psd(1.0, True), "speed"),
    (lambda: road.psd(1.0, "fast"), "speed"),
    (lambda: road.psd(1.0, ca.SX.sym("V", 2)), "speed"),
    (lambda: road.psd(0.0, 10.0), "f_hz"),
    (lambda: road.psd([1.0, -1.0], 10.0), "f_hz"),
    (lambda: road.psd(math.inf, 10.0), "f_hz"),
    (lambda: road.psd(ca.SX.sym("f"), 10.0), "f_hz"),
    (lambda: road.psd([], 10.0), "f_hz"),
    (lambda: road.psd(1.0, 10.0, road="class C"), "road"),
])
def test_bad_inputs_raise_parameter_error_naming_the_parameter(call, name):
    with pytest.raises(ParameterError, match=name) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert "got" in str(info.value)
