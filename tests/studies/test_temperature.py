"""The temperature study (studies/temperature.py) against the oracle: the table's numbers.

References: the oracle (tests/support/oracle.py) at the WLF-shifted τ, with a_T, the
ISO 2631-1 weighting and the ISO 8608 road PSD written here from MODEL.md sections 6
and 11 (not the package's functions).
"""

import dataclasses
import math

import numpy as np
import oracle
import pytest

from mountopt import paper_2025


def with_materials(veh, tau_factor=1.0):
    """The vehicle with every mount's τ scaled (τ → a_T·τ: the same law at T_ref)."""
    return dataclasses.replace(veh, mounts=tuple(
        dataclasses.replace(mt, material=dataclasses.replace(mt.material,
                                                             tau=mt.material.tau * tau_factor))
        for mt in veh.mounts))


def _wk_abs2(f):
    """|W_k|² of ISO 2631-1 from MODEL.md section 6 (written here)."""
    p = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    W = (1 / (1 + math.sqrt(2) * w1 / p + (w1 / p) ** 2)
         / (1 + math.sqrt(2) * p / w2 + (p / w2) ** 2)
         * (1 + p / w3) / (1 + p / (0.63 * w4) + (p / w4) ** 2)
         * (1 + p / (0.91 * w5) + (p / w5) ** 2) / (1 + p / (0.91 * w6) + (p / w6) ** 2)
         * (w5 / w6) ** 2)
    return np.abs(W) ** 2


def test_temperature_table_comfort_column_against_the_oracle():
    """a_w on an ISO 8608 class C road (G_d(n0) = 256e-6 m³) at 20 m/s, 0.5-80 Hz, from the
    oracle's rod at the shifted τ, the weighting and the road PSD written here."""
    from mountopt.studies.temperature import temperature_table

    tab = temperature_table(paper_2025(), temperatures_c=[23.0, -20.0], n_elements=4)
    f = np.geomspace(0.5, 80.0, 800)
    V = 20.0
    G = 256e-6 * (f / V / 0.1) ** -2.0 / V
    for Tc, got in zip(tab["temperature_c"], tab["a_w_road_C_20ms"]):
        T = 273.15 + Tc
        aT = 10 ** (-6.2 * (T - 296.15) / (145.0 + T - 296.15))
        x = oracle.response(with_materials(paper_2025(), tau_factor=aT), f, V, "road",
                            "rod")["x"][:, 0]
        a_w = math.sqrt(np.trapezoid(_wk_abs2(f) * np.abs((2 * np.pi * f) ** 2 * x) ** 2 * G, f))
        assert got == pytest.approx(a_w, rel=5e-3), Tc
    assert tab["a_w_road_C_20ms"][0] == pytest.approx(3.03, abs=0.01)   # the value
