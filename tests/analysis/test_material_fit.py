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
from mountopt.physics.material import law_modulus, wlf_shift

WLF = dict(T_ref=296.15, C1=6.2, C2=145.0)
ZENER = dict(E0=5.5e6, E_inf=100e6, tau=1e-6, alpha=0.4)
TWO = dict(E0=5.5e6, E_alpha=0.23e6, E_beta=331e6, tau=1e-9, alpha=0.1, beta=0.3)
TEMPS = (-20.0, 0.0, 23.0, 40.0, 60.0)


def dma(law, truth, noise=0.0, seed=0, temps=TEMPS, n_f=40):
    rng = np.random.default_rng(seed)
    f = np.logspace(-1, 2, n_f)
    rows = []
    for Tc in temps:
        aT = wlf_shift(Tc + 273.15, **WLF)
        re, im = law_modulus(law, truth, 2 * math.pi * aT * f)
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


def test_noisy_fits_cover_the_truth_within_three_standard_errors():
    hits = total = 0
    for seed in range(20):
        res = mo.material.fit(dma("fractional_zener", ZENER, noise=0.02, seed=seed, n_f=20),
                              law="fractional_zener", starts=2)
        assert res.success
        for k, v in {**ZENER, "C1": WLF["C1"], "C2": WLF["C2"]}.items():
            total += 1
            hits += abs(res.values[k] - v) <= 3 * res.std_errors[k]
        assert res.rms == pytest.approx(0.02, rel=0.3)       # the scatter put in
    assert hits / total >= 0.95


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
