"""Minimise the peak force above 1 kHz with the powertrain's excursion through a pothole bounded.

:mod:`hf_force` softens and reshapes the mounts to isolate the motor's
electromagnetic orders; soft mounts move most. This problem adds the
snubber clearance: through a half-sine pothole 50 mm deep and 0.5 m long at
15 m/s, the excursion δ_i = q_P − q_S of every mount (the powertrain's
motion relative to the frame along the mount axis) stays below 8 mm at all
times (MODEL.md section 12, :class:`~mountopt.metrics.transient.Excursion`:
one epigraph row per time sample, verified on a grid twice as fine and by a
local search around every maximum, grid points moved onto missed peaks).

- Objective, design variables and the other constraints: those of :mod:`hf_force`.
- Added: ``excursion.<mount> <= 8 mm`` for each of the four mounts.

Run: ``mountopt optimize hf_force_with_pothole --out results/`` or
``python problems/hf_force_with_pothole.py``.
"""

from __future__ import annotations

from collections.abc import Sequence

from mountopt.problems.hf_force import design_variables, engineering_constraints

from mountopt.design import DesignProblem, at_most, not_worse_than
from mountopt.metrics import Excursion, PeakForce, RideComfort
from mountopt.physics.road_events import Pothole
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle, paper_2025
from mountopt.vehicle.units import mm

POTHOLE = Pothole(depth=50 * mm, length=0.5)
"""The design event: a half-sine pothole 50 mm deep and 0.5 m long."""
SPEED = 15.0
"""Speed through the pothole [m/s]."""
CLEARANCE = 8 * mm
"""Allowed excursion at every mount [m] (the snubber clearance)."""


def excursion_constraints(vehicle: Vehicle, n_times: int = 200) -> list:
    """``excursion.<mount> <= CLEARANCE`` for every mount of ``vehicle``: rows every 10 ms
    over the whole record (2 s at the preset), moved onto the peaks by the verification."""
    return [at_most(Excursion(POTHOLE, SPEED, mount=m.name, clearance=CLEARANCE,
                              n_times=n_times))
            for m in vehicle.mounts]


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 500, n_times: int = 200) -> DesignProblem:
    """:mod:`hf_force` on ``vehicle`` (default the paper preset) plus the pothole clearance."""
    vehicle = vehicle or paper_2025()
    return DesignProblem(
        vehicle=vehicle,
        variables=design_variables(),
        objective=PeakForce(band=(1000.0, 5000.0), n_frequencies=n_frequencies,
                            excitation="powertrain_fy"),
        constraints=[*engineering_constraints(),
                     not_worse_than(RideComfort(road="average", speeds=20.0), 0.05),
                     *excursion_constraints(vehicle, n_times)],
        n_elements=n_elements, name="hf_force_with_pothole")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0],
                            "hf_force_with_pothole")


if __name__ == "__main__":
    raise SystemExit(main())
