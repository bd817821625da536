"""The shipped SYNTHETIC measurement sets are what scripts/make_synthetic_measurements.py
makes (headers, grids, values), and small."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

import mountopt as mo
from mountopt.physics.measured_frf import SYNTHETIC

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "make_synthetic_measurements.py"


def test_the_script_reproduces_the_shipped_files(tmp_path):
    spec = importlib.util.spec_from_file_location("make_synthetic_measurements", SCRIPT)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    script.main(tmp_path)
    assert sum(p.stat().st_size for p in SYNTHETIC.values()) < 200_000
    for name, shipped in SYNTHETIC.items():
        made = tmp_path / shipped.name
        if shipped.suffix == ".csv":
            head = [ln for ln in shipped.read_text().splitlines() if ln.startswith("#")]
            assert head == [ln for ln in made.read_text().splitlines() if ln.startswith("#")]
            assert "SYNTHETIC" in head[0] and "NOT a measurement" in head[0]
        a, b = mo.io.read_frf(shipped), mo.io.read_frf(made)
        assert mo.io.read_frf(name).labels == a.labels          # by its shipped name
        assert np.allclose(a.frequency, b.frequency, rtol=1e-14, atol=0)
        assert a.labels == b.labels
        for ca, cb in zip(a.channels, b.channels):
            assert np.allclose(ca.values, cb.values, rtol=1e-12, atol=0)
    veh = mo.io.read_frf("synthetic_vehicle_frf")
    assert len(veh) == 4 and veh.frequency.size == 400
    assert all(c.description.startswith("SYNTHETIC") for c in veh.channels)
