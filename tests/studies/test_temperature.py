"""The temperature study (studies/temperature.py) against the oracle: the table's numbers.

References: the oracle (tests/support/oracle.py) at the WLF-shifted τ, with a_T, the
ISO 2631-1 weighting and the ISO 8608 road PSD of tests/support/hand_formulas.py
(MODEL.md sections 6 and 11, not the package's functions).
"""

import dataclasses

import hand_formulas
import pytest

from mountopt import paper_2025


def with_materials(veh, tau_factor=1.0):
    """The vehicle with every mount's τ scaled (τ → a_T·τ: the same law at T_ref)."""
    return dataclasses.replace(veh, mounts=tuple(
        dataclasses.replace(mt, material=dataclasses.replace(mt.material,
                                                             tau=mt.material.tau * tau_factor))
        for mt in veh.mounts))


def test_temperature_table_comfort_column_against_the_oracle():
    """a_w on an ISO 8608 class C road (G_d(n0) = 256e-6 m³) at 20 m/s, 0.5-80 Hz, from the
    oracle's rod at the shifted τ (tests/support/hand_formulas.py)."""
    from mountopt.studies.temperature import temperature_table

    tab = temperature_table(paper_2025(), temperatures_c=[23.0, -20.0], n_elements=4)
    for Tc, got in zip(tab["temperature_c"], tab["a_w_road_C_20ms"]):
        a_w = hand_formulas.ride_comfort(
            with_materials(paper_2025(), tau_factor=hand_formulas.wlf(273.15 + Tc)), 20.0)
        assert got == pytest.approx(a_w, rel=5e-3), Tc
    assert tab["a_w_road_C_20ms"][0] == pytest.approx(3.03, abs=0.01)   # the value
