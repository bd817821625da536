"""Minimise the ISO 2631-1 weighted RMS seat acceleration on the average road at 20 m/s.

- Objective: a_w of the sprung mass's vertical acceleration (the seat at the
  sprung centre of mass), Wk-weighted over 0.5-80 Hz, road class C
  ("average"), 20 m/s.
- Constraints: those of :mod:`hf_force` (sag <= 5 mm, powertrain modes in
  5-14 Hz, mount mass, spacing), and the peak force above 1 kHz at most 5 %
  worse than the preset.
- Design: the same 10 mount variables as :mod:`hf_force`.

The problem is defined once, in ``ride_comfort.toml``; :func:`make_problem` reads it.

Run: ``mountopt optimize ride_comfort --out results/``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem
from mountopt.io.problem_file import problem_from_file
from mountopt.vehicle import Vehicle

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None) -> DesignProblem:
    """The ride-comfort problem of :data:`FILE` on ``vehicle`` (default the file's, the
    paper preset); ``n_elements`` and the peak-force constraint's ``n_frequencies``
    default to the file's (80, 500)."""
    return problem_from_file(FILE, vehicle, n_elements=n_elements,
                             sizes={"PeakForce": {"n_frequencies": n_frequencies}})


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "ride_comfort")


if __name__ == "__main__":
    raise SystemExit(main())
