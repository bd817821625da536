"""Fitting a modulus law and its WLF shift to DMA data (mountopt.material.fit).

References: data generated from known parameters (the fit must return them),
the statistics of least squares (the true value within three standard errors),
and the validation of bad data.
"""

import math

import numpy as np
import pandas as pd
import pytest

import mountopt as mo
from mountopt import ParameterError
from mountopt.cli.main import main
from mountopt.io.vehicle_file import dump_vehicle, loads_vehicle
from mountopt.physics.modulus_laws import law_modulus, wlf_shift

WLF = dict(T_ref=296.15, C1=6.2, C2=145.0)
ZENER = dict(E0=5.5e6, E_inf=100e6, tau=1e-6, alpha=0.4)
TWO = dict(E0=5.5e6, E_alpha=0.23e6, E_beta=331e6, tau=1e-9, alpha=0.1, beta=0.3)
TEMPS = (-20.0, 0.0, 23.0, 40.0, 60.0)


def _modulus(law, truth, omega):
    """E(ω) of MODEL.md sections 3 and 11 in numpy complex arithmetic, written here (not
    the package's law functions): the principal branch (iωτ)^α of numpy's power."""
    z = 1j * omega * truth["tau"]
    if law == "fractional_zener":
        za = z ** truth["alpha"]
        return (truth["E0"] + truth["E_inf"] * za) / (1 + za)
    return (truth["E0"] + truth["E_alpha"] * z ** truth["alpha"]
            + truth["E_beta"] * z ** truth["beta"])


def _shift(Tc):
    """a_T of the WLF form log10 a_T = −C1·(T − T_ref)/(C2 + T − T_ref), by hand."""
    dT = Tc + 273.15 - WLF["T_ref"]
    return 10.0 ** (-WLF["C1"] * dT / (WLF["C2"] + dT))


def dma(law, truth, noise=0.0, seed=0, temps=TEMPS, n_f=40):
    rng = np.random.default_rng(seed)
    f = np.logspace(-1, 2, n_f)
    rows = []
    for Tc in temps:
        E = _modulus(law, truth, 2 * math.pi * _shift(Tc) * f)
        re, im = E.real, E.imag
        e = np.exp(noise * rng.standard_normal((2, f.size)))
        rows.append(pd.DataFrame(dict(frequency_hz=f, temperature_c=Tc,
                                      storage_pa=re * e[0], loss_pa=im * e[1])))
    return pd.concat(rows, ignore_index=True)


@pytest.mark.parametrize("law,truth", [("fractional_zener", ZENER), ("two_fractional", TWO)])
def test_noiseless_data_recovered(law, truth):
    res = mo.material.fit(dma(law, truth), law=law)
    assert res.success
    for k, v in {**truth, "C1": WLF["C1"], "C2": WLF["C2"]}.items():
        assert res.values[k] == pytest.approx(v, rel=1e-6), k
    assert res.material.law == law and res.material.T_ref == WLF["T_ref"]
    assert res.rms < 1e-6
    assert ("tau" in res.held) == (law == "two_fractional")   # see the module notes


def test_the_data_maker_is_the_package_law():
    """The test's own formulas (_modulus, _shift) agree with the package's to round-off, so
    a shared formula error could not cancel between the data and the fit."""
    w = np.logspace(0, 7, 8)
    for law, truth in (("fractional_zener", ZENER), ("two_fractional", TWO)):
        re, im = law_modulus(law, truth, w)
        assert np.allclose(_modulus(law, truth, w), np.asarray(re) + 1j * np.asarray(im),
                           rtol=1e-13, atol=0)
    for Tc in TEMPS:
        assert _shift(Tc) == pytest.approx(wlf_shift(Tc + 273.15, **WLF), rel=1e-13)


def test_noisy_fits_cover_the_truth_as_their_standard_errors_say():
    """Two-sided: the standard errors are neither too small nor too large. Over 20 noisy
    sets × 6 parameters (measured: mean z² 1.01, 68.3 % within 1 SE, spread/SE 0.88-1.16),
    z = (estimate − truth)/SE must have mean z² in [0.7, 1.4] and 58-78 % within one SE
    (normal: 68.3 %); the spread of the estimates over the sets must match the mean SE."""
    names = {**ZENER, "C1": WLF["C1"], "C2": WLF["C2"]}
    z = {k: [] for k in names}
    est = {k: [] for k in names}
    se = {k: [] for k in names}
    for seed in range(20):
        res = mo.material.fit(dma("fractional_zener", ZENER, noise=0.02, seed=seed, n_f=20),
                              law="fractional_zener", starts=2)
        assert res.success
        for k, v in names.items():
            z[k].append((res.values[k] - v) / res.std_errors[k])
            est[k].append(res.values[k])
            se[k].append(res.std_errors[k])
        # the scatter put in: 2 % on each of E' and E'' (log residuals)
        assert res.rms == pytest.approx(0.02, rel=0.15)
    zz = np.concatenate([np.asarray(v) for v in z.values()])
    assert 0.7 <= np.mean(zz**2) <= 1.4
    assert 0.58 <= np.mean(np.abs(zz) <= 1.0) <= 0.78
    assert np.mean(np.abs(zz) <= 3.0) >= 0.95
    ratio = [np.std(est[k], ddof=1) / np.mean(se[k]) for k in names]
    assert 0.8 <= math.sqrt(np.mean(np.square(ratio))) <= 1.25


def test_held_wlf_constants_and_correlations():
    res = mo.material.fit(dma("fractional_zener", ZENER), law="fractional_zener",
                          C1=6.2, C2=145.0)
    assert res.held == ("C1", "C2") and res.std_errors["C1"] == 0.0
    assert res.values["alpha"] == pytest.approx(0.4, rel=1e-6)
    c = res.correlation.to_numpy()
    assert np.allclose(np.diag(c), 1.0) and np.allclose(c, c.T)


@pytest.mark.parametrize("edit,match", [
    (lambda d: d.drop(columns="loss_pa"), r"missing column\(s\) \['loss_pa'\]"),
    (lambda d: d.assign(storage_pa=d.storage_pa.where(d.index != 7, -1.0)),
     r"column 'storage_pa', row 7: must be a finite number > 0 Pa; got -1.0"),
    (lambda d: d.assign(loss_pa=d.loss_pa.where(d.index != 3, np.nan)),
     r"column 'loss_pa', row 3"),
    (lambda d: d.assign(frequency_hz=d.frequency_hz.astype(object).where(d.index != 2, "x")),
     r"column 'frequency_hz', row 2: .* got 'x'"),
    (lambda d: d[d.temperature_c == 23.0],
     r"shift='wlf' needs data at two or more temperatures.*'temperature_c' holds only"),
])
def test_bad_data_names_the_column_and_row(edit, match):
    with pytest.raises(ParameterError, match=match):
        mo.material.fit(edit(dma("fractional_zener", ZENER, n_f=8)), law="fractional_zener")


def test_shipped_synthetic_data_and_cli(tmp_path, capsys):
    path = mo.material.SYNTHETIC_DMA
    assert "SYNTHETIC" in path.read_text().splitlines()[0]
    d = mo.material.read_dma(path)
    assert len(d) == 200 and sorted(set(d.temperature_c)) == sorted(TEMPS)
    rc = main(["fit-material", str(path), "--law", "fractional_zener", "--out", str(tmp_path),
               "--no-plot"])
    assert rc == 0
    snippet = (tmp_path / "synthetic_dma_material.toml").read_text()
    # the snippet replaces a mount's material in a vehicle file and reads back exactly
    veh = mo.paper_2025()
    text = dump_vehicle(veh)
    start = text.index("[vehicle.mounts.material]")
    end = text.index("[[vehicle.mounts]]", start)
    loaded = loads_vehicle(text[:start] + snippet + "\n" + text[end:])
    fit = mo.material.fit(path, law="fractional_zener")
    assert loaded.mounts[0].material == fit.material
    # against the stated truth of the synthetic set (2 % noise): within 5 standard errors
    for k, v in {**ZENER, "C1": 6.2, "C2": 145.0}.items():
        assert abs(fit.values[k] - v) < 5 * fit.std_errors[k], k
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency_hz,temperature_c,storage_pa\n1,20,5e6\n")
    capsys.readouterr()
    assert main(["fit-material", str(bad), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing column(s) ['loss_pa']" in err[0]


def test_identifiability_notes():
    """Zener data: the Zener fit is well determined; a two-fractional fit merges its two
    orders (one element), which the fit says instead of printing meaningless errors."""
    z = mo.material.fit("synthetic_dma", law="fractional_zener")      # the shipped set by name
    assert z.extra["notes"] == [] and z.extra["condition"] < 1e3
    t = mo.material.fit("synthetic_dma", law="two_fractional")
    assert t.rms > 2 * z.rms
    assert any("alpha = beta" in n for n in t.extra["notes"])
