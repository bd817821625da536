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
- IPOPT: :data:`hf_force.IPOPT_OPTIONS` (the quality-function barrier oracle), as
  :mod:`hf_force`.

Run: ``mountopt optimize hf_force_blocks --out results/`` or
``python problems/hf_force_blocks.py``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from mountopt.problems import hf_force
from mountopt.problems.hf_force import IPOPT_OPTIONS

from mountopt.design import DesignProblem, at_most
from mountopt.metrics import Decoupling
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle, paper_2025_blocks

__all__ = ["IPOPT_OPTIONS", "MAX_COUPLING", "make_problem", "main"]

MAX_COUPLING = 0.05
"""The bound on every coupling coefficient of the mount system [-]."""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 500) -> DesignProblem:
    """:mod:`hf_force` on ``vehicle`` (default the bonded-block preset), decoupled."""
    base = hf_force.make_problem(vehicle or paper_2025_blocks(), n_elements=n_elements,
                                 n_frequencies=n_frequencies)
    return dataclasses.replace(base, constraints=[*base.constraints,
                                                  at_most(Decoupling(), MAX_COUPLING)],
                               name="hf_force_blocks")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "hf_force_blocks",
                            options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
