"""Minimise the peak force above 1 kHz with the mounts as bonded blocks, decoupled (issue 22).

:mod:`hf_force` on :func:`~mountopt.vehicle.presets.paper_2025_blocks`: each mount is a
bonded rubber block whose one part carries compression along its axis (stiffened
by its shape factor) and shear across it (softened by bending), so a block's D and
h set both, and its shear waves resonate from about 0.65 kHz (MODEL.md section 13).

- Objective, design variables (D and h of the vertical and of the horizontal
  blocks, E0 and E_beta, the four positions), bounds and constraints: those of
  :mod:`hf_force`.
- Added: the mount system decoupled, max(|c_xy|, |c_xγ|, |c_yγ|) <= 0.05
  (MODEL.md section 16, :class:`~mountopt.metrics.decoupling.Decoupling`: three
  smooth rows c² <= 0.05², no eigenvectors).
- IPOPT: :data:`hf_force.IPOPT_OPTIONS` (the quality-function barrier oracle), and
  the epigraph on 64 of its 500 rows at a time (``working_rows``), as :mod:`hf_force`.

The problem is defined once, in ``hf_force_blocks.toml``; :func:`make_problem` reads it.

Run: ``mountopt optimize hf_force_blocks --out results/`` or
``python problems/hf_force_blocks.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem
from mountopt.io.problem_file import load_problem_file, problem_from_file
from mountopt.vehicle import Vehicle

__all__ = ["FILE", "IPOPT_OPTIONS", "MAX_COUPLING", "make_problem", "main"]

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""

IPOPT_OPTIONS = dict(load_problem_file(FILE).solve_options.get("options") or {})
"""IPOPT options of the file's ``[solver.ipopt]`` (those of :mod:`hf_force`)."""

MAX_COUPLING = next(c.upper for c in load_problem_file(FILE).problem.constraints
                    if c.label == "decoupling")
"""The bound on every coupling coefficient of the mount system [-] (the file's, 0.05)."""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None) -> DesignProblem:
    """:mod:`hf_force` on ``vehicle`` (default the file's, the bonded-block preset),
    decoupled; ``n_elements`` and the peak's ``n_frequencies`` default to the file's
    (80, 500)."""
    return problem_from_file(FILE, vehicle, n_elements=n_elements,
                             sizes={"PeakForce": {"n_frequencies": n_frequencies}})


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "hf_force_blocks",
                            options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
