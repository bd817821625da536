"""Each claim's verdict function against hand-made responses where it holds and where not."""

import math

import numpy as np
import pytest

from mountopt.studies import claims as cl

F = np.geomspace(0.1, 100.0, 3000)
FPSD = np.geomspace(0.3, 100.0, 2000)
FHF = np.linspace(1000.0, 5000.0, 800)


def sdof(f, fn, zeta, gain=1.0):
    """|1 + 2iζr| / |1 − r² + 2iζr|: base-excited oscillator transmissibility (analytic)."""
    r = np.asarray(f) / fn
    return gain * np.abs((1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r))


def inputs(**over):
    """Hand-made responses where every testable claim holds; ``over`` breaks one."""
    tr = {}
    for V, g in ((10.0, 1.10), (20.0, 1.0), (30.0, 0.95)):
        tr["y_f", V] = sdof(F, 15.0, 0.3, g)
        tr["y_r", V] = sdof(F, 13.0, 0.3, g)
        # bounce at 1.5 Hz and a second, smaller peak that rises with speed
        tr["y", V] = sdof(F, 1.5, 0.3) + 0.05 * sdof(F, 4.0 + V / 5, 0.05)
    acc = (2 * np.pi * F) ** 2 * sdof(F, 1.7, 0.15)
    psd = {}
    for dof, fn in (("y_r", 17.0), ("y", 1.5), ("theta", 2.5)):
        g = sdof(FPSD, fn, 0.1) ** 2 / FPSD**2
        psd[dof, "good"], psd[dof, "average"] = g, 4.0 * g
    low = sdof(np.geomspace(0.1, 5000, 4000), 9.0, 0.1)
    force = {"spring": low, "chain": low * 1.001, "rod": low * 1.001}
    hf_spring = 1.0 / FHF
    hf_chain = hf_spring * (1 + 3 * sdof(FHF, 1450.0, 0.1))
    d = dict(f_low=F, transmissibility=tr, bounce_acceleration=acc, f_psd=FPSD, psd=psd,
             f_force=np.geomspace(0.1, 5000, 4000), force=force, f_hf=FHF,
             hf_force={"spring": hf_spring, "chain": hf_chain, "rod": hf_chain * 1.01},
             n_elements=80, n_dof=328)
    d.update(over)
    return cl.ClaimInputs(**d)


def verdicts(d):
    return {c.key: r.verdict for c, r in cl.evaluate_claims(d)}


def test_all_hold_on_the_made_responses():
    v = verdicts(inputs())
    tested = {k: x for k, x in v.items() if x != "cannot be tested"}
    assert set(tested.values()) == {"holds"}, tested
    assert sum(x == "cannot be tested" for x in v.values()) == 3


def test_primitives_against_analytic_values():
    # |T| of the oscillator crosses 1 at r = sqrt(2) exactly, for any damping
    assert cl.upper_edge(F, sdof(F, 10.0, 0.2)) == pytest.approx(10 * math.sqrt(2), rel=1e-3)
    assert math.isnan(cl.upper_edge(F, 0.5 * np.ones_like(F)))
    assert cl.near(20.0) == pytest.approx((14.142, 28.284), rel=1e-4)
    # a monotone curve has no peak; the light oscillator's peak sits at ~fn
    assert not cl.peak_in_band(F, F, (1, 10))
    fpk, prom = cl.band_prominence_db(F, sdof(F, 5.0, 0.05), (3, 7))
    assert fpk == pytest.approx(5.0, rel=0.01) and prom > 10


def _scale_speed(dof, gains):
    tr = dict(inputs().transmissibility)
    for V, g in gains.items():
        tr[dof, V] = tr[dof, V] * g
    return tr


@pytest.mark.parametrize("dof", ["y_f", "y_r"])
def test_speed_order_fails_when_30_is_highest(dof):
    d = inputs(transmissibility=_scale_speed(dof, {30.0: 1.2}))
    r = cl.hop_speed_order(dof)(d)
    assert r.verdict == "does not hold"
    assert r.numbers["ratio_min"] == pytest.approx(1.10 / (0.95 * 1.2), rel=1e-6)


@pytest.mark.parametrize("dof", ["y_f", "y_r"])
def test_hop_band_fails_for_a_40hz_hop(dof):
    tr = dict(inputs().transmissibility)
    for V in cl.SPEEDS:
        tr[dof, V] = sdof(F, 40.0, 0.3)
    assert cl.hop_band(dof)(inputs(transmissibility=tr)).verdict == "does not hold"


def test_bounce_band_and_second_peak_fail():
    tr = dict(inputs().transmissibility)
    for V in cl.SPEEDS:               # bounce at 4 Hz; second peak fixed at 8 Hz
        tr["y", V] = sdof(F, 4.0, 0.3) + 0.1 * sdof(F, 8.0, 0.05)
    d = inputs(transmissibility=tr)
    assert cl.bounce_band(d).verdict == "does not hold"
    assert cl.second_peak_moves(d).verdict == "does not hold"


def test_acceleration_peak_fails_for_a_heavily_damped_bounce():
    # with ζ = 0.5 the acceleration rises through the band: no local maximum
    acc = (2 * np.pi * F) ** 2 * sdof(F, 1.7, 0.5)
    r = cl.bounce_acceleration_peak(inputs(bounce_acceleration=acc))
    assert r.verdict == "does not hold" and r.numbers["prominence_db"] < 1.0


def test_force_claims_fail():
    d0 = inputs()
    off = dict(d0.force, spring=d0.force["chain"] * 1.2)
    assert cl.spring_low_peaks(inputs(force=off)).verdict == "does not hold"
    same = dict(d0.hf_force, spring=d0.hf_force["chain"])
    assert cl.chain_only_hf_peaks(inputs(hf_force=same)).verdict == "does not hold"
    far = dict(d0.hf_force, rod=d0.hf_force["chain"] * 1.2)
    assert cl.n80_converged(inputs(hf_force=far)).verdict == "does not hold"
    assert cl.n80_converged(inputs(hf_force=None)).verdict == "cannot be tested"
    assert cl.dof_count(inputs(n_dof=330)).verdict == "does not hold"


def test_psd_claims_fail():
    d0 = inputs()
    psd = dict(d0.psd)
    psd["y_r", "good"] = psd["y_r", "average"] = sdof(FPSD, 13.0, 0.4) ** 2 / FPSD**2
    assert cl.rear_psd_peak(inputs(psd=psd)).verdict == "does not hold"
    psd = dict(d0.psd)
    psd["theta", "average"] = psd["theta", "good"]
    assert cl.average_above_good(inputs(psd=psd)).verdict == "does not hold"


def test_table_and_csv(tmp_path):
    rows = cl.evaluate_claims(inputs(transmissibility=_scale_speed("y_f", {30.0: 1.2})))
    txt = cl.claims_table(rows)
    assert "[does not hold] front unsprung" in txt and "12 holds, 1 does not hold" in txt
    cl.write_claims_csv(tmp_path / "c.csv", rows)
    lines = (tmp_path / "c.csv").read_text().splitlines()
    assert lines[0] == "key,claim,source,quantity,value,verdict" and len(lines) == 17
    with pytest.raises(ValueError, match="verdict"):
        cl.ClaimResult("k", "maybe", "")


# ------------------------------------------------------------------ both sides of each threshold
# Each claim's threshold (studies/claims.py) with one case just inside and one just outside,
# breaking one condition at a time; the numbers are the readings of the module notes:
# "near f" = [f/√2, f·√2], a peak has >= 1 dB prominence, 5 % for the force claims.
R2 = math.sqrt(2.0)


def _hop(dof, fn):
    tr = dict(inputs().transmissibility)
    for V in cl.SPEEDS:
        tr[dof, V] = sdof(F, fn, 0.3)            # |T| = 1 at fn·√2 exactly
    return inputs(transmissibility=tr)


@pytest.mark.parametrize("dof", ["y_f", "y_r"])
@pytest.mark.parametrize("edge, verdict", [(28.0, "holds"), (28.6, "does not hold"),
                                           (14.3, "holds"), (14.0, "does not hold"),
                                           (25.0 * R2, "does not hold")])
def test_hop_band_on_both_sides_of_half_an_octave(dof, edge, verdict):
    r = cl.hop_band(dof)(_hop(dof, edge / R2))
    assert r.numbers["edge_V10"] == pytest.approx(edge, rel=1e-3)
    assert r.verdict == verdict


@pytest.mark.parametrize("edge, verdict", [(2.8, "holds"), (2.86, "does not hold"),
                                           (1.43, "holds"), (1.40, "does not hold")])
def test_bounce_band_on_both_sides_of_half_an_octave(edge, verdict):
    tr = dict(inputs().transmissibility)
    for V in cl.SPEEDS:
        tr["y", V] = sdof(F, edge / R2, 0.3)
    r = cl.bounce_band(inputs(transmissibility=tr))
    assert r.numbers["edge_V20"] == pytest.approx(edge, rel=1e-3)
    assert r.verdict == verdict


@pytest.mark.parametrize("gain, verdict", [(0.995, "holds"), (1.005, "does not hold")])
def test_speed_order_on_both_sides_of_equal_peaks(gain, verdict):
    g30 = 1.10 / 0.95 * gain                     # 10 m/s peak over the 30 m/s one: 1/gain
    r = cl.hop_speed_order("y_r")(inputs(transmissibility=_scale_speed("y_r", {30.0: g30})))
    assert r.numbers["ratio_min"] == pytest.approx(1 / gain, rel=1e-9)
    assert r.verdict == verdict


def _bump(f, f0, db, width=0.08):
    """A flat 1 with a smooth bump of height ``db`` dB at f0 (its prominence)."""
    return 10 ** (db / 20 * np.exp(-(np.log(f / f0) / width) ** 2))


@pytest.mark.parametrize("f0, db, verdict", [(2.0, 1.1, "holds"), (2.0, 0.9, "does not hold"),
                                             (2.75, 6.0, "holds"),
                                             (2.92, 6.0, "does not hold"),
                                             (1.46, 6.0, "holds"),
                                             (1.37, 6.0, "does not hold")])
def test_acceleration_peak_on_both_sides_of_1db_and_the_band(f0, db, verdict):
    r = cl.bounce_acceleration_peak(inputs(bounce_acceleration=_bump(F, f0, db)))
    assert r.verdict == verdict


@pytest.mark.parametrize("f0, db, verdict", [(20.0, 1.1, "holds"), (20.0, 0.9, "does not hold"),
                                             (27.5, 6.0, "holds"),
                                             (29.2, 6.0, "does not hold"),
                                             (14.6, 6.0, "holds"),
                                             (13.7, 6.0, "does not hold")])
def test_rear_psd_peak_on_both_sides_of_1db_and_the_band(f0, db, verdict):
    psd = dict(inputs().psd)
    psd["y_r", "good"] = _bump(FPSD, f0, db) * 1e-6
    psd["y_r", "average"] = 4 * psd["y_r", "good"]
    assert cl.rear_psd_peak(inputs(psd=psd)).verdict == verdict


@pytest.mark.parametrize("rise, verdict", [(0.3, "holds"), (0.0, "does not hold")])
def test_second_peak_must_rise_with_speed(rise, verdict):
    tr = dict(inputs().transmissibility)
    for V in cl.SPEEDS:            # the second peak at 6 Hz, + rise·V/10 Hz
        tr["y", V] = sdof(F, 1.5, 0.3) + 0.05 * sdof(F, 6.0 + rise * V / 10, 0.05)
    assert cl.second_peak_moves(inputs(transmissibility=tr)).verdict == verdict


@pytest.mark.parametrize("factor, verdict", [(1.049, "holds"), (1.051, "does not hold"),
                                             (0.951, "holds"), (0.949, "does not hold")])
def test_force_claims_on_both_sides_of_5_percent(factor, verdict):
    d0 = inputs()
    spring = dict(d0.force, spring=d0.force["chain"] * factor)
    r = cl.spring_low_peaks(inputs(force=spring))
    assert r.numbers["max_deviation"] == pytest.approx(abs(factor - 1), rel=1e-6)
    assert r.verdict == verdict
    rod = dict(d0.hf_force, rod=d0.hf_force["chain"] / factor)    # max|c − r| / max r
    r = cl.n80_converged(inputs(hf_force=rod))
    assert r.numbers["deviation"] == pytest.approx(abs(factor - 1), rel=1e-6)
    assert r.verdict == verdict


@pytest.mark.parametrize("db, verdict", [(1.1, "holds"), (1.3, "does not hold")])
def test_hf_peaks_on_both_sides_of_a_1db_spring_peak(db, verdict):
    # on the falling 1/f curve a bump of 1.1 (1.3) dB has a prominence of 0.91 (1.10) dB
    d0 = inputs()
    spring = d0.hf_force["spring"] * _bump(FHF, 3000.0, db, width=0.01)
    prom = cl.band_prominence_db(FHF, spring, (1000.0, 5000.0))[1]
    assert 0.9 < prom < 1.0 if verdict == "holds" else 1.0 < prom < 1.15
    r = cl.chain_only_hf_peaks(inputs(hf_force=dict(d0.hf_force, spring=spring)))
    assert r.verdict == verdict


@pytest.mark.parametrize("n_elements, n_dof, verdict", [(80, 328, "holds"),
                                                        (80, 329, "does not hold"),
                                                        (81, 332, "does not hold")])
def test_dof_count_on_both_sides(n_elements, n_dof, verdict):
    assert cl.dof_count(inputs(n_elements=n_elements, n_dof=n_dof)).verdict == verdict


def test_average_above_good_needs_both_the_peak_and_the_bandwidth():
    d0 = inputs()
    g = d0.psd["theta", "good"]
    i = int(np.argmax(g))
    # higher peak (a spike at the peak), the same band above 10 % of the good peak
    spike = g.copy()
    spike[i] *= 1.5
    # wider band (4 x good, clipped at the good peak), the same peak
    wide = np.minimum(4.0 * g, g.max())
    for a, pk, bw in ((spike, 1.5, 1.0), (wide, 1.0, None)):
        r = cl.average_above_good(inputs(psd=dict(d0.psd) | {("theta", "average"): a}))
        assert r.numbers["peak_ratio_min"] == pytest.approx(pk, rel=1e-12)
        if bw is not None:
            assert r.numbers["bandwidth_ratio_min"] == pytest.approx(bw, rel=1e-12)
        else:
            assert r.numbers["bandwidth_ratio_min"] > 1.1
        assert r.verdict == "does not hold"
    both = dict(d0.psd) | {("theta", "average"): np.maximum(wide, spike)}
    assert cl.average_above_good(inputs(psd=both)).verdict == "holds"


def _width_above(f, y, level):
    """Measure of {f: y(f) >= level} [Hz], crossings interpolated linearly (written here)."""
    above = y >= level
    width = 0.0
    for i in range(f.size - 1):
        a, b = above[i], above[i + 1]
        if a and b:
            width += f[i + 1] - f[i]
        elif a != b:
            t = (level - y[i]) / (y[i + 1] - y[i])
            fc = f[i] + t * (f[i + 1] - f[i])
            width += (f[i + 1] - fc) if b else (fc - f[i])
    return width


def test_average_above_good_bandwidth_ratio_by_hand():
    """The reported ratios: peak ratio 4 (average = 4 × good) and the bandwidth ratio above
    10 % of the good road's peak, the least over y_r, y, theta, measured here."""
    d = inputs()
    r = cl.average_above_good(d)
    ratios = []
    for dof in ("y_r", "y", "theta"):
        g, a = d.psd[dof, "good"], d.psd[dof, "average"]
        level = 0.1 * g.max()
        ratios.append(_width_above(FPSD, a, level) / _width_above(FPSD, g, level))
    assert r.numbers["peak_ratio_min"] == pytest.approx(4.0, rel=1e-12)
    assert r.numbers["bandwidth_ratio_min"] == pytest.approx(min(ratios), rel=5e-3)
