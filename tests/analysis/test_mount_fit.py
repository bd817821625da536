"""Fitting a part's material to its blocked transfer stiffness k_21 (MODEL.md section 15).

The model's k_21 of the spring, the chain and the rod against the oracle's
D21 (tests/oracle.py: dense chain, cot/sin rod, no shared code); noiseless
data recovered to 1e-6; noisy data within three standard errors; bad data refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import oracle
import pytest

import mountopt as mo
from mountopt.errors import ParameterError
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.physics.uff_export import Channel

TRUTH = mo.Material(law="fractional_zener", E0=5.5e6, E_inf=60e6, tau=2e-6, alpha=0.35,
                    rho=1100.0)
FREE = ("E0", "E_inf", "tau", "alpha")


@pytest.fixture(scope="module")
def part():
    return dataclasses.replace(mo.paper_2025().mounts[0], material=TRUTH)


def _data(f, k):
    return MeasuredFRF(frequency=f, channels=(Channel(name="k21", quantity="stiffness",
                                                      excitation="u1", values=k, unit="N/m"),))


def _start(part, rho=1100.0):
    return dataclasses.replace(part, material=dataclasses.replace(
        TRUTH, E0=4e6, E_inf=90e6, tau=1e-6, alpha=0.3, rho=rho))


@pytest.mark.parametrize("representation, N", [("spring", 0), ("chain", 5), ("chain", 40),
                                               ("rod", 0)])
def test_k21_is_the_oracles_minus_d21(part, representation, N):
    f = np.array([30.0, 800.0, 1500.0, 4000.0])
    k = mo.material.mount_stiffness(part, f, representation, n_elements=N)
    A = math.pi * part.D ** 2 / 4
    for fi, ki in zip(f, k):
        w = 2 * math.pi * fi
        E = complex(oracle.modulus(TRUTH, fi))
        if representation == "spring":
            D21 = -A * E / part.h
        elif representation == "rod":
            D21 = oracle.rod_end_stiffness(E, TRUTH.rho, A, part.h, w)[1, 0]
        else:
            S, M = oracle.chain_matrices((N + 1) * A * E / part.h, TRUTH.rho * A * part.h / N, N)
            K = S - w**2 * M
            b, i = [0, N + 1], list(range(1, N + 1))
            D = K[np.ix_(b, b)] - K[np.ix_(b, i)] @ np.linalg.solve(K[np.ix_(i, i)],
                                                                    K[np.ix_(i, b)])
            D21 = D[1, 0]
        assert ki == pytest.approx(-D21, rel=1e-10)
    # e^(+iωt): a dissipative part's k_21 leads its displacement below the first resonance
    assert 0 < np.angle(k[0]) < np.pi / 2


def test_driving_point_stiffness_is_the_oracles_d11(part):
    from mountopt.physics import complex_pairs as cc
    from mountopt.physics.elements import blocked_stiffness
    A = math.pi * part.D ** 2 / 4
    for fi in (30.0, 1500.0, 4000.0):
        w = 2 * math.pi * fi
        E = complex(oracle.modulus(TRUTH, fi))
        k11, _ = blocked_stiffness("rod", A, part.h, TRUTH.rho, (E.real, E.imag), w)
        D11 = oracle.rod_end_stiffness(E, TRUTH.rho, A, part.h, w)[0, 0]
        assert complex(cc.to_complex(k11)) == pytest.approx(D11, rel=1e-10)


def test_noiseless_data_are_recovered(part):
    f = np.geomspace(50, 5000, 120)
    data = _data(f, mo.material.mount_stiffness(part, f))
    fit = mo.material.fit_mount(data, _start(part, rho=1000.0), free=(*FREE, "rho"))
    assert fit.success
    for k in (*FREE, "rho"):
        assert fit.values[k] == pytest.approx(getattr(TRUTH, k), rel=1e-6)
    # the fitted material is a Material of the law, usable in every mount
    assert fit.material.law == "fractional_zener" and fit.mount.material is fit.material
    # the rod's first two resonances: the maxima of |k_21| of the fit in the band
    res = fit.resonances()
    assert res.size == 2 and 1.3e3 < res[0] < 1.7e3


def test_noisy_data_lie_within_three_standard_errors(part):
    f = np.geomspace(50, 5000, 80)
    k = mo.material.mount_stiffness(part, f)
    hits, total = 0, 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        noise = np.exp(0.02 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
        fit = mo.material.fit_mount(_data(f, k * noise), part, free=FREE, starts=1)
        tab = fit.table(truth={n: getattr(TRUTH, n) for n in FREE})
        hits += int((tab.loc[list(FREE), "error_in_se"].abs() <= 3).sum())
        total += len(FREE)
        assert fit.rms == pytest.approx(0.02, rel=0.3)       # the scatter put in
    assert hits >= 0.95 * total


def test_bad_data_and_parts_are_refused(part):
    f = np.geomspace(50, 5000, 40)
    k = mo.material.mount_stiffness(part, f)
    with pytest.raises(ParameterError, match=r"2 frequencies give 4 residuals .* 5 free"):
        mo.material.fit_mount(_data(f[:2], k[:2]), part, free=(*FREE, "rho"))
    with pytest.raises(ParameterError, match=r"rho is not identifiable .* below the part's "
                                             r"first internal resonance"):
        low = f < 800
        mo.material.fit_mount(_data(f[low], k[low]), part, free=(*FREE, "rho"))
    for field in ("D", "h"):
        for bad in (0.0, -0.04):
            with pytest.raises(ParameterError, match=rf"{field} must be > 0"):
                dataclasses.replace(part, **{field: bad})
    with pytest.raises(ParameterError, match=r"free must name fields"):
        mo.material.fit_mount(_data(f, k), part, free=("E_alpha",))
    kk = k.copy()
    kk[3] = np.nan
    with pytest.raises(ParameterError, match=r"k_21 at .* Hz is \(nan"):
        mo.material.fit_mount(_data(f, kk), part)
    with pytest.raises(ParameterError, match=r"frequencies must be finite, > 0 Hz"):
        mo.material.fit_mount(_data(-f, k), part)
    with pytest.raises(ParameterError, match=r"direction must be one of"):
        mo.material.fit_mount(_data(f, k), part, direction="torsion")
    for kw, msg in ((dict(tol=-1.0), r"tol must be > 0"), (dict(max_iter=0), r"max_iter"),
                    (dict(starts=1.5), r"starts"), (dict(representation="beam"),
                                                    r"representation"),
                    (dict(law="maxwell"), r"law must be one of")):
        with pytest.raises(ParameterError, match=msg):
            mo.material.fit_mount(_data(f, k), part, **kw)


def test_a_csv_and_a_uff_file_fit_alike(part, tmp_path):
    f = np.geomspace(50, 5000, 60)
    data = _data(f, mo.material.mount_stiffness(part, f))
    a = mo.material.fit_mount(data.to_csv(tmp_path / "k.csv"), _start(part), free=FREE)
    b = mo.material.fit_mount(data.to_uff(tmp_path / "k.uff"), _start(part), free=FREE)
    for k in FREE:
        assert a.values[k] == pytest.approx(b.values[k], rel=1e-9)
        assert a.values[k] == pytest.approx(getattr(TRUTH, k), rel=1e-6)


@pytest.mark.parametrize("direction", ["compression", "shear"])
def test_a_bonded_blocks_directions_are_fitted_through_their_apparent_moduli(part, direction):
    from mountopt.physics.bonded_block import block_k21
    block = dataclasses.replace(part, block=True)
    f = np.geomspace(50, 5000, 100)
    k = mo.material.mount_stiffness(block, f, direction=direction)
    # the same k_21 as the block's own (MODEL.md 13, representation rod)
    assert np.allclose(k, block_k21(TRUTH, part.D, part.h, f, direction=direction,
                                    representation="rod"), rtol=1e-12, atol=0)
    fit = mo.material.fit_mount(_data(f, k), dataclasses.replace(_start(part), block=True),
                                direction=direction, free=FREE)
    for n in FREE:
        assert fit.values[n] == pytest.approx(getattr(TRUTH, n), rel=1e-6)
    if direction == "shear":
        # the shear waves resonate first, below the compression resonance (MODEL.md 13)
        assert fit.resonances()[0] < 800.0
    with pytest.raises(ParameterError, match=r"a shear stiffness is that of a bonded block"):
        mo.material.fit_mount(_data(f, k), part, direction="shear")
