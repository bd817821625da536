"""The main job: files written, and the paper's qualitative findings (MODEL.md section 8)."""

import hand_formulas
import numpy as np
import pytest

from mountopt.cli import main
from mountopt.studies import reproduce


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    return reproduce(out, verbose=False), out


def test_files_written(result):
    res, out = result
    names = {p.name for p in res.files}
    for stem in ("fig3_transmissibility_y_f", "fig4_transmissibility_y_r",
                 "fig5_transmissibility_y", "fig6_bounce_acceleration",
                 "fig7_transmitted_force", "fig8_psd_y_r", "fig9_psd_y", "fig10_psd_theta"):
        for ext in (".png", ".csv"):
            assert stem + ext in names
            assert (out / (stem + ext)).stat().st_size > 1000
    assert "summary.txt" in names and "modes.txt" in names
    # the claims table: one computed verdict per claim, in the CSV and the summary
    claims = (out / "claims.csv").read_text().splitlines()
    assert len(claims) == 1 + len(res.claims) == 17
    assert all(ln.rsplit(",", 1)[1] in ("holds", "does not hold", "cannot be tested")
               for ln in claims[1:])
    assert "The paper's claims" in (out / "summary.txt").read_text()
    data = np.genfromtxt(out / "fig7_transmitted_force.csv", delimiter=",", names=True)
    assert set(data.dtype.names) >= {"frequency_hz", "F_T_spring_N", "F_T_chain_N", "F_T_rod_N"}


def test_paper_findings(result):
    res, _ = result
    f = res.curves["f_all"]
    F = res.curves["transmitted_force"]
    low = f < 50.0
    hf = (f >= 1000.0) & (f <= 5000.0)
    # the low-frequency peaks are captured by the spring too (within 1 %) ...
    assert F["spring"][low].max() == pytest.approx(F["chain N=80"][low].max(), rel=1e-2)
    # ... the peaks above 1 kHz only by the mount with inertia: chain and rod well above it
    for name in ("chain N=80", "rod"):
        assert F[name][hf].max() > 2.0 * F["spring"][hf].max()
    # and the chain N = 80 is within a few per cent of the exact rod there (first order, 2 %)
    assert F["chain N=80"][hf].max() == pytest.approx(F["rod"][hf].max(), rel=0.03)
    # hop peaks of the unsprung transmissibility between 10 and 20 Hz (paper figs 3-4)
    rows = {label: pk for fig, label, pk in res.peak_rows}
    for label in ("|y_f/Y_fi| at 30 m/s", "|y_r/Y_fi| at 30 m/s"):
        assert any(10.0 < fk < 20.0 for fk, _ in rows[label])


def test_comfort_table_follows_road_classes(result):
    res, _ = result
    a = {(V, c): a_w for V, c, a_w, _ in res.comfort_rows}
    # each ISO 8608 class has 4x the PSD of the one before: the RMS doubles exactly
    for V in (10.0, 20.0, 30.0):
        for lo, hi in ("AB", "BC", "CD"):
            assert a[V, hi] / a[V, lo] == pytest.approx(2.0, rel=1e-12)
    # the values and labels against ISO 2631-1 and Annex C: tests/studies/test_reproduce_numbers.py


def test_modes_in_summary(result):
    res, _ = result
    labels = [m for m in res.modes.table().splitlines()]
    assert any("sprung bounce" in line for line in labels)
    assert any("mount internal 1" in line for line in labels)


def test_cli(tmp_path, capsys):
    assert main(["frf", "--rows", "3", "--n-freq", "30", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "frf_road.csv").exists()
    assert "|F_T|" in capsys.readouterr().out
    assert main(["frf", "--speed", "-3"]) == 2
    assert "argument --speed: must be > 0 m/s" in capsys.readouterr().err


def test_campbell_of_the_preset_motor(result):
    res, out = result
    for name in ("campbell.png", "campbell.csv", "crossings.csv"):
        assert (out / "campbell" / name).stat().st_size > 1000 or name == "crossings.csv"
    rows = (out / "campbell" / "crossings.csv").read_text().splitlines()[1:]
    assert rows and {ln.split(",")[0] for ln in rows} <= {"24.0", "48.0", "96.0"}
    assert "Worst motor-order crossings" in (out / "summary.txt").read_text()

def test_temperature_table_and_figure(result):
    """The preset at -20..60 degC: the reproduce table agrees with the same built model
    evaluated at each temperature, and the physics of a stiffening rubber holds."""
    import pandas as pd
    res, out = result
    tab = pd.read_csv(out / "temperature_table.csv")
    assert list(tab["temperature_c"]) == [-20.0, 0.0, 23.0, 40.0, 60.0]
    assert "Mounts at temperature" in (out / "summary.txt").read_text()
    assert np.ptp(tab["static_sag_mm"]) == 0.0               # E at w -> 0 is E0: no change
    assert np.all(np.diff(tab["mode_1_hz"]) < 0)             # warmer: softer mounts
    assert np.all(np.diff(tab["internal_hz"]) < 0)
    assert tab.loc[2, "shift_factor"] == 1.0                 # 23 degC is T_ref
    curves = np.genfromtxt(out / "fig_temperature_transmitted_force.csv", delimiter=",",
                           names=True)
    for T, name in zip(tab["temperature_c"], curves.dtype.names[1:]):
        peak = tab.loc[tab["temperature_c"] == T, "peak_force_per_N"].item()
        assert np.max(curves[name]) == pytest.approx(peak, rel=2e-3)   # 2000 points each


def test_bump_in_time(result):
    """The preset through the 30 mm bump at 30 m/s in time: PNG, CSV, the metrics table."""
    res, out = result
    names = {p.name for p in res.files}
    assert {"fig_bump_transient.png", "fig_bump_transient.csv", "bump_transient.txt"} <= names
    data = np.genfromtxt(out / "fig_bump_transient.csv", delimiter=",", names=True)
    assert data["time_s"][0] == 0.0 and abs(data["y"][0]) < 1e-12
    assert np.max(data["road_front"]) == pytest.approx(0.03, rel=1e-3)
    assert "VDV" in (out / "bump_transient.txt").read_text()


def test_bump_transient_numbers_against_the_oracle(result):
    """The written bump transient (30 mm half-sine of 1 m at 30 m/s): y(t) and a_w(t) of the
    CSV from the oracle's rod road response (below 100 Hz the rod stands for the chain
    N = 80 to ppm), the textbook half-sine transform and a Fourier sum; the VDV and MTVV
    of bump_transient.txt from the CSV's a_w by the formulas of ISO 2631-1."""
    import math
    import re

    import oracle

    from mountopt import paper_2025
    _, out = result
    data = np.genfromtxt(out / "fig_bump_transient.csv", delimiter=",", names=True)
    text = (out / "bump_transient.txt").read_text()
    f_max = float(re.search(r"f_max ([0-9.eE+-]+) Hz", text).group(1))
    t = data["time_s"]
    dt = t[1] - t[0]
    T = t.size * dt
    f = np.arange(1, int(f_max * T) + 1) / T
    f = f[f <= 150.0]                       # the bump's content above is far below 1e-4
    H, L, V = 0.03, 1.0, 30.0
    x = oracle.response(paper_2025(), f, V, "road", mount_model="rod")["x"]
    w, tau = 2 * np.pi * f, L / V
    a = np.pi / tau
    Z = H * a * (1 + np.exp(-1j * w * tau)) / (a**2 - w**2)
    sel = slice(0, t.size, 7)
    ph = 2 * np.pi * np.outer(t[sel], f)

    def series(Y, from_rest):
        return (2 / T) * ((np.cos(ph) - from_rest) @ Y.real - np.sin(ph) @ Y.imag)

    y = series(x[:, 0] * Z, 1.0)
    assert np.max(np.abs(data["y"][sel] - y)) <= 2e-3 * np.max(np.abs(y))
    aw = series(hand_formulas.wk(f) * -(w**2) * x[:, 0] * Z, 0.0)
    assert np.max(np.abs(data["a_w"][sel] - aw)) <= 2e-3 * np.max(np.abs(aw))
    # the metrics table from the CSV's a_w: VDV = (∫a_w⁴)^¼, MTVV = max 1 s running RMS
    a_w = data["a_w"]
    vdv = np.trapezoid(a_w**4, dx=dt) ** 0.25
    n = int(round(1.0 / dt))
    cum = np.concatenate([[0.0], np.cumsum((a_w[1:] ** 2 + a_w[:-1] ** 2) / 2) * dt])
    mtvv = math.sqrt(np.max(cum - np.concatenate([np.zeros(n), cum[:-n]])))
    got = {k: float(v) for k, v in re.findall(r"(VDV|MTVV) \[[^\]]*\]\s+([0-9.eE+-]+)", text)}
    assert got["VDV"] == pytest.approx(vdv, rel=1e-4)
    assert got["MTVV"] == pytest.approx(mtvv, rel=1e-4)


def test_campbell_crossings_against_the_oracle(result):
    """The three worst crossings of campbell/crossings.csv: frequency k·n/60, road speed
    2πn/60·r_w/i, and the largest mount force |r_k·T(n)·H| from the oracle's chain N = 80,
    T(n) = min(110 N·m, 40 kW/Ω) (MODEL.md section 10's literals)."""
    import math

    import oracle

    from mountopt import paper_2025
    _, out = result
    lines = (out / "campbell" / "crossings.csv").read_text().splitlines()
    head = lines[0].split(",")
    rows = [dict(zip(head, ln.split(","))) for ln in lines[1:4]]
    ratio = {24.0: 0.02, 48.0: 0.01, 96.0: 0.003}
    veh = paper_2025()
    for r in rows:
        k, n = float(r["order"]), float(r["rpm"])
        omega = 2 * math.pi * n / 60
        assert float(r["frequency_hz"]) == pytest.approx(k * n / 60, rel=1e-12)
        assert float(r["road_speed"]) == pytest.approx(omega * 0.32 / 4.5, rel=1e-12)
        o = oracle.response(veh, k * n / 60, omega * 0.32 / 4.5, "powertrain_moment", "chain",
                            80)
        amp = ratio[k] * min(110.0, 40e3 / omega)
        level = abs(amp * o["mount_force"][r["mount"]][0])
        assert level == pytest.approx(max(abs(amp * v[0]) for v in o["mount_force"].values()),
                                      rel=1e-12)
        assert float(r["level"]) == pytest.approx(level, rel=1e-6)
        assert float(r["level_db"]) == pytest.approx(20 * math.log10(level), abs=1e-4)
