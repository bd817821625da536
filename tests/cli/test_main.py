"""The command line: every command has --help with --vehicle and --out, prints plain
tables whose numbers are the library's, and fails with one line and status 2."""

from __future__ import annotations

import numpy as np
import pytest

import mountopt as mo
from mountopt.analysis import elasticities
from mountopt.cli import main
from mountopt.cli.main import build_parser
from mountopt.io import save_vehicle
from mountopt.metrics import RideComfort, StaticSag
from mountopt.physics import PlanarModel

COMMANDS = ["reproduce", "frf", "converge", "modes", "optimize", "sensitivity", "sweep",
            "pareto", "campbell", "transient", "export-uff", "fit-mount", "update-model"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help_with_vehicle_and_out(command, capsys):
    assert main([command, "--help"]) == 0          # main returns argparse's exit status
    text = capsys.readouterr().out
    assert "--vehicle" in text and "--out" in text


def test_parser_lists_every_command():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert sorted(sub.choices) == sorted([*COMMANDS, "explore", "fit-material",
                                          "robust-check"])   # no --vehicle


def test_sweep_prints_and_writes_the_metric(tmp_path, capsys):
    vehicle = mo.paper_2025()
    path = tmp_path / "bike.toml"
    save_vehicle(vehicle, path)
    rc = main(["sweep", "--axis", "mounts.front_vertical.material.E0=3e6:9e6:3",
               "--metric", "static_sag", "--mount-model", "spring", "--executor", "serial",
               "--no-progress", "--vehicle", str(path), "--out", str(tmp_path / "out")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "static_sag" in out and "3 points, 0 failed" in out
    import pandas as pd
    df = pd.read_csv(tmp_path / "out" / "sweep.csv")
    model = PlanarModel(vehicle, mount_model="spring")
    for E, sag in zip(df["mounts.front_vertical.material.E0"], df["static_sag"]):
        p = model.parameters({"mounts.front_vertical.material.E0": E})
        assert sag == pytest.approx(StaticSag().numeric(model, p), rel=1e-12)
    assert (tmp_path / "out" / "sweep_static_sag.png").stat().st_size > 0


def test_sensitivity_table_is_the_library_one(capsys):
    assert main(["sensitivity", "--metric", "ride_comfort", "--mount-model", "spring",
                 "--rows", "4", "--fd-check"]) == 0
    out = capsys.readouterr().out
    model = PlanarModel(mo.paper_2025(), mount_model="spring")
    res = elasticities(model, RideComfort(road="C", speeds=20.0))
    rows = [line.split() for line in out.splitlines() if line.strip()[:2] in ("1 ", "2 ")]
    assert rows[0][1] == res.names[0]
    assert float(rows[0][4]) == pytest.approx(res.elasticity[0], abs=1e-5)
    assert "finite-difference check" in out and "OK" in out


@pytest.mark.parametrize("argv, words", [
    (["sweep", "--axis", "k_q=1:2:3", "--executor", "serial"], "k_q"),
    (["sweep", "--axis", "k_f=1:2", "--executor", "serial"], "NAME=START:STOP:N"),
    (["sweep", "--axis", "k_f=-1,2e4", "--executor", "serial", "--mount-model", "spring",
      "--metric", "static_sag"], "k_f"),
    (["sweep", "--axis", "k_f=1e4,2e4", "--metric", "comfort"], "comfort"),
    (["sensitivity", "--params", "k_q"], "k_q"),
    (["sweep", "--axis", "k_f=1e4", "--vehicle", "/nonexistent/bike.toml"], "bike.toml"),
])
def test_bad_input_is_one_line_with_status_2(argv, words, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err and err.startswith("mountopt ")


def test_sweep_over_speed_changes_only_comfort(capsys):
    assert main(["sweep", "--axis", "speed=10,30", "--metric", "ride_comfort", "static_sag",
                 "--mount-model", "spring", "--executor", "serial", "--no-progress"]) == 0
    lines = [ln.split() for ln in capsys.readouterr().out.splitlines()[1:3]]
    a_w = np.array([float(r[1]) for r in lines])
    sag = np.array([float(r[2]) for r in lines])
    assert a_w[0] != a_w[1] and sag[0] == sag[1]


def _small_problem_file(tmp_path):
    """The small trade-off problem of test_pareto as a problem file."""
    from small_problems import tradeoff

    from mountopt.io import save_problem_file
    path = tmp_path / "small.toml"
    save_problem_file(tradeoff(), path, {"jit": False})
    return path, tradeoff


def test_pareto_and_optimisation_sweep_from_a_problem_file(tmp_path, capsys):
    import pandas as pd

    from mountopt.studies import pareto_front
    path, tradeoff = _small_problem_file(tmp_path)
    rc = main(["pareto", "--problem", str(path), "--levels", "1,0.6", "--executor", "serial",
               "--no-progress", "--out", str(tmp_path / "front")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "Pareto front" in out and "Solve_Succeeded" in out
    csv = pd.read_csv(tmp_path / "front" / "front.csv")
    ref = pareto_front(tradeoff(), levels=[1.0, 0.6], executor="serial", progress=False)
    assert np.allclose(csv["objective"], ref.frame["objective"], rtol=1e-9)
    assert (tmp_path / "front" / "pareto_front.png").exists()
    assert (tmp_path / "front" / "point_1.json").exists()

    rc = main(["sweep", "--problem", str(path), "--axis", "m_p=110,140", "--executor",
               "serial", "--no-progress"])
    assert rc == 0
    assert "2 points, 0 failed" in capsys.readouterr().out


def test_modes_and_convergence_tables_are_saved(tmp_path, capsys):
    import pandas as pd

    from mountopt.modal import modes
    assert main(["modes", "--mount-model", "spring", "--f-max", "500",
                 "--out", str(tmp_path)]) == 0
    df = pd.read_csv(tmp_path / "modes.csv")
    ref = modes(mo.paper_2025(), mount_model="spring", f_max=500.0)
    assert np.array_equal(df["f_n_hz"].to_numpy(), ref.frequencies)
    assert list(df["label"]) == ref.labels
    assert np.allclose(df.filter(like="energy.").fillna(0).sum(axis=1), 1.0)
    assert main(["converge", "--excitation", "powertrain_fy", "--f-min", "1000",
                 "--f-max", "5000", "--n-max", "20", "--all", "--out", str(tmp_path)]) == 0
    conv = pd.read_csv(tmp_path / "convergence.csv")
    assert list(conv["N"]) == [5, 10, 20] and conv["change"].iloc[1:].gt(0).all()


def test_receiver_metrics_as_sweep_columns_are_the_oracle(tmp_path, capsys):
    """``--metric receiver`` with the flags of the point, the quantity and W_h: each column
    value is the peak over the band of |W_h·(−ω²)·u_y| at the handlebar, u_y from the dense
    oracle (no package code) on the beam preset with that mount position."""
    import dataclasses

    import oracle
    import pandas as pd

    from mountopt.physics.iso5349 import hand_arm_weighting
    vehicle = mo.paper_2025_beam()
    name = "mounts.front_vertical.on_frame.x"
    rc = main(["sweep", "--axis", f"{name}=0.28,0.36", "--metric", "receiver",
               "--preset", "beam", "--weighting", "Wh", "--point", "handlebar",
               "--f-min", "200", "--f-max", "900", "--n-frequencies", "7",
               "--mount-model", "spring", "--executor", "serial", "--no-progress",
               "--out", str(tmp_path)])
    assert rc == 0
    df = pd.read_csv(tmp_path / "sweep.csv")
    f = np.linspace(200.0, 900.0, 7)
    for x, got in zip(df[name], df["receiver"]):
        mounts = tuple(dataclasses.replace(m, on_frame=dataclasses.replace(m.on_frame, x=x))
                       if m.name == "front_vertical" else m for m in vehicle.mounts)
        o = oracle.response(dataclasses.replace(vehicle, mounts=mounts), f, 20.0,
                            "powertrain_fy", mount_model="spring")
        u_y = o["receivers"]["handlebar"][:, 1]
        level = np.abs(hand_arm_weighting(f) * (2 * np.pi * f) ** 2 * u_y)
        assert got == pytest.approx(float(level.max()), rel=1e-9)


def test_receiver_metric_with_an_unknown_point_is_one_line(capsys):
    assert main(["sensitivity", "--metric", "order_receiver", "--point", "tank",
                 "--mount-model", "spring"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "tank" in err and "handlebar" in err
