"""Minimise the worst frame force along the motor's orders over the run-up (issue 12).

What reaches the frame above 1 kHz is the motor's orders (MODEL.md section
10): torque ripple at orders 24, 48, 96 of the preset motor, at the torque of
its full-load traction curve, sweeping 0.4-9.6 kHz over 1000-6000 rpm. This
problem judges a mount design as an NVH engineer does, on the frame force
along those orders, instead of per unit force (``hf_force``).

- Objective: the largest mount force |F_S,i| on the frame along every order
  of the vehicle's motor whose frequency lies in 1-5 kHz while the motor runs
  1000-6000 rpm at full load (:class:`~mountopt.metrics.orders.OrderForce`), in
  epigraph form on a grid of motor speeds per (order, mount), verified on a
  grid twice as fine and by a local search.
- Constraints: those of ``hf_force`` (static sag <= 5 mm, powertrain modes in
  5-14 Hz, mount mass <= 0.5 kg, vertical mounts >= 0.5 m apart) and ride
  comfort (ISO 2631-1 Wk, road class C, 20 m/s) at most 5 % worse than the preset.
- Design: the 10 variables of ``hf_force``.

Run: ``mountopt optimize motor_orders --out results/`` or ``python problems/motor_orders.py``.
"""

from __future__ import annotations

from collections.abc import Sequence

from mountopt.problems.hf_force import design_variables, engineering_constraints

from mountopt.design import DesignProblem, not_worse_than
from mountopt.metrics import RideComfort
from mountopt.metrics.orders import OrderForce
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle, paper_2025


def objective(n_speeds: int = 81) -> OrderForce:
    """The worst mount force along the vehicle's motor orders, 1-5 kHz, 1000-6000 rpm."""
    return OrderForce(rpm=(1000.0, 6000.0), band=(1000.0, 5000.0), quantity="mount",
                      aggregate="peak", n_speeds=n_speeds)


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 81) -> DesignProblem:
    """The motor-order problem on ``vehicle`` (default the paper preset with its motor).

    ``n_frequencies`` is the number of motor speeds on the (order, mount) segment that
    spans the widest frequency range (the others in proportion).
    """
    return DesignProblem(
        vehicle=vehicle or paper_2025(),
        variables=design_variables(),
        objective=objective(n_frequencies),
        constraints=[*engineering_constraints(),
                     not_worse_than(RideComfort(road="average", speeds=20.0), 0.05)],
        n_elements=n_elements, name="motor_orders")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table and the KKT check, write the plots."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "motor_orders")


if __name__ == "__main__":
    raise SystemExit(main())
