"""Minimise the peak force above 1 kHz with the powertrain's excursion through a pothole bounded.

:mod:`hf_force` softens and reshapes the mounts to isolate the motor's
electromagnetic orders; soft mounts move most. This problem adds the
snubber clearance: through a half-sine pothole 50 mm deep and 0.5 m long at
15 m/s, the excursion δ_i = q_P − q_S of every mount (the powertrain's
motion relative to the frame along the mount axis) stays below 8 mm at all
times (MODEL.md section 12, :class:`~mountopt.metrics.transient_metrics.Excursion`:
one epigraph row per time sample, verified on a grid twice as fine and by a
local search around every maximum, grid points moved onto missed peaks). The
rows cover the first 0.5 s of the record (``window``), where the peaks are: the
tyres leave the pothole at 0.13 s, and after 0.5 s the free decay stays below
4 % of the peak at the optimum (23 % at the preset). The peak check reads the
record after the window too: a tail above the window's peak leaves the design
unverified.

- Objective, design variables and the other constraints: those of :mod:`hf_force`.
- Added: ``excursion.<mount> <= 8 mm`` for each of the four mounts.
- IPOPT: the limited-memory Hessian's augmented systems solved as one extended system
  (:data:`IPOPT_OPTIONS`) instead of IPOPT's default Sherman-Morrison updates.

The problem is defined once, in ``hf_force_with_pothole.toml`` (its IPOPT options too);
:func:`make_problem` and :data:`IPOPT_OPTIONS` read it.

Run: ``mountopt optimize hf_force_with_pothole --out results/`` or
``python problems/hf_force_with_pothole.py``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem
from mountopt.io.problem_file import load_problem_file, problem_from_file
from mountopt.metrics import Excursion
from mountopt.vehicle import Vehicle

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""

IPOPT_OPTIONS = dict(load_problem_file(FILE).solve_options.get("options") or {})
"""IPOPT options of this problem's script and file (``[solver.ipopt]``, over the package's
defaults): ``limited_memory_aug_solver = "extended"``.

The limited-memory Hessian is a diagonal plus a low-rank term; IPOPT's default solves each
step's augmented system by Sherman-Morrison updates, a back solve per column of the
low-rank term, "extended" as one larger system. The same arithmetic up to rounding: the
same 161 iterations and two refinements, the objective 9·10⁻¹¹ relative and the design
7·10⁻⁹ (scaled) from the default's, every excursion over the whole record equal to six
digits, ``kkt_check`` ok; IPOPT's own work (the solve without the function evaluations)
1.1 -> 0.6 s (measured, issue 21). motor_orders takes it too; on hf_force it saves only
0.02-0.12 s and is not set. The LOQO and quality-function barrier oracles took this
problem to 835 and 469 iterations, its band peaks unresolved after three refinements.
"""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None, n_times: int | None = None
                 ) -> DesignProblem:
    """:mod:`hf_force` plus the pothole clearance, as :data:`FILE`, on ``vehicle``
    (default the file's, the paper preset: then one excursion constraint per mount of
    ``vehicle``, as the file's); ``n_elements``, the peak's ``n_frequencies`` and the
    excursions' ``n_times`` default to the file's (80, 500, 50: every 10 ms over the
    first 0.5 s of the record)."""
    problem = problem_from_file(FILE, vehicle, n_elements=n_elements,
                                sizes={"PeakForce": {"n_frequencies": n_frequencies},
                                       "Excursion": {"n_times": n_times}})
    if vehicle is None:
        return problem
    def is_excursion(c: Any) -> bool:
        return isinstance(getattr(c, "metric", None), Excursion)

    excursions = [c for c in problem.constraints if is_excursion(c)]
    other = [c for c in problem.constraints if not is_excursion(c)]
    template = excursions[0]
    per_mount = [dataclasses.replace(template, metric=dataclasses.replace(
        template.metric, mount=m.name, name=f"excursion.{m.name}")) for m in vehicle.mounts]
    return dataclasses.replace(problem, constraints=[*other, *per_mount])


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0],
                            "hf_force_with_pothole", options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
