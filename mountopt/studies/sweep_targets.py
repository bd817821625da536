"""What a sweep computes at its points: the :class:`Evaluate` target of a metric sweep,
:func:`with_speed`, and the workers that run one chain of points (a chain is one task
of :func:`mountopt.studies.sweep.sweep`: the unit of parallel work, of warm starting
and of saving).

A point that fails is returned as a failed row (``success=False`` with the error or
IPOPT's status), never dropped.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mountopt.errors import SweepError
from mountopt.metrics.base import Metric
from mountopt.studies.records import result_record
from mountopt.vehicle.params import Vehicle

__all__ = ["Evaluate", "with_speed", "evaluate_chain", "optimise_chain", "optimise_cold",
           "SPEED"]

SPEED = "speed"
"""The sweep axis of the forward speed [m/s] (every other axis is a vehicle parameter)."""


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



def evaluate_chain(target: Evaluate, points: list[dict]) -> list[dict]:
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
        except (ArithmeticError, ValueError, RuntimeError, SystemError) as err:
            _reraise_interrupt(err)
            rec.update(success=False, status="error", message=f"{type(err).__name__}: {err}")
        rec["time"] = time.perf_counter() - t0
        out.append(rec)
    return out


def _reraise_interrupt(err: BaseException) -> None:
    """A point's error that is a Ctrl-C (seen first by CasADi) stops the sweep instead of
    being journaled as a failed point (which a resume would not recompute)."""
    from mountopt.interrupts import caused_by_interrupt
    if caused_by_interrupt(err):
        raise KeyboardInterrupt from err


def optimise_chain(problem: Any, points: list[dict], solve_kwargs: dict,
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
        except (ArithmeticError, ValueError, RuntimeError, SystemError) as err:
            _reraise_interrupt(err)
            rec.update(success=False, status="error", message=f"{type(err).__name__}: {err}",
                       time=time.perf_counter() - t0)
            out.append(rec)
            prev = None
            continue
        if r.status == "User_Requested_Stop":          # CasADi saw a Ctrl-C in the solve:
            raise KeyboardInterrupt(f"point {pt['index']}")  # not a result to journal
        rec.update(result_record(r))
        rec["nit"] += extra_nit
        rec["start"] = start
        rec["time"] = time.perf_counter() - t0
        rec["_result"] = r
        out.append(rec)
        prev = r
    return out


def optimise_cold(problem: Any, points: list[dict], solve_kwargs: dict,
                  x_start: dict | None) -> list[dict]:
    """Worker: solve each point of a chain from the problem's initial design."""
    return [r for pt in points for r in optimise_chain(problem, [pt], solve_kwargs, None)]
