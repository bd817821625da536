"""Write mountopt/vehicle/data/synthetic_dma.csv: a SYNTHETIC DMA sweep, not a measurement.

Run from the repository root: ``python scripts/make_synthetic_dma.py``. The
file it writes is shipped with the package (the tests, notebook 06 and the
README's example of ``mountopt fit-material`` read it); real DMA data take the
same path.

How it is made (stated here and in the file's header):

- law: fractional Zener, E0 = 5.5 MPa, E_inf = 100 MPa, tau = 1e-6 s,
  alpha = 0.4, at T_ref = 23 °C; WLF shift C1 = 6.2, C2 = 145 K (the preset's
  assumed constants, MODEL.md section 11). In 1 Hz – 1 kHz at 23 °C this is
  close to the preset's two-fractional law; above 10 kHz it reaches its
  glassy plateau;
- grid: temperatures −20, 0, 23, 40, 60 °C; 40 frequencies log-spaced over
  0.1 – 100 Hz at each (the range of a typical DMA), 200 rows;
- noise: each of E′ and E″ multiplied by exp(0.02·n), n standard normal,
  independent, from numpy.random.default_rng(2025) (2 % scatter).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mountopt.physics.modulus_laws import wlf_shift, zener_modulus

TRUTH = dict(E0=5.5e6, E_inf=100e6, tau=1e-6, alpha=0.4)
WLF = dict(T_ref=296.15, C1=6.2, C2=145.0)
TEMPERATURES_C = (-20.0, 0.0, 23.0, 40.0, 60.0)
FREQUENCIES_HZ = np.logspace(-1, 2, 40)
NOISE, SEED = 0.02, 2025
OUT = Path(__file__).resolve().parents[1] / "mountopt" / "vehicle" / "data" / "synthetic_dma.csv"


def main() -> None:
    rng = np.random.default_rng(SEED)
    lines = ["# SYNTHETIC DMA data, made by scripts/make_synthetic_dma.py; NOT a measurement.",
             "# fractional Zener E0=5.5e6 Pa, E_inf=1e8 Pa, tau=1e-6 s, alpha=0.4, "
             "T_ref=23 degC;",
             "# WLF C1=6.2, C2=145 K; 2 % log-normal noise on E' and E'', numpy seed 2025.",
             "frequency_hz,temperature_c,storage_pa,loss_pa"]
    for Tc in TEMPERATURES_C:
        aT = wlf_shift(Tc + 273.15, **WLF)
        re, im = zener_modulus(**TRUTH, omega=2 * math.pi * aT * FREQUENCIES_HZ)
        noise = np.exp(NOISE * rng.standard_normal((2, FREQUENCIES_HZ.size)))
        for f, s, lo in zip(FREQUENCIES_HZ, re * noise[0], im * noise[1]):
            lines.append(f"{f:.6g},{Tc:g},{s:.6g},{lo:.6g}")
    OUT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {OUT} ({len(lines) - 4} rows)")


if __name__ == "__main__":
    main()
