"""A design as a whole: physical plausibility, units never guessed, fits that say so,
work refused before it starts, a robust check that resumes.

References: the static deflection of the powertrain on axial springs (K d = W by
hand), pint's own conversion for revolutions, the counting rule of least squares
(more numbers than parameters), the memory estimate against its definition and a
journal resumed against an uninterrupted run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import mountopt as mo
from mountopt.errors import BudgetError, FitError, ParameterError
from mountopt.vehicle.validation import MAX_STATIC_STRAIN, PLAUSIBILITY


def _soft(E0: float) -> mo.Vehicle:
    v = mo.paper_2025()
    return dataclasses.replace(v, mounts=tuple(
        dataclasses.replace(m, material=dataclasses.replace(m.material, E0=E0))
        for m in v.mounts))


def test_a_mount_crushed_under_the_powertrain_is_refused_at_the_stated_strain():
    # the preset: two vertical mounts under the powertrain's weight, at the centre of
    # mass in x (a sum of moments by hand) -> each carries m_p g / 2 along its axis
    v = mo.paper_2025()
    k = v.mounts[0].static_stiffness
    strain = v.m_p * 9.81 / 2 / k / v.mounts[0].h          # 5.5 MPa: 0.089
    E_crush = v.mounts[0].material.E0 * strain / MAX_STATIC_STRAIN
    _soft(1.05 * E_crush)                                   # just holds
    with pytest.raises(ParameterError, match=r"rubber would be crushed.*MPa instead of Pa"):
        _soft(0.95 * E_crush)
    with pytest.raises(ParameterError, match="static deflection"):
        _soft(5.5)                                          # E0 given in MPa
    m = mo.PlanarModel(v, n_elements=2)
    with pytest.raises(ParameterError, match=r"params: .*crushed"):
        m.frequency_response([10.0], params={"mounts.*.material.E0": 5.5})


def test_whole_vehicle_checks_name_the_quantity_and_the_likely_mistake():
    v = mo.paper_2025()
    with pytest.raises(ParameterError, match=r"m_p = 1e-09 kg .*lighter than its mounts"):
        dataclasses.replace(v, m_p=1e-9)
    with pytest.raises(ParameterError, match=r"I_p = 1e-12 .*radius of gyration"):
        dataclasses.replace(v, I_p=1e-12)
    with pytest.raises(ParameterError, match=r"T_ref must be >= 150 K .*did you give °C"):
        dataclasses.replace(v.mounts[0].material, T_ref=23.0)
    with pytest.raises(ParameterError, match=r"height must be <= 0.3 m.*did you give mm"):
        mo.Bump(height=1000.0, length=0.5)
    with pytest.raises(ParameterError, match=r"order must be <= 1000"):
        mo.MotorOrder(order=1e9)
    with pytest.raises(ParameterError, match=r"576000 Hz, beyond the model's validity"):
        dataclasses.replace(mo.paper_motor(), n_max=360000.0)     # 6000 rev/s as rpm
    assert set(PLAUSIBILITY) == {"static strain", "powertrain mass", "radius of gyration",
                                 "temperature", "road event", "motor order"}


def test_the_range_table_of_the_manual_lists_every_plausibility_limit():
    """The README's range table moved to docs/validation.md (linked from the README)."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    text = (root / "docs" / "validation.md").read_text(encoding="utf-8")
    assert "docs/validation.md" in (root / "README.md").read_text(encoding="utf-8")
    for name, limit in PLAUSIBILITY.items():
        assert limit in text, f"docs/validation.md lacks the {name} limit: {limit!r}"


def test_rotational_speeds_in_files_say_revolutions():
    from mountopt.io.vehicle_file import QuantityError, to_si
    assert to_si("6000 rev/s", "rpm") == pytest.approx(360000.0, rel=1e-12)
    assert to_si("100 rps", "rpm") == pytest.approx(6000.0, rel=1e-12)
    assert to_si("6000 rpm", "rpm") == 6000.0 and to_si(6000, "rpm") == 6000.0
    for text in ("6000 Hz", "600 rad/s", "6000 1/s"):
        with pytest.raises(QuantityError, match="ambiguous for a rotational speed"):
            to_si(text, "rpm")


def test_the_cli_reference_temperature_is_kelvin_as_the_api_or_says_celsius(capsys):
    from mountopt.cli.main import main
    assert main(["fit-material", "synthetic_dma", "--t-ref", "23"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--t-ref" in err[0] and "did you give °C" in err[0]


def _dma(n_f: int = 6) -> object:
    import pandas as pd

    from mountopt.physics.modulus_laws import law_modulus, wlf_shift
    f = np.logspace(-1, 2, n_f)
    rows = []
    for Tc in (0.0, 23.0, 60.0):
        aT = wlf_shift(Tc + 273.15, 296.15, 6.2, 145.0)
        re, im = law_modulus("fractional_zener", dict(E0=5.5e6, E_inf=1e8, tau=1e-6,
                                                      alpha=0.4), 2 * math.pi * aT * f)
        rows.append(pd.DataFrame(dict(frequency_hz=f, temperature_c=Tc, storage_pa=re,
                                      loss_pa=im)))
    return pd.concat(rows, ignore_index=True)


def test_fits_that_cannot_be_fitted_say_so():
    d = _dma()
    with pytest.raises(FitError, match=r"2 row\(s\) give 4 numbers .* 6 parameters"):
        mo.material.fit(d.iloc[[0, 7]], law="fractional_zener")
    falling = d.assign(storage_pa=d["storage_pa"].to_numpy()[::-1])
    with pytest.raises(FitError, match=r"'storage_pa' falls with frequency"):
        mo.material.fit(falling, law="fractional_zener")
    # the two-fractional law on Zener data: its two orders merge and their moduli are
    # not determined; the fit says so instead of success with tiny errors
    t = mo.material.fit(d, law="two_fractional", starts=2)
    assert not t.success and t.extra["notes"]


def test_a_transient_beyond_the_memory_budget_is_refused_before_the_work(monkeypatch):
    from mountopt.physics.road_transient import Record, check_record_budget, record_bytes
    rec = Record(duration=2.0, f_max=400.0, dt=1e-3)
    rows = 22
    assert record_bytes(rec, rows) == 4096 * 800 + 32 * rows * 2000
    monkeypatch.setenv("MOUNTOPT_MEMORY_BUDGET", str(3 * record_bytes(rec, rows)))
    check_record_budget(rec, rows, 1)                   # record + doubled = 3 x one
    with pytest.raises(BudgetError, match=r"would allocate about .*shorter duration"):
        check_record_budget(rec, rows, 2)               # 7 x one
    m = mo.PlanarModel(mo.paper_2025(), n_elements=2)
    monkeypatch.setenv("MOUNTOPT_MEMORY_BUDGET", "1e6")
    with pytest.raises(BudgetError, match="memory budget"):
        m.transient(mo.Bump(height=0.05, length=0.5), 15.0, duration=2.0, dt=1e-4)


def test_a_robust_check_resumes_from_its_journal(tmp_path):
    from mountopt.design import DesignProblem, DesignVariable, at_most, solve
    from mountopt.metrics import MountMass, StaticSag
    from mountopt.studies.yield_check import CHUNK, Distribution, robust_check
    p = DesignProblem(mo.paper_2025(), [DesignVariable("mounts.*.D", 0.02, 0.05)],
                      MountMass(), [at_most(StaticSag(), 5e-3)], n_elements=2)
    r = solve(p, quiet=True)
    d = {"m_p": Distribution("normal", 1.0, 0.02)}
    n = 3 * CHUNK
    fresh = robust_check(r, d, n=n, seed=5)
    store = tmp_path / "rc.jsonl"
    robust_check(r, d, n=n, seed=5, store=store)
    lines = store.read_text().splitlines()
    store.write_text("\n".join(lines[:2]) + "\n" + lines[2][:25])   # one chunk and a cut line
    again = robust_check(r, d, n=n, seed=5, store=store)
    assert again.resumed == 1
    assert np.array_equal(again.metrics["static_sag"], fresh.metrics["static_sag"])
    assert again.yield_ == fresh.yield_
    with pytest.raises(mo.MountoptError, match="another robust check"):
        robust_check(r, d, n=n, seed=6, store=store)
    with pytest.raises(mo.DesignError, match="distributions is empty"):
        robust_check(r, {}, n=5)
    with pytest.raises(mo.DesignError, match="seed must be an integer"):
        robust_check(r, d, n=5, seed="abc")
