"""The motor as data (vehicle/motor.py): the preset against MODEL.md section 10's literals."""

import pytest

from mountopt.vehicle import paper_2025


def test_the_preset_motor_is_model_md_section_10():
    """Every value of the preset motor against the literals of MODEL.md section 10 (not
    against the shipped TOML, which is written from the same Python preset)."""
    m = paper_2025().motor
    assert (m.pole_pairs, m.slots) == (4, 48)
    assert (m.T_max, m.P_max, m.n_max) == (110.0, 40e3, 6000.0)
    assert (m.reduction, m.rolling_radius) == (4.5, 0.32)
    got = sorted((k.order, k.channel, k.ratio, k.unbalance, k.phase) for k in m.orders)
    assert got == [(1.0, "unbalance", 0.0, 4e-5, 0.0), (24.0, "moment", 0.02, 0.0, 0.0),
                   (48.0, "moment", 0.01, 0.0, 0.0), (96.0, "moment", 0.003, 0.0, 0.0)]
    assert m.n_base == pytest.approx(3472, abs=0.5)             # "n_base ≈ 3472 rpm"
    assert m.road_speed(6000.0) == pytest.approx(44.7, abs=0.05)   # "V ≈ 44.7 m/s"
