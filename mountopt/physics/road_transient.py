"""Transient response to a road event through the model's own road response (MODEL.md section 12).

The route
---------
On a record of length T the frequencies are f_k = k/T, k = 1 … K (K/T the
highest frequency kept, ``f_max``). For an output with road response H(f)
(per unit front-road displacement, wheelbase delay included) and static limit
H(0), and an event with transform Z(f) (:mod:`mountopt.physics.road_events`)
that ends at the height Δz, the response is

    y(t) = H(0)·Δz·t/T + (2/T)·Re Σ_k H(f_k)·Z(f_k)·(e^(i2πf_k t) − 1),

the exact integral from 0 to t of the Fourier series of the velocity
response ẏ. The velocity of every event has compact support (ż = 0 before
and after the event, also for a ramp), so its periodic extension needs no
window, and integrating it from rest gives a response that starts at 0 and
ends at H(0)·Δz: a profile that ends higher than it starts does not wrap
around. Subtracting the term at t = 0 is what "at rest at t = 0" means; the
only approximation left is the part of the transient that has not decayed
within T (wrap-around of a decaying tail) and the content above ``f_max``:
:func:`choose_record` picks both from the model, and a transient reports the
change when both are doubled.

The static limit H(0) is the rigid vertical translation of the whole
vehicle (a uniform road rise strains no element): 1 on y, y_f, y_r, y_p and
on the ends of each mount along e_y, 0 on the pitch and horizontal DOFs, on
every deflection δ_i = q_P − q_S and every force. Accelerations are
derivatives: y'' has no secular term and no subtraction.

The map from the frequency samples to the time samples is linear,
y(t_j) = Σ_k [C_jk·u_k − S_jk·v_k] with u + iv = (2/T)·H(f_k)·Z(f_k),
C = cos(2π t f) − 1, S = sin(2π t f): :func:`time_samples` evaluates it for
numpy arrays and CasADi expressions alike (the time grid may be symbolic),
which puts a transient on the optimiser's graph
(:mod:`mountopt.metrics.transient_metrics`); :func:`synthesize` is the same sum by an
inverse FFT on a uniform grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.physics.iso2631 import weighting
from mountopt.physics.road_events import MeasuredProfile, RoadEvent
from mountopt.physics.time_response import TimeResponse
from mountopt.vehicle.validation import FIELD_RANGES, check_budget, check_field, check_range

__all__ = ["Record", "choose_record", "check_record", "event_time", "time_samples",
           "time_matrices",
           "synthesize", "road_channels", "static_limit", "transient_response", "wheelbase",
           "prepared_event", "DEFAULT_TOLERANCE", "F_CAP"]

DEFAULT_TOLERANCE = 1e-4
"""Target relative change of a transient when the record and the bandwidth are doubled."""
F_CAP = 2000.0
"""Highest frequency [Hz] the automatic choice keeps (road content above it is negligible)."""
_SCAN = (0.05, 4000.0, 900)        # the log grid of the automatic choice: lo, hi [Hz], points


@dataclass(frozen=True, kw_only=True)
class Record:
    """Length and sampling of a transient record.

    Attributes
    ----------
    duration : float
        Record length T [s]; the frequencies are k/T.
    f_max : float
        Highest frequency kept [Hz] (K = floor(f_max·T) frequencies).
    dt : float
        Output sampling step [s] (T/dt samples).
    """

    duration: float
    f_max: float
    dt: float

    def __post_init__(self) -> None:
        for name in ("duration", "f_max", "dt"):
            object.__setattr__(self, name, check_field("Record", name, getattr(self, name)))
        n = self.n_samples
        object.__setattr__(self, "dt", self.duration / n)
        if self.n_frequencies < 1:
            raise ParameterError(f"Record: f_max = {self.f_max:g} Hz keeps no frequency of a "
                                 f"{self.duration:g} s record (need f_max >= 1/duration).")
        if 2 * self.n_frequencies >= n:
            raise ParameterError(f"Record: dt = {self.dt:g} s samples below twice f_max = "
                                 f"{self.f_max:g} Hz (Nyquist); use dt < {0.5 / self.f_max:g} s.")

    @property
    def n_samples(self) -> int:
        return max(2, int(round(self.duration / self.dt)))

    @property
    def n_frequencies(self) -> int:
        return int(math.floor(self.f_max * self.duration + 1e-9))

    @property
    def frequencies(self) -> np.ndarray:
        """f_k = k/T, k = 1 … K [Hz]."""
        return np.arange(1, self.n_frequencies + 1) / self.duration

    @property
    def time(self) -> np.ndarray:
        """t_j = j·dt, j = 0 … n − 1 [s]."""
        return np.arange(self.n_samples) * self.dt

    def doubled(self) -> Record:
        """Twice the length and twice the bandwidth, half the step."""
        return Record(duration=2 * self.duration, f_max=2 * self.f_max, dt=self.dt / 2)


def event_time(event: RoadEvent, speed: float, wheelbase: float) -> float:
    """Time for the rear tyre to leave the event [s]: (extent + p)/V."""
    return (event.extent + wheelbase) / speed


def road_channels(model: Any, f: np.ndarray, speed: float, params: Any,
                  seat_x: float = 0.0) -> dict[str, np.ndarray]:
    """Complex road responses at ``f`` per unit front-road input, by channel (rows × n_f).

    ``"X"`` the 8 DOFs, ``"delta"`` q_P − q_S and ``"FS"`` the force of each
    mount (then of each bonded block's shear element, :func:`element_names`),
    ``"FT"`` (x, y), ``"acc"`` the seat's vertical acceleration −ω²(y + seat_x·θ),
    ``"acc_w"`` the same, Wk-weighted (ISO 2631-1), ``"R"`` the receivers' u_x (one row
    each, :attr:`PlanarModel.receivers` order) then their u_y.
    """
    o = model.outputs(f, speed, "road", params)

    def z(name: str) -> np.ndarray:
        return np.atleast_2d(o[name + "_re"] + 1j * o[name + "_im"])

    X = z("X")
    if getattr(model, "n_modes", 0):    # the seat reads the frame kinematics (MODEL.md 14)
        acc = -(2 * np.pi * f) ** 2 * (model.point_rows(seat_x, 0.0)[1] @ X)
    else:
        acc = -(2 * np.pi * f) ** 2 * (X[0] + seat_x * X[1])
    delta, FS = z("qP") - z("qS"), z("FS")
    if getattr(model, "blocks", ()):        # the blocks' shear rows after the mounts' rows
        delta = np.vstack([delta, z("qPsh") - z("qSsh")])
        FS = np.vstack([FS, z("Fsh")])
    out = {"X": X, "delta": delta, "FS": FS, "FT": z("FT"),
           "acc": acc[None, :], "acc_w": (weighting("Wk", f) * acc)[None, :]}
    if "RX_re" in o:                # the receivers' (u_x rows, then u_y rows), MODEL.md 14
        out["R"] = np.vstack([z("RX"), z("RY")])
    return out


def element_names(model: Any) -> list[str]:
    """Rows of the ``"delta"`` and ``"FS"`` channels: the mounts (a block's compression),
    then ``"<block>.shear"`` of each bonded block (MODEL.md section 13)."""
    return [*model.mounts, *(f"{b}.shear" for b in getattr(model, "blocks", ()))]


def static_limit(n_dofs: int, translation: tuple[int, ...]) -> dict[str, np.ndarray]:
    """H(0) of the displacement channels: the rigid translation (see the module docstring)."""
    X0 = np.zeros(n_dofs)
    X0[list(translation)] = 1.0
    return {"X": X0}


def time_matrices(t: np.ndarray, f: np.ndarray, from_rest: bool = True
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The matrices (cos 2πf_k t_j − 1, sin 2πf_k t_j) of :func:`time_samples` at the times
    ``t`` [s] (n_t × K, the ``− 1`` only ``from_rest``), bit for bit those that
    :func:`time_samples` computes on a CasADi graph: the same products t_j·2πf_k, CasADi's
    own cos and sin (the C library's, as the compiled graph's; numpy's differ in the last
    bit). A graph that takes them as parameters (``matrices=``) evaluates no trigonometric
    function: they depend on the time grid alone, set once per solve."""
    ph = ca.DM(np.outer(np.asarray(t, dtype=float).ravel(), 2 * np.pi * np.asarray(f)))
    shift = 1.0 if from_rest else 0.0
    return np.array(ca.cos(ph) - shift), np.array(ca.sin(ph))


def time_samples(t: Any, f: np.ndarray, zh_re: Any, zh_im: Any, duration: float,
                 from_rest: bool = True, matrices: Any = None) -> Any:
    """y(t_j) = (2/T) Σ_k [(cos 2πf_k t_j − 1)·u_k − sin(2πf_k t_j)·v_k], u + iv = H·Z.

    Parameters
    ----------
    t : numpy.ndarray or casadi.MX
        Times [s], a column (n_t,) or (n_t × 1).
    f : numpy.ndarray
        Frequencies f_k [Hz] (K,).
    zh_re, zh_im : numpy.ndarray or casadi
        Re and Im of H(f_k)·Z(f_k), columns (K,) or (K × 1).
    duration : float
        Record length T [s].
    from_rest : bool
        Subtract the value at t = 0 (the ``− 1``; a displacement-like output).
        False for an acceleration (the plain Fourier series).
    matrices : tuple of casadi.MX, optional
        The two matrices of :func:`time_matrices` at ``t`` (for the same ``from_rest``),
        e.g. NLP parameters, in place of the cos and sin of the graph (same numbers).
    """
    shift = 1.0 if from_rest else 0.0
    if matrices is not None:
        C, S = matrices
        return (2.0 / duration) * (ca.mtimes(C, ca.reshape(zh_re, -1, 1))
                                   - ca.mtimes(S, ca.reshape(zh_im, -1, 1)))
    if any(isinstance(a, (ca.MX, ca.SX)) for a in (t, zh_re, zh_im)):
        tt = t if isinstance(t, (ca.MX, ca.SX)) else ca.DM(np.asarray(t, dtype=float))
        ph = ca.mtimes(ca.reshape(tt, -1, 1), ca.DM(2 * np.pi * f[None, :]))
        return (2.0 / duration) * (ca.mtimes(ca.cos(ph) - shift, ca.reshape(zh_re, -1, 1))
                                   - ca.mtimes(ca.sin(ph), ca.reshape(zh_im, -1, 1)))
    ph = 2 * np.pi * np.outer(np.asarray(t, dtype=float).ravel(), f)
    return (2.0 / duration) * ((np.cos(ph) - shift) @ np.ravel(zh_re)
                               - np.sin(ph) @ np.ravel(zh_im))


def synthesize(Y: np.ndarray, record: Record, static: np.ndarray | None = None,
               final_height: float = 0.0, derivative: bool = False) -> np.ndarray:
    """Time samples on ``record.time`` of the outputs with H·Z samples ``Y`` (rows × K).

    The inverse FFT of the same sum as :func:`time_samples`; ``static`` is
    H(0) per row (the secular term H(0)·Δz·t/T); ``derivative`` rows (an
    acceleration) take neither the secular term nor the subtraction at t = 0.
    """
    Y = np.atleast_2d(Y)
    n, K, T = record.n_samples, record.n_frequencies, record.duration
    c = np.zeros((Y.shape[0], n // 2 + 1), dtype=complex)
    c[:, 1:K + 1] = Y[:, :K]
    y = np.fft.irfft(c, n, axis=1) * (n / T)
    if derivative:
        return y
    y = y - y[:, :1]
    if static is not None and final_height != 0.0:
        y = y + np.outer(np.asarray(static, dtype=float) * final_height, record.time / T)
    return y


def _tail_frequency(f: np.ndarray, mag: np.ndarray, tol: float) -> float:
    """Lowest f beyond which ∫|Y| df is below ``tol`` of the whole (per row, the largest)."""
    seg = 0.5 * (mag[:, 1:] + mag[:, :-1]) * np.diff(f)[None, :]
    tail = np.cumsum(seg[:, ::-1], axis=1)[:, ::-1]              # ∫ from f_i to the top
    total = tail[:, :1]
    ok = tail <= tol * np.maximum(total, 1e-300)
    idx = [int(np.argmax(r)) if r.any() else f.size - 1 for r in ok]
    return float(max(f[i] for i in idx))


def _slowest_decay(f: np.ndarray, H: np.ndarray, mag: np.ndarray) -> float:
    """Largest group delay −dφ/dω [s] of the responses (median over the outputs at each f).

    A mode of decay rate σ = ζω has group delay 1/σ at resonance in every output
    it drives; the median over outputs where they carry content (≥ 1e-3 of
    their peak) ignores the large group delays near the zeros of single
    outputs (e.g. where the front and the rear tyre's contributions cancel).
    """
    dphi = -np.angle(H[:, 1:] / np.where(H[:, :-1] == 0, 1, H[:, :-1]))
    tg = dphi / (2 * np.pi * np.diff(f))[None, :]
    m = np.minimum(mag[:, 1:], mag[:, :-1])
    keep = m >= 1e-3 * np.max(mag, axis=1, keepdims=True)
    med = [float(np.median(tg[keep[:, j], j])) for j in range(tg.shape[1]) if keep[:, j].any()]
    return max(med, default=0.0)


def choose_record(model: Any, event: RoadEvent, speed: float, params: Any = None,
                  tol: float = DEFAULT_TOLERANCE, channels: tuple[str, ...] | None = None,
                  seat_x: float = 0.0, duration: float | None = None,
                  dt: float | None = None) -> Record:
    """Record length and bandwidth from the model (slowest decay, highest frequency that matters).

    On a log grid of 0.05 Hz … 4 kHz: ``f_max`` is the lowest frequency above
    which every channel's spectral content ∫|H·Z| df is below tol/4 of its
    whole (at least 4/τ of the event, at most :data:`F_CAP`); the decay time
    is the largest group delay 1/σ of the responses where they carry content
    (a mode of decay rate σ = ζω has group delay 1/σ at resonance; the median
    over the outputs, :func:`_slowest_decay`), and
    T = (event + wheelbase)/V + ln(1/tol)/σ rounded up to 0.25 s
    (:func:`transient_response` doubles an automatic record, at most
    :data:`MAX_EXTENSIONS` times, while the doubling check exceeds ``tol``: a
    mode that drives few outputs can hide from the median). ``dt`` defaults to
    1/(10 f_max).
    A ``duration`` or ``dt`` of the user replaces the choice (``dt`` then caps
    ``f_max`` below its Nyquist frequency).
    """
    if duration is not None:          # checked before the scan, so a bad one costs nothing
        duration = check_range("duration", duration, FIELD_RANGES["Record.duration"])
    if dt is not None:
        dt = check_range("dt", dt, FIELD_RANGES["Record.dt"])
    # the group delay needs the fine scan; the spectral tail alone a third of it
    f = np.geomspace(*_SCAN[:2], int(_SCAN[2]) if duration is None else int(_SCAN[2]) // 3)
    ch = road_channels(model, f, speed, params, seat_x)
    Z = event.spectrum(f, speed)
    names = channels or ("X", "delta", "FS", "FT", "acc_w")
    H = np.vstack([ch[n] for n in names])
    mag = np.abs(H * Z[None, :])
    t_ev = event_time(event, speed, wheelbase(model, params))
    f_hi = max(_tail_frequency(f, mag, 0.25 * tol), 4.0 * speed / event.extent)
    f_hi = min(f_hi, F_CAP)
    if duration is None:
        sigma_inv = max(_slowest_decay(f, H, mag), 0.05)
        duration = t_ev + math.log(1.0 / tol) * sigma_inv
        duration = 0.25 * math.ceil(duration / 0.25)
    else:
        duration = check_range("duration", duration, FIELD_RANGES["Record.duration"])
    if duration <= t_ev:
        raise ParameterError(f"duration = {duration:g} s is shorter than the event: the rear "
                             f"tyre leaves the {event.describe()} at {t_ev:.4g} s at "
                             f"{speed:g} m/s; give a longer record.")
    if dt is None:
        dt = 1.0 / (10.0 * f_hi)
    else:
        dt = check_range("dt", dt, FIELD_RANGES["Record.dt"])
        f_hi = min(f_hi, 0.49 / dt)
    f_hi = max(f_hi, 1.0 / duration)
    return Record(duration=float(duration), f_max=float(f_hi), dt=float(dt))


def wheelbase(model: Any, params: Any = None) -> float:
    """The wheelbase p [m] of the model's parameter vector."""
    vec = model.parameters(params)
    return float(vec[list(model.parameter_names).index("p")])


def check_record(event: RoadEvent, speed: float, record: Record, p: float) -> None:
    """ParameterError if the event (front and rear tyre) does not fit in the record."""
    t_ev = event_time(event, speed, p)
    if t_ev >= record.duration:
        raise ParameterError(f"the {event.describe()} lasts {t_ev:.4g} s at {speed:g} m/s "
                             f"(front and rear tyre), longer than the record of "
                             f"{record.duration:g} s; give a longer duration.")


BYTES_PER_FREQUENCY = 4096
"""Bytes a transient holds per record frequency (the model's channels and their products with
the event's spectrum); with 32 bytes per signal and sample it over-estimates the peak: the
preset at N = 10, 20 m/s, dt = 1/2000 s, no check, grew its peak resident memory by 4.2 kB per
frequency (20 s and 80 s records), the estimate says 7.2 kB."""


def record_bytes(record: Record, rows: int) -> float:
    """Estimated peak memory [bytes] of a transient on ``record`` with ``rows`` signals."""
    return (BYTES_PER_FREQUENCY * record.n_frequencies
            + 8.0 * 4 * rows * record.n_samples)


def check_record_budget(record: Record, rows: int, doublings: int) -> None:
    """BudgetError before the work if the record (and its doublings, for the check) would
    allocate more than the memory budget (:func:`mountopt.vehicle.validation.check_budget`)."""
    total = sum(record_bytes(record, rows) * 2 ** k for k in range(doublings + 1))
    check_budget(f"the transient on a record of {record.duration:g} s at dt = {record.dt:.3g} s "
                 f"({record.n_samples} samples, {record.n_frequencies} frequencies"
                 f"{', doubled for the check' if doublings else ''})", nbytes=total,
                 reduce="give a shorter duration or a larger dt (or check=False)")


def prepared_event(event: RoadEvent, speed: float, f_max: float) -> RoadEvent:
    """A long measured profile resampled at V/(100 f_max) (cost of its spectrum; others as is)."""
    if isinstance(event, MeasuredProfile) and event.distance.size > 4096:
        dx = speed / (100.0 * f_max)
        if event.extent / dx < 0.5 * event.distance.size:
            return event.resampled(dx)
    return event


def _signals(model: Any, event: RoadEvent, speed: float, record: Record, params: Any,
             seat_x: float, static: np.ndarray) -> dict[str, np.ndarray]:
    f = record.frequencies
    ch = road_channels(model, f, speed, params, seat_x)
    Z = event.spectrum(f, speed)[None, :]
    dz = event.final_height
    out = {"X": synthesize(ch["X"] * Z, record, static, dz)}
    for name in ("delta", "FS", "FT"):
        out[name] = synthesize(ch[name] * Z, record)
    for name in ("acc", "acc_w"):
        out[name] = synthesize(ch[name] * Z, record, derivative=True)[0]
    if "R" in ch:                   # receivers: u_y → the final height statically, u_x → 0
        n_r = ch["R"].shape[0] // 2
        static_r = np.r_[np.zeros(n_r), np.ones(n_r)]
        out["R"] = synthesize(ch["R"] * Z, record, static_r, dz)
        w2 = (2 * np.pi * f) ** 2
        out["R_acc"] = synthesize(-w2[None, :] * ch["R"] * Z, record, derivative=True)
    return out


MAX_EXTENSIONS = 2
"""Times an automatic record is doubled when the doubling check exceeds the tolerance."""


def _changes(s: dict, ref: dict, n: int, dofs: tuple[str, ...],
             mounts: list[str]) -> dict[str, float]:
    """Relative change of each signal of ``s`` against ``ref`` (twice as long and fine)."""
    def coarse(y: np.ndarray) -> np.ndarray:
        return y[..., 0:2 * n:2]

    out = {d: _change(s["X"][i], coarse(ref["X"][i])) for i, d in enumerate(dofs)}
    out.update({f"delta.{m}": _change(s["delta"][i], coarse(ref["delta"][i]))
                for i, m in enumerate(mounts)})
    out["F_T"] = _change(np.hypot(*s["FT"]), np.hypot(*coarse(ref["FT"])))
    out["a_w"] = _change(s["acc_w"], coarse(ref["acc_w"]))
    return out


def _change(a: np.ndarray, b: np.ndarray) -> float:
    peak = float(np.max(np.abs(b)))
    return float(np.max(np.abs(a - b)) / peak) if peak > 0 else 0.0


def transient_response(model: Any, event: RoadEvent, speed: float, *,
                       duration: float | None = None, dt: float | None = None,
                       params: Any = None, seat_x: float = 0.0,
                       tol: float = DEFAULT_TOLERANCE, check: bool = True,
                       dofs: tuple[str, ...], translation: tuple[int, ...],
                       record: Record | None = None) -> TimeResponse:
    """The transient of ``model`` through ``event`` at ``speed`` (:meth:`PlanarModel.transient`)."""
    if not isinstance(event, RoadEvent):
        raise ParameterError(f"event must be a RoadEvent (Bump, Pothole, Ramp, "
                             f"MeasuredProfile); got {event!r}.")
    speed = check_range("speed", speed, FIELD_RANGES["transient.speed"])
    tol = check_range("tol", tol, FIELD_RANGES["transient.tol"])
    seat_x = check_range("seat_x", seat_x, FIELD_RANGES["transient.seat_x"])
    if not isinstance(check, (bool, np.bool_)):
        raise ParameterError(f"check must be True or False; got {check!r}.")
    if record is not None and not isinstance(record, Record):
        raise ParameterError(f"record must be a Record or None; got {record!r}.")
    given = record
    if record is None:
        record = choose_record(model, event, speed, params, tol, seat_x=seat_x,
                               duration=duration, dt=dt)
    p = wheelbase(model, params)
    check_record(event, speed, record, p)
    auto = duration is None and dt is None and given is None
    check_record_budget(record, len(dofs) + 2 * len(model.mounts) + 6
                        + 4 * len(getattr(model, "receivers", ())),
                        (1 + MAX_EXTENSIONS if auto else 1) if check else 0)
    ev = prepared_event(event, speed, 2 * record.f_max)
    static = static_limit(len(dofs), translation)["X"]
    s = _signals(model, ev, speed, record, params, seat_x, static)
    tols: dict[str, float] = {}
    for k in range(MAX_EXTENSIONS + 1):
        if not check:
            break
        ref = _signals(model, ev, speed, record.doubled(), params, seat_x, static)
        tols = _changes(s, ref, record.n_samples, dofs, element_names(model))
        if max(tols.values()) <= tol or not auto or k == MAX_EXTENSIONS:
            break
        # the automatic choice fell short: the doubled record is the better result
        record, s = record.doubled(), ref
    t = record.time
    names = element_names(model)
    recv = tuple(getattr(model, "receivers", ())) if "R" in s else ()
    n_r = len(recv)

    def pairs(rows: np.ndarray) -> dict[str, np.ndarray]:
        return {r: np.column_stack([rows[i], rows[n_r + i]]) for i, r in enumerate(recv)}

    return TimeResponse(
        time=t, road=np.vstack([event.profile(speed * t), event.profile(speed * t - p)]),
        dofs={d: s["X"][i] for i, d in enumerate(dofs)},
        deflections={m: s["delta"][i] for i, m in enumerate(names)},
        mount_forces={m: s["FS"][i] for i, m in enumerate(names)},
        transmitted_force=s["FT"].T.copy(), seat_acceleration=s["acc"],
        weighted_seat_acceleration=s["acc_w"], seat_x=float(seat_x), event=event,
        speed=float(speed), record=record,
        tolerance=max(tols.values()) if tols else float("nan"), tolerances=tols,
        receivers=pairs(s["R"]) if n_r else {},
        receiver_accelerations=pairs(s["R_acc"]) if n_r else {})
