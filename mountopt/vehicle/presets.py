"""Ready vehicles. ``paper_2025()`` is the preset of MODEL.md section 7."""

from __future__ import annotations

import math
from pathlib import Path

from mountopt.vehicle.motor import paper_motor
from mountopt.vehicle.params import Material, Mount, Point, Vehicle
from mountopt.vehicle.units import MPa, deg, kN_per_m, mm

__all__ = ["paper_2025", "paper_material", "PRESET_DIR"]

PRESET_DIR = Path(__file__).parent / "data"
"""The folder of the vehicle files shipped with the package (``paper_2025.toml``, ...)."""


def paper_material() -> Material:
    """Mount elastomer of the paper, with the assumed values marked.

    From the paper: E0 = 5.5, Eα = 0.23, Eβ = 331, read as **MPa** (assumed:
    the paper prints kPa, with which four mounts of this size would be ~300 N/m
    and could not carry the 125 kg powertrain).

    Assumed (the paper's parameter list is cut off): τ = 1e-9 s, α = 0.1,
    β = 0.3 (|E| rises about 2x from 1 Hz to 1 kHz, loss factor 0.08 to 0.3,
    typical of filled rubber); ρ = 1100 kg/m³ (rubber).

    Assumed WLF constants (MODEL.md section 11), the Material defaults
    :data:`~mountopt.vehicle.params.PRESET_WLF`:
    T_ref = 296.15 K (23 °C, the mounts' operating temperature by default),
    C1 = 6.2, C2 = 145 K; then a_T ≈ 411 at −20 °C and ≈ 0.055 at 60 °C.
    """
    return Material(E0=5.5 * MPa, E_alpha=0.23 * MPa, E_beta=331 * MPa,
                    tau=1e-9, alpha=0.1, beta=0.3, rho=1100.0)


def paper_2025() -> Vehicle:
    """The motorcycle of the source paper (Int. J. Acoust. Vib., 2025), MODEL.md section 7.

    From the paper: p = 1.4 m, b = 0.7 m, m = 200 kg, I = 38 kg m², k_f = 15 kN/m,
    k_r = 24 kN/m, k_pf = k_pr = 180 kN/m, m_f = 15 kg, m_r = 18 kg,
    m_p = 125 kg, I_p = 8 kg m², x_f1 = 325 mm, y_f1 = 20 mm, x_r1 = 320 mm,
    y_r1 = 55 mm, x_sa = 270 mm, y_sa = 30 mm, and the moduli of
    :func:`paper_material` (read as MPa, assumed).

    Assumed (each a documented choice, the paper's list being cut off):

    - mounts: D = h = 40 mm for all four (static stiffness 173 kN/m each,
      3.5 mm static sag of the powertrain); ρ = 1100 kg/m³; τ = 1e-9 s,
      α = 0.1, β = 0.3;
    - suspension damping c_f = 1.0 kN s/m, c_r = 1.4 kN s/m (sprung bounce
      damping ratio about 0.35);
    - tyre damping c_pf = c_pr = 100 N s/m;
    - swing-arm angle φ = 10° (axle slightly below the pivot) and axial
      stiffness k_sa = 1e8 N/m (an aluminium swing arm);
    - mount layout: front mounts at P = (325, 20) mm, rear at (−320, −55) mm
      on the powertrain; their frame points S at the same x and y = 0 on the
      sprung mass, so the horizontal mounts put no pitch moment on it;
    - the motor :func:`mountopt.vehicle.motor.paper_motor` (MODEL.md section 10;
      the paper has no motor data).

    The number of chain elements (the paper's N = 80) is a model option,
    ``PlanarModel(..., n_elements=80)``, not a vehicle field.
    """
    mat = paper_material()
    D = h = 40 * mm
    front_P, rear_P = Point(x=325 * mm, y=20 * mm), Point(x=-320 * mm, y=-55 * mm)
    front_S, rear_S = Point(x=325 * mm, y=0.0), Point(x=-320 * mm, y=0.0)
    mounts = (
        Mount(name="front_vertical", angle=math.pi / 2, on_powertrain=front_P,
              on_frame=front_S, D=D, h=h, material=mat),
        Mount(name="rear_vertical", angle=math.pi / 2, on_powertrain=rear_P,
              on_frame=rear_S, D=D, h=h, material=mat),
        Mount(name="front_horizontal", angle=0.0, on_powertrain=front_P,
              on_frame=front_S, D=D, h=h, material=mat),
        Mount(name="rear_horizontal", angle=0.0, on_powertrain=rear_P,
              on_frame=rear_S, D=D, h=h, material=mat),
    )
    return Vehicle(p=1.4, b=0.7, m=200.0, I=38.0, m_f=15.0, m_r=18.0, m_p=125.0, I_p=8.0,
                   k_f=15 * kN_per_m, k_r=24 * kN_per_m, c_f=1.0e3, c_r=1.4e3,
                   k_pf=180 * kN_per_m, k_pr=180 * kN_per_m, c_pf=100.0, c_pr=100.0,
                   x_sa=270 * mm, y_sa=30 * mm, phi=10 * deg, k_sa=1e8, mounts=mounts,
                   motor=paper_motor())
