"""Small design problems the tests share (coarse grids, a few variables, about 1 s each)."""

from __future__ import annotations

import mountopt as mo
from mountopt.design import Constraint, DesignProblem, DesignVariable, at_most
from mountopt.metrics import PeakForce, RideComfort, StaticSag


def tradeoff(level: float = 1.0, vehicle=None) -> DesignProblem:
    """Ride comfort against the peak HF force: 3 variables, N = 4, coarse grids (~1 s)."""
    return DesignProblem(
        vehicle or mo.paper_2025(),
        [DesignVariable("mounts.*.material.E0", 2e6, 2e7, name="E0"),
         DesignVariable("mounts.front_vertical.D", 0.02, 0.08,
                        ties=("mounts.rear_vertical.D",), name="D_v"),
         DesignVariable("mounts.front_vertical.h", 0.02, 0.08,
                        ties=("mounts.rear_vertical.h",), name="h_v")],
        RideComfort(n_frequencies=40),
        [at_most(StaticSag(), 0.006),
         Constraint(PeakForce(n_frequencies=40), upper=level, relative=True,
                    name="peak_force")],
        n_elements=4, name="small_tradeoff")
