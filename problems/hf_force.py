"""Minimise the peak force transmitted to the frame above 1 kHz (issue 4).

The motor's electromagnetic orders excite the powertrain above 1 kHz, where
the mounts' internal (standing-wave) resonances carry force into the frame.

- Objective: max over 1-5 kHz of |F_T| per unit vertical force on the
  powertrain (``powertrain_fy``), in epigraph form on 500 frequencies,
  verified afterwards on a grid twice as fine and by a local search.
- Constraints: static sag of the powertrain <= 5 mm; ride comfort (ISO 2631-1
  Wk, road class C, 20 m/s) at most 5 % worse than the preset; powertrain
  rigid-body modes on the mounts within 5-14 Hz (above the sprung pitch mode
  at 3.1 Hz, below the wheel hop at 16.8 Hz); mount mass <= 0.5 kg; the
  vertical mounts at least 0.5 m apart.
- Design (10 variables): D and h of the vertical mounts (front = rear) and of
  the horizontal mounts (front = rear), E0 and E_beta of the elastomer (all
  mounts), the x position of each vertical mount and the y position of each
  horizontal mount (powertrain and frame points moved together).

- IPOPT: the adaptive barrier with the quality-function oracle
  (:data:`IPOPT_OPTIONS`) instead of the package's probing default.

Run: ``mountopt optimize hf_force --out results/`` or ``python problems/hf_force.py``.
"""

from __future__ import annotations

from collections.abc import Sequence

from mountopt.design import (
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    at_least,
    at_most,
    not_worse_than,
)
from mountopt.metrics import MountMass, ParameterCombination, PeakForce, RideComfort, StaticSag
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle, paper_2025
from mountopt.vehicle.units import MPa, mm

IPOPT_OPTIONS = {"mu_oracle": "quality-function"}
"""IPOPT options of this problem's script and file (over the package's defaults).

Measured (issue 21; compiled, N = 80, 500 frequencies, from the preset, a feasible start):
the probing oracle of the defaults takes 112 iterations, this one 50, to the same optimum
(objective equal to 11 digits, on the fine grid too). It is no package default: on
``ride_comfort`` it takes 147 iterations against 50, and on ``motor_orders`` its path ends
where the band peaks are not resolved after three grid refinements.
"""


def design_variables() -> list[DesignVariable]:
    """The mount design of the paper's layout: geometry, moduli, positions."""
    V = DesignVariable
    return [
        V("mounts.front_vertical.D", 20 * mm, 80 * mm, ties=("mounts.rear_vertical.D",),
          name="D_vertical"),
        V("mounts.front_vertical.h", 15 * mm, 80 * mm, ties=("mounts.rear_vertical.h",),
          name="h_vertical"),
        V("mounts.front_horizontal.D", 20 * mm, 80 * mm, ties=("mounts.rear_horizontal.D",),
          name="D_horizontal"),
        V("mounts.front_horizontal.h", 15 * mm, 80 * mm, ties=("mounts.rear_horizontal.h",),
          name="h_horizontal"),
        V("mounts.*.material.E0", 2 * MPa, 15 * MPa, name="E0"),
        V("mounts.*.material.E_beta", 50 * MPa, 1000 * MPa, name="E_beta"),
        V.position("front_vertical", "x", 250 * mm, 400 * mm),
        V.position("rear_vertical", "x", -400 * mm, -250 * mm),
        V.position("front_horizontal", "y", -30 * mm, 70 * mm),
        V.position("rear_horizontal", "y", -105 * mm, -5 * mm),
    ]


def engineering_constraints() -> list:
    """Sag, isolation band of the powertrain modes, mount mass, packaging."""
    spacing = ParameterCombination({"mounts.front_vertical.on_powertrain.x": 1.0,
                                    "mounts.rear_vertical.on_powertrain.x": -1.0},
                                   name="vertical_mount_spacing", unit="m")
    return [at_most(StaticSag(), 5 * mm), MountSystemModeBounds(f_min=5.0, f_max=14.0),
            at_most(MountMass(), 0.5), at_least(spacing, 0.5)]


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 500) -> DesignProblem:
    """The HF-force problem on ``vehicle`` (default the paper preset)."""
    return DesignProblem(
        vehicle=vehicle or paper_2025(),
        variables=design_variables(),
        objective=PeakForce(band=(1000.0, 5000.0), n_frequencies=n_frequencies,
                            excitation="powertrain_fy"),
        constraints=[*engineering_constraints(),
                     not_worse_than(RideComfort(road="average", speeds=20.0), 0.05)],
        n_elements=n_elements, name="hf_force")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "hf_force",
                            options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
