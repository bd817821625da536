"""Transient metrics on the model's graph: the powertrain's excursion and the shock VDV.

A transient is a linear map of the road response's frequency samples
(:func:`mountopt.physics.road_transient.time_samples`), so it lives on the same
CasADi graph as every other metric: the model Function ``frf(K)`` at the
record's frequencies f_k = k/T, times the event's spectrum, times a
cos/sin matrix of the time grid.

- :class:`Excursion`: max over time of |δ_i(t)|, δ_i = q_P − q_S of one
  mount (the snubber clearance quantity), a :class:`~mountopt.metrics.base.TimePeak`
  on a time grid [s] over the window [0, T): the optimiser takes it in
  epigraph form (objective) or as one row per time sample (constraint),
  verifies it on a grid twice as fine plus a local search around every
  maximum, and moves grid points onto missed peaks, just as for a frequency
  band peak.
- :class:`ShockVDV`: the ISO 2631-1 vibration dose value of the Wk-weighted
  seat acceleration, a smooth function of the design.

The speed belongs to the event: it fixes the event's spectrum and the
record, so it is a constant of the graph (not a run-time NLP parameter like
the speed of a frequency-domain metric). The record (length T, bandwidth
f_max) is fixed when the metric first meets a model: given, or chosen by
:func:`mountopt.physics.road_transient.choose_record` from the model's own vehicle
for the metric's tolerance (the NLP's structure cannot change during a
solve). :meth:`Excursion.record_change` reports how much the value moves
when both are doubled at another design.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import GraphContext, Metric, PeakCheck, TimePeak, refined_grid
from mountopt.physics import iso2631
from mountopt.physics.frequency_response import MOUNT_COMPONENTS
from mountopt.physics.iso2631 import weighting
from mountopt.physics.model import PlanarModel
from mountopt.physics.road_events import EVENT_KINDS, Bump, Pothole, Ramp, RoadEvent, road_event
from mountopt.physics.road_transient import (
    Record,
    check_record,
    choose_record,
    time_matrices,
    time_samples,
    wheelbase,
)
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    check_choice,
    check_field,
    check_int,
    check_range,
    check_real,
)

EVENT_SPEED = 15.0
"""Forward speed [m/s] over a road event by default."""

__all__ = ["EVENT_SPEED", "Excursion", "ShockVDV"]


def _normalise_event(owner: str, m: Any) -> None:
    """Accept ``event`` as a RoadEvent or as a kind with ``height`` and ``length`` [m] (the
    form of a problem file); keep both forms (a measured profile only as the object)."""
    ev = m.event
    if isinstance(ev, str):
        if m.height is None or m.length is None:
            raise ParameterError(f"{owner}: event {ev!r} needs height= and length= [m] "
                                 "(for a pothole, height is its depth).")
        obj = road_event(ev, m.height, m.length)
    elif isinstance(ev, RoadEvent):
        obj = ev
        kind = {Bump: "bump", Pothole: "pothole", Ramp: "ramp"}.get(type(ev))
        own = (ev.depth if kind == "pothole" else ev.height, ev.length) if kind else None
        for what, given, i in (("height", m.height, 0), ("length", m.length, 1)):
            if given is not None and (own is None or check_real(
                    f"{owner}: {what}", given, "m") != own[i]):
                raise ParameterError(
                    f"{owner}: {what} = {given!r} m contradicts the event {ev!r} "
                    f"({f'its {what} is {own[i]:g} m' if own else 'no such field'}); give "
                    f"{what}= only with an event kind (a string), or change the event.")
        if kind is not None:
            object.__setattr__(m, "event", kind)
            object.__setattr__(m, "height", ev.depth if kind == "pothole" else ev.height)
            object.__setattr__(m, "length", ev.length)
    else:
        raise ParameterError(f"{owner}: event must be a RoadEvent (Bump, Pothole, Ramp, "
                             f"MeasuredProfile) or one of {EVENT_KINDS}; got {ev!r}.")
    object.__setattr__(m, "road_event", obj)


def _check_common(owner: str, speed: Any, tol: Any) -> float:
    check_range(f"{owner}: tol", tol, FIELD_RANGES["transient.tol"])
    return check_range(f"{owner}: speed", speed, FIELD_RANGES["transient.speed"])


_CHOSEN: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
"""Records chosen on a model (while it lives), by event, speed, tolerance and channels."""


def _chosen_record(model: PlanarModel, event: RoadEvent, speed: float, tol: float,
                   channels: tuple[str, ...]) -> Record:
    """:func:`~mountopt.physics.road_transient.choose_record` at the model's own vehicle,
    once per model for the same event, speed, tolerance and channels: the excursions of
    the four mounts through one pothole choose one record (0.16 s each), the same one (the
    choice reads every mount's channel)."""
    memo = _CHOSEN.setdefault(model, {})
    key = (pickle.dumps(event), float(speed), float(tol), tuple(channels))
    if key not in memo:
        memo[key] = choose_record(model, event, speed, None, tol, channels=channels)
    return memo[key]


_MEMO_TIMES = 1024
"""A time grid of at least this many points (the record after an excursion's window: 3795
points by 253 frequencies on ``hf_force_with_pothole``) keeps its cos/sin matrices
(:func:`_numeric_matrices`)."""

_NUMERIC_MATRICES: dict[tuple[bytes, bytes], tuple[np.ndarray, np.ndarray]] = {}
_EVENT_OUTPUTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _numeric_matrices(t: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cos 2πf_k t_j − 1, sin 2πf_k t_j) as :func:`~mountopt.physics.road_transient.
    time_samples` computes them with numpy (the same products, so the same samples bit for
    bit), kept for the last two grids: the peak check of every mount's excursion reads the
    same record after the window at every solve step (twelve times per
    ``hf_force_with_pothole`` solve, 24 ms each to recompute)."""
    key = (t.tobytes(), np.asarray(f, dtype=float).tobytes())
    if key not in _NUMERIC_MATRICES:
        ph = 2 * np.pi * np.outer(t.ravel(), f)
        if len(_NUMERIC_MATRICES) >= 2:
            _NUMERIC_MATRICES.clear()
        _NUMERIC_MATRICES[key] = (np.cos(ph) - 1.0, np.sin(ph))
    return _NUMERIC_MATRICES[key]


def _event_outputs(model: PlanarModel, f: np.ndarray, speed: float, p: np.ndarray
                   ) -> dict[str, Any]:
    """``model.outputs(f, speed, "road", p)``, kept per model for its last designs: the
    excursions of the four mounts through one event read the same response (the checks
    and the report evaluate each mount at the same design)."""
    memo = _EVENT_OUTPUTS.setdefault(model, {})
    key = (np.asarray(f, dtype=float).tobytes(), float(speed),
           np.asarray(p, dtype=float).tobytes())
    if key not in memo:
        if len(memo) > 8:
            memo.clear()
        memo[key] = model.outputs(f, speed, "road", p)
    return memo[key]


_MODEL_KEYS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _model_key(model: PlanarModel) -> tuple[bytes, str]:
    """(p0, mounts) of a model, the key of its records, made once per model (a model's
    vector and mounts are set when it is built): the repr of the mounts takes 40 µs, and
    every numeric sample of a peak check's local search asks for the record."""
    key = _MODEL_KEYS.get(model)
    if key is None:
        key = _MODEL_KEYS[model] = (model.p0.tobytes(), repr(sorted(model.mounts.items())))
    return key


class _RecordMixin:
    """Resolve the record of a transient metric once per model (``_records`` is a memo of
    derived values keyed by the model, never state: the metric's value does not depend
    on what was evaluated before)."""

    road_event: RoadEvent
    speed: float
    tol: float
    record: Record | None
    _records: dict

    _channels: tuple[str, ...] = ("delta",)

    def record_for(self, model: PlanarModel) -> Record:
        """The metric's record on ``model`` (given, or chosen at the model's own vehicle)."""
        key = _model_key(model)
        if key not in self._records:
            rec = self.record or _chosen_record(model, self.road_event, self.speed, self.tol,
                                                self._channels)
            check_record(self.road_event, self.speed, rec, wheelbase(model))
            self._records[key] = rec
        return self._records[key]


@dataclass(frozen=True)
class Excursion(_RecordMixin, TimePeak):
    """Peak powertrain excursion max_t |δ_i(t)| at one mount through a road event [m].

    Parameters
    ----------
    event : RoadEvent or str
        The road event (e.g. ``Pothole(depth=0.05, length=0.5)``), or its kind
        (``"bump"``, ``"pothole"``, ``"ramp"``) with ``height`` and ``length``.
    speed : float
        V [m/s].
    mount : str
        The mount's name (δ_i = q_P − q_S along its axis).
    clearance : float, optional
        The allowed excursion [m] (the snubber clearance): the bound of
        ``at_most(excursion)`` when no upper bound is given.
    n_times : int
        Points of the time grid (the epigraph's rows).
    window : float, optional
        The grid covers [0, window) [s] (default: the whole record). The peak
        excursion through an event comes while the tyres are in it and in the
        first cycles after; a window of a few tenths of a second puts the
        rows where it is. :meth:`check` also looks at the record after the
        window: a tail above the window's peak is a miss no grid point can
        take, so the optimiser reports the design unverified
        (:meth:`full_record_peak` gives the whole record's maximum).
    tol : float
        Relative tolerance of the automatic record.
    record : Record, optional
        A fixed record (default: chosen from the model).
    name : str, optional
        Default ``"excursion.<mount>"``.
    height, length : float, optional
        Height (a pothole's depth) and length [m] of an event given by its kind.
    component : {"norm", "compression", "shear"}
        For a bonded block: the norm sqrt(δ_c² + δ_s²) of its deflection along
        and across its axis (default), or one component (MODEL.md sections 12,
        13); a pad has its axial deflection only.
    spacing : {"linear"}
        The time grid's spacing (files write it; only linear).
    """

    event: Any = "pothole"
    speed: float = EVENT_SPEED
    mount: str = ""
    clearance: float | None = None
    height: float | None = None
    length: float | None = None
    n_times: int = 200
    window: float | None = None
    tol: float = 1e-3
    record: Record | None = None
    name: str = ""
    unit: str = "m"
    spacing: str = "linear"
    component: str = "norm"
    _records: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    road_event: RoadEvent = field(default=None, init=False, repr=False,  # type: ignore
                                  compare=False)

    def __post_init__(self) -> None:
        _normalise_event("Excursion", self)
        object.__setattr__(self, "speed", _check_common("Excursion", self.speed, self.tol))
        if not isinstance(self.mount, str) or not self.mount:
            raise ParameterError(f"Excursion: mount must be a mount name; got {self.mount!r}.")
        if self.clearance is not None:
            object.__setattr__(self, "clearance", check_field("Excursion", "clearance",
                                                              self.clearance))
        object.__setattr__(self, "n_times", check_int("Excursion: n_times", self.n_times, 8,
                                                      100000))
        if self.window is not None:
            object.__setattr__(self, "window", check_field("Excursion", "window", self.window))
        if self.record is not None and not isinstance(self.record, Record):
            raise ParameterError(f"Excursion: record must be a Record; got {self.record!r}.")
        check_choice("Excursion: component", self.component, MOUNT_COMPONENTS)
        if self.spacing != "linear":
            raise ParameterError(f"Excursion: spacing of the time grid must be 'linear'; got "
                                 f"{self.spacing!r}.")
        if not self.name:
            object.__setattr__(self, "name", f"excursion.{self.mount}")

    # the time axis: a grid of n_times points over the window [0, T) of the record
    def time_range(self, model: PlanarModel) -> tuple[float, float]:
        """The first and the last time of the grid [s]."""
        return (0.0, self._span(self.record_for(model)) * (1.0 - 1.0 / self.n_times))

    def _span(self, rec: Record) -> float:
        return rec.duration if self.window is None else min(self.window, rec.duration)

    def _index(self, model: PlanarModel) -> int:
        names = list(model.mounts)
        if self.mount not in names:
            raise ParameterError(f"Excursion: mount {self.mount!r} is not a mount of the "
                                 f"vehicle; mounts are {names}.")
        return names.index(self.mount)

    def _parts(self, model: PlanarModel) -> list[tuple[str, int]]:
        """(output prefix, row) of each deflection component the metric reads."""
        i = self._index(model)
        blocks = list(getattr(model, "blocks", ()))
        if self.mount not in blocks:
            if self.component == "shear":
                raise ParameterError(f"Excursion: component='shear' needs a bonded block; "
                                     f"mount {self.mount!r} is a pad (Mount(block=False)).")
            return [("", i)]
        j = blocks.index(self.mount)
        return {"norm": [("", i), ("sh", j)], "compression": [("", i)],
                "shear": [("sh", j)]}[self.component]

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        rec = self.record_for(ctx.model)
        fk = rec.frequencies
        # the event's speed, fixed; one response for every mount's excursion, its deflections
        sfx = ("", "sh") if getattr(ctx.model, "blocks", ()) else ("",)
        o = ctx.event_response(fk, self.speed, outputs=tuple(
            f"{q}{s}_{c}" for s in sfx for q in ("qP", "qS") for c in ("re", "im")))
        Z = self.road_event.spectrum(fk, self.speed)
        zr, zi = ca.DM(Z.real[None, :]), ca.DM(Z.imag[None, :])
        mats = self._time_matrices(ctx, f, fk)
        out = 0
        for sfx, i in self._parts(ctx.model):      # δ² summed over the components
            dr = o[f"qP{sfx}_re"][i, :] - o[f"qS{sfx}_re"][i, :]
            di = o[f"qP{sfx}_im"][i, :] - o[f"qS{sfx}_im"][i, :]
            y = time_samples(f, fk, (zr * dr - zi * di).T, (zr * di + zi * dr).T,
                             rec.duration, matrices=mats)
            out = y * y if isinstance(out, int) else out + y * y
        return out

    def _time_matrices(self, ctx: GraphContext, f: Any, fk: np.ndarray
                       ) -> tuple[Any, Any] | None:
        """The cos/sin matrices of a grid that is an NLP parameter, as NLP parameters set
        from it (:func:`~mountopt.physics.road_transient.time_matrices`; None for any other
        grid): n_t × K cosines and sines per evaluation otherwise (the pothole problem:
        4 × 200 × 253 of each, 8 ms of its 13 ms per g), recomputed although the grid is
        fixed during a solve."""
        key = ctx.parameter_name(f)
        if key is None:
            return None
        n, k = int(f.numel()), fk.size

        memo = self._records.setdefault("time_matrices", {})

        def part(j: int) -> Callable[[np.ndarray], np.ndarray]:
            def matrix(grid: np.ndarray) -> np.ndarray:
                key = (np.asarray(grid, dtype=float).tobytes(), fk.tobytes())
                if key not in memo:         # both at once: each parameter takes one
                    if len(memo) > 8:
                        memo.clear()
                    memo[key] = time_matrices(grid, fk)
                return memo[key][j].ravel(order="F")
            return matrix

        return tuple(ca.reshape(ctx.derived_parameter(f"{name}.{key}", key, part(j)), n, k)
                     for j, name in enumerate(("cos_map", "sin_map")))

    def _spectrum(self, model: PlanarModel, p: np.ndarray) -> list[np.ndarray]:
        key = (id(model), np.asarray(p, dtype=float).tobytes())
        cache = self._records.setdefault("spectra", {})
        if key not in cache:
            rec = self.record_for(model)
            fk = rec.frequencies
            o = _event_outputs(model, fk, self.speed, p)
            Z = self.road_event.spectrum(fk, self.speed)
            parts = []
            for sfx, i in self._parts(model):
                d = ((o[f"qP{sfx}_re"][i] - o[f"qS{sfx}_re"][i])
                     + 1j * (o[f"qP{sfx}_im"][i] - o[f"qS{sfx}_im"][i]))
                parts.append(d * Z)
            if len(cache) > 16:
                cache.clear()
            cache[key] = parts
        return cache[key]

    def numeric_samples(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        rec = self.record_for(model)
        t = np.asarray(f, dtype=float)
        mats = _numeric_matrices(t, rec.frequencies) if t.size >= _MEMO_TIMES else None
        out = 0
        for zh in self._spectrum(model, p):
            if mats is None:
                y = time_samples(t, rec.frequencies, zh.real, zh.imag, rec.duration)
            else:                   # time_samples' own numpy products, on kept matrices
                y = (2.0 / rec.duration) * (mats[0] @ np.ravel(zh.real)
                                            - mats[1] @ np.ravel(zh.imag))
            out = y * y if isinstance(out, int) else out + y * y
        return out

    def sample_grid(self, model: PlanarModel) -> np.ndarray:
        """The epigraph's time grid [s]: ``n_times`` points over the window."""
        rec = self.record_for(model)
        return np.arange(self.n_times) * (self._span(rec) / self.n_times)

    def time_grid(self, model: PlanarModel) -> np.ndarray:
        """:meth:`sample_grid`, by the name of its axis."""
        return self.sample_grid(model)

    def full_record_peak(self, model: PlanarModel, p: np.ndarray, start: float = 0.0
                         ) -> tuple[float, float]:
        """(max |δ| over the record from ``start`` [s] on, at 20 samples per period of
        f_max [m], its time [s])."""
        rec = self.record_for(model)
        t = np.arange(int(20 * rec.f_max * rec.duration)) * (1.0 / (20 * rec.f_max))
        t = t[t >= start] if start > 0 else t
        s = self.numeric_samples(model, p, t)
        i = int(np.argmax(s))
        return math.sqrt(float(s[i])), float(t[i])

    def check(self, model: PlanarModel, p: np.ndarray, grid: np.ndarray | None = None,
              factor: int = 2, xtol: float | None = None) -> PeakCheck:
        """:meth:`TimePeak.check <mountopt.metrics.base.SampledPeak.check>` over the window;
        with a window shorter than the record, the record after it too: a tail above the
        window's refined peak becomes the check's peak, with no grid point to move there
        (the rows cover the window only), so a solve calls the design unverified."""
        out = super().check(model, p, grid, factor, xtol)
        rec = self.record_for(model)
        end = self._span(rec)
        if end >= rec.duration:
            return out
        tail, at = self.full_record_peak(model, p, start=end)
        if tail <= out.refined_peak:
            return out
        return dataclasses.replace(out, refined_peak=tail, at=at, points=np.zeros(0),
                                   label=f"{at:.4g} s, after the {end:.3g} s window")

    def record_change(self, model: PlanarModel, p: np.ndarray) -> float:
        """Relative change of the value on the fine grid when record and bandwidth double."""
        rec = self.record_for(model)
        twin = Excursion(event=self.road_event, speed=self.speed, mount=self.mount,
                         n_times=2 * self.n_times, window=self._span(rec), tol=self.tol,
                         record=rec.doubled(), component=self.component)
        t = refined_grid(self.time_grid(model), 4, False)
        a = self.numeric(model, p, t)
        b = twin.numeric(model, p, t)
        return abs(a - b) / b if b > 0 else 0.0

    def curve(self, model: PlanarModel, p: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, str, str]:
        t = refined_grid(self.time_grid(model), 4, False)
        return (t, 1e3 * np.sqrt(self.numeric_samples(model, p, t)),
                f"|δ| at {self.mount} [mm] (x: time [s])", "linear")


@dataclass(frozen=True)
class ShockVDV(_RecordMixin, Metric):
    """ISO 2631-1 VDV of the Wk-weighted seat acceleration through a road event [m/s^1.75].

    VDV = (∫ a_w⁴ dt)^(1/4) by the trapezoid rule on the record's samples at
    dt = 1/(5 f_max) (a_w⁴ has content up to 4 f_max: the sum of the periodic
    record is then exact).

    Parameters
    ----------
    event : RoadEvent or str
        As for :class:`Excursion` (a kind needs ``height`` and ``length`` [m]).
    speed : float
        V [m/s].
    seat_x : float
        Seat position forward of the sprung centre of mass [m].
    tol : float
        Relative tolerance of the automatic record.
    record : Record, optional
        A fixed record (its ``dt`` is replaced by 1/(5 f_max)).
    """

    event: Any = "bump"
    speed: float = EVENT_SPEED
    seat_x: float = 0.0
    height: float | None = None
    length: float | None = None
    tol: float = 1e-3
    record: Record | None = None
    name: str = "shock_vdv"
    unit: str = "m/s^1.75"
    _records: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    road_event: RoadEvent = field(default=None, init=False, repr=False,  # type: ignore
                                  compare=False)
    _channels = ("acc_w",)

    def __post_init__(self) -> None:
        _normalise_event("ShockVDV", self)
        object.__setattr__(self, "speed", _check_common("ShockVDV", self.speed, self.tol))
        object.__setattr__(self, "seat_x", check_range("ShockVDV: seat_x", self.seat_x,
                                                       FIELD_RANGES["transient.seat_x"]))
        if self.record is not None and not isinstance(self.record, Record):
            raise ParameterError(f"ShockVDV: record must be a Record; got {self.record!r}.")

    def _grid(self, model: PlanarModel) -> tuple[Record, np.ndarray, np.ndarray]:
        rec = self.record_for(model)
        n = int(math.ceil(5 * rec.f_max * rec.duration))
        t = np.arange(n) * (rec.duration / n)
        w = np.full(n, rec.duration / n)
        w[0] = w[-1] = 0.5 * rec.duration / n
        return rec, t, w

    def _weights(self, rec: Record) -> np.ndarray:
        f = rec.frequencies
        return (-(2 * np.pi * f) ** 2 * weighting("Wk", f)
                * self.road_event.spectrum(f, self.speed))

    def symbolic(self, ctx: GraphContext) -> Any:
        rec, t, w = self._grid(ctx.model)
        f = rec.frequencies
        o = ctx.event_response(f, self.speed)               # the event's speed, fixed
        seat = ca.DM(ctx.model.point_rows(self.seat_x)[1][None, :])   # u_y (section 14)
        hr, hi = ca.mtimes(seat, o["X_re"]), ca.mtimes(seat, o["X_im"])
        c = self._weights(rec)
        cr, ci = ca.DM(c.real[None, :]), ca.DM(c.imag[None, :])
        a = time_samples(t, f, (cr * hr - ci * hi).T, (cr * hi + ci * hr).T, rec.duration,
                         from_rest=False)
        return ca.dot(ca.DM(w), a**4) ** 0.25

    def numeric(self, model: PlanarModel, p: np.ndarray) -> float:
        rec, t, w = self._grid(model)
        f = rec.frequencies
        o = model.outputs(f, self.speed, "road", p)
        seat = model.point_rows(self.seat_x)[1]
        h = seat @ np.asarray(o["X_re"]) + 1j * (seat @ np.asarray(o["X_im"]))
        zh = self._weights(rec) * h
        a = time_samples(t, f, zh.real, zh.imag, rec.duration, from_rest=False)
        return iso2631.vdv(a, float(t[1] - t[0]))
