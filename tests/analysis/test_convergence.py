"""Convergence in N: bookkeeping, the rod and chain responses against the dense oracle,
the observed order and the Richardson estimate."""

import numpy as np
import oracle
import pytest

from mountopt import ParameterError, paper_2025
from mountopt.analysis import convergence, convergence_order, n_sequence, relative_deviation
from mountopt.physics import PlanarModel
from mountopt.plotting import plot_convergence, plot_order


def test_relative_deviation_definitions():
    a, b = np.array([2.0, 2.0, 4.0]), np.array([1.0, 2.0, 4.0])
    assert relative_deviation(a, b, "peak") == pytest.approx(0.25)       # 1 / max(b)
    assert relative_deviation(a, b, "pointwise") == pytest.approx(1.0)   # 1 / b[0]
    with pytest.raises(ParameterError, match="metric"):
        relative_deviation(a, b, "rms")


def test_n_sequence():
    assert n_sequence(5, 2.0, 80) == [5, 10, 20, 40, 80]
    assert n_sequence(5, 2.0, 79) == [5, 10, 20, 40]
    assert n_sequence(1, 1.5, 10) == [1, 2, 3, 4, 6, 9]     # at least +1 each step
    with pytest.raises(ParameterError, match="growth"):
        n_sequence(5, 1.0, 80)
    with pytest.raises(ParameterError, match="n_start"):
        n_sequence(0, 2.0, 80)


def test_forces_are_the_oracles():
    """The study's |F_T| of each N and of the rod equal the dense oracle's."""
    v = paper_2025()
    r = convergence(v, band=(800.0, 4000.0), excitation="powertrain_fy", n_start=2,
                    growth=2.0, n_max=8, n_freq=5, stop=False)
    assert list(r.n) == [2, 4, 8]
    ref = oracle.response(v, r.frequency, 30.0, "powertrain_fy", "rod", 0)
    np.testing.assert_allclose(r.force_rod, np.linalg.norm(ref["F_T"], axis=1), rtol=1e-9)
    for k, N in enumerate(r.n):
        ch = oracle.response(v, r.frequency, 30.0, "powertrain_fy", "chain", int(N))
        np.testing.assert_allclose(r.force[k], np.linalg.norm(ch["F_T"], axis=1), rtol=1e-9)
    assert np.isnan(r.change[0])
    assert r.change[2] == pytest.approx(relative_deviation(r.force[1], r.force[2], "peak"))
    assert r.error[1] == pytest.approx(relative_deviation(r.force[1], r.force_rod, "peak"))


def test_stop_rule_and_table():
    v = paper_2025()
    r = convergence(v, criterion=0.05, band=(1000.0, 5000.0), excitation="powertrain_fy",
                    n_start=5, growth=2.0, n_max=640, n_freq=60, metric="pointwise")
    # the paper's procedure stops at the first N whose change is below the criterion
    assert r.n_converged == r.n[-1]
    assert r.change[-1] < 0.05 and np.all(r.change[1:-1] >= 0.05)
    text = r.table()
    assert f"N needed (change criterion): {r.n_converged}" in text
    assert str(r) == text and "error vs rod" in text
    loose = convergence(v, criterion=0.9, band=(1000.0, 5000.0), n_freq=20, n_max=40)
    assert loose.n_converged == 10 and list(loose.n) == [5, 10]


def test_first_order_convergence_and_richardson_estimate():
    """The MODEL.md chain (N masses rho*A*h/N, none at the ends) misplaces O(1/N) of the
    mount mass: error vs rod ~ 1/N. With doubling the change then equals the error
    (Richardson: error = change/(2^p - 1)), so the 5 % criterion is reliable."""
    v = paper_2025()
    r = convergence(v, band=(1000.0, 5000.0), excitation="powertrain_fy", n_start=10,
                    n_max=160, n_freq=120, metric="pointwise", stop=False)
    assert r.order == pytest.approx(1.0, abs=0.05)
    assert r.change_order == pytest.approx(1.0, abs=0.05)
    # asymptotic range (N = 80, 160): the rod-free estimate is the error
    np.testing.assert_allclose(r.estimated_error[3:], r.error[3:], rtol=0.05)
    assert r.reliable is True
    assert np.all(np.diff(r.error) < 0)


def test_convergence_order_below_cutoff():
    v = paper_2025()
    o = convergence_order(v, band=(1.0, 500.0), n_values=(10, 20, 40, 80), n_freq=60)
    assert o.cutoff_ratio < 0.1
    assert o.order == pytest.approx(1.0, abs=0.06)
    assert np.all(np.abs(o.local_order - 1.0) < 0.08)
    assert "observed order" in o.table()


def test_model_input_keeps_other_mounts_and_errors():
    v = paper_2025()
    names = v.mount_names
    mixed = PlanarModel(v, mount_model={n: ("spring" if "horizontal" in n else "chain")
                                        for n in names}, n_elements=3)
    r = convergence(mixed, band=(1000.0, 3000.0), n_freq=4, n_start=2, n_max=4, stop=False,
                    excitation="powertrain_fy")
    models = {n: ("spring" if "horizontal" in n else "rod") for n in names}
    ref = oracle.response(v, r.frequency, 30.0, "powertrain_fy", models, 0)
    np.testing.assert_allclose(r.force_rod, np.linalg.norm(ref["F_T"], axis=1), rtol=1e-9)
    with pytest.raises(ParameterError, match="no chain"):
        convergence(PlanarModel(v, mount_model="spring"))
    with pytest.raises(ParameterError, match="band"):
        convergence(v, band=(10.0, 1.0))
    with pytest.raises(ParameterError, match="excitation"):
        convergence(v, excitation="wind")


def test_plots_return_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = paper_2025()
    r = convergence(v, band=(1000.0, 3000.0), n_freq=10, n_start=2, n_max=8, stop=False)
    assert plot_convergence(r).get_xscale() == "log"
    o = convergence_order(v, n_values=(4, 8), n_freq=10)
    assert plot_order(o).get_yscale() == "log"
    plt.close("all")
