"""Minimise the peak force transmitted to the frame above 1 kHz (issue 4).

The motor's electromagnetic orders excite the powertrain above 1 kHz, where
the mounts' internal (standing-wave) resonances carry force into the frame.

- Objective: max over 1-5 kHz of |F_T| per unit vertical force on the
  powertrain (``powertrain_fy``), in epigraph form on 500 frequencies,
  verified afterwards on a grid twice as fine and by a local search. IPOPT
  takes 64 of the 500 rows at a time (``working_rows``,
  :mod:`mountopt.design.working_set`), every frequency verified at the optimum.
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

The problem is defined once, in ``hf_force.toml`` (its IPOPT options too);
:func:`make_problem` and :data:`IPOPT_OPTIONS` read it.

Run: ``mountopt optimize hf_force --out results/`` or ``python problems/hf_force.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem, DesignVariable
from mountopt.io.problem_file import load_problem_file, problem_from_file
from mountopt.vehicle import Vehicle

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""

IPOPT_OPTIONS = dict(load_problem_file(FILE).solve_options.get("options") or {})
"""IPOPT options of this problem's script and file (``[solver.ipopt]``, over the package's
defaults): the quality-function oracle.

Measured (issue 21; compiled, N = 80, 500 frequencies, from the preset, a feasible start):
the probing oracle of the defaults takes 112 iterations, this one 50, to the same optimum
(objective equal to 11 digits, on the fine grid too); on the working set of 64 rows
(``working_rows``) 76 and 63, the objective equal to 2·10⁻¹². It is no package default: on
``ride_comfort`` it takes 147 iterations against 50, and on ``motor_orders`` its path ends
where the band peaks are not resolved after three grid refinements.
"""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None) -> DesignProblem:
    """The HF-force problem of :data:`FILE` on ``vehicle`` (default the file's, the paper
    preset); ``n_elements`` and the peak's ``n_frequencies`` default to the file's (80,
    500)."""
    return problem_from_file(FILE, vehicle, n_elements=n_elements,
                             sizes={"PeakForce": {"n_frequencies": n_frequencies}})


def design_variables() -> list[DesignVariable]:
    """The mount design of the paper's layout: geometry, moduli, positions (the file's)."""
    return list(make_problem().variables)


def engineering_constraints() -> list:
    """Sag, isolation band of the powertrain modes, mount mass, packaging (the file's
    constraints but the ride comfort)."""
    return [c for c in make_problem().constraints if c.label != "ride_comfort"]


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "hf_force",
                            options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
