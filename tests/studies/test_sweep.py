"""Sweeps of metrics: values against independently built models, executors agree,
failed points kept, interrupted sweeps resume, plots draw the numbers."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import numpy as np
import pytest

import mountopt as mo
from mountopt.errors import SweepError
from mountopt.metrics import Metric, PeakForce, RideComfort, StaticSag
from mountopt.physics import PlanarModel
from mountopt.studies import Evaluate, load_sweep, sweep

E0 = "mounts.front_vertical.material.E0"
N = 12
VALUES = np.linspace(3e6, 9e6, 4)


@pytest.fixture(scope="module")
def target():
    return Evaluate(mo.paper_2025(), {"peak": PeakForce(n_frequencies=60),
                                      "a_w": RideComfort(n_frequencies=40),
                                      "sag": StaticSag()}, n_elements=N)


def _replaced(vehicle, name, value):
    mounts = tuple(dataclasses.replace(m, material=dataclasses.replace(m.material, E0=value))
                   if m.name == name else m for m in vehicle.mounts)
    return dataclasses.replace(vehicle, mounts=mounts)


@pytest.fixture(scope="module")
def serial(target):
    return sweep(target, {E0: VALUES, "speed": [10.0, 25.0]}, executor="serial",
                 progress=False)


def test_metric_sweep_matches_models_built_for_each_point(serial, target):
    """Each point's value equals the metric of a model built from the replaced vehicle."""
    assert serial.shape == (4, 2)
    for i, E in enumerate(VALUES):
        v = _replaced(target.vehicle, "front_vertical", float(E))
        model = PlanarModel(v, n_elements=N)
        for j, V in enumerate([10.0, 25.0]):
            a_w = RideComfort(n_frequencies=40, speeds=V).numeric(model, model.p0)
            assert serial.values("a_w")[i, j] == pytest.approx(a_w, rel=1e-12)
        assert serial.values("peak")[i, 0] == pytest.approx(
            PeakForce(n_frequencies=60).numeric(model, model.p0), rel=1e-12)
        assert serial.values("sag")[i, 1] == pytest.approx(
            StaticSag().numeric(model, model.p0), rel=1e-12)
    # the speed acts on ride comfort only (the powertrain force has no wheelbase delay)
    assert np.all(serial.values("peak")[:, 0] == serial.values("peak")[:, 1])
    assert not np.allclose(serial.values("a_w")[:, 0], serial.values("a_w")[:, 1])


def test_tidy_frame_and_vehicle(serial, target):
    df = serial.frame
    assert list(df.columns[:2]) == [E0, "speed"]
    assert len(df) == 8 and df["success"].all()
    assert set(df[E0]) == set(VALUES)
    v = serial.vehicle(5)            # E0 = VALUES[2], speed 25
    assert v.mounts[0].material.E0 == pytest.approx(VALUES[2])
    assert v.mounts[1].material.E0 == target.vehicle.mounts[1].material.E0


def test_process_pool_and_dask_give_identical_numbers(serial, target):
    pooled = sweep(target, {E0: VALUES, "speed": [10.0, 25.0]}, executor=2, progress=False)
    for c in ("peak", "a_w", "sag"):
        assert np.array_equal(pooled.values(c), serial.values(c))
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = sweep(target, {E0: VALUES, "speed": [10.0, 25.0]}, executor=client,
                        progress=False)
    for c in ("peak", "a_w", "sag"):
        assert np.array_equal(on_dask.values(c), serial.values(c))


# ------------------------------------------------------------------ failures and resuming

CALLS: list[float] = []
STOP_AT: list[float] = []


@dataclass(frozen=True)
class CountingSag(Metric):
    """The static sag, counting its evaluations; raises KeyboardInterrupt at STOP_AT
    (an interruption) and ValueError at ``fail_at`` (a failed point)."""

    fail_at: float = -1.0
    name: str = "sag"
    unit: str = "m"

    def numeric(self, model, p):
        E = float(p[model.parameter_names.index(E0)])
        if STOP_AT and E >= STOP_AT[0]:
            raise KeyboardInterrupt
        CALLS.append(E)
        if E == self.fail_at:
            raise ValueError("no convergence at this point")
        return StaticSag().numeric(model, p)


def test_failed_point_is_kept_as_a_failed_row():
    values = np.linspace(3e6, 9e6, 5)
    t = Evaluate(mo.paper_2025(), {"sag": CountingSag(fail_at=float(values[2]))},
                 mount_model="spring")
    res = sweep(t, {E0: values}, executor="serial", progress=False)
    ok = res.success
    assert ok.tolist() == [True, True, False, True, True]
    assert "no convergence" in res.records[2]["message"]
    assert np.isnan(res.values("sag")[2]) and np.all(np.isfinite(res.values("sag")[ok]))
    assert len(res.frame) == 5


def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    values = np.linspace(3e6, 9e6, 10)
    t = Evaluate(mo.paper_2025(), {"sag": CountingSag()}, mount_model="spring")
    store = tmp_path / "sweep.jsonl"
    CALLS.clear()
    STOP_AT[:] = [float(values[6])]
    with pytest.raises(KeyboardInterrupt):
        sweep(t, {E0: values}, executor="serial", progress=False, store=store,
              chain_length=3)
    STOP_AT.clear()
    saved = [json.loads(line) for line in store.read_text().splitlines()[1:]]
    assert sorted(r["index"] for r in saved) == [0, 1, 2, 3, 4, 5]   # two whole chains
    CALLS.clear()
    res = sweep(t, {E0: values}, executor="serial", progress=False, store=store,
                chain_length=3)
    assert sorted(CALLS) == sorted(float(v) for v in values[6:])    # only the rest
    assert res.resumed == 6
    full = sweep(t, {E0: values}, executor="serial", progress=False)
    assert np.array_equal(res.values("sag"), full.values("sag"))
    back = load_sweep(store)
    assert np.array_equal(back.values("sag"), full.values("sag"))
    # a different sweep cannot resume this store by mistake
    with pytest.raises(SweepError, match="another sweep"):
        sweep(t, {E0: values[:5]}, executor="serial", progress=False, store=store)


def test_bad_axes_are_named():
    t = Evaluate(mo.paper_2025(), {"sag": StaticSag()}, mount_model="spring")
    with pytest.raises(SweepError, match=r"mounts\.front_vertical\.material\.E0"):
        sweep(t, {"mounts.front_vertical.material.E": [1e6]}, executor="serial")
    with pytest.raises(SweepError, match="not a valid vehicle"):
        sweep(t, {E0: [5e6, -1e6]}, executor="serial")
    with pytest.raises(SweepError, match="one or two"):
        sweep(t, {E0: [5e6], "speed": [1.0], "k_f": [1e4]}, executor="serial")
    with pytest.raises(SweepError, match="speed"):
        sweep(t, {"speed": [0.0, 10.0]}, executor="serial")
    with pytest.raises(ValueError, match="executor"):
        sweep(t, {E0: [5e6]}, executor="threads")


def test_plots_draw_the_swept_numbers(serial):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    one = sweep(Evaluate(mo.paper_2025(), {"sag": StaticSag()}, mount_model="spring"),
                {E0: VALUES}, executor="serial", progress=False)
    ax = one.plot("sag")
    assert np.allclose(ax.lines[0].get_ydata(), one.values("sag"))
    ax = serial.plot("a_w", kind="lines")
    assert np.allclose(ax.lines[1].get_ydata(), serial.values("a_w")[:, 1])
    ax = serial.plot("a_w", kind="contour")
    assert ax.get_xlabel() == "speed" and ax.get_ylabel() == E0
    ax = serial.plot(kind="carpet", x="peak", y="a_w")
    assert np.allclose(ax.lines[0].get_xdata(), serial.values("peak")[0])
    plt.close("all")
