"""One- and two-parameter sweeps of design metrics or of whole optimisations.

A sweep walks a grid of one or two *axes*: any numeric field of the vehicle
by its flat name (``"mounts.front_vertical.material.E0"``, see
:func:`mountopt.vehicle.params.parameter_names`) or ``"speed"`` (the forward speed of
every metric that has one). At each grid point it either

- evaluates metrics (:class:`Evaluate`: a vehicle and named
  :class:`~mountopt.metrics.base.Metric` objects such as ``PeakForce``,
  ``RideComfort``, ``StaticSag``), or
- solves a :class:`~mountopt.design.problem.DesignProblem` with the swept fields held
  at the point's values (``solve(problem, fixed=...)``: one NLP for the
  whole sweep, no rebuild), each point warm-started from its neighbour.

Work is split into *chains* of consecutive points (a chain is one task: the
unit of parallel work, of warm starting and of saving). The chains depend on
the sweep only, never on the executor, so a sweep run serially, in a process
pool or on a Dask cluster gives the same numbers. A point whose solve fails is
kept as a failed row (``success=False`` with IPOPT's status), never dropped.

With ``store="sweep.jsonl"`` each finished chain is appended to a JSON-lines
journal as soon as it arrives; running the same sweep again with the same
store skips the saved points (an interrupted sweep resumes). The journal's
first line identifies the sweep, so a store cannot be resumed by a different
sweep by mistake.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mountopt.errors import SweepError
from mountopt.io.files import read_text
from mountopt.metrics.base import Metric
from mountopt.studies.executors import chunks, run_tasks
from mountopt.vehicle.params import ParameterError, Vehicle, flatten, match_paths, unflatten

__all__ = ["Evaluate", "SweepResult", "SweepError", "sweep", "load_sweep", "with_speed"]

SPEED = "speed"


# --------------------------------------------------------------------------- targets

@dataclass(frozen=True)
class Evaluate:
    """Evaluate named metrics of a vehicle (the target of a metric sweep).

    Parameters
    ----------
    vehicle : Vehicle
        The base design; the swept fields replace its values.
    metrics : mapping of str to Metric
        Column name -> metric (anything with ``numeric(model, p)``).
    mount_model, n_elements
        Passed to :class:`~mountopt.physics.model.PlanarModel`.
    """

    vehicle: Vehicle
    metrics: Any
    mount_model: Any = "chain"
    n_elements: Any = 80

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, Vehicle):
            raise SweepError(f"Evaluate: vehicle must be a Vehicle; got {self.vehicle!r}.")
        items = (tuple(self.metrics.items()) if isinstance(self.metrics, Mapping)
                 else tuple(self.metrics))
        if not items:
            raise SweepError("Evaluate: give at least one metric, e.g. "
                             "{'peak': PeakForce()}.")
        for name, m in items:
            if not isinstance(name, str) or not callable(getattr(m, "numeric", None)):
                raise SweepError(f"Evaluate: metrics must map names to Metric objects; got "
                                 f"{name!r}: {m!r}.")
        object.__setattr__(self, "metrics", items)

    @property
    def names(self) -> list[str]:
        return [n for n, _ in self.metrics]


_MODELS: dict[str, Any] = {}


def _model(vehicle: Vehicle, mount_model: Any, n_elements: Any) -> Any:
    """A PlanarModel per (structure, representation), cached in each process."""
    from mountopt.physics.model import PlanarModel
    key = repr((mount_model, n_elements, vehicle))   # the vehicle fixes the structure
    if key not in _MODELS:
        if len(_MODELS) > 8:
            _MODELS.clear()
        _MODELS[key] = PlanarModel(vehicle, mount_model=mount_model, n_elements=n_elements)
    return _MODELS[key]


def with_speed(obj: Any, speed: float) -> Any:
    """A copy of a metric, constraint or problem with every metric's speed set
    (:meth:`~mountopt.metrics.base.Metric.at_speed`); metrics without a speed are
    returned unchanged.

    An optimisation sweep does not need it: the speed is an NLP parameter, set by
    ``solve(problem, fixed={"speed": V})`` without a rebuild.
    """
    from mountopt.design.constraints import Constraint
    from mountopt.design.problem import DesignProblem
    if isinstance(obj, DesignProblem):
        objective = (with_speed(obj.objective, speed) if isinstance(obj.objective, Metric)
                     else [(w, with_speed(m, speed)) for w, m in obj.terms])
        return DesignProblem(vehicle=obj.vehicle, variables=obj.variables, objective=objective,
                             constraints=[with_speed(c, speed) for c in obj.constraints],
                             mount_model=obj.mount_model, n_elements=obj.n_elements,
                             name=f"{obj.name}@{speed:g}m/s")
    if isinstance(obj, Constraint):
        return dataclasses.replace(obj, metric=obj.metric.at_speed(speed))
    if isinstance(obj, Metric):
        return obj.at_speed(speed)
    return obj


# --------------------------------------------------------------------------- tasks

def _evaluate_chain(target: Evaluate, points: list[dict]) -> list[dict]:
    """Worker: the metrics at each point of a chain (a failure is a failed row)."""
    model = _model(target.vehicle, target.mount_model, target.n_elements)
    out = []
    for pt in points:
        t0 = time.perf_counter()
        rec: dict[str, Any] = {"index": pt["index"]}
        values = pt["values"]
        fixed = {k: v for k, v in values.items() if k != SPEED}
        try:
            p = model.parameters(fixed)
            for name, metric in target.metrics:
                m = with_speed(metric, values[SPEED]) if SPEED in values else metric
                v = float(m.numeric(model, p))
                if not math.isfinite(v):
                    raise FloatingPointError(f"metric {name!r} is {v!r}")
                rec[name] = v
            rec.update(success=True, status="evaluated", message="")
        except (ArithmeticError, ValueError, RuntimeError) as err:
            rec.update(success=False, status="error", message=f"{type(err).__name__}: {err}")
        rec["time"] = time.perf_counter() - t0
        out.append(rec)
    return out


def _optimise_chain(problem: Any, points: list[dict], solve_kwargs: dict,
                    x_start: dict | None) -> list[dict]:
    """Worker: solve at each point of a chain, each warm-started from the previous.

    The swept fields and the speed are run-time values of the one built NLP
    (``fixed=``, the speed as ``fixed["speed"]``): no point rebuilds or recompiles.
    """
    from mountopt.design.solve import solve
    out = []
    prev = None
    solve_kwargs = dict(solve_kwargs)
    base_fixed = dict(solve_kwargs.pop("fixed", None) or {})    # the study's own overrides
    prob = problem
    for pt in points:
        fixed = {**base_fixed, **pt["values"]}
        rec: dict[str, Any] = {"index": pt["index"]}
        t0 = time.perf_counter()
        try:
            kw = dict(solve_kwargs)
            if prev is not None and prev.success:
                kw["warm_start"] = prev
                kw.pop("x0", None)
            elif x_start:
                kw["x0"] = x_start
            r = solve(prob, fixed=fixed or None, **kw)
            start = ("warm start" if "warm_start" in kw else
                     "previous point's design" if "x0" in kw else "initial design")
            extra_nit = 0
            if not r.success and ("warm_start" in kw or "x0" in kw):
                extra_nit = r.nit                      # a failed warm start: retry cold
                r = solve(prob, fixed=fixed or None, **solve_kwargs)
                start = "initial design (after a failed warm start)"
        except (ArithmeticError, ValueError, RuntimeError) as err:
            rec.update(success=False, status="error", message=f"{type(err).__name__}: {err}",
                       time=time.perf_counter() - t0)
            out.append(rec)
            prev = None
            continue
        rec.update(result_record(r))
        rec["nit"] += extra_nit
        rec["start"] = start
        rec["time"] = time.perf_counter() - t0
        rec["_result"] = r
        out.append(rec)
        prev = r
    return out


def records_frame(records: Sequence[dict]) -> Any:
    """A tidy pandas DataFrame of study records (keys starting with ``_`` left out)."""
    import pandas as pd
    return pd.DataFrame([{k: v for k, v in r.items() if not k.startswith("_")}
                         for r in records])


def result_record(r: Any) -> dict[str, Any]:
    """The table row of an OptimizationResult: ``objective``, the metrics after (NaN if
    it failed), the design ``x.<name>`` (IPOPT's last iterate if it failed),
    ``success``, ``status``, ``message`` and ``nit``."""
    rec: dict[str, Any] = {"objective": float(r.objective_after) if r.success else math.nan}
    for k, v in (r.metrics_after or {}).items():
        rec[k] = float(v) if r.success else math.nan
    x = r.x if r.success else r.last_iterate
    for k, v in (x or {}).items():
        rec[f"x.{k}"] = float(v)
    rec.update(success=bool(r.success), status=str(r.status), message=str(r.message),
               nit=int(r.nit))
    return rec


# --------------------------------------------------------------------------- result

@dataclass
class SweepResult:
    """The points of a sweep and what was found at each.

    Attributes
    ----------
    axes : dict of str to ndarray
        The swept names and their values, in order (the first axis is the
        outer one of a two-axis grid).
    records : list of dict
        One per grid point, in grid order: the axis values, the metric
        columns, ``success``, ``status``, ``message``, ``time`` [s] (and for an
        optimisation ``objective``, ``nit``, ``start`` (warm start, or a cold
        retry after a failed warm start) and the design ``x.<name>``).
    kind : {"metrics", "optimisation"}
    columns : list of str
        The value columns (metrics, or objective and metrics after).
    results : list
        For an optimisation sweep, the OptimizationResult of each point
        computed in this run (None for points read back from a store).
    target : Evaluate or DesignProblem or None
    resumed : int
        Points read from the store instead of computed.
    wall_time : float
        [s]
    """

    axes: dict[str, np.ndarray]
    records: list[dict]
    kind: str
    columns: list[str]
    results: list[Any] = field(default_factory=list, repr=False)
    target: Any = field(default=None, repr=False)
    resumed: int = 0
    wall_time: float = 0.0

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    @property
    def success(self) -> np.ndarray:
        """Bool array of the grid's shape."""
        return np.array([bool(r.get("success")) for r in self.records]).reshape(self.shape)

    def values(self, column: str) -> np.ndarray:
        """A column on the grid (shape of the axes), NaN where a point failed."""
        if column not in self.records[0] and column not in self.columns:
            raise KeyError(f"no column {column!r}; columns are {self.columns}")
        v = [float(r.get(column, math.nan)) if r.get("success") else math.nan
             for r in self.records]
        return np.array(v).reshape(self.shape)

    @property
    def frame(self) -> Any:
        """A tidy pandas DataFrame, one row per point."""
        return records_frame(self.records)

    def to_frame(self) -> Any:
        return self.frame

    def table(self, columns: Sequence[str] | None = None) -> str:
        """A plain-text table of the points."""
        cols = list(self.axes) + list(columns or self.columns)
        width = {c: max(12, len(c) + 1) for c in cols}
        lines = ["".join(f"{c:>{width[c]}}" for c in cols) + "  status"]
        for r in self.records:
            row = []
            for c in cols:
                v = r.get(c, "")
                if not r.get("success") and c not in self.axes:
                    v = "-"
                row.append(f"{v:>{width[c]}.5g}" if isinstance(v, float)
                           else f"{str(v)[:width[c] - 1]:>{width[c]}}")
            lines.append("".join(row) + f"  {r.get('status', '')}")
        n_fail = sum(not r.get("success") for r in self.records)
        lines.append(f"{len(self.records)} points, {n_fail} failed, {self.resumed} read from "
                     f"the store, {self.wall_time:.1f} s")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def vehicle(self, i: int) -> Vehicle:
        """The vehicle of point ``i`` (grid order): the swept fields and, for an
        optimisation, the optimised design."""
        r = self.records[i]
        if self.kind == "optimisation":
            if not r.get("success"):
                raise SweepError(f"point {i} failed ({r.get('status')}): it has no design.")
            if i < len(self.results) and self.results[i] is not None:
                return self.results[i].vehicle
            if self.target is None:
                raise SweepError("this sweep was read from its journal without its problem; "
                                 "the design values are in the x.<name> columns.")
            prob = self.target
            x = {k[2:]: v for k, v in r.items() if k.startswith("x.")}
            p = prob.parameters(x)
            names = prob.names
        else:
            if self.target is None:
                raise SweepError("this sweep was read from its journal without its target; "
                                 "pass the Evaluate target to rebuild its vehicles.")
            names, p = flatten(self.target.vehicle)
            p = p.copy()
        idx = {n: j for j, n in enumerate(names)}
        for a in self.axes:
            if a != SPEED:
                for n in axis_names(a, idx):
                    p[idx[n]] = float(r[a])
        base = self.target.vehicle
        return unflatten(base, p)

    def save(self, path: str | Path) -> Path:
        """Write the table as CSV or Parquet (by the suffix), with a JSON sidecar."""
        from mountopt.io.archive import save_table
        return save_table(self.frame, path)

    def plot(self, column: str | None = None, kind: str = "auto", ax: Any = None,
             **kwargs: Any) -> Any:
        """Plot a column: a line (one axis), contour or family of lines (two axes),
        or ``kind="carpet"`` with ``x=`` and ``y=`` two columns.

        See :func:`mountopt.plotting.studies.plot_sweep`.
        """
        from mountopt.plotting.studies import plot_sweep
        return plot_sweep(self, column, kind=kind, ax=ax, **kwargs)


# --------------------------------------------------------------------------- driver

def _axes(axes: Mapping[str, Any], names: Sequence[str]) -> dict[str, np.ndarray]:
    if not isinstance(axes, Mapping) or not 1 <= len(axes) <= 2:
        raise SweepError(f"axes must map one or two names to values, e.g. "
                         f"{{'speed': [10, 20, 30]}}; got {axes!r}.")
    out = {}
    for k, v in axes.items():
        if k != SPEED and k not in names and not ("*" in k and match_paths(k, names)):
            import difflib
            close = difflib.get_close_matches(k, names, n=3)
            hint = f" Did you mean {close}?" if close else ""
            raise SweepError(f"sweep axis {k!r} is neither 'speed' nor a parameter of the "
                             f"vehicle.{hint} See mountopt.vehicle.params.parameter_names.")
        arr = np.asarray(v, dtype=float).ravel()
        if arr.size == 0 or not np.all(np.isfinite(arr)):
            raise SweepError(f"sweep axis {k!r}: give finite values; got {v!r}.")
        if k == SPEED and np.any(arr <= 0):
            raise SweepError(f"sweep axis 'speed' must be > 0 m/s; got {arr.tolist()}.")
        out[k] = arr
    return out


def axis_names(axis: str, names: Sequence[str]) -> list[str]:
    """The parameters a sweep axis sets: itself, or every match of a ``*`` pattern
    (``"mounts.*.temperature"``: all the mounts' temperatures at once)."""
    return match_paths(axis, list(names)) if "*" in axis else [axis]


def _points(axes: dict[str, np.ndarray]) -> list[dict]:
    keys = list(axes)
    return [{"index": i, "values": dict(zip(keys, map(float, combo)))}
            for i, combo in enumerate(itertools.product(*axes.values()))]


def _check_vehicles(base: Vehicle, points: list[dict], driven: set[str]) -> None:
    """Every grid point must be a valid vehicle (a user error, raised before running)."""
    names, p0 = flatten(base)
    idx = {n: i for i, n in enumerate(names)}
    for pt in points:
        p = p0.copy()
        for k, v in pt["values"].items():
            if k in driven:
                raise SweepError(f"sweep axis {k!r} is a design variable of the problem; "
                                 "sweep a fixed parameter instead.")
            if k != SPEED:
                for n in axis_names(k, idx):
                    p[idx[n]] = v
        try:
            unflatten(base, p)
        except ParameterError as err:
            raise SweepError(f"sweep point {pt['values']} is not a valid vehicle: {err}") from None


def _signature(target: Any, axes: dict[str, np.ndarray], extra: Any) -> str:
    from mountopt.design.problem import DesignProblem
    from mountopt.version import __version__
    if isinstance(target, DesignProblem):
        desc = repr((target.vehicle, target.variables, target.objective, target.constraints,
                     target.mount_model, target.n_elements))
    else:
        desc = repr(target)
    blob = json.dumps({"target": desc, "axes": {k: v.tolist() for k, v in axes.items()},
                       "extra": repr(extra), "version": __version__}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _jsonable(v: Any) -> Any:
    if isinstance(v, (np.floating, float)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _journal_head(path: Path, lines: list[str]) -> dict:
    """The header (line 1) of a sweep journal; SweepError naming the file otherwise."""
    try:
        head = json.loads(lines[0])
    except json.JSONDecodeError as err:
        raise SweepError(f"{str(path)}:1: not a mountopt sweep journal (the header is not "
                         f"JSON: {err.msg}; truncated or another file).") from None
    if not isinstance(head, dict) or head.get("kind") != "mountopt-sweep" \
            or "signature" not in head or not isinstance(head.get("axes"), dict):
        raise SweepError(f"{str(path)}:1: not a mountopt sweep journal (no mountopt-sweep "
                         "header with signature and axes).")
    return head


def _end_broken_line(path: Path) -> None:
    """Terminate a last line cut off by an interruption, so the next record starts afresh."""
    with path.open("rb+") as fh:
        fh.seek(0, 2)
        if fh.tell() == 0:
            return
        fh.seek(-1, 2)
        if fh.read(1) != b"\n":
            fh.write(b"\n")


def _read_store(path: Path, signature: str) -> dict[int, dict]:
    done: dict[int, dict] = {}
    lines = read_text(path, "sweep journal").splitlines()
    if not lines:
        return done
    head = _journal_head(path, lines)
    if head.get("signature") != signature:
        raise SweepError(f"store {str(path)!r} holds another sweep (signature "
                         f"{head.get('signature')} != {signature}); give a new path, or "
                         "resume=False to overwrite it.")
    for line in lines[1:]:
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:       # a line cut by an interruption
            continue
        if not isinstance(rec, dict) or not isinstance(rec.get("index"), int):
            continue                       # not a record of this journal: recomputed
        rec = {k: (math.nan if v is None else v) for k, v in rec.items()}
        done[int(rec["index"])] = rec
    return done


def sweep(target: Any, axes: Mapping[str, Any], *, executor: Any = None,
          store: str | Path | None = None, resume: bool = True, progress: bool = True,
          chain_length: int | None = None, warm_start: bool = True,
          **solve_kwargs: Any) -> SweepResult:
    """Sweep one or two parameters (or the speed) of metrics or of an optimisation.

    Parameters
    ----------
    target : Evaluate or DesignProblem
        What to compute at each point.
    axes : mapping of str to sequence of float
        One or two axes: a flat parameter name or ``"speed"`` [m/s] -> values
        (SI). Two axes make a grid, the first the outer (row) axis. A name
        with ``*`` sets every parameter it matches to the axis value:
        ``{"mounts.*.temperature": [253.15, 296.15, 333.15]}`` is a temperature
        axis [K] (the temperature is a parameter of the built model and NLP, so
        no point rebuilds or recompiles).
    executor : see :mod:`mountopt.studies.executors`
        Default: a process pool with one worker per core.
    store : path, optional
        JSON-lines journal written as chains finish; with ``resume`` the
        points it holds are not computed again.
    resume : bool
        Read back an existing store of the same sweep (False: start it anew).
    progress : bool
        A progress bar on stderr.
    chain_length : int, optional
        Points per chain (task). Default: metric sweeps 8; optimisation sweeps
        4 on one axis, a whole row of the grid on two. Chains are warm-started
        along their points; they are the same for every executor.
    warm_start : bool
        Optimisation sweeps: warm-start each point from the previous point of
        its chain (False: every point from the problem's initial design).
    **solve_kwargs
        Passed to :func:`mountopt.design.solve.solve` (``options``, ``jit``,
        ``limits`` ...); ``quiet`` defaults to True and ``jit`` to True when gcc
        is on the PATH (the compiled NLP is cached on disk and shared by the
        workers).

    Returns
    -------
    SweepResult
    """
    from mountopt.design.problem import DesignProblem
    t_start = time.perf_counter()
    if isinstance(target, DesignProblem):
        kind = "optimisation"
        base = target.vehicle
        driven = {target.names[i] for b in target.bound for i in b.index}
    elif isinstance(target, Evaluate):
        kind = "metrics"
        base = target.vehicle
        driven = set()
        if solve_kwargs:
            raise SweepError(f"sweep: solver options {sorted(solve_kwargs)} need a "
                             "DesignProblem target, not Evaluate.")
    else:
        raise SweepError(f"sweep: target must be Evaluate(...) or a DesignProblem; got "
                         f"{type(target).__name__}.")
    grid = _axes(axes, flatten(base)[0])
    points = _points(grid)
    _check_vehicles(base, points, driven)
    if kind == "optimisation":
        from mountopt.design.compiled import default_jit
        solve_kwargs.setdefault("quiet", True)
        solve_kwargs.setdefault("jit", default_jit(None))
        if chain_length is None:
            chain_length = 4 if len(grid) == 1 else len(list(grid.values())[1])
    else:
        chain_length = chain_length or 8
    signature = _signature(target, grid, (chain_length, warm_start,
                                          sorted(solve_kwargs.items(), key=str)))
    done: dict[int, dict] = {}
    path = Path(store) if store is not None else None
    if path is not None:
        if resume and path.exists():
            done = _read_store(path, signature)
            _end_broken_line(path)
        if not (resume and path.exists() and path.stat().st_size > 0):
            path.parent.mkdir(parents=True, exist_ok=True)
            head = {"kind": "mountopt-sweep", "signature": signature,
                    "axes": {k: v.tolist() for k, v in grid.items()}, "target_kind": kind,
                    "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
            from mountopt.version import __version__
            head["mountopt_version"] = __version__
            path.write_text(json.dumps(head) + "\n")
    tasks, units = [], []
    for c in chunks(points, chain_length):
        todo = [pt for pt in c if pt["index"] not in done]
        if not todo:
            continue
        if kind == "metrics":
            tasks.append((target, todo))
        else:
            start = None
            first = todo[0]["index"]
            prev = done.get(first - 1)
            if prev is not None and prev.get("success") and any(pt["index"] == first - 1
                                                                 for pt in c):
                start = {k[2:]: v for k, v in prev.items() if k.startswith("x.")}
            tasks.append((target, todo, solve_kwargs, start if warm_start else None))
        units.append(len(todo))

    def save(i: int, recs: list[dict]) -> None:
        if path is None:
            return
        with path.open("a") as fh:
            for r in recs:
                fh.write(json.dumps({k: _jsonable(v) for k, v in r.items()
                                     if not k.startswith("_")}) + "\n")

    fn = _evaluate_chain if kind == "metrics" else (_optimise_chain if warm_start
                                                     else _optimise_cold)
    out = run_tasks(fn, tasks, executor, progress=progress, units=units,
                    description=f"sweep ({kind})", on_result=save)
    computed = {r["index"]: r for recs in out for r in recs}
    records, results = [], []
    for pt in points:
        r = computed.get(pt["index"]) or done[pt["index"]]
        rec = dict(pt["values"])
        rec.update({k: v for k, v in r.items() if k not in pt["values"]})
        records.append(rec)
        results.append(rec.pop("_result", None))
    if kind == "metrics":
        columns = target.names
    else:
        columns = ["objective"] + sorted({k for r in records for k in r
                                          if k not in grid and k not in
                                          ("index", "objective", "success", "status",
                                           "message", "nit", "time", "start")
                                          and not k.startswith("x.")})
    return SweepResult(axes=grid, records=records, kind=kind, columns=columns,
                       results=results if kind == "optimisation" else [], target=target,
                       resumed=len(done), wall_time=time.perf_counter() - t_start)


def _optimise_cold(problem: Any, points: list[dict], solve_kwargs: dict,
                   x_start: dict | None) -> list[dict]:
    """Worker: solve each point of a chain from the problem's initial design."""
    return [r for pt in points for r in _optimise_chain(problem, [pt], solve_kwargs, None)]


def load_sweep(path: str | Path) -> SweepResult:
    """A sweep's journal read back as a SweepResult (without its target)."""
    path = Path(path)
    lines = read_text(path, "sweep journal").splitlines()
    if not lines:
        raise SweepError(f"store {str(path)!r} is empty.")
    head = _journal_head(path, lines)
    done = _read_store(path, head["signature"])
    grid = {k: np.asarray(v, dtype=float) for k, v in head["axes"].items()}
    points = _points(grid)
    records = []
    for pt in points:
        rec = dict(pt["values"])
        r = done.get(pt["index"])
        if r is None:
            rec.update(index=pt["index"], success=False, status="not computed", message="")
        else:
            rec.update({k: v for k, v in r.items() if k not in pt["values"]})
        records.append(rec)
    kind = head.get("target_kind", "metrics")
    reserved = {"index", "success", "status", "message", "nit", "time", "start", *grid}
    columns = sorted({k for r in records for k in r if k not in reserved
                      and not k.startswith("x.")})
    if "objective" in columns:
        columns.remove("objective")
        columns.insert(0, "objective")
    return SweepResult(axes=grid, records=records, kind=kind, columns=columns,
                       resumed=len(done))
