"""Result archives (JSON) and tables (CSV / Parquet): exact round trips and version metadata."""

from __future__ import annotations

import dataclasses
import datetime
import importlib.util
import json
import math

import casadi
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mountopt
from mountopt import paper_2025
from mountopt.design import (
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    at_most,
    not_worse_than,
    solve,
)
from mountopt.errors import MissingDependencyError
from mountopt.io import (
    SavedResult,
    load_json,
    load_result,
    load_table,
    problems_equal,
    save_json,
    save_result,
    save_table,
)
from mountopt.io.archive import result_to_dict, to_jsonable
from mountopt.metrics import ParameterExpression, PeakForce, RideComfort, StaticSag


def small_problem(**kw) -> DesignProblem:
    args = dict(
        vehicle=paper_2025(),
        variables=[DesignVariable("mounts.*.material.E0", 2e6, 15e6, name="E0"),
                   DesignVariable.position("front_vertical", "x", 0.25, 0.4)],
        objective=PeakForce(n_frequencies=20),
        constraints=[at_most(StaticSag(), 5e-3), MountSystemModeBounds(f_min=5.0, f_max=14.0),
                     not_worse_than(RideComfort(n_frequencies=32), 0.05)],
        mount_model="spring", n_elements=0, name="small")
    args.update(kw)
    return DesignProblem(**args)


@pytest.fixture(scope="module")
def solved():
    return solve(small_problem(), quiet=True)


def assert_same_result(saved: SavedResult, r) -> None:
    for f in dataclasses.fields(r):
        if f.name in ("problem",):
            continue
        a, b = getattr(saved, f.name), getattr(r, f.name)
        if f.name in ("solution", "grids"):
            assert a.keys() == b.keys()
            for k in a:
                np.testing.assert_array_equal(a[k], b[k])
        elif f.name == "peak_checks":
            assert a.keys() == b.keys()
            for k in a:
                for g in ("grid_peak", "fine_peak", "refined_peak", "f_peak"):
                    assert getattr(a[k], g) == getattr(b[k], g)
                np.testing.assert_array_equal(a[k].peak_frequencies, b[k].peak_frequencies)
        elif isinstance(b, float) and math.isnan(b):
            assert math.isnan(a)
        else:
            assert a == b, f.name


def test_result_round_trip_is_exact(solved, tmp_path):
    r = solved
    assert r.success
    path = save_result(r, tmp_path / "result.json")
    saved = load_result(path)
    assert_same_result(saved, r)
    assert saved.x == r.x and saved.vehicle == r.vehicle and saved.vehicle is not r.vehicle
    assert saved.vehicle_before == paper_2025()
    assert (saved.success, saved.status, saved.nit) == (True, r.status, r.nit)
    assert problems_equal(saved.problem, r.problem)
    assert saved.table() == r.table()
    assert saved.epigraph_active() == r.epigraph_active()
    meta = saved.metadata
    assert meta["mountopt_version"] == mountopt.__version__
    assert meta["casadi_version"] == casadi.__version__
    created = datetime.datetime.fromisoformat(meta["created"])
    assert abs((datetime.datetime.now(datetime.timezone.utc) - created).total_seconds()) < 600
    # saving the loaded result again gives the same document (but the timestamp)
    again = result_to_dict(saved)
    first = json.loads(path.read_text())
    for d in (again, first):
        d.pop("created")
    assert again == first


def test_archive_is_strict_json_with_options_fixed_limits(solved, tmp_path):
    r = dataclasses.replace(solved)
    r.objective_fine = math.nan
    path = save_result(r, tmp_path / "r.json")

    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    doc = json.loads(path.read_text(), parse_constant=no_constants)
    assert doc["objective_fine"] == "NaN"
    assert doc["options"] == r.options and doc["options"]["hessian_approximation"]
    assert doc["fixed"] == {} and doc["limits"] == r.limits
    assert set(r.limits) == {"static_sag", "ride_comfort"} and r.limits["static_sag"] == 0.005
    saved = load_result(path)
    assert saved.options == r.options and saved.limits == r.limits
    assert math.isnan(saved.objective_fine)
    assert doc["vehicle_before"]["parameters"]["mounts.front_vertical.D"] == 0.04


def test_run_time_variant_round_trips_and_warm_starts(solved, tmp_path):
    p = solved.problem
    r = solve(p, quiet=True, fixed={"m_p": 130.0}, limits={"static_sag": 0.0055})
    assert r.success and r.fixed == {"m_p": 130.0} and r.limits["static_sag"] == 0.0055
    saved = load_result(save_result(r, tmp_path / "variant.json"))
    assert saved.fixed == r.fixed and saved.limits == r.limits
    assert saved.vehicle_before == r.vehicle_before and saved.vehicle_before.m_p == 130.0
    assert saved.vehicle == r.vehicle
    # an archive warm-starts the next solve like the live result
    again = solve(saved.problem, quiet=True, fixed={"m_p": 130.0},
                  limits={"static_sag": 0.0055}, warm_start=saved.to_result())
    assert again.success and again.nit <= max(10, r.nit // 2)    # measured <= 5
    assert again.fun == pytest.approx(r.fun, rel=1e-6)


def test_failed_result_and_unrepresentable_problem(tmp_path):
    expr = ParameterExpression(lambda P: P["mounts.front_vertical.D"], name="d", unit="m")
    p = small_problem(constraints=[at_most(expr, 0.05)])
    r = solve(p, quiet=True, options={"max_iter": 1})
    assert not r.success and r.vehicle is None
    saved = load_result(save_result(r, tmp_path / "failed.json"))
    assert saved.vehicle is None and not saved.success and saved.status == r.status
    assert saved.problem is None and "function" in saved.problem_reason
    assert saved.last_iterate == r.last_iterate
    assert saved.table().splitlines()[0] == r.table().splitlines()[0]


def test_not_an_archive(tmp_path):
    save_json({"a": 1}, tmp_path / "x.json")
    with pytest.raises(ValueError, match="not a mountopt result archive"):
        load_result(tmp_path / "x.json")


def test_to_jsonable_and_save_json(tmp_path):
    data = {"a": np.arange(3), "b": (1.5, math.inf), "c": np.float32(0.25),
            "z": np.array([1 + 2j]), "v": paper_2025(), 3: None}
    j = to_jsonable(data)
    assert j["a"] == [0, 1, 2] and j["b"] == [1.5, "Infinity"] and j["c"] == 0.25
    assert j["z"] == {"re": [1.0], "im": [2.0]} and j["3"] is None
    assert j["v"]["parameters"]["m"] == 200.0
    doc = load_json(save_json(data, tmp_path / "d.json", kind="mountopt.studies.sweep", n=3))
    assert doc["format"] == "mountopt.studies.sweep" and doc["metadata"]["n"] == 3
    assert doc["metadata"]["mountopt_version"] == mountopt.__version__
    with pytest.raises(TypeError, match="object"):
        to_jsonable(object())


# --------------------------------------------------------------------------- tables

def frame(x: list[float]) -> pd.DataFrame:
    n = len(x)
    return pd.DataFrame({"x": np.array(x, dtype=float), "i": np.arange(n, dtype=np.int64),
                         "label": [f"{k}" for k in range(n)],          # numeric-looking text
                         "ok": [k % 2 == 0 for k in range(n)]})


def assert_frames_equal(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a, b, check_exact=True, check_dtype=False)
    for c in a.columns:
        if a[c].dtype.kind == "f":
            assert np.array_equal(a[c].to_numpy(), b[c].to_numpy(), equal_nan=True)
            real = ~np.isnan(a[c].to_numpy())             # -0.0 stays -0.0 (NaN: no sign)
            assert np.array_equal(np.signbit(a[c].to_numpy()[real]),
                                  np.signbit(b[c].to_numpy()[real]))
        assert a[c].dtype.kind == b[c].dtype.kind or a[c].dtype == object


EDGE = [0.1, 1 / 3, -0.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
        math.inf, -math.inf, math.nan, 123456789.123456789, -1e-300]


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_table_round_trip_is_exact(tmp_path, suffix):
    df = frame(EDGE)
    path = save_table(df, tmp_path / f"t{suffix}", metadata={"study": "sweep", "n": 3})
    back = load_table(path)
    assert_frames_equal(df, back)
    meta = back.attrs["mountopt"]
    assert meta["mountopt_version"] == mountopt.__version__ and meta["study"] == "sweep"
    if suffix == ".csv":
        assert (tmp_path / "t.csv.json").is_file()


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=20))
def test_csv_floats_round_trip_exactly(tmp_path_factory, xs):
    path = tmp_path_factory.mktemp("csv") / "t.csv"
    assert_frames_equal(frame(xs), load_table(save_table(frame(xs), path)))


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_table_index_round_trips(tmp_path, suffix):
    df = frame([1.0, 2.5, 3.0]).set_index(["label", "i"])
    back = load_table(save_table(df, tmp_path / f"t{suffix}"))
    assert list(back.index.names) == ["label", "i"]
    assert back["x"].tolist() == [1.0, 2.5, 3.0]


def test_table_errors(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"\.csv or \.parquet"):
        save_table(frame([1.0]), tmp_path / "t.xlsx")
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyarrow" else real(name, *a))
    with pytest.raises(MissingDependencyError, match=r'pip install "mountopt\[parquet\]"'):
        save_table(frame([1.0]), tmp_path / "t.parquet")
