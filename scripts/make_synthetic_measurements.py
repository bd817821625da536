"""Write SYNTHETIC measurement sets (MODEL.md section 15): NOT measurements.

Run from the repository root: ``python scripts/make_synthetic_measurements.py``
(or give an output directory). The files it writes are shipped with the
package in ``mountopt/vehicle/data/`` as inputs of the tests, notebook 11, the
README and ``mountopt fit-mount`` / ``mountopt update-model``; real rig and
bench data take the same paths. Every number below is stated here and in the
files' headers.

1. ISO 10846 rig of one bonded block (MODEL.md sections 13 and 15), blocked
   transfer stiffness k_21(f) of the exact rod, in compression
   (``synthetic_block_compression.csv``) and in shear
   (``synthetic_block_shear.csv``):

   - block: D = 40 mm, h = 40 mm, bonded (``block = True``), k_S = 1.0;
   - material: fractional Zener (MODEL.md 11), E0 = 5.5 MPa, E_inf = 60 MPa,
     tau = 2e-6 s, alpha = 0.35, rho = 1100 kg/m³, at its reference
     temperature (23 °C);
   - 200 frequencies log-spaced over 50 Hz – 5 kHz;
   - noise: k_21 multiplied by exp(0.01·(n1 + i·n2)), n1, n2 standard normal,
     independent (1 % in magnitude, 0.01 rad in phase), from
     numpy.random.default_rng(2310) (compression) and (2311) (shear).

2. Vehicle FRFs (``synthetic_vehicle_frf.uff``, UFF dataset 58, binary double):
   the accelerances per unit vertical force on the powertrain (excitation
   ``powertrain_fy``) at the powertrain and frame points of the two vertical
   mounts (channels ``front_vertical.P``, ``front_vertical.S``,
   ``rear_vertical.P``, ``rear_vertical.S``, acceleration along the mount
   axis), of the preset ``paper_2025`` with its mounts as exact rods and these
   assumed values perturbed (the "true" vehicle):

   - c_f 1.0 -> 1.3 kN s/m, c_r 1.4 -> 1.12 kN s/m;
   - every mount's E0 5.5 -> 6.325 MPa (+15 %), E_beta 331 -> 297.9 MPa (−10 %),
     rho 1100 -> 1210 kg/m³ (+10 %);

   400 frequencies log-spaced over 1 Hz – 2 kHz; noise: each value
   multiplied by exp(0.02·(n1 + i·n2)) (2 % in magnitude, 0.02 rad in phase)
   from numpy.random.default_rng(2312); coherence 1 − 0.5·exp(−f/3 Hz)
   (stated, not estimated: lower at the lowest frequencies, where a bench's
   shaker and accelerometers are weakest).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from mountopt.analysis.material.mount_fit import mount_stiffness
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.physics.model import PlanarModel
from mountopt.physics.uff_export import Channel
from mountopt.vehicle.params import Material
from mountopt.vehicle.presets import paper_2025

DATA = Path(__file__).resolve().parents[1] / "mountopt" / "vehicle" / "data"
BLOCK_MATERIAL = dict(law="fractional_zener", E0=5.5e6, E_inf=60e6, tau=2e-6, alpha=0.35,
                      rho=1100.0, shape_k=1.0)
BLOCK_GEOMETRY = dict(D=0.040, h=0.040)
BLOCK_FREQUENCIES = np.geomspace(50.0, 5000.0, 200)
BLOCK_NOISE, BLOCK_SEEDS = 0.01, {"compression": 2310, "shear": 2311}

VEHICLE_TRUTH = {"c_f": 1.3e3, "c_r": 1.12e3, "mounts.*.material.E0": 6.325e6,
                 "mounts.*.material.E_beta": 297.9e6, "mounts.*.material.rho": 1210.0}
VEHICLE_CHANNELS = ("front_vertical.P", "front_vertical.S", "rear_vertical.P",
                    "rear_vertical.S")
VEHICLE_FREQUENCIES = np.geomspace(1.0, 2000.0, 400)
VEHICLE_NOISE, VEHICLE_SEED = 0.02, 2312
FILES = ("synthetic_block_compression.csv", "synthetic_block_shear.csv",
         "synthetic_vehicle_frf.uff")


def block():
    """The bonded block of the ISO 10846 set (a Mount of the preset's geometry)."""
    mt = paper_2025().mounts[0]
    return dataclasses.replace(mt, block=True, material=Material(**BLOCK_MATERIAL),
                               **BLOCK_GEOMETRY)


def _noise(rng: np.random.Generator, n: int, sigma: float) -> np.ndarray:
    return np.exp(sigma * (rng.standard_normal(n) + 1j * rng.standard_normal(n)))


def block_set(direction: str) -> MeasuredFRF:
    f = BLOCK_FREQUENCIES
    k = mount_stiffness(block(), f, "rod", direction=direction)
    k = k * _noise(np.random.default_rng(BLOCK_SEEDS[direction]), f.size, BLOCK_NOISE)
    return MeasuredFRF(frequency=f, channels=(Channel(
        name="k21", quantity="stiffness", excitation="u1", values=k, unit="N/m",
        response=(2, 3 if direction == "compression" else 1), reference=(1, 3 if direction ==
                                                                          "compression" else 1),
        description=f"SYNTHETIC ISO 10846 k21, bonded block, {direction}"),),
        source=f"SYNTHETIC block {direction}")


def vehicle_set() -> MeasuredFRF:
    model = PlanarModel(paper_2025(), mount_model="rod")
    f = VEHICLE_FREQUENCIES
    fr = model.frequency_response(f, excitation="powertrain_fy",
                                  params=model.parameters(VEHICLE_TRUTH))
    rng = np.random.default_rng(VEHICLE_SEED)
    coherence = 1.0 - 0.5 * np.exp(-f / 3.0)
    chans = []
    for c in fr.channels("acceleration", include=("mount_ends",)):
        if c.name in VEHICLE_CHANNELS:
            chans.append(dataclasses.replace(
                c, values=c.values * _noise(rng, f.size, VEHICLE_NOISE), coherence=coherence,
                description="SYNTHETIC: perturbed paper_2025, see the script"))
    return MeasuredFRF(frequency=f, channels=tuple(chans), source="SYNTHETIC vehicle FRFs")


def main(out: Path = DATA) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    m = BLOCK_MATERIAL
    written = []
    for direction in ("compression", "shear"):
        head = (f"SYNTHETIC ISO 10846 blocked transfer stiffness k21 [N/m], made by "
                f"scripts/make_synthetic_measurements.py; NOT a measurement.\n"
                f"bonded block D = h = 40 mm, k_S = 1, {direction}, exact rod; fractional "
                f"Zener E0 = {m['E0']:g} Pa, E_inf = {m['E_inf']:g} Pa, tau = {m['tau']:g} s, "
                f"alpha = {m['alpha']:g}, rho = {m['rho']:g} kg/m^3;\n"
                f"noise exp(0.01 (n1 + i n2)), numpy seed {BLOCK_SEEDS[direction]}.")
        written.append(block_set(direction).to_csv(out / f"synthetic_block_{direction}.csv",
                                                   comment=head))
    written.append(vehicle_set().to_uff(out / "synthetic_vehicle_frf.uff"))
    for p in written:
        print(f"wrote {p} ({p.stat().st_size} bytes)")
    return written


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DATA)
