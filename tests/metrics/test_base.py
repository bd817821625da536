"""The band-peak check of :class:`~mountopt.metrics.base.SampledPeak`: its grid peak is
the metric on the optimisation grid, whether it is read off the fine grid's samples (a
pointwise or stretchwise metric) or evaluated on its own."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.metrics import OrderForce, PeakForce
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.motor import paper_motor


def test_the_grid_peak_of_a_check_is_the_metric_on_the_grid(preset):
    model = PlanarModel(preset, n_elements=3)
    p = model.p0.copy()
    p[model.parameter_names.index("mounts.front_vertical.h")] *= 1.2
    rng = np.random.default_rng(3)
    peak = PeakForce(band=(1000.0, 3000.0), n_frequencies=17, excitation="powertrain_fy")
    orders = OrderForce(motor=paper_motor(), rpm=(2000.0, 6000.0), band=(100.0, 2000.0),
                        n_speeds=9)
    for m in (peak, orders):
        grid = m.sample_grid(model)
        d = np.diff(grid)
        inner = np.flatnonzero((d[1:] < 1e6) & (d[:-1] < 1e6)) + 1   # not a segment's end
        moved = grid.copy()
        moved[inner] += 0.3 * d[inner]               # off the default grid, still inside
        for g in (grid, rng.permutation(moved)):
            chk = m.check(model, p, g)
            assert chk.grid_peak == m.numeric(model, p, g)
            # the fine grid holds the grid's points: its peak is at least the grid's
            assert chk.fine_peak >= chk.grid_peak
            assert chk.refined_peak >= chk.fine_peak


def test_a_local_search_point_is_the_metric_at_that_point(preset):
    # the lean route of OrderForce's local searches (a segment's one-point Function) and
    # the default route give the samples of numeric_samples, on every search interval
    model = PlanarModel(preset, n_elements=3)
    p = model.p0
    peak = PeakForce(band=(1000.0, 3000.0), n_frequencies=17, excitation="powertrain_fy")
    orders = OrderForce(motor=paper_motor(), rpm=(2000.0, 6000.0), band=(100.0, 2000.0),
                        n_speeds=9)
    for m in (peak, orders):
        fine = m.refine_grid(model, m.sample_grid(model), 2)
        intervals = m.search_intervals(model, fine)
        assert len(intervals) == (1 if m is peak else orders.layout(model).orders.size)
        for k, (idx, lo, hi, _tol) in enumerate(intervals):
            z = np.array([lo + 0.37 * (hi - lo), lo + 0.81 * (hi - lo)])
            batch = m.numeric_samples(model, p, np.r_[z, fine[idx]])[:2]  # among others
            sample = m.point_sample(model, p, k)
            for zi, bi in zip(z, batch):
                assert sample(zi) == m.numeric_samples(model, p, np.array([zi]))[0]
                assert sample(zi) == pytest.approx(bi, rel=1e-12)
