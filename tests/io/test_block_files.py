"""Bonded blocks in vehicle files and on the command line (MODEL.md section 13)."""

import dataclasses
import math

import pytest

from mountopt.cli.main import main
from mountopt.errors import ConfigError
from mountopt.io import dump_vehicle, load_vehicle, loads_vehicle
from mountopt.io.vehicle_file import preset_path
from mountopt.studies.block_comparison import compare_pads_blocks
from mountopt.vehicle import paper_2025, paper_2025_blocks


def test_preset_file_is_the_preset_and_round_trips():
    v = load_vehicle(preset_path("paper_2025_blocks"))
    assert v == paper_2025_blocks()
    assert all(m.block and m.material.shape_k == 1.0 for m in v.mounts)
    assert loads_vehicle(dump_vehicle(v)) == v
    soft = dataclasses.replace(v, mounts=tuple(dataclasses.replace(
        m, material=dataclasses.replace(m.material, shape_k=0.55)) for m in v.mounts))
    text = dump_vehicle(soft)
    assert "shape_k = 0.55" in text and text.count("block = true") == 4
    assert loads_vehicle(text) == soft
    pads = dump_vehicle(paper_2025())                     # a pad's file is unchanged
    assert "block" not in pads and "shape_k" not in pads


@pytest.mark.parametrize("old,new,match", [
    ("\nblock = true", "\nblock = \"yes\"", "block"),
    ("\nshape_k = 1.0", "\nshape_k = 2.5", "shape_k"),
    ("\nshape_k = 1.0", "\nshape_k = 0", "shape_k"),
])
def test_bad_block_entries_name_the_key(old, new, match):
    text = preset_path("paper_2025_blocks").read_text().replace(old, new, 1)
    with pytest.raises(ConfigError, match=match):
        loads_vehicle(text)


def test_cli_preset_flag(capsys):
    assert main(["frf", "--preset", "blocks", "--n-freq", "3", "--rows", "3", "--dof",
                 "y_p"]) == 0
    blocks = capsys.readouterr().out
    assert main(["frf", "--n-freq", "3", "--rows", "3", "--dof", "y_p"]) == 0
    assert capsys.readouterr().out != blocks              # the preset was used
    assert main(["frf", "--preset", "blocks", "--vehicle", "v.toml"]) == 2
    err = capsys.readouterr().err
    assert "--preset" in err and "Traceback" not in err


def test_pads_against_blocks_table():
    c = compare_pads_blocks(paper_2025(), n_elements=20, n_freq=200)
    assert c.sag["pads"] == pytest.approx(3.547e-3, rel=1e-3)     # MODEL.md section 7
    assert c.sag["blocks"] == pytest.approx(2.61e-3, rel=1e-2)    # MODEL.md section 13
    # the first clamped shear resonance: Re(κ)h = π with κ = ω·sqrt(ρ/G_a), by hand
    mt = paper_2025().mounts[0]
    f = c.resonances["blocks"]["front_vertical.shear"]
    from mountopt.physics.modulus_laws import material_modulus
    S = mt.D / (4 * mt.h)
    c_b = 1 / (1 + (4 / 9) * (mt.h / mt.D) ** 2 / (1 + (2 / 3) * S * S))
    re, im = material_modulus(mt.material, 2 * math.pi * f)
    G = complex(float(re), float(im)) * c_b / 3
    kh = (2 * math.pi * f * (mt.material.rho / G) ** 0.5 * mt.h).real
    assert kh == pytest.approx(math.pi, rel=1e-4)
    assert "front_vertical.shear" not in c.resonances["pads"]
    assert c.modes["blocks"][0].frequency > c.modes["pads"][0].frequency
    text = c.table()
    assert "static sag [mm]" in text and "2.61" in text
