"""The transient's surface: the CLI command, the pothole problem file, the metric family
(sensitivity target, sweep column, at_most with the clearance)."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from mountopt.problems import hf_force_with_pothole

from mountopt.analysis import elasticities
from mountopt.cli import main
from mountopt.design import at_most
from mountopt.errors import ParameterError
from mountopt.io.problem_file import load_problem_file, loads_problem
from mountopt.metrics import Excursion, StaticSag
from mountopt.physics.model import PlanarModel
from mountopt.physics.road_events import Bump, Pothole
from mountopt.studies.sweep import sweep
from mountopt.studies.sweep_targets import Evaluate
from mountopt.vehicle import paper_2025

POTHOLE = Pothole(depth=0.05, length=0.5)


def test_cli_transient_writes_png_csv_and_the_library_numbers(tmp_path, capsys, preset):
    out = tmp_path / "tr"
    rc = main(["transient", "--event", "pothole", "--height", "0.05", "--length", "0.5",
               "--speed", "15", "--mount-model", "spring", "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    ref = PlanarModel(preset, mount_model="spring").transient(POTHOLE, 15.0)
    peak_mm = 1e3 * ref.peak_deflections()["rear_vertical"][0]
    row = next(r for r in text.splitlines() if "delta_max.rear_vertical" in r)
    assert float(row.split()[-1]) == pytest.approx(peak_mm, rel=1e-4)
    assert (out / "transient.png").stat().st_size > 10_000
    with open(out / "transient.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    col = rows[0].index("delta.rear_vertical")
    v = np.array([float(r[col]) for r in rows[1:]])
    assert np.allclose(v, ref.deflections["rear_vertical"], rtol=0, atol=1e-12)
    assert "VDV" in (out / "metrics.txt").read_text()


@pytest.mark.parametrize("argv, match", [
    (["--event", "pothole", "--height", "-0.05", "--length", "0.5"], "depth"),
    (["--event", "bump", "--height", "0.03"], "--length"),
    (["--event", "bump", "--height", "0.03", "--length", "60", "--duration", "1"], "longer"),
    (["--event", "hole", "--height", "0.03", "--length", "1"], "invalid choice"),
    (["--profile", "missing.csv"], "cannot be read"),
])
def test_cli_transient_bad_input_is_one_line_and_exit_2(argv, match, tmp_path, capsys):
    rc = main(["transient", *argv, "--mount-model", "spring", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and match in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_shipped_pothole_file_is_the_python_problem():
    from mountopt.io.problem_file import shipped_problem_files
    spec = load_problem_file(shipped_problem_files()["hf_force_with_pothole"])
    ref = hf_force_with_pothole.make_problem()
    assert list(spec.problem.constraints) == list(ref.constraints)
    assert spec.problem.objective == ref.objective
    assert [b.var for b in spec.problem.bound] == [b.var for b in ref.bound]
    exc = [c for c in ref.constraints if isinstance(getattr(c, "metric", None), Excursion)]
    assert [c.metric.mount for c in exc] == [m.name for m in ref.vehicle.mounts]
    assert all(c.upper == 0.008 for c in exc)
    again = loads_problem(spec.dumps())
    assert list(again.problem.constraints) == list(ref.constraints)
    # the file solves as the script does: its IPOPT options are the script's
    assert spec.solve_options["options"] == hf_force_with_pothole.IPOPT_OPTIONS
    assert again.solve_options["options"] == hf_force_with_pothole.IPOPT_OPTIONS


def test_at_most_takes_the_clearance_and_metrics_are_validated():
    e = Excursion(POTHOLE, 15.0, mount="front_vertical", clearance=0.008)
    assert at_most(e).upper == 0.008
    assert e.event == "pothole" and e.height == 0.05                 # the file form
    assert Excursion("pothole", 15.0, mount="front_vertical", height=0.05,
                     length=0.5) == Excursion(POTHOLE, 15.0, mount="front_vertical")
    with pytest.raises(ParameterError, match="clearance"):
        at_most(StaticSag())
    with pytest.raises(ParameterError, match="needs height"):
        Excursion("bump", 15.0, mount="front_vertical")
    with pytest.raises(ParameterError, match="clearance"):
        Excursion(POTHOLE, 15.0, mount="front_vertical", clearance=-1.0)
    with pytest.raises(ParameterError, match="not a mount"):
        model = PlanarModel(paper_2025(), mount_model="spring")
        Excursion(POTHOLE, 15.0, mount="nope").numeric(model, model.p0)


def test_excursion_as_sensitivity_target_and_sweep_column(preset):
    model = PlanarModel(preset, mount_model="spring")
    e = Excursion(Bump(height=0.03, length=1.0), 20.0, mount="rear_vertical", window=0.6)
    name = "mounts.rear_vertical.material.E0"
    res = elasticities(model, e, params=[name])
    k = model.parameter_names.index(name)
    h = 1e-6 * model.p0[k]
    p1, p2 = model.p0.copy(), model.p0.copy()
    p1[k] += h
    p2[k] -= h
    fd = (e.numeric(model, p1) - e.numeric(model, p2)) / (2 * h)
    d = float(res.derivative[list(res.names).index(name)])
    assert d == pytest.approx(fd, rel=1e-5)
    sw = sweep(Evaluate(preset, {"excursion": e}, mount_model="spring"),
               {name: [4e6, 8e6]}, executor="serial", progress=False)
    col = np.asarray(sw.to_frame()["excursion"], dtype=float)
    for v, E0 in zip(col, (4e6, 8e6)):
        p = model.p0.copy()
        p[k] = E0
        assert v == pytest.approx(e.numeric(model, p), rel=1e-12)       # the grid maximum
        peak = model.transient(Bump(height=0.03, length=1.0), 20.0, params=p, check=False)
        ref = peak.peak_deflections()["rear_vertical"][0]
        assert e.check(model, p).refined_peak == pytest.approx(ref, rel=1e-3)
        assert v <= e.check(model, p).refined_peak * (1 + 1e-12)


def test_excursion_constraint_is_met_and_active_at_the_clearance(preset):
    """Softer mounts isolate better and move more: minimising the force transmitted at
    40-200 Hz over the modulus E0 of all mounts, the excursion limit decides the optimum.
    The optimum's E0 is the root of "continuous peak excursion = clearance" found by
    brentq on model.transient (the inverse-FFT route), independently of the NLP."""
    from scipy.optimize import brentq

    from mountopt.design import DesignProblem, DesignVariable, solve
    from mountopt.metrics import PeakForce
    clearance = 0.012
    e = Excursion(POTHOLE, 15.0, mount="rear_vertical", clearance=clearance, n_times=100)
    problem = DesignProblem(
        vehicle=preset, variables=[DesignVariable("mounts.*.material.E0", 2e6, 15e6,
                                                  name="E0")],
        objective=PeakForce(band=(40.0, 200.0), n_frequencies=60, excitation="powertrain_fy"),
        constraints=[at_most(e)], mount_model="spring", name="excursion_test")
    res = solve(problem, quiet=True)
    assert res.success, res.message
    value = next(c.value for c in res.constraints if c.name == "excursion.rear_vertical")
    assert value == pytest.approx(clearance, rel=1e-3)
    model = PlanarModel(preset, mount_model="spring")
    idx = [i for i, n in enumerate(model.parameter_names) if n.endswith("material.E0")]

    def excess(E0):
        p = model.p0.copy()
        p[idx] = E0
        tr = model.transient(POTHOLE, 15.0, params=p, check=False)
        return tr.peak_deflections()["rear_vertical"][0] - clearance

    E0 = brentq(excess, 2e6, 15e6, xtol=1e3)
    assert res.x["E0"] == pytest.approx(E0, rel=5e-3)
