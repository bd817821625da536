"""A campaign of bad inputs and faults on the newer capabilities (issue 27); prints a count table.

Run ``python tests/support/campaign_new_capabilities.py`` (a few minutes; ``--fast``
skips the faults). The capabilities: the motor's orders, rubber (laws and the DMA
fit), robust design, transients, the explorer and their command line. Cases:

- every case the issue lists as formerly failing (category "issue"), each with the
  words its message must hold; ``--messages`` prints what each now says;
- the fuzz table of every registered public signature (tests/support/fuzz_registry.py),
  per capability;
- command-line cases (exit status 2, one line naming the flag; 0 for a valid call);
- faults: SIGINT at several moments of a graph build, a serial sweep, a robust check
  and a mode search (exit 130, one line), a SIGKILLed ``robust-check --workers 2`` and
  ``explore`` (no child left), a killed robust check resumed from its journal.

Outcomes: ``clear`` (a MountoptError holding the case's words; CLI: exit 2 and one
line), ``correct`` (the result passes the case's check), ``unclear`` (a mountopt
error without the words, or CLI output of more than one line), ``traceback`` (any
other exception, a traceback on stderr, another exit status), ``silent`` (a result
where an error was due, or one that fails its check).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fuzz_registry as fz  # noqa: E402
from bad_input_campaign import count_table  # noqa: E402

import mountopt as mo  # noqa: E402
from mountopt.errors import MountoptError  # noqa: E402

CATEGORIES = ("issue", "orders", "rubber", "robust", "transients", "explorer", "vehicle",
              "CLI", "faults")
OUTCOMES = ("clear", "correct", "unclear", "traceback", "silent")
NAN = math.nan


@dataclass
class Case:
    category: str
    name: str
    run: Callable[[], Any]
    needles: tuple[str, ...] | None = ()
    check: Callable[[Any], bool] | None = None
    cli: bool = False


_TMP: dict[str, Path] = {}


def tmp() -> Path:
    if "d" not in _TMP:
        _TMP["d"] = Path(tempfile.mkdtemp(prefix="mountopt_campaign27_"))
    return _TMP["d"]


def classify(case: Case) -> tuple[str, str]:
    import warnings
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            res = case.run()
    except MountoptError as err:
        text = str(err)
        if case.needles is None:
            return "clear", f"{type(err).__name__}: {text}"
        missing = [w for w in case.needles if w.lower() not in text.lower()]
        return ("clear" if not missing else "unclear",
                f"{type(err).__name__}: {text}" + (f" [missing {missing}]" if missing else ""))
    except Exception as err:  # noqa: BLE001 - the campaign counts exactly these
        return "traceback", f"{type(err).__name__}: {err}"
    if case.cli:
        rc, err_text = res
        lines = [ln for ln in err_text.splitlines() if ln.strip()]
        if "Traceback" in err_text:
            return "traceback", f"exit {rc}: {err_text.strip()[-300:]}"
        if case.needles is None:
            ok = case.check(res) if case.check else rc == 0
            return ("correct" if ok else "silent"), f"exit {rc}: {err_text.strip()[-300:]}"
        if rc == 0:
            return "silent", f"exit 0: {err_text.strip()}"
        missing = [w for w in case.needles if w.lower() not in err_text.lower()]
        if rc != 2:
            return "traceback", f"exit {rc}: {err_text.strip()}"
        ok = len(lines) == 1 and not missing
        return ("clear" if ok else "unclear"), f"exit {rc}: {err_text.strip()}"
    if case.needles is not None:
        return "silent", f"no error; returned {res!r:.200}"
    ok = bool(case.check(res)) if case.check else True
    return ("correct" if ok else "silent"), f"returned {res!r:.200}"


def cli(*argv: str) -> tuple[int, str]:
    from mountopt.cli.main import main
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        rc = main(list(argv))
    return rc, err.getvalue()


# --------------------------------------------------------------------------- fixtures

_C: dict[str, Any] = {}


def model() -> Any:
    return fz.model()


def result() -> Any:
    """A solved small sag problem (the design of the robust checks)."""
    if "result" not in _C:
        from mountopt.design import DesignProblem, DesignVariable, at_most, solve
        from mountopt.metrics import MountMass, StaticSag
        p = DesignProblem(mo.paper_2025(), [DesignVariable("mounts.*.D", 0.02, 0.05)],
                          MountMass(), [at_most(StaticSag(), 5e-3)], n_elements=2)
        _C["result"] = solve(p, quiet=True)
    return _C["result"]


def saved_result() -> Path:
    if "saved" not in _C:
        from mountopt.io import save_result
        path = tmp() / "result.json"
        save_result(result(), path)
        _C["saved"] = path
    return _C["saved"]


def failed_result() -> Path:
    if "failed" not in _C:
        from mountopt.design import DesignProblem, DesignVariable, at_most, solve
        from mountopt.io import save_result
        from mountopt.metrics import MountMass, StaticSag
        p = DesignProblem(mo.paper_2025(), [DesignVariable("mounts.*.D", 0.02, 0.05)],
                          MountMass(), [at_most(StaticSag(), 1e-6)], n_elements=2)
        r = solve(p, quiet=True, options={"max_iter": 3})
        path = tmp() / "failed.json"
        save_result(r, path)
        _C["failed"] = path
    return _C["failed"]


def toml_with(**fields: str) -> str:
    import re

    from mountopt.io import dump_vehicle
    text = dump_vehicle(mo.paper_2025())
    for k, v in fields.items():
        text = re.sub(rf"(?m)^{k} = .*$", f"{k} = {v}", text, count=1)
    return text


def _vehicle_E0(E0: float) -> Any:
    v = mo.paper_2025()
    return dataclasses.replace(v, mounts=tuple(dataclasses.replace(
        m, material=dataclasses.replace(m.material, E0=E0)) for m in v.mounts))


def _dma_rows(rows: list[int]) -> Any:
    from mountopt.analysis.material.material_fit import SYNTHETIC_DMA, read_dma
    return read_dma(SYNTHETIC_DMA).iloc[rows]


# --------------------------------------------------------------------------- the issue's cases

def issue_cases() -> list[Case]:
    from mountopt.explorer.state import ExplorerState
    from mountopt.io import loads_vehicle
    from mountopt.metrics import Excursion, OrderForce
    from mountopt.studies.yield_check import Distribution, robust_check
    motor = mo.paper_motor()
    rpm = np.linspace(1000.0, 6000.0, 21)
    shuffled = np.random.default_rng(1).permutation(rpm)
    pothole = mo.Pothole(depth=0.05, length=0.5)
    dist = {"m_p": Distribution("normal", 1.0, 0.02)}

    def design_problem(**kw: Any) -> Any:
        from mountopt.design import DesignProblem, DesignVariable, at_most
        from mountopt.metrics import MountMass, StaticSag
        return DesignProblem(mo.paper_2025(), [DesignVariable("mounts.*.D", 0.02, 0.05)],
                             MountMass(), [at_most(StaticSag(), 5e-3)], n_elements=2, **kw)

    def crossings_same() -> bool:
        a = model().order_response(rpm=shuffled).worst_crossings()
        b = model().order_response(rpm=rpm).worst_crossings()
        return a == b

    return [Case("issue", n, f, w, check=c, cli=cl) for n, f, w, c, cl in [
        ("MotorOrder(order=1e9)", lambda: mo.MotorOrder(order=1e9), ("order", "1000"), None,
         False),
        ("motor.road_speed(1e9)", lambda: motor.road_speed(1e9), ("rpm", "n_max"), None,
         False),
        ("worst_crossings on unsorted rpm = on sorted", crossings_same, None, bool, False),
        ("worst_crossings(band=(5000, 1000))",
         lambda: model().order_response(rpm=rpm).worst_crossings(band=(5000, 1000)),
         ("band", "lo < hi"), None, False),
        ("worst_crossings(n=-1)", lambda: model().order_response(rpm=rpm).worst_crossings(
            n=-1), ("n", ">= 1"), None, False),
        ("TOML n_max = '6000 Hz'", lambda: loads_vehicle(toml_with(n_max='"6000 Hz"')),
         ("n_max", "ambiguous"), None, False),
        ("E0 = 5.5 from the API", lambda: _vehicle_E0(5.5), ("static deflection", "MPa"),
         None, False),
        ("E0 = 5.5 from a TOML file", lambda: loads_vehicle(toml_with(E0='"5.5 Pa"')),
         ("static deflection", "MPa"), None, False),
        ("E0 = 5.5 through params=", lambda: model().frequency_response(
            [10.0], params={"mounts.*.material.E0": 5.5}), ("params", "crushed"), None, False),
        ("Material(T_ref=23)", lambda: dataclasses.replace(
            mo.paper_2025().mounts[0].material, T_ref=23.0), ("T_ref", "°C"), None, False),
        ("CLI fit-material --t-ref 23 (°C given for K)", lambda: cli(
            "fit-material", "synthetic_dma", "--t-ref", "23"), ("--t-ref", "°C"), None, True),
        ("material.fit on 2 rows", lambda: mo.material.fit(_dma_rows([0, 60]), law=
                                                            "fractional_zener"),
         ("2 row", "parameters"), None, False),
        ("robust_check(r, {}, n=5)", lambda: robust_check(result(), {}, n=5),
         ("distributions", "empty"), None, False),
        ("Bump(height=1000, length=0.5)", lambda: mo.Bump(height=1000.0, length=0.5),
         ("height", "0.3 m"), None, False),
        ("MeasuredProfile with a 1e300 height", lambda: mo.MeasuredProfile(
            distance=[0.0, 1.0, 2.0], height=[0.0, 1e300, 0.0]), ("height",), None, False),
        ("Excursion(pothole, height=0.2)", lambda: Excursion(
            pothole, mount="front_vertical", height=0.2), ("height", "contradicts"), None,
         False),
        ("ExplorerState(temperature_range=(-20, 80))", lambda: ExplorerState(
            temperature_range=(-20.0, 80.0), jit=False), ("temperature_range", "°C"), None,
         False),
        ("explore --save /proc/x.toml", lambda: cli("explore", "--save", "/proc/x.toml"),
         ("--save",), None, True),
        ("m_p = 1e-9 kg", lambda: dataclasses.replace(mo.paper_2025(), m_p=1e-9),
         ("m_p", "mounts"), None, False),
        ("I_p = 1e-12 kg m^2", lambda: dataclasses.replace(mo.paper_2025(), I_p=1e-12),
         ("I_p", "radius of gyration"), None, False),
        ("order_response(orders=[])", lambda: model().order_response(rpm=rpm, orders=[]),
         ("orders",), None, False),
        ("worst_crossings(n=2.5)", lambda: model().order_response(rpm=rpm).worst_crossings(
            n=2.5), ("n", "integer"), None, False),
        ("order_cut(25)", lambda: model().order_response(rpm=rpm).order_cut(25),
         ("order", "25"), None, False),
        ("fit(T_ref=nan)", lambda: mo.material.fit("synthetic_dma", T_ref=NAN),
         ("T_ref",), None, False),
        ("DesignProblem(scenarios=None)", lambda: design_problem(scenarios=None),
         ("scenarios",), None, False),
        ("DesignProblem(scenarios=Scenario(...))", lambda: design_problem(
            scenarios=mo.Scenario("hot", temperature=333.15)), ("scenarios", "sequence"),
         None, False),
        ("robust_check(seed='abc')", lambda: robust_check(result(), dist, n=5, seed="abc"),
         ("seed",), None, False),
        ("robust_check(r, [dist])", lambda: robust_check(result(), [dist["m_p"]], n=5),
         ("distributions", "mapping"), None, False),
        ("a long MeasuredProfile (2e7 points)", lambda: model().transient(mo.MeasuredProfile(
            distance=np.arange(2e7) * 1e-3, height=np.zeros(int(2e7))), 15.0),
         ("budget",), None, False),
        ("a tiny dt (1e-8 s)", lambda: model().transient(pothole, 15.0, dt=1e-8),
         ("budget", "dt"), None, False),
        ("a huge duration (1e6 s)", lambda: model().transient(pothole, 15.0, duration=1e6),
         ("duration",), None, False),
        ("Excursion(clearance='8 mm')", lambda: Excursion(
            pothole, mount="front_vertical", clearance="8 mm"), ("clearance",), None, False),
        ("ExplorerState.optimise(progress='x')", lambda: ExplorerState(jit=False).optimise(
            progress="x"), ("progress",), None, False),
        ("OrderForce(n_speeds=nan)", lambda: OrderForce(n_speeds=NAN), ("n_speeds",), None,
         False),
        ("Excursion(n_times=nan)", lambda: Excursion(pothole, mount="front_vertical",
                                                     n_times=NAN), ("n_times",), None, False),
        ("DesignProblem(nominal_only='static_sag')", lambda: design_problem(
            nominal_only="static_sag"), ("nominal_only",), None, False),
        ("fit(T_ref=23)", lambda: mo.material.fit("synthetic_dma", T_ref=23.0),
         ("T_ref", "°C"), None, False),
        ("fit of a storage modulus that falls with frequency", lambda: mo.material.fit(
            _falling()), ("storage_pa", "falls"), None, False),
        ("ExplorerState(speed_range=(40, 5))", lambda: ExplorerState(speed_range=(40.0, 5.0),
                                                                       jit=False),
         ("speed_range", "lo < hi"), None, False),
        ("CLI fit-material --t-ref 296.15 (K)", lambda: cli(
            "fit-material", "synthetic_dma", "--t-ref", "296.15", "--law", "fractional_zener",
            "--no-plot", "--out", str(tmp() / "fit_out")), None, lambda r: r[0] == 0, True),
        ("robust-check of a failed result", lambda: cli("robust-check", str(failed_result())),
         ("no design",), None, True),
        ("mountopt --version", lambda: _version(), None, lambda r: r[0] == 0 and
         r[1].startswith("mountopt "), True),
        ("modes --mount-model rod --f-max 1e6", lambda: cli(
            "modes", "--mount-model", "rod", "--f-max", "1e6"), ("budget", "f_max"), None,
         True),
    ]]


def _version() -> tuple[int, str]:
    out = subprocess.run([sys.executable, "-c", "from mountopt.console import run; import "
                          "sys; sys.argv = ['mountopt', '--version']; run()"],
                         capture_output=True, text=True, timeout=120)
    return out.returncode, out.stdout.strip()


def _falling() -> Any:
    from mountopt.analysis.material.material_fit import SYNTHETIC_DMA, read_dma
    d = read_dma(SYNTHETIC_DMA)
    out = d.copy()
    for _, g in d.groupby("temperature_c"):
        out.loc[g.index, "storage_pa"] = g["storage_pa"].to_numpy()[::-1]
    return out


# --------------------------------------------------------------------------- fuzz, by capability

_CAPABILITY = {
    "orders": ("Motor", "MotorOrder", "paper_motor", "OrderForce", "order_response",
               "worst_crossings", "OrderResponse.level", "road_speed", "Motor.rpm",
               "Motor.torque"),
    "rubber": ("Material", "material.", "paper_material"),
    "robust": ("Scenario", "Distribution", "temperature_scenarios", "DesignVariable"),
    "transients": ("Bump", "Pothole", "Ramp", "MeasuredProfile", "road_event", "Record",
                   "Excursion", "ShockVDV", "transient"),
    "explorer": ("ExplorerState",),
}


def _category(name: str) -> str:
    for cat, keys in _CAPABILITY.items():
        if any(k in name for k in keys):
            return cat
    return "vehicle"


def fuzz_cases() -> list[Case]:
    out = []
    for name, arg, bad in fz.cases():
        def run(n=name, a=arg, b=bad) -> Any:
            kind, detail = fz.run_case(n, a, b)
            return kind, detail
        out.append(Case(_category(name), f"{name}({arg}={bad!r:.30})", run, None,
                        check=lambda r: r[0] in ("clear", "correct")))
    return out


def classify_fuzz(case: Case) -> tuple[str, str]:
    kind, detail = case.run()
    return kind, detail


# --------------------------------------------------------------------------- CLI

def cli_cases() -> list[Case]:
    runs = [
        (("campbell", "--rpm", "abc"), "--rpm"),
        (("campbell", "--rpm", "5000:1000:500"), "--rpm"),
        (("campbell", "--rpm", "1000:1e9:500"), "rpm"),
        (("campbell", "--rpm", "1000:6000:0"), "--rpm"),
        (("campbell", "--load", "2"), "--load"),
        (("campbell", "--load", "nan"), "--load"),
        (("campbell", "--f-min", "5000", "--f-max", "1000"), "--f-min"),
        (("campbell", "--f-max", "1e9"), "--f-max"),
        (("transient", "--event", "wave"), "--event"),
        (("transient", "--height", "1000"), "height"),
        (("transient", "--height", "nan"), "--height"),
        (("transient", "--speed", "-3"), "--speed"),
        (("transient", "--length", "0"), "--length"),
        (("transient", "--height", "0.05", "--length", "0.5", "--dt", "1e-9"), "budget"),
        (("transient", "--height", "0.05", "--length", "0.5", "--duration", "1e6"),
         "duration"),
        (("campbell", "--rpm", "1000:6000:0.0001", "--n-elements", "2"), "100000"),
        (("campbell", "--n-elements", "2.5"), "--n-elements"),
        (("fit-material", "synthetic_dma", "--t-ref", "nan"), "--t-ref"),
        (("fit-material", "synthetic_dma", "--t-ref-c", "-300"), "--t-ref-c"),
        (("fit-material", "synthetic_dma", "--t-ref", "300", "--t-ref-c", "23"), "--t-ref"),
        (("fit-material", "synthetic_dma", "--starts", "2.5"), "--starts"),
        (("fit-material", "synthetic_dma", "--law", "maxwell"), "--law"),
        (("fit-material", "synthetic_dma", "--rho", "-1"), "--rho"),
        (("robust-check", str(tmp() / "none.json")), "none.json"),
        (("robust-check", "RESULT", "--samples", "0"), "--samples"),
        (("robust-check", "RESULT", "--samples", "2.5"), "--samples"),
        (("robust-check", "RESULT", "--seed", "abc"), "--seed"),
        (("robust-check", "RESULT", "--seed", "-1"), "--seed"),
        (("robust-check", "RESULT", "--workers", "0"), "--workers"),
        (("robust-check", "RESULT", "--dist", "m_p=normal:1"), "m_p=normal:1"),
        (("robust-check", "RESULT", "--dist", "m_p=gauss:1:0.1"), "kind"),
        (("robust-check", "RESULT", "--dist", "m_q=normal:1:0.1"), "m_q"),
        (("robust-check", "RESULT", "--dist", "m_p=normal:a:b"), "numbers"),
        (("robust-check", "RESULT", "--dist", "m_p=uniform:2:1"), "uniform"),
        (("explore", "--save", "/nonexistent/dir/x.toml"), "--save"),
        (("explore", "--save", "/tmp"), "--save"),
        (("explore", "--port", "0"), "--port"),
        (("modes", "--n-elements", "3000"), "budget"),
        (("modes", "--f-max", "nan"), "--f-max"),
    ]
    out = []
    for a, w in runs:
        def run(a=a) -> Any:
            args = [str(saved_result()) if x == "RESULT" else x for x in a]
            return cli(*args)
        out.append(Case("CLI", "mountopt " + " ".join(a), run, (w,), cli=True))
    return out


# --------------------------------------------------------------------------- faults

_CODE = ("import sys\nfrom mountopt.console import run\nimport mountopt.cli.main, "
         "mountopt.physics.model, mountopt.studies.sweep, mountopt.design, mountopt.modal\n"
         "print('ready', flush=True)\nsys.argv = ['mountopt', *sys.argv[1:]]\nrun()")


def sigint_after(delay: float, *args: str, timeout: float = 180.0) -> tuple[int, str, float]:
    """Run ``mountopt args`` after its imports, SIGINT ``delay`` s later: (status, stderr,
    seconds from the signal to the exit)."""
    p = subprocess.Popen([sys.executable, "-c", _CODE, *args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    time.sleep(delay)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
    return p.returncode, err, time.monotonic() - t0


def _interrupted(r: tuple[int, str, float]) -> bool:
    rc, err, _ = r
    lines = [ln for ln in err.splitlines() if ln.strip()]
    return rc == 130 and len(lines) == 1 and "interrupted" in lines[0]


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(stat[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return stat[0] != "Z"


def killed_robust_check_leaves_no_worker() -> dict[str, Any]:
    """SIGKILL a 2-worker robust check once its pool is up: no worker outlives it."""
    store = tmp() / "killed_rc.jsonl"
    p = subprocess.Popen([sys.executable, "-c", _CODE, "robust-check", str(saved_result()),
                          "--samples", "4000", "--workers", "2", "--store", str(store),
                          "--dist", "m_p=normal:1:0.02"], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    kids: list[int] = []
    t_end = time.monotonic() + 120
    while time.monotonic() < t_end and len(kids) < 2:
        kids = [k for k in _children(p.pid) if _alive(k)]
        time.sleep(0.2)
    time.sleep(2.0)
    kids = [k for k in _children(p.pid) if _alive(k)] or kids
    p.kill()
    p.wait()
    t_end = time.monotonic() + 10.0            # SIGKILL by the kernel: at once
    while time.monotonic() < t_end and any(_alive(k) for k in kids):
        time.sleep(0.2)
    left = [k for k in kids if _alive(k)]
    for k in left:
        with contextlib.suppress(ProcessLookupError):
            os.kill(k, signal.SIGKILL)
    return {"workers": len(kids), "left": left, "ok": len(kids) >= 1 and not left}


def killed_robust_check_resumes() -> dict[str, Any]:
    """SIGKILL a serial robust check after some chunks; resume: same numbers as fresh."""
    from mountopt.io import load_result
    from mountopt.studies.yield_check import Distribution, robust_check
    store = tmp() / "resume_rc.jsonl"
    store.unlink(missing_ok=True)
    p = subprocess.Popen([sys.executable, "-c", _CODE, "robust-check", str(saved_result()),
                          "--samples", "3000", "--store", str(store), "--dist",
                          "m_p=normal:1:0.02"], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    t_end = time.monotonic() + 180
    while time.monotonic() < t_end:
        if store.exists() and len(store.read_text().splitlines()) >= 4:
            break
        time.sleep(0.05)
    p.kill()
    p.wait()
    before = max(0, len(store.read_text().splitlines()) - 1)
    saved = load_result(saved_result())
    d = {"m_p": Distribution("normal", 1.0, 0.02)}
    again = robust_check(saved, d, n=3000, store=store)
    fresh = robust_check(saved, d, n=3000)
    ok = (0 < again.resumed < 60 and again.resumed >= before - 1
          and np.array_equal(again.metrics["static_sag"], fresh.metrics["static_sag"]))
    return {"journaled": before, "resumed": again.resumed, "ok": ok}


def killed_explore_leaves_nothing() -> dict[str, Any]:
    """SIGKILL ``mountopt explore`` once it serves: Voilà and its kernel go with it."""
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    p = subprocess.Popen([sys.executable, "-c", _CODE, "explore", "--port", str(port),
                          "--save", str(tmp() / "explored.toml")], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    t_end = time.monotonic() + 180
    served = False
    while time.monotonic() < t_end:
        line = p.stdout.readline()
        if "serving the explorer" in line:
            served = True
            break
        if p.poll() is not None:
            break
    kids = _children(p.pid)
    grand = [g for k in kids for g in _children(k)]
    p.kill()
    p.wait()
    time.sleep(5.0)
    left = [k for k in kids + grand if _alive(k)]
    if left:           # the next start on the port stops the group left behind
        from mountopt.studies.lifeline import reap_stale
        reap_stale(f"explore-{port}")
        time.sleep(2.0)
    still = [k for k in kids + grand if _alive(k)]
    return {"served": served, "children": len(kids + grand), "left_at_kill": left,
            "left_after_next_start": still, "ok": served and not still}


def fault_cases() -> list[Case]:
    sweep = ("sweep", "--axis", "k_f=1e4:3e4:400", "--metric", "peak_force", "--executor",
             "serial", "--no-progress", "--n-elements", "5", "--store",
             str(tmp() / "sigint_sweep.jsonl"))
    robust = ("robust-check", "RESULT", "--samples", "20000", "--no-store",
              "--dist", "m_p=normal:1:0.02")
    out = []
    for d in (0.2, 0.5, 0.8, 1.1, 1.4, 1.7):
        out.append(Case("faults", f"SIGINT {d} s into a graph build (frf N=300)",
                        lambda d=d: sigint_after(d, "frf", "--n-elements", "300",
                                                 "--n-freq", "4000"),
                        None, check=lambda r: _interrupted(r) or r[0] == 0))
    for d in (0.5, 1.5, 2.5):
        out.append(Case("faults", f"SIGINT {d} s into a serial sweep",
                        lambda d=d: sigint_after(d, *sweep), None, check=_interrupted))
    for d in (1.0, 3.0):
        out.append(Case("faults", f"SIGINT {d} s into a robust check",
                        lambda d=d: sigint_after(d, *[str(saved_result()) if x == "RESULT"
                                                      else x for x in robust]),
                        None, check=_interrupted))
    out.append(Case("faults", "SIGINT 1 s into a mode search (N=160)",
                    lambda: sigint_after(1.0, "modes", "--n-elements", "160"), None,
                    check=lambda r: _interrupted(r) or r[0] == 0))
    out.append(Case("faults", "SIGKILL robust-check --workers 2: no worker left",
                    killed_robust_check_leaves_no_worker, None, check=lambda r: r["ok"]))
    out.append(Case("faults", "SIGKILL a robust check, resume from its journal",
                    killed_robust_check_resumes, None, check=lambda r: r["ok"]))
    out.append(Case("faults", "SIGKILL explore: Voilà and its kernel gone",
                    killed_explore_leaves_nothing, None, check=lambda r: r["ok"]))
    return out


# --------------------------------------------------------------------------- run

def all_cases(faults: bool = True) -> list[Case]:
    return issue_cases() + fuzz_cases() + cli_cases() + (fault_cases() if faults else [])


def run(cases: list[Case]) -> list[tuple[Case, str, str]]:
    out = []
    for c in cases:
        if c.needles is None and c.check is not None and c.category != "issue" \
                and c.name and "(" in c.name and c.category not in ("CLI", "faults"):
            kind, detail = classify_fuzz(c)
        else:
            kind, detail = classify(c)
        out.append((c, kind, detail))
    return out


def table(results: list[tuple[Case, str, str]]) -> str:
    return count_table(Counter((c.category, k) for c, k, _ in results), CATEGORIES, OUTCOMES,
                       widths=(12, 10))


def main() -> int:
    os.chdir(tmp())                       # commands that write into the working directory
    results = run(all_cases(faults="--fast" not in sys.argv))
    print(table(results))
    bad = [(c, k, d) for c, k, d in results if k not in ("clear", "correct")]
    for c, k, d in bad:
        print(f"\n[{k}] {c.category}: {c.name}\n    {d[:400]}")
    if "--messages" in sys.argv:
        print("\nWhat each formerly failing case of the issue says now:")
        for c, k, d in results:
            if c.category in ("issue", "faults"):
                print(f"- [{k}] {c.name}: {d[:600]}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
