"""``mountopt export-uff``, ``fit-mount`` and ``update-model`` (MODEL.md section 15):
files another tool reads, the fit tables of the shipped SYNTHETIC sets, one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
import pyuff

import mountopt as mo
from mountopt.cli import main


def test_export_uff_writes_a_file_pyuff_reads(tmp_path, capsys):
    assert main(["export-uff", "--out", str(tmp_path), "--n-freq", "12", "--f-max", "2000",
                 "--mount-model", "spring"]) == 0
    path = tmp_path / "frf_powertrain_fy_acceleration.uff"
    sets = pyuff.UFF(str(path)).read_sets()
    assert len(sets) == 22 and all(s["type"] == 58 and s["func_type"] == 4 for s in sets)
    y_p = next(s for s in sets if s["id1"].strip() == "mountopt y_p:acceleration/powertrain_fy")
    assert (y_p["rsp_node"], y_p["rsp_dir"], y_p["ref_node"], y_p["ref_dir"]) == (4, 2, 4, 2)
    assert y_p["ordinate_axis_units_lab"].strip() == "m/s^2"
    fr = mo.PlanarModel(mo.paper_2025(), mount_model="spring").frequency_response(
        np.geomspace(1.0, 2000.0, 12), excitation="powertrain_fy")
    assert np.array_equal(y_p["data"], fr.acceleration("y_p"))


def test_fit_mount_on_the_shipped_shear_set(tmp_path, capsys):
    rc = main(["fit-mount", "synthetic_block_shear", "--D", "40mm", "--h", "40 mm", "--law",
               "fractional_zener", "--direction", "shear", "--starts", "1", "--out",
               str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and "Solve_Succeeded" in out
    snippet = (tmp_path / "synthetic_block_shear_material.toml").read_text()
    assert "[vehicle.mounts.material]" in snippet and 'law = "fractional_zener"' in snippet
    assert (tmp_path / "synthetic_block_shear_fit.png").is_file()


@pytest.mark.parametrize("argv, flag", [
    (["fit-mount", "synthetic_block_shear", "--D", "-40mm"], "--D"),
    (["fit-mount", "synthetic_block_shear", "--h", "0"], "--h"),
    (["fit-mount", "synthetic_block_shear", "--h", "forty"], "--h"),
    (["update-model", "synthetic_vehicle_frf"], "--parameters"),
])
def test_bad_flags_fail_in_one_line(argv, flag, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and flag in err[0]


def test_a_missing_file_and_an_unknown_parameter_fail_in_one_line(tmp_path, capsys):
    assert main(["fit-mount", str(tmp_path / "none.csv")]) == 2
    assert main(["update-model", "synthetic_vehicle_frf", "--parameters", "c_q",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "none.csv" in err[0] and "'c_q'" in err[1]
