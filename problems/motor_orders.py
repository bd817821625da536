"""Minimise the worst frame force along the motor's orders over the run-up (issue 12).

What reaches the frame above 1 kHz is the motor's orders (MODEL.md section
10): torque ripple at orders 24, 48, 96 of the preset motor, at the torque of
its full-load traction curve, sweeping 0.4-9.6 kHz over 1000-6000 rpm. This
problem judges a mount design as an NVH engineer does, on the frame force
along those orders, instead of per unit force (``hf_force``).

- Objective: the largest mount force |F_S,i| on the frame along every order
  of the vehicle's motor whose frequency lies in 1-5 kHz while the motor runs
  1000-6000 rpm at full load (:class:`~mountopt.metrics.order_force.OrderForce`), in
  epigraph form on a grid of motor speeds per (order, mount), verified on a
  grid twice as fine and by a local search.
- Constraints: those of ``hf_force`` (static sag <= 5 mm, powertrain modes in
  5-14 Hz, mount mass <= 0.5 kg, vertical mounts >= 0.5 m apart) and ride
  comfort (ISO 2631-1 Wk, road class C, 20 m/s) at most 5 % worse than the preset.
- Design: the 10 variables of ``hf_force``.
- IPOPT: the adaptive barrier with the LOQO oracle (:data:`IPOPT_OPTIONS`) instead of
  the package's probing default, and the limited-memory Hessian's augmented systems solved
  as one extended system.

The problem is defined once, in ``motor_orders.toml`` (its IPOPT options too);
:func:`make_problem` and :data:`IPOPT_OPTIONS` read it.

Run: ``mountopt optimize motor_orders --out results/`` or ``python problems/motor_orders.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem
from mountopt.io.problem_file import load_problem_file, problem_from_file
from mountopt.vehicle import Vehicle

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""

IPOPT_OPTIONS = dict(load_problem_file(FILE).solve_options.get("options") or {})
"""IPOPT options of this problem's script and file (``[solver.ipopt]``, over the package's
defaults): the LOQO barrier oracle, and ``limited_memory_aug_solver = "extended"``.

Measured (issue 21; compiled, N = 80, 81 speeds, from the preset): the probing oracle of
the defaults takes 195 iterations and two grid refinements (113 + 41 + 41; each pass ends
in a long tail at the smallest barrier parameter), this one 88 and none, to the same
objective (grid peak 1.7e-7 relative above, the verified peak 3.3e-4 below: the probing
run's refined peak was left 3.3e-4 above its grid). With the order-force rows
differentiated one speed at a time (last digits of the Jacobian changed) the LOQO path is
the same; the probing path went to 264 iterations with a peak unresolved after three
refinements. Neither oracle resolves the peaks at 79 or 83 speeds: the horizontal mounts
are free within a flat valley of the optimum, and a resonance of the order-24 force slides
into the next gap of the grid after each refinement (docs/results.md).

The limited-memory Hessian is a diagonal plus a low-rank term; IPOPT's default solves each
step's augmented system by Sherman-Morrison updates (a back solve per low-rank column),
"extended" as one larger system, as for ``hf_force_with_pothole``. The same arithmetic up
to rounding (measured, issue 21; compiled, from the preset): the same 88 iterations, the
objective 2·10⁻¹⁶ and the design 1.6·10⁻¹⁰ relative from the default's, the verified peak
equal to 2·10⁻¹⁶, ``kkt_check`` ok with the same residuals; IPOPT's own work (the solve
without the function evaluations) 0.45 -> 0.30 s.

Tried and not adopted: the epigraph on a working set of rows (``working_rows`` in
``[objective]``, shared among the 12 segments). The first working solve alone takes as
many iterations as the 732 rows (91 at 160 rows) and lands in another basin (objective
0.44 against 0.10 of the optimum); the working-set rounds then hop between basins:
160 rows 408 iterations in 7 rounds, the objective 6.9e-6 relative above; 96 rows not
settled after 8 rounds; 256 and 400 rows 291 and 477 iterations with a peak unresolved
after 3 refinements (compiled, load 3, against 88 iterations, 2.2 s IPOPT). A smaller
``acceptable_iter`` (5, 3: 71, 69 iterations) stops in the flat valley 10 % away in the
design, the objective 3e-7 relative: not the same optimum.
"""


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None) -> DesignProblem:
    """The motor-order problem of :data:`FILE` on ``vehicle`` (default the file's, the
    paper preset with its motor).

    ``n_frequencies`` is the number of motor speeds on the (order, mount) segment that
    spans the widest frequency range (the others in proportion; default the file's
    ``n_speeds``, 81); ``n_elements`` defaults to the file's (80).
    """
    return problem_from_file(FILE, vehicle, n_elements=n_elements,
                             sizes={"OrderForce": {"n_speeds": n_frequencies}})


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "motor_orders",
                            options=IPOPT_OPTIONS)


if __name__ == "__main__":
    raise SystemExit(main())
