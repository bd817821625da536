"""The rows of a :class:`~mountopt.design.constraints.Constraint`: their bounds alone
(:meth:`~mountopt.design.constraints.Constraint.row_bounds`, what the NLP build reads at the
baseline) are those of its rows."""

from __future__ import annotations

import casadi as ca
import numpy as np

from mountopt.design.constraints import at_least, at_most, not_worse_than
from mountopt.metrics import MountMass, PeakForce, RideComfort, StaticSag
from mountopt.metrics.base import GraphContext
from mountopt.physics.model import PlanarModel


def test_the_row_bounds_are_those_of_the_rows(preset):
    model = PlanarModel(preset, n_elements=3)
    ctx = GraphContext(model, ca.MX.sym("p", len(model.parameter_names)))
    cons = [at_most(StaticSag(), 5e-3), at_least(MountMass(), 0.1),
            not_worse_than(RideComfort(n_frequencies=16), 0.05),
            at_most(PeakForce(band=(1000.0, 3000.0), n_frequencies=7,
                              excitation="powertrain_fy"), 40.0)]
    for con in cons:
        base = con.baseline(model, model.p0)
        e, lo, hi, names = con.rows(ctx, base, "grid.c")
        lo2, hi2, names2 = con.row_bounds(model, base)
        assert np.array_equal(lo, lo2) and np.array_equal(hi, hi2) and names == names2
        assert e.numel() == len(names) == lo.size
        s = con.scale(base)
        b_lo, b_hi = con.bounds(base)
        if isinstance(con.metric, PeakForce):
            assert np.all(hi == (b_hi / s) ** 2) and len(names) == 7
        else:
            assert (lo[0], hi[0]) == (-np.inf if b_lo is None else b_lo / s,
                                      np.inf if b_hi is None else b_hi / s)
