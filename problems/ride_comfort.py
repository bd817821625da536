"""Minimise the ISO 2631-1 weighted RMS seat acceleration on the average road at 20 m/s.

- Objective: a_w of the sprung mass's vertical acceleration (the seat at the
  sprung centre of mass), Wk-weighted over 0.5-80 Hz, road class C
  ("average"), 20 m/s.
- Constraints: those of :mod:`hf_force` (sag <= 5 mm, powertrain modes in
  5-14 Hz, mount mass, spacing), and the peak force above 1 kHz at most 5 %
  worse than the preset.
- Design: the same 10 mount variables as :mod:`hf_force`.

Run: ``mountopt optimize ride_comfort --out results/``.
"""

from __future__ import annotations

from collections.abc import Sequence

from mountopt.problems.hf_force import design_variables, engineering_constraints

from mountopt.design import DesignProblem, not_worse_than
from mountopt.metrics import PeakForce, RideComfort
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle, paper_2025


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 500) -> DesignProblem:
    """The ride-comfort problem on ``vehicle`` (default the paper preset)."""
    return DesignProblem(
        vehicle=vehicle or paper_2025(),
        variables=design_variables(),
        objective=RideComfort(road="average", speeds=20.0),
        constraints=[*engineering_constraints(),
                     not_worse_than(PeakForce(n_frequencies=n_frequencies), 0.05)],
        n_elements=n_elements, name="ride_comfort")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "ride_comfort")


if __name__ == "__main__":
    raise SystemExit(main())
