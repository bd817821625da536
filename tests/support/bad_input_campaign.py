"""A campaign of bad inputs and faults, as a new user would make them; prints a count table.

Run ``python tests/support/bad_input_campaign.py`` (about a minute). Each case is one
call into mountopt with a bad input (it must fail with a clear error) or with
a valid but extreme input (it must give a correct result, or fail honestly).
The outcome of each case is one of:

``clear``
    A mountopt error (or an OSError for a missing file) whose message holds
    every word the case names (the parameter, the flag, the file, ...); for
    the CLI: exit status 2 and one line on stderr naming the flag.
``correct``
    No error, and the case's own check of the result holds (a correct result,
    or an optimisation that reports its failure).
``unclear``
    Any other exception (a bare numpy/CasADi/JSON error, a message that does
    not name the culprit) or, for the CLI, a traceback / other exit status.
``silent``
    A result where an error was due, or a result that fails its check.

tests/system/test_bad_input.py runs every case marked ``fast`` and asserts its outcome
is ``clear`` or ``correct``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import os
import sys
import tempfile
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import mountopt as mo
from mountopt.errors import MountoptError

CATEGORIES = ("API", "params=", "road/comfort arrays", "optimisation", "files", "CLI",
              "killed sweeps", "numerical extremes")
OUTCOMES = ("clear", "correct", "unclear", "silent")
NAN, INF = math.nan, math.inf
BAD_VALUES: tuple[Any, ...] = (NAN, INF, -INF, "abc", None, 1e12, -1e12)
"""Values outside every field's range (or no number at all)."""


@dataclass
class Case:
    """One bad input or fault.

    Attributes
    ----------
    category : str
        One of :data:`CATEGORIES`.
    name : str
        What is tried.
    run : callable
        Does it; returns the result.
    needles : tuple of str
        Expected error: words its message must hold. None: no error expected.
    check : callable, optional
        For ``needles=None``: True if the result is correct / an honest failure.
    fast : bool
        Part of the test suite (tests/system/test_bad_input.py).
    """

    category: str
    name: str
    run: Callable[[], Any]
    needles: tuple[str, ...] | None = ()
    check: Callable[[Any], bool] | None = None
    fast: bool = True
    cli: bool = False


@dataclass
class Outcome:
    case: Case
    kind: str
    detail: str = ""
    extra: dict = field(default_factory=dict)


def classify(case: Case) -> Outcome:
    """Run one case and classify it (see the module docstring)."""
    try:
        with warnings_as_errors():
            result = case.run()
    except (MountoptError, OSError, KeyError) as err:
        text = str(err)
        if case.needles is None:
            ok = isinstance(err, MountoptError)
            return Outcome(case, "clear" if ok else "unclear", f"{type(err).__name__}: {text}")
        missing = [w for w in case.needles if w.lower() not in text.lower()]
        kind = "clear" if not missing else "unclear"
        return Outcome(case, kind, f"{type(err).__name__}: {text}"
                       + (f" [missing {missing}]" if missing else ""))
    except Exception as err:  # noqa: BLE001 - the campaign counts exactly these
        return Outcome(case, "unclear", f"{type(err).__name__}: {err}")
    if case.cli:
        rc, err_text = result
        lines = [ln for ln in err_text.splitlines() if ln.strip()]
        if case.needles is None:
            return Outcome(case, "correct" if case.check(result) else "silent", err_text)
        missing = [w for w in case.needles if w.lower() not in err_text.lower()]
        ok = rc == 2 and len(lines) == 1 and "Traceback" not in err_text and not missing
        if rc == 0:
            return Outcome(case, "silent", f"exit 0: {err_text}")
        return Outcome(case, "clear" if ok else "unclear", f"exit {rc}: {err_text.strip()}")
    if case.needles is not None:
        return Outcome(case, "silent", f"no error; returned {result!r:.200}")
    good = bool(case.check(result)) if case.check else True
    return Outcome(case, "correct" if good else "silent", f"returned {result!r:.200}")


@contextlib.contextmanager
def warnings_as_errors():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --------------------------------------------------------------------------- fixtures

_CACHE: dict[str, Any] = {}


def vehicle() -> mo.Vehicle:
    return mo.paper_2025()


def model() -> Any:
    if "model" not in _CACHE:
        from mountopt.physics.model import PlanarModel
        _CACHE["model"] = PlanarModel(vehicle(), n_elements=2)
    return _CACHE["model"]


def tmpdir() -> Path:
    if "tmp" not in _CACHE:
        _CACHE["tmp"] = Path(tempfile.mkdtemp(prefix="mountopt_campaign_"))
    return _CACHE["tmp"]


def write(name: str, data: str | bytes) -> Path:
    path = tmpdir() / name
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data, encoding="utf-8")
    return path


def cli(*argv: str) -> tuple[int, str]:
    """(exit status, stderr) of ``mountopt argv`` run in this process."""
    from mountopt.cli.main import main
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        rc = main(list(argv))
    return rc, err.getvalue()


# --------------------------------------------------------------------------- cases

def _api_cases() -> list[Case]:
    from mountopt.vehicle.parameter_vector import VEHICLE_SCALARS
    out = []
    v = vehicle()
    for name in VEHICLE_SCALARS:
        for bad in BAD_VALUES:
            out.append(Case("API", f"Vehicle({name}={bad!r})",
                            lambda n=name, b=bad: dataclasses.replace(v, **{n: b}), (n_(name),)))
    mat = v.mounts[0].material
    for name in ("E0", "E_alpha", "E_beta", "tau", "alpha", "beta", "rho"):
        for bad in BAD_VALUES:
            out.append(Case("API", f"Material({name}={bad!r})",
                            lambda n=name, b=bad: dataclasses.replace(mat, **{n: b}), (name,)))
    mt = v.mounts[0]
    for name in ("D", "h", "angle"):
        for bad in BAD_VALUES:
            out.append(Case("API", f"Mount({name}={bad!r})",
                            lambda n=name, b=bad: dataclasses.replace(mt, **{n: b}), (name,)))
    out.append(Case("API", "Vehicle b > p", lambda: dataclasses.replace(v, b=2.0), ("b", "p")))
    out.append(Case("API", "Mount on_powertrain=(nan, 0)",
                    lambda: dataclasses.replace(mt, on_powertrain=(NAN, 0.0)), ("on_powertrain",)))
    out.append(Case("API", "Mount name '1 bad'",
                    lambda: dataclasses.replace(mt, name="1 bad"), ("name",)))
    # metric fields at construction
    from mountopt.metrics.closed_form import MountMass, StaticSag
    from mountopt.metrics.comfort import comfort_label
    from mountopt.metrics.force import PeakForce
    from mountopt.metrics.ride import RideComfort
    metric_cases = [
        ("StaticSag(gravity=-9.81)", lambda: StaticSag(gravity=-9.81), ("gravity",)),
        ("StaticSag(gravity=nan)", lambda: StaticSag(gravity=NAN), ("gravity",)),
        ("StaticSag(point=(nan, 0))", lambda: StaticSag(point=(NAN, 0.0)), ("point",)),
        ("StaticSag(point=3)", lambda: StaticSag(point=3), ("point",)),
        ("RideComfort(seat_x=nan)", lambda: RideComfort(seat_x=NAN), ("seat_x",)),
        ("RideComfort(speeds=-20)", lambda: RideComfort(speeds=-20.0), ("speeds",)),
        ("RideComfort(speeds='fast')", lambda: RideComfort(speeds="fast"), ("speeds",)),
        ("RideComfort(weights=(1, 2)) one speed", lambda: RideComfort(weights=(1.0, 2.0)),
         ("weights",)),
        ("RideComfort(road='Z')", lambda: RideComfort(road="Z"), ("road",)),
        ("RideComfort(n_frequencies=3)", lambda: RideComfort(n_frequencies=3),
         ("n_frequencies",)),
        ("RideComfort(weighting='Wq')", lambda: RideComfort(weighting="Wq"), ("Wq",)),
        ("PeakForce(band=(5000, 1000))", lambda: PeakForce(band=(5000.0, 1000.0)), ("band",)),
        ("PeakForce(band=('a', 'b'))", lambda: PeakForce(band=("a", "b")), ("band",)),
        ("PeakForce(speed=nan)", lambda: PeakForce(speed=NAN), ("speed",)),
        ("PeakForce(n_frequencies=2.5)", lambda: PeakForce(n_frequencies=2.5),
         ("n_frequencies",)),
        ("PeakForce(excitation='wind')", lambda: PeakForce(excitation="wind"), ("excitation",)),
        ("MountMass(mounts='front_vertical')", lambda: MountMass(mounts="front_vertical"),
         ("mounts",)),
        ("MountMass(mounts=('foo',)).numeric", lambda: MountMass(mounts=("foo",)).numeric(
            model(), model().p0), ("foo",)),
        ("frequency_response(f_hz='abc')", lambda: model().frequency_response("abc"),
         ("f_hz",)),
        ("frequency_response(f_hz=[])", lambda: model().frequency_response([]), ("f_hz",)),
        ("frequency_response(f_hz=-1)", lambda: model().frequency_response([-1.0]), ("f_hz",)),
        ("frequency_response(speed=0)", lambda: model().frequency_response([1.0], 0.0),
         ("speed",)),
        ("frequency_response(speed='x')", lambda: model().frequency_response([1.0], "x"),
         ("speed",)),
        ("frequency_response(excitation='wind')",
         lambda: model().frequency_response([1.0], excitation="wind"), ("excitation",)),
        ("PlanarModel(n_elements=-1)",
         lambda: __import__("mountopt.physics.model", fromlist=["x"]).PlanarModel(v, "chain", -1),
         ("n_elements",)),
        ("PlanarModel(mount_model='beam')",
         lambda: __import__("mountopt.physics.model", fromlist=["x"]).PlanarModel(v, "beam"),
         ("mount_model",)),
        ("comfort_label(-0.1)", lambda: comfort_label(-0.1), ("a_w",)),
        ("comfort_label('high')", lambda: comfort_label("high"), ("a_w",)),
    ]
    out += [Case("API", n, f, w) for n, f, w in metric_cases]
    return out


def n_(name: str) -> str:
    return name


def _params_cases() -> list[Case]:
    from mountopt.metrics.force import PeakForce
    out = []
    m = model()
    names = [n for n in m.parameter_names
             if not n.startswith("mounts.") or n.startswith("mounts.front_vertical.")]
    for name in names:
        for bad in (NAN, "abc", 1e12):
            out.append(Case("params=", f"params={{{name!r}: {bad!r}}}",
                            lambda n=name, b=bad: m.frequency_response([100.0], 30.0, "road",
                                                                       params={n: b}), (name,)))
    out += [
        Case("params=", "params m_p=-125, b=2", lambda: m.frequency_response(
            [100.0], params={"m_p": -125.0, "b": 2.0}), ("m_p",)),
        Case("params=", "params b=2 (> p)", lambda: m.frequency_response(
            [100.0], params={"b": 2.0}), ("b", "p")),
        Case("params=", "params all-NaN vector", lambda: m.frequency_response(
            [100.0], params=np.full(m.p0.size, NAN)), ("params",)),
        Case("params=", "params vector too short", lambda: m.frequency_response(
            [100.0], params=m.p0[:-1]), ("params", str(m.p0.size))),
        Case("params=", "params unknown name", lambda: m.frequency_response(
            [100.0], params={"k_front": 1e4}), ("k_front",)),
        Case("params=", "Metric.numeric with a NaN entry", lambda: PeakForce(
            n_frequencies=4).numeric(m, np.where(np.arange(m.p0.size) == 0, NAN, m.p0)),
            ("p",)),
        Case("params=", "unflatten with a string", lambda: mo.unflatten(
            vehicle(), {"k_f": "15 kN/m"}), ("k_f",)),
        Case("params=", "params k_f='15 kN/m'", lambda: m.frequency_response(
            [100.0], params={"k_f": "15 kN/m"}), ("k_f",)),
    ]
    return out


def _array_cases() -> list[Case]:
    from mountopt import comfort, road
    f = np.geomspace(0.5, 80.0, 60)
    acc = (1.0 + 0.5j) * np.ones(f.size)
    G = road.psd(f, 20.0)
    nan_acc = acc.copy()
    nan_acc[7] = NAN
    cases = [
        ("a_w with acc[:-1]", lambda: comfort.weighted_rms_acceleration(acc[:-1], f, G),
         ("acc_frf",)),
        ("a_w with G[:-1]", lambda: comfort.weighted_rms_acceleration(acc, f, G[:-1]), ("G",)),
        ("a_w with NaN in acc", lambda: comfort.weighted_rms_acceleration(nan_acc, f, G),
         ("acc_frf", "7")),
        ("a_w with NaN in G", lambda: comfort.weighted_rms_acceleration(
            acc, f, np.where(np.arange(f.size) == 3, NAN, G)), ("G",)),
        ("a_w with negative G", lambda: comfort.weighted_rms_acceleration(acc, f, -G), ("G",)),
        ("a_w with decreasing f", lambda: comfort.weighted_rms_acceleration(acc, f[::-1], G),
         ("f_hz",)),
        ("a_w with one frequency", lambda: comfort.weighted_rms_acceleration(
            acc[:1], f[:1], G[:1]), ("f_hz",)),
        ("a_w with band (80, 0.5)", lambda: comfort.weighted_rms_acceleration(
            acc, f, G, band=(80.0, 0.5)), ("band",)),
        ("a_w weighting 'Wz'", lambda: comfort.weighted_rms_acceleration(
            acc, f, G, weighting="Wz"), ("Wz",)),
        ("a_w with acc as text", lambda: comfort.weighted_rms_acceleration("abc", f, G),
         ("acc_frf",)),
        ("response_psd short G", lambda: comfort.response_psd(acc, G[:10]), ("G",)),
        ("response_psd NaN H", lambda: comfort.response_psd(nan_acc, G), ("H",)),
        ("rms with S of another length", lambda: comfort.rms(G[:-2], f), ("S",)),
        ("rms with method 'simpson'", lambda: comfort.rms(G, f, method="simpson"),
         ("method",)),
        ("road.psd(f, [10, 20, 30])", lambda: road.psd(f, [10.0, 20.0, 30.0]), ("speed",)),
        ("road.psd(f, -20)", lambda: road.psd(f, -20.0), ("speed",)),
        ("road.psd(f, 20, road='Q')", lambda: road.psd(f, 20.0, "Q"), ("road",)),
        ("road.psd(f, 20, road=-1)", lambda: road.psd(f, 20.0, -1.0), ("road",)),
        ("road.psd(-f, 20)", lambda: road.psd(-f, 20.0), ("f_hz",)),
        ("road.psd(f, 20, waviness=nan)", lambda: road.psd(f, 20.0, waviness=NAN),
         ("waviness",)),
        ("road.psd(f, 20, n0=0)", lambda: road.psd(f, 20.0, n0=0.0), ("n0",)),
    ]
    return [Case("road/comfort arrays", n, fn, w) for n, fn, w in cases]


def _optimisation_cases() -> list[Case]:
    from mountopt.design import DesignProblem, at_most, solve
    from mountopt.design.variables import DesignVariable as DV
    from mountopt.metrics.closed_form import MountMass, StaticSag

    def problem(**kw: Any) -> Any:
        return DesignProblem(vehicle(), [DV("mounts.*.D", 0.02, 0.06)], MountMass(),
                             [at_most(StaticSag(), 5e-3)], n_elements=2, **kw)

    def solved(options: dict) -> Any:
        return solve(problem(), quiet=True, options=options)

    cases = [
        Case("optimisation", "DV bounds as strings", lambda: DV("mounts.*.D", "0.02", "0.08"),
             ("lower",)),
        Case("optimisation", "DV lower > upper", lambda: DV("mounts.*.D", 0.08, 0.02),
             ("bounds",)),
        Case("optimisation", "DV upper nan", lambda: DV("mounts.*.D", 0.02, NAN), ("upper",)),
        Case("optimisation", "DV initial outside", lambda: DV("mounts.*.D", 0.02, 0.08,
                                                               initial=0.1), ("initial",)),
        Case("optimisation", "DV tie 'mirror'", lambda: DV("mounts.*.D", 0.02, 0.08,
                                                            tie="mirror"), ("tie",)),
        Case("optimisation", "DV scale 'exp'", lambda: DV("mounts.*.D", 0.02, 0.08,
                                                           scale="exp"), ("scale",)),
        Case("optimisation", "DV negative diameter bound", lambda: DesignProblem(
            vehicle(), [DV("mounts.*.D", -0.02, 0.06, scale="linear")], MountMass(),
            n_elements=2).nlp(), ("D",)),
        Case("optimisation", "DV path matches nothing", lambda: DesignProblem(
            vehicle(), [DV("mounts.*.diameter", 0.02, 0.06)], MountMass(), n_elements=2).nlp(),
            ("diameter",)),
        Case("optimisation", "at_most(limit='5 mm')", lambda: at_most(StaticSag(), "5 mm"),
             ("upper",)),
        Case("optimisation", "at_most(limit=inf)", lambda: at_most(StaticSag(), INF),
             ("upper",)),
        Case("optimisation", "at_most(StaticSag(gravity=-9.81))",
             lambda: at_most(StaticSag(gravity=-9.81), 0.005), ("gravity",)),
        Case("optimisation", "options tol='abc'", lambda: solved({"tol": "abc"}), ("tol",)),
        Case("optimisation", "options max_iter=-1", lambda: solved({"max_iter": -1}),
             ("max_iter",)),
        Case("optimisation", "options max_iter=2.5", lambda: solved({"max_iter": 2.5}),
             ("max_iter",)),
        Case("optimisation", "options mu_strategy=3", lambda: solved({"mu_strategy": 3}),
             ("mu_strategy",)),
        Case("optimisation", "options max_iters (typo)", lambda: solved({"max_iters": 5}),
             ("max_iters",)),
        Case("optimisation", "max_iter=2: an honest failure", lambda: solved({"max_iter": 2}),
             None, check=lambda r: (not r.success) and "Maximum" in r.status),
        Case("optimisation", "a solvable problem: success and feasible",
             lambda: solved({}), None,
             check=lambda r: r.success and all(c.violation <= 1e-6 * 5e-3
                                              for c in r.constraints)),
    ]
    return cases


def _file_cases() -> list[Case]:
    from mountopt.io.archive import load_json, load_result
    from mountopt.io.problem_file import load_problem_file
    from mountopt.io.tables import load_table
    from mountopt.io.vehicle_file import load_vehicle
    from mountopt.studies.sweep import load_sweep
    from mountopt.vehicle.presets import PRESET_DIR
    good = (Path(PRESET_DIR) / "paper_2025.toml").read_text(encoding="utf-8")
    res = {"format": "mountopt.design.optimization_result", "format_version": 1}
    files = [
        ("load_result empty", load_result, "empty.json", "", ("empty.json",)),
        ("load_result truncated", load_result, "trunc.json",
         '{"format": "mountopt.design.optimization_result", "form', ("trunc.json", ":1")),
        ("load_result corrupted bytes", load_result, "bin.json", b"\x00\xff\x13garbage",
         ("bin.json",)),
        ("load_result a list", load_result, "list.json", "[1, 2]", ("list.json",)),
        ("load_result format 'other'", load_result, "other.json",
         json.dumps({"format": "other", "format_version": 1}), ("other.json", "format")),
        ("load_result format_version 'abc'", load_result, "vabc.json",
         json.dumps({**res, "format_version": "abc"}), ("vabc.json", "format_version")),
        ("load_result format_version 99", load_result, "v99.json",
         json.dumps({**res, "format_version": 99}), ("v99.json", "99")),
        ("load_result no success key", load_result, "nokey.json", json.dumps(res),
         ("nokey.json", "missing")),
        ("load_json truncated", load_json, "t2.json", '{"a": [1, 2', ("t2.json",)),
        ("load_vehicle invalid UTF-8", load_vehicle, "latin1.toml",
         good.replace("# The motorcycle", "# Caf\u00e9 motorcycle").encode("latin-1",
                                                                           "replace"),
         ("latin1.toml", "UTF-8")),
        ("load_vehicle TOML syntax error", load_vehicle, "syntax.toml", "[vehicle\np = 1",
         ("syntax.toml",)),
        ("load_vehicle empty", load_vehicle, "empty.toml", "", ("empty.toml",)),
        ("load_vehicle E0 = 'abc'", load_vehicle, "e0.toml",
         good.replace('E0 = "5.5 MPa"', 'E0 = "abc"', 1), ("e0.toml", "E0")),
        ("load_vehicle E0 = 1e20 Pa", load_vehicle, "e20.toml",
         good.replace('E0 = "5.5 MPa"', 'E0 = "1e20 Pa"', 1), ("e20.toml", "E0", "steel")),
        ("load_vehicle m = -1 kg", load_vehicle, "mneg.toml",
         good.replace('m = "200 kg"', 'm = "-1 kg"', 1), ("mneg.toml", "m")),
        ("load_vehicle mass in m", load_vehicle, "unit.toml",
         good.replace('m = "200 kg"', 'm = "200 m"', 1), ("unit.toml",)),
        ("load_problem_file garbage", load_problem_file, "p.toml", b"\xff\xfe\x00",
         ("p.toml",)),
        ("load_problem_file empty", load_problem_file, "pempty.toml", "", ("pempty.toml",)),
        ("load_sweep truncated header", load_sweep, "s1.jsonl", '{"kind": "mountopt-sw',
         ("s1.jsonl",)),
        ("load_sweep empty", load_sweep, "s2.jsonl", "", ("s2.jsonl",)),
        ("load_sweep another JSON", load_sweep, "s3.jsonl", '{"kind": "other"}\n',
         ("s3.jsonl",)),
        ("load_sweep not UTF-8", load_sweep, "s4.jsonl", b"\xff\xff\n", ("s4.jsonl",)),
    ]
    out = [Case("files", n, lambda f=fn, p=p, d=d: f(write(p, d)), w)
           for n, fn, p, d, w in files]

    def table(sidecar: str | None, csv: str = "a,b\n1,2\n", name: str = "t.csv") -> Any:
        path = write(name, csv)
        if sidecar is not None:
            write(name + ".json", sidecar)
        return load_table(path)
    out += [
        Case("files", "load_table bad sidecar", lambda: table('{"dtypes": ', name="t1.csv"),
             ("t1.csv.json",)),
        Case("files", "load_table empty CSV", lambda: table(None, "", "t2.csv"), ("t2.csv",)),
        Case("files", "load_table garbage parquet", lambda: load_table(
            write("t3.parquet", b"not parquet")), ("t3.parquet",)),
        Case("files", "load_table .xlsx", lambda: load_table(write("t4.xlsx", "x")),
             ("t4.xlsx",)),
        Case("files", "load_result missing file", lambda: load_result(tmpdir() / "no.json"),
             ("no.json",)),
        Case("files", "load_vehicle a directory", lambda: load_vehicle(tmpdir()),
             (tmpdir().name,)),
    ]
    return out


def _cli_cases() -> list[Case]:
    bad_toml = write("cli_bad.toml", b"[vehicle]\nm = \"\xff\"\n")
    runs = [
        (("frf", "--rows", "0"), "--rows"), (("frf", "--rows", "-3"), "--rows"),
        (("frf", "--f-min", "0"), "--f-min"), (("frf", "--f-min", "nan"), "--f-min"),
        (("frf", "--f-min", "100", "--f-max", "10"), "--f-min"),
        (("frf", "--n-freq", "1"), "--n-freq"), (("frf", "--speed", "abc"), "--speed"),
        (("frf", "--speed", "-3"), "--speed"), (("frf", "--n-elements", "2.5"), "--n-elements"),
        (("frf", "--excitation", "wind"), "--excitation"),
        (("frf", "--vehicle", str(bad_toml)), "cli_bad.toml"),
        (("frf", "--vehicle", str(tmpdir() / "none.toml")), "none.toml"),
        (("frf", "--mount-model", "beam"), "--mount-model"),
        (("reproduce", "--n-elements", "-1"), "--n-elements"),
        (("converge", "--criterion", "0"), "--criterion"),
        (("converge", "--growth", "1"), "--growth"), (("converge", "--n-max", "0"), "--n-max"),
        (("converge", "--f-min", "5000", "--f-max", "1"), "--f-min"),
        (("modes", "--f-max", "-1"), "--f-max"), (("modes", "--n-elements", "x"), "--n-elements"),
        (("optimize", "no_such_problem"), "no_such_problem"),
        (("optimize", "hf_force", "--n-elements", "-2"), "--n-elements"),
        (("optimize", "hf_force", "--max-iter", "-1"), "--max-iter"),
        (("optimize", str(tmpdir() / "none_problem.toml")), "none_problem.toml"),
        (("sensitivity", "--rows", "0"), "--rows"), (("sensitivity", "--seat-x", "nan"),
                                                     "--seat-x"),
        (("sensitivity", "--f-min", "6000"), "--f-min"),
        (("sensitivity", "--metric", "loudness"), "--metric"),
        (("sweep", "--axis", "k_f"), "--axis"), (("sweep", "--axis", "k_f=1:2:0"), "--axis"),
        (("sweep", "--axis", "k_f=a:b:3"), "--axis"),
        (("sweep", "--axis", "nosuch=1:2:3", "--executor", "serial", "--no-progress"),
         "nosuch"),
        (("sweep", "--axis", "k_f=-1:2:3", "--executor", "serial", "--no-progress",
          "--metric", "static_sag"), "k_f"),
        (("sweep", "--axis", "k_f=1e4:2e4:2", "--executor", "lots", "--no-progress",
          "--metric", "static_sag"), "executor"),
        (("pareto", "--levels", "a,b"), "--levels"), (("pareto", "--n-points", "1"),
                                                     "--n-points"),
        (("pareto", "--max-iter", "x"), "--max-iter"),
        (("pareto", "--problem", "nosuch"), "nosuch"),
        (("nosuchcommand",), "nosuchcommand"),
        (("explore", "--port", "abc"), "--port"),
        (("explore", "--vehicle", str(bad_toml)), "cli_bad.toml"),
        (("fit-material", str(tmpdir() / "none.csv")), "none.csv"),
        (("fit-material", "data.csv", "--c1", "-1"), "--c1"),
        (("fit-material", "data.csv", "--starts", "0"), "--starts"),
        (("fit-mount", str(tmpdir() / "none_k21.csv")), "none_k21.csv"),
        (("fit-mount", "synthetic_block_shear", "--D", "-40mm"), "--D"),
        (("fit-mount", "synthetic_block_shear", "--h", "2 m"), "--h"),
        (("fit-mount", "synthetic_block_shear", "--free", "E_q"), "free"),
        (("fit-mount", "synthetic_block_shear", "--starts", "0"), "--starts"),
        (("update-model", "synthetic_vehicle_frf"), "--parameters"),
        (("update-model", "synthetic_vehicle_frf", "--parameters", "nosuch"), "nosuch"),
        (("update-model", str(tmpdir() / "none.uff"), "--parameters", "c_f"), "none.uff"),
        (("export-uff", "--n-freq", "1"), "--n-freq"),
        (("export-uff", "--f-min", "5000", "--f-max", "1"), "--f-min"),
        (("export-uff", "--quantity", "jerk"), "--quantity"),
    ]
    return [Case("CLI", "mountopt " + " ".join(a), lambda a=a: cli(*a), (w,), cli=True)
            for a, w in runs]


def _sweep_target() -> Any:
    from mountopt.metrics.closed_form import MountMass, StaticSag
    from mountopt.studies.sweep_targets import Evaluate
    return Evaluate(vehicle(), {"sag": StaticSag(), "mass": MountMass()}, n_elements=2)


AXIS = "mounts.front_vertical.material.E0"


def glued_line_resumes() -> list[int]:
    """Cut the journal's last line, resume, three times: the resumed counts are 3, 5, 5.

    Six points; the journal keeps three whole records and a cut fourth; each
    resume recomputes what is missing, then the last record is cut again. A
    record glued onto the cut line would be lost a second time (3, 4, 4...).
    """
    from mountopt.studies.sweep import sweep
    path = tmpdir() / "glued.jsonl"
    path.unlink(missing_ok=True)
    axes = {AXIS: np.linspace(3e6, 9e6, 6)}
    sweep(_sweep_target(), axes, executor="serial", store=path, progress=False)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:4]) + lines[4][:10])    # header, 3 records, a cut line
    counts = []
    for _ in range(3):
        r = sweep(_sweep_target(), axes, executor="serial", store=path, progress=False)
        counts.append(r.resumed)
        text = path.read_text()
        path.write_text(text[:-5])                         # cut the last record again
    return counts


def _sweep_cases() -> list[Case]:
    from mountopt.studies.sweep import sweep
    axes = {AXIS: np.linspace(3e6, 9e6, 4)}

    def other_sweep() -> Any:
        path = tmpdir() / "other.jsonl"
        path.unlink(missing_ok=True)
        sweep(_sweep_target(), axes, executor="serial", store=path, progress=False)
        return sweep(_sweep_target(), {AXIS: np.linspace(1e6, 2e6, 3)}, executor="serial",
                     store=path, progress=False)

    def garbage_middle() -> Any:
        path = tmpdir() / "garbage.jsonl"
        path.unlink(missing_ok=True)
        full = sweep(_sweep_target(), axes, executor="serial", store=path, progress=False)
        lines = path.read_text().splitlines(keepends=True)
        path.write_text(lines[0] + lines[1] + "@@ not json @@\n" + lines[3] + '{"x": 1}\n')
        again = sweep(_sweep_target(), axes, executor="serial", store=path, progress=False)
        return full, again

    return [
        Case("killed sweeps", "cut last line, three resumes", glued_line_resumes, None,
             check=lambda c: c == [3, 5, 5]),
        Case("killed sweeps", "journal of another sweep", other_sweep, ("signature",)),
        Case("killed sweeps", "garbage lines in the journal: recomputed, same table",
             garbage_middle, None, check=lambda r: r[1].resumed == 2 and np.array_equal(
                 r[0].values("sag"), r[1].values("sag"))),
        Case("killed sweeps", "SIGKILL mid-run and resume", lambda: killed_sweep(tmpdir()),
             None, check=lambda r: r["ok"], fast=False),
    ]


def killed_sweep(where: Path, n: int = 24) -> dict[str, Any]:
    """Run a sweep in a subprocess, SIGKILL it mid-run, resume; compare with a fresh run.

    Returns a dict: ``ok`` (no point lost or recomputed, identical table), the
    number of points journaled before the kill, and the resumed count.
    """
    import signal
    import subprocess
    import time
    store = where / "killed.jsonl"
    store.unlink(missing_ok=True)
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r})\n"
            "import bad_input_campaign as c, numpy as np, time\n"
            "from mountopt.studies.sweep import sweep\n"
            "s = sys.modules['mountopt.studies.sweep']\n"
            "orig = s.evaluate_chain\n"
            "def slow(target, points):\n"
            "    time.sleep(0.15)\n"
            "    return orig(target, points)\n"
            "s.evaluate_chain = slow\n"
            f"sweep(c._sweep_target(), {{c.AXIS: np.linspace(3e6, 9e6, {n})}},"
            f" executor='serial', store={str(store)!r}, progress=False, chain_length=1)\n")
    log = where / "killed.log"
    with log.open("w") as fh:
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                                stderr=fh)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if store.exists() and len(store.read_text().splitlines()) >= 1 + n // 3:
            break
        if proc.poll() is not None:
            raise RuntimeError(f"the sweep subprocess ended early: {log.read_text()!r}")
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = [json.loads(ln)["index"] for ln in store.read_text().splitlines()[1:]
              if ln.strip().endswith("}")]
    from mountopt.studies.sweep import sweep
    computed: list[int] = []
    s = sys.modules["mountopt.studies.sweep"]
    orig = s.evaluate_chain

    def spy(target: Any, points: list[dict]) -> list[dict]:
        computed.extend(p["index"] for p in points)
        return orig(target, points)
    s.evaluate_chain = spy
    try:
        resumed = sweep(_sweep_target(), {AXIS: np.linspace(3e6, 9e6, n)}, executor="serial",
                        store=store, progress=False, chain_length=1)
    finally:
        s.evaluate_chain = orig
    fresh = sweep(_sweep_target(), {AXIS: np.linspace(3e6, 9e6, n)}, executor="serial",
                  progress=False)
    ok = (0 < len(before) < n and resumed.resumed == len(set(before))
          and sorted(computed) == sorted(set(range(n)) - set(before))
          and all(np.array_equal(resumed.values(c), fresh.values(c)) for c in fresh.columns))
    return {"ok": ok, "journaled": len(before), "resumed": resumed.resumed,
            "recomputed": len(computed)}


def _extreme_cases() -> list[Case]:
    m = model()
    names = [n for n in m.parameter_names if n.endswith(".material.E0")]

    def fy_static(E: float) -> float:
        fr = m.frequency_response([1e-3], 30.0, "powertrain_fy", params={n: E for n in names})
        return float(fr.transmitted_force_norm[0])

    def road_static(f: float, V: float) -> float:
        return abs(complex(m.frequency_response([f], V, "road")["y"][0]))

    cases = [
        Case("numerical extremes", "E0 = 2.1e11 Pa (steel): static |F_T|/F_y = 1",
             lambda: fy_static(2.1e11), None, check=lambda x: abs(x - 1.0) < 1e-3),
        Case("numerical extremes", "E0 = 1e3 Pa: static |F_T|/F_y = 1",
             lambda: fy_static(1e3), None, check=lambda x: abs(x - 1.0) < 1e-3),
        Case("numerical extremes", "E0 = 1e20 Pa: rejected", lambda: fy_static(1e20),
             ("E0", "steel")),
        Case("numerical extremes", "E0 = 1e50 Pa: rejected", lambda: fy_static(1e50), ("E0",)),
        Case("numerical extremes", "E0 = 1e200 Pa: rejected", lambda: fy_static(1e200),
             ("E0",)),
        Case("numerical extremes", "road at 1e-4 Hz: |y| = 1", lambda: road_static(1e-4, 30.0),
             None, check=lambda x: abs(x - 1.0) < 1e-6),
        # quasi-static, the centre of mass midway (b = p/2) follows the mean of the two
        # wheel inputs: |y| = |1 + exp(-i w p/V)|/2 = cos(w p / 2V)
        Case("numerical extremes", "road at 0.1 m/s, 1e-3 Hz: |y| = cos(w p / 2V)",
             lambda: road_static(1e-3, 0.1), None,
             check=lambda x: abs(x - math.cos(2e-3 * math.pi * 1.4 / 0.2)) < 1e-4),
        Case("numerical extremes", "road at 150 m/s, 1 Hz: finite",
             lambda: road_static(1.0, 150.0), None, check=math.isfinite),
        Case("numerical extremes", "road at 1e5 Hz: finite and tiny",
             lambda: road_static(1e5, 30.0), None, check=lambda x: 0 <= x < 1e-6),
        Case("numerical extremes", "speed 1e4 m/s: rejected",
             lambda: m.frequency_response([1.0], 1e4), ("speed",)),
        Case("numerical extremes", "mass 5 t: rejected",
             lambda: dataclasses.replace(vehicle(), m=5000.0), ("m", "tonne")),
        Case("numerical extremes", "rho of 1e6 kg/m^3: rejected",
             lambda: dataclasses.replace(vehicle().mounts[0].material, rho=1e6), ("rho",)),
        Case("numerical extremes", "alpha = 1e-9: finite response",
             lambda: m.frequency_response([10.0, 1e3], params={
                 "mounts.front_vertical.material.alpha": 1e-9}).transmitted_force_norm, None,
             check=lambda x: np.all(np.isfinite(x))),
        Case("numerical extremes", "k_sa = 1e10 N/m: finite, static force 1",
             lambda: float(m.frequency_response([1e-3], 30.0, "powertrain_fy", params={
                 "k_sa": 1e10}).transmitted_force_norm[0]), None,
             check=lambda x: 0.0 <= x <= 1.0 + 1e-6),
        Case("numerical extremes", "1e5 frequencies: finite",
             lambda: m.frequency_response(np.geomspace(0.1, 5000.0, 100000), 30.0,
                                          "powertrain_fy").transmitted_force_norm, None,
             check=lambda x: x.size == 100000 and np.all(np.isfinite(x)), fast=False),
    ]
    return cases


def all_cases() -> list[Case]:
    return (_api_cases() + _params_cases() + _array_cases() + _optimisation_cases()
            + _file_cases() + _cli_cases() + _sweep_cases() + _extreme_cases())


def run(cases: list[Case] | None = None) -> list[Outcome]:
    return [classify(c) for c in (all_cases() if cases is None else cases)]


def count_table(counts: Counter, categories: tuple[str, ...], outcomes: tuple[str, ...],
                widths: tuple[int, int] = (22, 9)) -> str:
    """Counts by (category, outcome) as a text table with row and column totals."""
    wc, wk = widths
    head = f"{'category':<{wc}}" + "".join(f"{k:>{wk}}" for k in outcomes) + f"{'total':>8}"
    rows = [head, "-" * len(head)]
    for cat in categories:
        n = [counts[(cat, k)] for k in outcomes]
        rows.append(f"{cat:<{wc}}" + "".join(f"{x:>{wk}}" for x in n) + f"{sum(n):>8}")
    tot = [sum(counts[(c, k)] for c in categories) for k in outcomes]
    rows.append("-" * len(head))
    rows.append(f"{'all':<{wc}}" + "".join(f"{x:>{wk}}" for x in tot) + f"{sum(tot):>8}")
    return "\n".join(rows)


def table(outcomes: list[Outcome]) -> str:
    return count_table(Counter((o.case.category, o.kind) for o in outcomes),
                       CATEGORIES, OUTCOMES)


def main() -> int:
    outcomes = run()
    print("clear = clear error; correct = correct result or honest failure;")
    print("unclear = unclear error or traceback; silent = silent wrong answer or NaN\n")
    print(table(outcomes))
    bad = [o for o in outcomes if o.kind in ("unclear", "silent")]
    for o in bad:
        print(f"\n[{o.kind}] {o.case.category}: {o.case.name}\n    {o.detail[:400]}")
    if "-v" in sys.argv:
        for o in outcomes:
            print(f"[{o.kind}] {o.case.category}: {o.case.name}: {o.detail[:160]}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
