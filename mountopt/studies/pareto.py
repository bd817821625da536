"""Pareto fronts by the ε-constraint method, warm-started along the front.

The problem minimises one metric (e.g. ride comfort) subject, among its other
constraints, to an ε-constraint on a second metric (e.g. the peak force above
1 kHz). Solving it for a sequence of limits ε, loose to tight, traces the
front of designs that no other design beats in both metrics. Each limit only
changes a bound of the one NLP (``solve(problem, limits={...})``): nothing is
rebuilt or recompiled, and each point starts from its neighbour's solution and
multipliers (the looser one; on an anchored front's tight chain, the tighter).

Without explicit levels the front is bracketed by two *anchor* solves: the
problem without the ε-constraint (the loosest useful ε: the second metric at
the first metric's optimum) and the problem that minimises the second metric
subject to the other constraints (the tightest feasible ε). The front is then
traced from both ends (two chains): the looser levels loose to tight from the
loose anchor's optimum (which is the loosest point's), the tightest third tight
to loose from the tight anchor's design, so that no chain starts cold in the
middle of the front.

The levels are split into chains of consecutive points (the tasks), the same
for every executor, so serial, process-pool and Dask runs agree. A warm start
along the front crosses a real change of the limit, so its bounds, slacks and
multipliers are pushed :data:`FRONT_WARM_START_OPTIONS` (10⁻³) into the
interior rather than :data:`~mountopt.design.solve.WARM_START_OPTIONS`' 10⁻⁶:
with 10⁻⁶ the barrier parameter IPOPT starts from is ~10⁻¹¹ and the iterates
crawl along the old active set (``tradeoff``, 6 points, the second and third
point: 92 and 137 iterations against 36 and 37, to the same optima).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mountopt.design.constraints import Constraint
from mountopt.design.problem import DesignProblem
from mountopt.errors import ParetoError
from mountopt.metrics.base import Metric
from mountopt.studies.executors import chunks, run_tasks
from mountopt.studies.records import records_frame, result_record
from mountopt.text import Tabulated
from mountopt.vehicle.params import Vehicle

__all__ = ["FRONT_WARM_START_OPTIONS", "ParetoFront", "pareto_front", "load_front"]

FRONT_WARM_START_OPTIONS: dict[str, float] = {
    "warm_start_bound_push": 1e-3,
    "warm_start_slack_bound_push": 1e-3,
    "warm_start_mult_bound_push": 1e-3,
}
"""IPOPT options of a point warm-started from its neighbour on the front (the user's
``options`` override them).

Measured on ``mountopt pareto --problem tradeoff --n-points 6`` (compiled): the
looser points loose to tight take 45/36/37/30 iterations with these against
45/92/137/33 with 10⁻⁶, to the same optima (objectives equal to 8 digits)."""

ANCHORS = ("loose", "tight")


def _constraint(problem: DesignProblem, label: str | None) -> Constraint:
    from mountopt.metrics.base import SampledPeak
    cons = [c for c in problem.constraints if isinstance(c, Constraint)]
    if label is None:
        peaks = [c for c in cons if isinstance(c.metric, SampledPeak)]
        if len(cons) == 1 or len(peaks) == 1:
            return cons[0] if len(cons) == 1 else peaks[0]
        raise ParetoError(f"pareto_front: name the ε-constraint with constraint=, one of "
                          f"{[c.label for c in cons]} (the default is the one band-peak "
                          "constraint, and this problem has "
                          f"{len(peaks)}).")
    for c in cons:
        if c.label == label:
            return c
    raise ParetoError(f"pareto_front: no constraint {label!r}; the problem's constraints are "
                      f"{[c.label for c in cons]}.")


def _objective_metric(problem: DesignProblem) -> Metric:
    if not isinstance(problem.objective, Metric):
        raise ParetoError("pareto_front: the problem's objective must be one Metric (the "
                          "front's first axis), not a weighted sum.")
    return problem.objective


def _front_chain(problem: DesignProblem, label: str, levels: list[tuple[int, float]],
                 solve_kwargs: dict,
                 fallbacks: Sequence[tuple[str, dict]] = (("initial design", {}),)
                 ) -> list[dict]:
    """Worker: solve at each level of a chain, warm-started from the previous one.

    The first level, and a warm-started solve that fails, is solved from each of
    ``fallbacks`` (a name and the start's keywords of ``solve``: ``{}`` the problem's
    initial design, ``x0=`` or ``warm_start=``) until one succeeds; the record says which
    start gave the point. Every warm start takes :data:`FRONT_WARM_START_OPTIONS`."""
    from mountopt.design.solve import solve
    out, prev = [], None
    for i, level in levels:
        t0 = time.perf_counter()
        starts: list[tuple[str, dict]] = []
        if prev is not None and prev.success:
            starts.append(("warm start from the previous level", {"warm_start": prev}))
        starts += list(fallbacks)
        r, err, how, nit = None, None, "", 0
        for name, extra in starts:
            how = name
            kw = {**solve_kwargs, **extra}
            if "warm_start" in kw:
                kw.pop("x0", None)
                kw["options"] = {**FRONT_WARM_START_OPTIONS, **(kw.get("options") or {})}
            kw["limits"] = {**(solve_kwargs.get("limits") or {}), label: level}
            try:
                r = solve(problem, **kw)
            except (ArithmeticError, ValueError, RuntimeError) as e:
                err, r = e, None
                continue
            nit += r.nit
            if r.success:
                break
        rec = {"index": i, "level": level, "time": time.perf_counter() - t0, "_result": r,
               "start": how, "nit_total": nit}
        if r is None:
            rec.update(success=False, status="error", message=f"{type(err).__name__}: {err}")
        out.append(rec)
        prev = r
    return out


def _as_front_start(problem: DesignProblem, anchor: Any) -> Any:
    """The loose anchor's optimum as a warm start of the front's NLP, or None.

    The loose anchor is the front's problem without the ε-constraint: the front's NLP
    has its variables and rows and the ε-constraint's rows besides. This is the anchor's
    result with its x and multipliers by name, the ε-rows' multipliers zero. At the
    loosest level (the ε-metric at this optimum) the point is feasible and optimal, so
    the loosest point is the anchor's optimum confirmed rather than solved again
    (``tradeoff``: 21 iterations instead of 45 from the initial design, the objective
    equal to 2e-9, the loose chain 148 -> 125 iterations to the same points)."""
    import dataclasses

    from mountopt.design.nlp import build_nlp
    nlp = build_nlp(problem)
    sol = anchor.solution
    xi = {n: k for k, n in enumerate(anchor.x_names)}
    gi = {n: k for k, n in enumerate(anchor.g_names)}
    if set(xi) != set(nlp.x_names) or not set(gi) <= set(nlp.g_names):
        return None
    x = np.array([sol["x"][xi[n]] for n in nlp.x_names], dtype=float)
    lam_x = np.array([sol["lam_x"][xi[n]] for n in nlp.x_names], dtype=float)
    lam_g = np.array([sol["lam_g"][gi[n]] if n in gi else 0.0 for n in nlp.g_names],
                     dtype=float)
    return dataclasses.replace(anchor, solution={"x": x, "lam_x": lam_x, "lam_g": lam_g},
                               x_names=list(nlp.x_names), g_names=list(nlp.g_names), grids={})


def _anchor(problem: DesignProblem, which: str, label: str, solve_kwargs: dict) -> Any:
    """Worker: the anchor solves bracketing the front."""
    from mountopt.design.solve import solve
    con = _constraint(problem, label)
    others = [c for c in problem.constraints if c is not con]
    if which == "loose":
        prob = DesignProblem(vehicle=problem.vehicle, variables=problem.variables,
                             objective=problem.objective, constraints=others,
                             mount_model=problem.mount_model, n_elements=problem.n_elements,
                             name=f"{problem.name}_anchor_loose")
    else:
        prob = DesignProblem(vehicle=problem.vehicle, variables=problem.variables,
                             objective=con.metric, constraints=others,
                             mount_model=problem.mount_model, n_elements=problem.n_elements,
                             name=f"{problem.name}_anchor_tight")
    return solve(prob, **solve_kwargs)


def _anchored_chains(pairs: Sequence[tuple[int, float]]) -> list[list[tuple[int, float]]]:
    """The two chains of an anchored front, ``pairs`` its levels' (index, value) loose to
    tight: the loose chain (the looser levels, loose to tight, its first point from the
    loose anchor's optimum) and the tight chain (the tightest ``len(pairs) // 3``
    levels, at least one, tight to loose, its first point from the tight anchor's design).

    Each chain starts where a design is known to be good, so none starts cold in the
    middle of the front (``tradeoff``, 6 points, chains of 3 from the initial design: the
    fourth point took 238 iterations to a local optimum 55 % above the one the loose
    chain reaches in 30). The tight chain is the shorter: its first point starts from
    another NLP's optimum (cold multipliers), the costlier start.
    """
    pairs = list(pairs)
    if len(pairs) < 2:
        return [pairs]
    n_tight = max(1, len(pairs) // 3)
    return [pairs[:-n_tight], pairs[-n_tight:][::-1]]


@dataclass
class ParetoFront(Tabulated):
    """The ε-constraint points of a front.

    Attributes
    ----------
    problem : DesignProblem
    constraint : str
        The ε-constraint's label.
    constraint_metric, objective_metric : str
        The metrics' names (columns of :attr:`frame`).
    levels : ndarray
        The limits in the unit the constraint was defined in (a fraction of
        the baseline for a relative constraint).
    records : list of dict
        One per level: ``level``, ``limit_value`` (absolute), ``objective``,
        the metrics after, ``success``, ``status``, ``message``, ``nit``,
        ``time``, ``start`` (which start gave the point: the warm start from the
        looser level, or a cold retry after it failed), the design ``x.<name>``
        and ``dominated``.
    results : list of OptimizationResult or None
    anchors : dict of str to OptimizationResult
        ``"loose"`` and ``"tight"`` when the levels were chosen by anchors.
    baseline : (float, float) or None
        (constraint metric, objective metric) of the baseline vehicle.
    wall_time : float
    """

    problem: DesignProblem | None
    constraint: str
    constraint_metric: str
    objective_metric: str
    levels: np.ndarray
    records: list[dict]
    results: list[Any] = field(default_factory=list, repr=False)
    anchors: dict[str, Any] = field(default_factory=dict, repr=False)
    baseline: tuple[float, float] | None = None
    relative: bool = False
    constraint_unit: str = ""
    objective_unit: str = ""
    wall_time: float = 0.0

    log_x = True

    @property
    def constraint_label(self) -> str:
        u = f" [{self.constraint_unit}]" if self.constraint_unit else ""
        return f"{self.constraint_metric}{u} (ε-constrained)"

    @property
    def objective_label(self) -> str:
        u = f" [{self.objective_unit}]" if self.objective_unit else ""
        return f"{self.objective_metric}{u} (minimised)"

    @property
    def frame(self) -> Any:
        """A tidy pandas DataFrame, one row per level."""
        return records_frame(self.records)

    def to_frame(self) -> Any:
        return self.frame

    @property
    def success(self) -> np.ndarray:
        return np.array([bool(r["success"]) for r in self.records])

    def vehicle(self, i: int) -> Vehicle:
        """The optimised vehicle of point ``i``."""
        r = self.records[i]
        if not r["success"]:
            raise ParetoError(f"Pareto point {i} (level {r['level']:g}) failed "
                              f"({r['status']}): it has no design.")
        if i < len(self.results) and self.results[i] is not None:
            return self.results[i].vehicle
        if self.problem is None:
            raise ParetoError("this front was loaded without its problem; load the point's "
                              "result file instead.")
        return self.problem.vehicle_at({k[2:]: v for k, v in r.items() if k.startswith("x.")})

    def table(self) -> str:
        """A plain-text table of the front."""
        c, o = self.constraint_metric, self.objective_metric
        lines = [f"Pareto front: minimise {o} subject to {self.constraint} <= ε "
                 f"({'relative to the baseline' if self.relative else 'absolute'})",
                 f"{'#':>3} {'ε':>9} {'limit':>11} {o:>14} {c:>14} {'front':>6} "
                 f"{'iter':>5} {'time':>7}  status"]
        if self.baseline is not None:
            lines.append(f"{'-':>3} {'baseline':>9} {'':>11} {self.baseline[1]:>14.5g} "
                         f"{self.baseline[0]:>14.5g}")
        for i, r in enumerate(self.records):
            ok = r["success"]
            val = (f"{r.get('objective', math.nan):>14.5g} {r.get(c, math.nan):>14.5g}" if ok
                   else f"{'-':>14} {'-':>14}")
            front = "" if not ok else ("no" if r.get("dominated") else "yes")
            lines.append(f"{i:>3} {r['level']:>9.4g} {r.get('limit_value', math.nan):>11.4g} "
                         f"{val} {front:>6} {r.get('nit', 0):>5} {r.get('time', 0.0):>6.1f}s"
                         f"  {r['status']}")
        return "\n".join(lines)

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """See :func:`mountopt.plotting.studies.plot_pareto`."""
        from mountopt.plotting.studies import plot_pareto
        return plot_pareto(self, ax=ax, **kwargs)

    def save(self, directory: str | Path) -> Path:
        """Write ``front.json`` (the study), ``front.csv`` (the table) and one
        ``point_<i>.json`` result archive per successful point into ``directory``."""
        from mountopt.io.archive import save_result
        from mountopt.io.tables import save_table
        from mountopt.version import __version__
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        save_table(self.frame, d / "front.csv")
        files = {}
        for i, r in enumerate(self.results):
            if r is not None and r.success:
                save_result(r, d / f"point_{i}.json")
                files[i] = f"point_{i}.json"
        meta = {"kind": "mountopt-pareto-front", "mountopt_version": __version__,
                "constraint": self.constraint, "constraint_metric": self.constraint_metric,
                "objective_metric": self.objective_metric, "levels": self.levels.tolist(),
                "relative": self.relative, "baseline": self.baseline,
                "constraint_unit": self.constraint_unit, "objective_unit": self.objective_unit,
                "points": files, "wall_time": self.wall_time,
                "problem": None if self.problem is None else self.problem.name}
        (d / "front.json").write_text(json.dumps(meta, indent=2) + "\n")
        return d


def load_front(directory: str | Path) -> ParetoFront:
    """A front saved by :meth:`ParetoFront.save` (the points' results as archives)."""
    from mountopt.io.archive import load_result
    from mountopt.io.tables import load_table
    d = Path(directory)
    meta = json.loads((d / "front.json").read_text())
    if meta.get("kind") != "mountopt-pareto-front":
        raise ParetoError(f"{str(d)!r} holds no saved Pareto front (front.json).")
    frame = load_table(d / "front.csv")
    records = frame.to_dict("records")
    results: list[Any] = [None] * len(records)
    for i, name in meta["points"].items():
        results[int(i)] = load_result(d / name)
    base = tuple(meta["baseline"]) if meta.get("baseline") else None
    return ParetoFront(problem=None, constraint=meta["constraint"],
                       constraint_metric=meta["constraint_metric"],
                       objective_metric=meta["objective_metric"],
                       levels=np.asarray(meta["levels"], dtype=float), records=records,
                       results=results, baseline=base, relative=bool(meta["relative"]),
                       constraint_unit=meta.get("constraint_unit", ""),
                       objective_unit=meta.get("objective_unit", ""),
                       wall_time=float(meta.get("wall_time", 0.0)))


def _dominated(records: list[dict], c: str) -> None:
    """Mark points that another successful point beats in both metrics."""
    pts = [(i, r["objective"], r[c]) for i, r in enumerate(records) if r["success"]]
    for i, o, v in pts:
        records[i]["dominated"] = any((o2 <= o and v2 <= v) and (o2 < o or v2 < v)
                                      and not (math.isclose(o2, o, rel_tol=1e-6)
                                               and math.isclose(v2, v, rel_tol=1e-6))
                                      for j, o2, v2 in pts if j != i)


def pareto_front(problem: DesignProblem, *, constraint: str | None = None,
                 levels: Sequence[float] | None = None, n_points: int = 6,
                 executor: Any = None, chain_length: int | None = None,
                 progress: bool = True, tight_margin: float = 0.02,
                 **solve_kwargs: Any) -> ParetoFront:
    """Trace a Pareto front by the ε-constraint method.

    Parameters
    ----------
    problem : DesignProblem
        Minimises the front's first metric (a single Metric objective) with an
        ε-constraint on the second (an upper bound, as ``at_most`` or a
        relative ``Constraint(..., upper=..., relative=True)`` gives).
    constraint : str, optional
        The ε-constraint's label (default: the problem's one band-peak
        constraint, e.g. the peak HF force).
    levels : sequence of float, optional
        The limits ε in the constraint's own terms (a fraction of the baseline
        for a relative constraint). Default: ``n_points`` levels spaced
        geometrically between the two anchors (see the module docstring), the
        tightest ``tight_margin`` above the minimum.
    n_points : int
        Levels when ``levels`` is not given.
    executor : see :mod:`mountopt.studies.executors`
    chain_length : int, optional
        Levels per chain (task), solved loose to tight with warm starts, the
        first of each chain from the problem's initial design. Default: with
        ``levels``, 3; with the anchors' levels, two chains: the looser levels
        from the loose anchor's optimum, the tightest third (at least one
        level) tight to loose from the tight anchor's design.
    progress : bool
    tight_margin : float
        Relative margin of the tightest automatic level above the minimum.
    **solve_kwargs
        Passed to :func:`mountopt.design.solve.solve`; ``quiet`` defaults to True and
        ``jit`` to True when gcc is on the PATH (compiled once, cached on disk).

    Returns
    -------
    ParetoFront
    """
    t_start = time.perf_counter()
    if not isinstance(problem, DesignProblem):
        raise ParetoError(f"pareto_front: problem must be a DesignProblem; got "
                          f"{type(problem).__name__}.")
    con = _constraint(problem, constraint)
    obj = _objective_metric(problem)
    if con.upper is None or con.lower is not None:
        raise ParetoError(f"pareto_front: the ε-constraint {con.label!r} must have an upper "
                          "bound only.")
    from mountopt.design.compiled import default_jit
    solve_kwargs.setdefault("quiet", True)
    solve_kwargs.setdefault("jit", default_jit(None))
    base_c = float(con.baseline(problem.model, problem.p0))
    base_o = float(obj.numeric(problem.model, problem.p0))
    factor = base_c if con.relative else 1.0
    anchors: dict[str, Any] = {}
    if levels is None:
        if int(n_points) < 2:
            raise ParetoError(f"pareto_front: n_points must be >= 2; got {n_points!r}.")
        loose, tight = run_tasks(_anchor, [(problem, w, con.label, solve_kwargs)
                                           for w in ANCHORS],
                                 executor, progress=progress, description="Pareto anchors")
        anchors = {"loose": loose, "tight": tight}
        for name, r in anchors.items():
            if not r.success:
                raise ParetoError(f"pareto_front: the {name} anchor solve failed ({r.status}: "
                                  f"{r.message}); give levels= explicitly.")
        def value(r: Any) -> float:     # the ε-metric on the constraint's own grid
            return float(con.metric.numeric(problem.model, problem.parameters(r.x)))
        hi, lo = value(loose), value(tight) * (1 + tight_margin)
        if not hi > lo:
            raise ParetoError(f"pareto_front: the ε-constraint {con.label!r} does not "
                              f"conflict with the objective (its value at the objective's "
                              f"optimum, {hi:.4g}, is within {100 * tight_margin:g} % of its "
                              "minimum): the front is a single point.")
        levels = np.geomspace(hi, lo, int(n_points)) / factor
    lev = np.asarray(levels, dtype=float).ravel()
    if lev.size == 0 or not np.all(np.isfinite(lev)) or np.any(lev <= 0):
        raise ParetoError(f"pareto_front: levels must be finite and > 0; got {levels!r}.")
    order = np.argsort(-lev, kind="stable")      # loose to tight
    pairs = [(int(i), float(lev[i])) for i in order]
    initial: tuple[str, dict] = ("initial design", {})
    if anchors:
        at_tight = ("the tight anchor's design", {"x0": anchors["tight"].x})
        start = _as_front_start(problem, anchors["loose"])
        at_loose = [] if start is None else [("the loose anchor's optimum",
                                              {"warm_start": start})]
        chains = (_anchored_chains(pairs) if chain_length is None
                  else chunks(pairs, chain_length))
        tails = [(*at_loose, initial, at_tight) if c[0] == pairs[0] else
                 (at_tight, initial) if chain_length is None else (initial, at_tight)
                 for c in chains]
    else:
        chains = chunks(pairs, 3 if chain_length is None else chain_length)
        tails = [(initial,)] * len(chains)
    tasks = [(problem, con.label, c, solve_kwargs, f) for c, f in zip(chains, tails)]
    out = run_tasks(_front_chain, tasks, executor, progress=progress,
                    units=[len(t[2]) for t in tasks], description="Pareto front")
    by_index = {rec["index"]: rec for recs in out for rec in recs}
    records, results = [], []
    for i, level in enumerate(lev):
        rec = by_index[i]
        r = rec.pop("_result")
        row: dict[str, Any] = {"level": level, "limit_value": level * factor}
        if r is not None:
            row.update(result_record(r), nit=int(rec["nit_total"]))
        else:
            row.update(success=False, status=rec["status"], message=rec["message"], nit=0)
        row["time"] = rec["time"]
        row["start"] = rec["start"]
        records.append(row)
        results.append(r)
    _dominated(records, con.metric.name)
    return ParetoFront(problem=problem, constraint=con.label,
                       constraint_metric=con.metric.name, objective_metric=obj.name,
                       levels=lev, records=records, results=results, anchors=anchors,
                       baseline=(base_c, base_o), relative=bool(con.relative),
                       constraint_unit=con.metric.unit, objective_unit=obj.unit,
                       wall_time=time.perf_counter() - t_start)
