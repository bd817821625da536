"""The hf_force problem held in six scenarios: three temperatures x two E0 tolerances (issue 14).

The nominal ``hf_force`` optimum sits on the 5 mm sag limit, so a produced
part with a softer compound sags more than allowed. Here the same objective
and constraints hold in every scenario of

- the mount temperature at -20, 23 and 60 °C (the WLF shift of the elastomer,
  ``mounts.*.temperature``), times
- the static modulus E0 at 0.85 and 1.15 of the designed value (a ±15 %
  part-to-part tolerance; it scales the design variable E0),

with the worst case over the six scenarios as the objective (the peak
transmitted force over 1-5 kHz, in one epigraph over scenarios and
frequencies). The isolation band of the powertrain modes (5-14 Hz) is a
specification at room temperature and nominal compound: it is imposed at the
nominal vehicle only (``nominal_only``); with it imposed in every scenario
(10 elements, 60 frequencies) IPOPT reports a locally infeasible problem after
1356 iterations: the cold, stiff corner keeps its highest mode at 14.2 Hz while
the hot, soft one is down at 7.5 Hz, and the sag limit holds the soft corner up.

Run: ``mountopt optimize robust_hf --out results/`` or ``python problems/robust_hf.py``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from mountopt.problems import hf_force

from mountopt.design import DesignProblem
from mountopt.design.scenarios import (
    Scenario,
    scenario_product,
    temperature_scenarios,
    tolerance_corners,
)
from mountopt.studies import solve_and_report
from mountopt.vehicle import Vehicle

TEMPERATURES_C = (-20.0, 23.0, 60.0)
E0_TOLERANCE = (0.85, 1.15)
NOMINAL_ONLY = ("mount_system_modes",)


def scenarios() -> list[Scenario]:
    """The six scenarios: temperatures [°C] x E0 factors."""
    return scenario_product(temperature_scenarios(TEMPERATURES_C, unit="degC"),
                            tolerance_corners({"mounts.*.material.E0": E0_TOLERANCE}))


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int = 80,
                 n_frequencies: int = 500, aggregate: str = "worst") -> DesignProblem:
    """The robust HF-force problem on ``vehicle`` (default the paper preset)."""
    plain = hf_force.make_problem(vehicle, n_elements=n_elements, n_frequencies=n_frequencies)
    return dataclasses.replace(plain, scenarios=scenarios(), aggregate=aggregate,
                               nominal_only=NOMINAL_ONLY, name="robust_hf")


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table, the scenario table and the KKT check."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "robust_hf")


if __name__ == "__main__":
    raise SystemExit(main())
