"""The frame force along the motor's orders over a run-up (MODEL.md section 10).

:class:`OrderForce` is the worst (``aggregate="peak"``) or the RMS over the
run-up (``"rms"``) of an order output: the largest mount force |F_S,i| on the
frame (``quantity="mount"``, the default), the net force |F_T| (``"net"``)
or the net moment |M_T| (``"moment"``), along every order whose frequency
f_k = k·n/60 lies in ``band`` while n sweeps ``rpm``, at the torque of the
traction curve times ``load``.

The peak is a :class:`~mountopt.metrics.base.BandPeak`: its samples are the
squared level on a grid of motor speeds, one *segment* of the grid per
(order, mount) pair (per order for ``"net"`` and ``"moment"``), each spanning
the speeds at which that order lies in the band. So each sample is smooth
and the optimiser takes the max in epigraph form, verifies it on a grid twice
as fine and by a local search, and moves grid points onto missed peaks, as
for :class:`~mountopt.metrics.force.PeakForce`. The grid is held in *run-up
coordinates* x = s·:data:`SEGMENT_OFFSET` + n [rpm] (s the segment index),
which keeps the segments apart when the optimiser sorts a refined grid.

The RMS aggregate is sqrt((1/Δn)·Σ_k ∫_{I_k} |Y_k(n)|²/2 dn) (amplitudes are
peak values, Δn the rpm range, I_k the speeds where order k is in the band),
by the trapezoidal rule on ``n_speeds`` points per order; for ``"mount"`` one
sample per mount (the max over mounts in epigraph form), no grid to refine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import BandPeak, GraphContext, PeakCheck, local_maxima
from mountopt.physics.order_response import ORDER_BAND, QUANTITIES
from mountopt.physics.orders import combine, frame_moment_arms, order_columns, points_function
from mountopt.physics.response import MOUNT_COMPONENTS
from mountopt.vehicle.motor import Motor, check_load
from mountopt.vehicle.parameters import ParameterView
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    check_choice,
    check_int,
    check_interval,
    check_sequence,
)

__all__ = ["OrderForce", "SEGMENT_OFFSET", "OrderLayout"]

SEGMENT_OFFSET = 1.0e7
"""Offset [rpm] between the segments of the run-up coordinate (above any n_max)."""


@dataclass(frozen=True)
class OrderLayout:
    """The samples of an :class:`OrderForce` on one model.

    Attributes
    ----------
    orders, mounts : numpy.ndarray
        Order number and mount index (-1: all) of each segment.
    lo, hi : numpy.ndarray
        Speed range [rpm] of each segment.
    grid : numpy.ndarray
        The default grid in run-up coordinates (peak), or the quadrature speeds (rms).
    weights : numpy.ndarray
        Quadrature weights of the rms (empty for peak).
    n_samples : int
        Number of samples (epigraph rows).
    counts : numpy.ndarray
        Grid points of each segment (peak).
    """

    orders: np.ndarray
    mounts: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    grid: np.ndarray
    weights: np.ndarray
    n_samples: int
    counts: np.ndarray


@dataclass(frozen=True)
class OrderForce(BandPeak):
    """Worst (or RMS) frame force along the motor's orders over a run-up.

    Parameters
    ----------
    motor : Motor, optional
        The motor; None: the model's vehicle's motor.
    rpm : (float, float)
        Motor speed range [rpm] of the run-up.
    band : (float, float)
        Frequency band [Hz]: an order counts where k·n/60 lies in it.
    orders : tuple of float, optional
        Order numbers to include (default all of the motor's).
    quantity : {"mount", "net", "moment"}
        Largest mount force |F_S,i| [N], net force |F_T| [N], net moment |M_T| [N m].
    component : {"norm", "compression", "shear"}
        For ``"mount"``: a bonded block's |F_S,i| as the norm sqrt(|F_c|² + |F_s|²)
        (default; a pad's only component), or its compression or shear component
        alone (``"shear"`` counts the blocks only; MODEL.md section 13).
    aggregate : {"peak", "rms"}
        Maximum over the run-up, or its RMS over the rpm range.
    n_speeds : int
        Grid points of the segment that spans the widest frequency range, the
        other segments in proportion (at least 5), so the grid spacing in Hz
        is about the same on every order (peak); quadrature points per order (rms).
    load : float
        Load fraction λ ∈ [0, 1] of the traction curve.
    """

    motor: Motor | None = None
    rpm: tuple[float, float] = (1000.0, 6000.0)
    band: tuple[float, float] = ORDER_BAND
    orders: tuple[float, ...] | None = None
    quantity: str = "mount"
    aggregate: str = "peak"
    n_speeds: int = 41
    load: float = 1.0
    name: str = "order_force"
    spacing: str = "linear"
    component: str = "norm"

    field_units = {"rpm": ("rpm", "rpm"), "band": ("Hz", "Hz")}

    def __post_init__(self) -> None:
        for what in ("rpm", "band"):
            object.__setattr__(self, what, check_interval(
                f"OrderForce: {what}", getattr(self, what), FIELD_RANGES[f"OrderForce.{what}"]))
        if self.motor is not None and not isinstance(self.motor, Motor):
            raise ParameterError(f"OrderForce: motor must be a Motor or None; got "
                                 f"{self.motor!r}.")
        if self.orders is not None:
            seq = ([self.orders] if np.ndim(self.orders) == 0
                   and not isinstance(self.orders, (str, bytes)) else self.orders)
            object.__setattr__(self, "orders", tuple(float(k) for k in check_sequence(
                "OrderForce: orders", seq, FIELD_RANGES["MotorOrder.order"])))
        check_choice("OrderForce: quantity", self.quantity, QUANTITIES)
        check_choice("OrderForce: aggregate", self.aggregate, ("peak", "rms"))
        check_choice("OrderForce: component", self.component, MOUNT_COMPONENTS)
        object.__setattr__(self, "n_speeds", check_int("OrderForce: n_speeds", self.n_speeds,
                                                       3, 10000))
        object.__setattr__(self, "load", check_load(self.load))
        if self.motor is not None:
            self._segments(self.motor)            # bad orders / rpm fail here

    @property
    def unit(self) -> str:  # type: ignore[override]
        return "N m" if self.quantity == "moment" else "N"

    # ---------------------------------------------------------------- layout
    def motor_of(self, model: Any) -> Motor:
        """The metric's motor, else the model's vehicle's (ParameterError if neither)."""
        motor = self.motor or getattr(model.vehicle, "motor", None)
        if motor is None:
            raise ParameterError("OrderForce: no motor: give OrderForce(motor=...) or a "
                                 "vehicle with a motor ([vehicle.motor] in its file).")
        return motor

    def _segments(self, motor: Motor) -> list[tuple[float, float, float]]:
        lo, hi = self.rpm
        if hi > motor.n_max * (1 + 1e-12):
            raise ParameterError(f"OrderForce: rpm must lie in (0, n_max = {motor.n_max:g}] "
                                 f"rpm; got {self.rpm!r}.")
        ks = self.orders if self.orders is not None else motor.order_numbers
        for k in ks:
            motor.terms(k)
        out = []
        for k in ks:
            a = max(lo, 60.0 * self.band[0] / k)
            b = min(hi, 60.0 * self.band[1] / k)
            if b > a * (1 + 1e-9):
                out.append((float(k), a, b))
        if not out:
            raise ParameterError(f"OrderForce: no order of {list(ks)} lies in the band "
                                 f"{self.band} Hz at speeds {self.rpm} rpm.")
        return out

    def layout(self, model: Any) -> OrderLayout:
        """The segments and default grid on ``model`` (cached per model structure)."""
        motor = self.motor_of(model)
        blocks = tuple(getattr(model, "blocks", ()))
        key = (motor, tuple(model.mounts), blocks)     # a frozen Motor hashes by value
        cache = self.__dict__.setdefault("_layouts", {})
        if key not in cache:
            segs = self._segments(motor)
            n_m = len(model.mounts)
            if self.quantity == "mount" and self.component == "shear":
                if not blocks:
                    raise ParameterError("OrderForce: component='shear' needs bonded blocks "
                                         "(Mount(block=True)); this model's mounts are pads.")
                n_m = len(blocks)               # one row per block's shear element
            mounts = range(n_m) if self.quantity == "mount" else [-1]
            rows = [(k, i, a, b) for (k, a, b) in segs for i in mounts]
            m = self.n_speeds
            span = np.array([k * (b - a) / 60.0 for (k, _, a, b) in rows])   # [Hz]
            counts = np.maximum(np.minimum(5, m), np.round(m * span / span.max())).astype(int)
            if self.aggregate == "peak":
                grid = np.concatenate([s * SEGMENT_OFFSET + np.linspace(a, b, c)
                                       for s, ((_, _, a, b), c) in enumerate(zip(rows,
                                                                                 counts))])
                w = np.zeros(0)
            else:                                  # quadrature nodes per order
                grid = np.concatenate([np.linspace(a, b, m) for (_, a, b) in segs])
                w = np.concatenate([np.full(m, (b - a) / (m - 1)) * np.r_[0.5, np.ones(m - 2),
                                                                          0.5]
                                    for (_, a, b) in segs]) / (self.rpm[1] - self.rpm[0])
            cache[key] = OrderLayout(
                orders=np.array([r[0] for r in rows]), mounts=np.array([r[1] for r in rows]),
                lo=np.array([r[2] for r in rows]), hi=np.array([r[3] for r in rows]),
                grid=grid, weights=w, counts=counts,
                n_samples=grid.size if self.aggregate == "peak" else
                (n_m if self.quantity == "mount" else 1))
        self.__dict__["_last"] = cache[key]
        return cache[key]

    @property
    def n_frequencies(self) -> int:  # type: ignore[override]
        """Number of samples (epigraph rows) on the model last laid out."""
        lay = self.__dict__.get("_last")
        if lay is None:
            raise ParameterError("OrderForce: the number of samples depends on the model; "
                                 "call layout(model) first.")
        return int(lay.n_samples)

    @property
    def grid(self) -> np.ndarray:  # type: ignore[override]
        lay = self.__dict__.get("_last")
        if lay is None:
            raise ParameterError("OrderForce: the grid depends on the model; call "
                                 "layout(model) first.")
        return self._sample_grid(lay)

    def _sample_grid(self, lay: OrderLayout) -> np.ndarray:
        if self.aggregate == "rms":          # one abscissa per sample (no refinement)
            return np.arange(float(lay.n_samples))
        return lay.grid

    def grid_parameter(self, ctx: GraphContext, key: str) -> ca.MX:
        return ctx.parameter(key, self._sample_grid(self.layout(ctx.model)))

    # ---------------------------------------------------------------- samples
    def _decode(self, lay: OrderLayout, x: np.ndarray) -> tuple[list[float], np.ndarray,
                                                                list[int]]:
        """Order, speed [rpm] and mount of run-up coordinates ``x`` (peak)."""
        seg = np.floor(x / SEGMENT_OFFSET + 1e-9).astype(int)
        if np.any((seg < 0) | (seg >= lay.orders.size)):
            raise ParameterError("OrderForce: a run-up coordinate lies outside the segments.")
        n = x - seg * SEGMENT_OFFSET
        if np.any((n < lay.lo[seg] * (1 - 1e-9)) | (n > lay.hi[seg] * (1 + 1e-9))):
            raise ParameterError("OrderForce: a run-up coordinate lies outside its segment's "
                                 "speed range.")
        return list(lay.orders[seg]), n, list(lay.mounts[seg])

    def _squares(self, model: Any, p: Any, ks: list[float], n: Any, mts: list[int],
                 weights: np.ndarray | None = None) -> Any:
        """Squared levels at the points (peak), or the mean squares (``weights``: rms)."""
        f, V, u, ri, ii = order_columns(self.motor_of(model), ks, n, self.load)
        out = dict(zip(model.frf_1.name_out(), points_function(model, f.shape[1])(p, f, V, u)))
        pr = combine(out, ri, ii)
        if not isinstance(p, ca.MX):
            pr = {k: (ca.DM(a), ca.DM(b)) for k, (a, b) in pr.items()}
        names = list(model.mounts)
        blocks = list(getattr(model, "blocks", ()))
        if self.quantity == "net":
            re, im = pr["FT"]
            sq = ca.sum1(re * re) + ca.sum1(im * im)
        elif self.quantity == "moment":
            P = ParameterView(model.parameter_names, p)
            arms = ca.vertcat(*frame_moment_arms(P, names))
            re, im = pr["FS"]
            mr, mi = ca.mtimes(arms.T, re), ca.mtimes(arms.T, im)
            if blocks:                                  # the blocks' shear along t_i
                arms_t = ca.vertcat(*frame_moment_arms(P, blocks, "shear"))
                rs, is_ = pr["Fsh"]
                mr, mi = mr + ca.mtimes(arms_t.T, rs), mi + ca.mtimes(arms_t.T, is_)
            sq = mr * mr + mi * mi
        elif self.component == "shear":
            re, im = pr["Fsh"]
            sq = re * re + im * im                      # n_blocks × points
        else:
            re, im = pr["FS"]
            sq = re * re + im * im                      # n_m × points
            if blocks and self.component == "norm":     # |F_c|² + |F_s|² of each block
                rs, is_ = pr["Fsh"]
                B = np.zeros((len(names), len(blocks)))
                B[[names.index(b) for b in blocks], range(len(blocks))] = 1.0
                sq = sq + ca.mtimes(ca.DM(B), rs * rs + is_ * is_)
        if weights is not None:                         # |Y|²/2: amplitude -> mean square
            return ca.mtimes(sq, ca.DM(weights[:, None] / 2.0))
        if self.quantity == "mount":
            mask = np.zeros((sq.shape[0], len(mts)))
            mask[mts, range(len(mts))] = 1.0
            sq = ca.sum1(sq * ca.DM(mask))
        return ca.vec(sq)

    def _rms_points(self, lay: OrderLayout) -> list[float]:
        ks = list(dict.fromkeys(lay.orders.tolist()))
        return [k for k in ks for _ in range(self.n_speeds)]

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        lay = self.layout(ctx.model)
        if self.aggregate == "rms":
            return self._squares(ctx.model, ctx.p, self._rms_points(lay), lay.grid, [],
                                 lay.weights)
        seg = np.repeat(np.arange(lay.orders.size), lay.counts)   # the grid's structure
        x = f if isinstance(f, ca.MX) else ca.DM(np.asarray(f, dtype=float).reshape(-1, 1))
        n = ca.reshape(x, 1, seg.size) - ca.DM(seg[None, :] * SEGMENT_OFFSET)
        return self._squares(ctx.model, ctx.p, list(lay.orders[seg]), n,
                             list(lay.mounts[seg]))

    def numeric_samples(self, model: Any, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        lay = self.layout(model)
        pd = ca.DM(np.asarray(p, dtype=float))
        if self.aggregate == "rms":
            sq = self._squares(model, pd, self._rms_points(lay), lay.grid, [], lay.weights)
        else:
            ks, n, mts = self._decode(lay, np.asarray(f, dtype=float).ravel())
            sq = self._squares(model, pd, ks, n, mts)
        return np.asarray(ca.DM(sq)).ravel()

    # ---------------------------------------------------------------- values
    def symbolic(self, ctx: GraphContext) -> Any:
        return ca.sqrt(ca.mmax(self.samples(ctx, self._sample_grid(self.layout(ctx.model)))))

    def numeric(self, model: Any, p: np.ndarray, f: np.ndarray | None = None) -> float:
        x = self._sample_grid(self.layout(model)) if f is None else f
        return float(math.sqrt(max(float(np.max(self.numeric_samples(model, p, x))), 0.0)))

    def fine_grid(self, lay: OrderLayout, grid: np.ndarray, factor: int) -> np.ndarray:
        """Each segment of ``grid`` refined ``factor`` times (segment end points kept)."""
        out = []
        for s in range(lay.orders.size):
            g = np.sort(grid[np.floor(grid / SEGMENT_OFFSET + 1e-9).astype(int) == s])
            t = np.linspace(0.0, 1.0, int(factor) + 1)[:-1]
            fine = (g[:-1, None] + np.diff(g)[:, None] * t[None, :]).ravel()
            out.append(np.append(fine, g[-1]))
        return np.concatenate(out)

    def fine(self, model: Any, p: np.ndarray, factor: int = 2) -> float:
        if self.aggregate == "rms":
            return self.numeric(model, p)
        lay = self.layout(model)
        return self.numeric(model, p, self.fine_grid(lay, lay.grid, factor))

    def _movable(self, lay: OrderLayout, grid: np.ndarray, targets: list) -> list[float]:
        """The targets whose segment still has a grid point that was never moved.

        The optimiser moves the nearest free grid point onto each target; a
        segment whose points have all been moved would lend a point of its
        neighbour and break the segment structure, so its targets are dropped
        (the verification then fails honestly instead).
        """
        ends = np.r_[0, np.cumsum(lay.counts)]
        free = {}
        for sg in range(lay.orders.size):
            g = np.sort(grid[ends[sg]:ends[sg + 1]])
            d = lay.grid[ends[sg]:ends[sg + 1]]
            moved = ~np.isclose(g[:, None], d[None, :], rtol=0, atol=1e-9 * SEGMENT_OFFSET
                                ).any(axis=1)
            free[sg] = g.size - 2 - int(moved.sum())     # the ends may be the band's edges
        out = []
        for x, sg in targets:
            if free[sg] > 0:
                free[sg] -= 1
                out.append(x)
        return out

    def check(self, model: Any, p: np.ndarray, grid: np.ndarray | None = None,
              factor: int = 2, xtol_hz: float = 1e-3) -> PeakCheck:
        """Grid peak vs a grid ``factor`` times as fine and a local search in each segment.

        ``peak_frequencies`` are run-up coordinates (the points to add to the
        grid); ``f_peak`` is the order frequency [Hz] of the refined peak.
        """
        lay = self.layout(model)
        if self.aggregate == "rms":
            v = self.numeric(model, p)
            return PeakCheck(grid_peak=v, fine_peak=v, refined_peak=v, f_peak=math.nan)
        from scipy.optimize import minimize_scalar

        grid = lay.grid if grid is None else np.sort(np.asarray(grid, dtype=float))
        gp = self.numeric(model, p, grid)
        fine = self.fine_grid(lay, grid, factor)
        s = self.numeric_samples(model, p, fine)
        seg = np.floor(fine / SEGMENT_OFFSET + 1e-9).astype(int)
        found = []
        for sg in range(lay.orders.size):
            idx = np.flatnonzero(seg == sg)
            lo, hi = sg * SEGMENT_OFFSET + lay.lo[sg], sg * SEGMENT_OFFSET + lay.hi[sg]
            xtol = xtol_hz * 60.0 / lay.orders[sg]
            for i in idx[local_maxima(s[idx])]:
                a, b = fine[max(i - 1, idx[0])], fine[min(i + 1, idx[-1])]
                best = (float(s[i]), float(fine[i]))
                if b > a:
                    res = minimize_scalar(
                        lambda z: -float(self.numeric_samples(model, p, np.array([z]))[0]),
                        bounds=(max(a, lo), min(b, hi)), method="bounded",
                        options={"xatol": xtol})
                    best = max(best, (-float(res.fun), float(res.x)))
                found.append((math.sqrt(max(best[0], 0.0)), best[1], sg))
        found.sort(reverse=True)
        fp = math.sqrt(max(float(np.max(s)), 0.0))
        rp, xp, sp = found[0]
        rp = max(rp, fp)
        f_peak = lay.orders[sp] * (xp - sp * SEGMENT_OFFSET) / 60.0
        over = np.array(self._movable(lay, grid, [(x, sg) for v, x, sg in found if v > gp]))
        return PeakCheck(grid_peak=gp, fine_peak=fp, refined_peak=rp, f_peak=float(f_peak),
                         peak_frequencies=over)
