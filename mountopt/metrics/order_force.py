"""The frame force along the motor's orders over a run-up (MODEL.md section 10).

:class:`OrderForce` is the worst (``aggregate="peak"``) or the RMS over the
run-up (``"rms"``) of an order output: the largest mount force |F_S,i| on the
frame (``quantity="mount"``, the default), the net force |F_T| (``"net"``)
or the net moment |M_T| (``"moment"``), along every order whose frequency
f_k = k·n/60 lies in ``band`` while n sweeps ``rpm``, at the torque of the
traction curve times ``load``.

The peak is a :class:`~mountopt.metrics.base.SpeedPeak`: its samples are the
squared level on a grid of motor speeds [rpm], one *segment* of the grid per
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
from dataclasses import dataclass, field
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import GraphContext, SpeedPeak
from mountopt.physics.frequency_response import MOUNT_COMPONENTS
from mountopt.physics.order_response import ORDER_BAND, QUANTITIES
from mountopt.physics.order_run_up import combine, frame_moment_arms, order_columns, points_function
from mountopt.vehicle.motor import Motor, check_load
from mountopt.vehicle.parameter_vector import ParameterView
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

FEW_POINTS = 4
"""Up to this many points, :meth:`OrderForce.numeric_samples` evaluates each through its
segment's one-point Function (the local searches of the peak check)."""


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
class OrderForce(SpeedPeak):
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
    working_rows : int, optional
        As a peak objective, the epigraph's rows at a time, as for
        :class:`~mountopt.metrics.force.PeakForce`: the optimiser keeps this many grid
        points as rows, shared among the segments in proportion to their points (each
        segment at least its two end points and one inside, :meth:`working_counts`), and
        grows them on the whole grid until every point holds; the optimum is that of the
        whole grid. None (default): a row at every grid point. Peak aggregate only.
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
    working_rows: int | None = None
    _layouts: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """A memo of :meth:`layout` per model structure (derived, never state)."""

    field_units = {"rpm": ("rpm", "rpm"), "band": ("Hz", "Hz")}
    stretchwise: ClassVar[bool] = True     # a row per speed within each segment (peak)
    quantities: ClassVar[tuple[str, ...]] = QUANTITIES
    """The values ``quantity`` may take."""

    def __post_init__(self) -> None:
        where = type(self).__name__
        for what in ("rpm", "band"):
            object.__setattr__(self, what, check_interval(
                f"{where}: {what}", getattr(self, what), FIELD_RANGES[f"OrderForce.{what}"]))
        if self.motor is not None and not isinstance(self.motor, Motor):
            raise ParameterError(f"{where}: motor must be a Motor or None; got "
                                 f"{self.motor!r}.")
        if self.orders is not None:
            seq = ([self.orders] if np.ndim(self.orders) == 0
                   and not isinstance(self.orders, (str, bytes)) else self.orders)
            object.__setattr__(self, "orders", tuple(float(k) for k in check_sequence(
                f"{where}: orders", seq, FIELD_RANGES["MotorOrder.order"])))
        check_choice(f"{where}: quantity", self.quantity, self.quantities)
        check_choice(f"{where}: aggregate", self.aggregate, ("peak", "rms"))
        check_choice(f"{where}: component", self.component, MOUNT_COMPONENTS)
        object.__setattr__(self, "n_speeds", check_int(f"{where}: n_speeds", self.n_speeds,
                                                       3, 10000))
        object.__setattr__(self, "load", check_load(self.load))
        self.check_working_rows()
        if self.working_rows is not None and self.aggregate != "peak":
            raise ParameterError(f"{where}: working_rows needs aggregate='peak' (the rms has "
                                 f"no grid of rows); got aggregate={self.aggregate!r}.")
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
            where = type(self).__name__
            raise ParameterError(f"{where}: no motor: give {where}(motor=...) or a "
                                 "vehicle with a motor ([vehicle.motor] in its file).")
        return motor

    def _segments(self, motor: Motor) -> list[tuple[float, float, float]]:
        lo, hi = self.rpm
        if hi > motor.n_max * (1 + 1e-12):
            raise ParameterError(f"{type(self).__name__}: rpm must lie in (0, n_max = "
                                 f"{motor.n_max:g}] rpm; got {self.rpm!r}.")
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
            raise ParameterError(f"{type(self).__name__}: no order of {list(ks)} lies in the band "
                                 f"{self.band} Hz at speeds {self.rpm} rpm.")
        return out

    def layout(self, model: Any) -> OrderLayout:
        """The segments and default grid on ``model`` (cached per model structure)."""
        motor = self.motor_of(model)
        blocks = tuple(getattr(model, "blocks", ()))
        key = (motor, tuple(model.mounts), blocks)     # a frozen Motor hashes by value
        cache = self._layouts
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
        return cache[key]

    def sample_grid(self, model: Any) -> np.ndarray:
        """The grid in run-up coordinates [rpm] on ``model`` (rms: one abscissa per
        sample, nothing to refine)."""
        lay = self.layout(model)
        if self.aggregate == "rms":
            return np.arange(float(lay.n_samples))
        return lay.grid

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

    def _squares(self, model: Any, p: Any, ks: list[float], n: Any, mts: list[int] | None,
                 weights: np.ndarray | None = None) -> Any:
        """Squared levels at the points (peak), or the mean squares (``weights``: rms);
        ``mts=None``: every mount's (a column per point, stacked), not one each."""
        f, V, u, ri, ii = order_columns(self.motor_of(model), ks, n, self.load)
        need = self.order_outputs()        # the others are left out of the conversions
        out = {k: v for k, v in zip(model.frf_1.name_out(),
                                    points_function(model, f.shape[1])(p, f, V, u))
               if k.rsplit("_", 1)[0] in need}
        pr = combine(out, ri, ii)
        if not isinstance(p, ca.MX):
            pr = {k: (ca.DM(a), ca.DM(b)) for k, (a, b) in pr.items()}
        sq = self.order_squares(model, p, pr, ks, n)
        if weights is not None:                         # |Y|²/2: amplitude -> mean square
            return ca.mtimes(sq, ca.DM(weights[:, None] / 2.0))
        if self.quantity == "mount" and mts is not None:
            mask = np.zeros((sq.shape[0], len(mts)))
            mask[mts, range(len(mts))] = 1.0
            sq = ca.sum1(sq * ca.DM(mask))
        return ca.vec(sq)

    def order_outputs(self) -> tuple[str, ...]:
        """The outputs of the model (``X``, ``FT``, ``FS``, ...; a block model's ``Fsh``)
        whose order responses :meth:`order_squares` reads."""
        return ("FT",) if self.quantity == "net" else ("FS", "Fsh")

    def order_squares(self, model: Any, p: Any, pr: dict[str, tuple], ks: list[float],
                      n: Any) -> Any:
        """Squared levels (rows × points) from the order responses ``pr`` (the (re, im)
        pairs of :func:`~mountopt.physics.order_run_up.combine`) at the points (ks, n)."""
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
        return sq

    def _rms_points(self, lay: OrderLayout) -> list[float]:
        ks = list(dict.fromkeys(lay.orders.tolist()))
        return [k for k in ks for _ in range(self.n_speeds)]

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        lay = self.layout(ctx.model)
        if self.aggregate == "rms":
            return self._squares(ctx.model, ctx.p, self._rms_points(lay), lay.grid, [],
                                 lay.weights)
        n_f = int(f.numel()) if isinstance(f, ca.MX) else int(np.size(f))
        seg = np.repeat(np.arange(lay.orders.size), self._counts(ctx.model, n_f))
        x = f if isinstance(f, ca.MX) else ca.DM(np.asarray(f, dtype=float).reshape(-1, 1))
        n = ca.reshape(x, 1, seg.size) - ca.DM(seg[None, :] * SEGMENT_OFFSET)
        return self._squares(ctx.model, ctx.p, list(lay.orders[seg]), n,
                             list(lay.mounts[seg]))

    def working_counts(self, model: Any, m: int) -> np.ndarray:
        """Grid points of each segment on a working set of ``m`` rows (peak): each
        segment's share of ``m`` in proportion to its points, at least three (its end
        points and one inside; all of a shorter segment's), at most all of its points;
        they add up to ``m`` (ParameterError when ``m`` is below the minimum)."""
        lay = self.layout(model)
        c = lay.counts
        lo = np.minimum(c, 3)
        if m < lo.sum() or m > c.sum():
            raise ParameterError(f"{type(self).__name__}: working_rows must lie in "
                                 f"[{int(lo.sum())}, {int(c.sum())}] on this model (at least "
                                 f"three rows of each of its {c.size} segments); got {m}.")
        out = np.clip(np.floor(m * c / c.sum()).astype(int), lo, c)
        while out.sum() != m:                      # the rest to the largest shortfalls
            gap = m * c / c.sum() - out
            if out.sum() < m:
                gap[out >= c] = -np.inf
                out[int(np.argmax(gap))] += 1
            else:
                gap[out <= lo] = np.inf
                out[int(np.argmin(gap))] -= 1
        return out

    def _counts(self, model: Any, n: int) -> np.ndarray:
        """Points of each segment on a grid of ``n`` points: the whole grid's, or a
        working set's (:meth:`working_counts`)."""
        c = self.layout(model).counts
        return c if n == int(c.sum()) else self.working_counts(model, n)

    def point_samples(self, ctx: GraphContext, n: int | None = None
                      ) -> list[tuple[slice, Any]]:
        """Each segment (one order at one mount) of a peak's grid (of ``n`` points: a
        working set's; default the whole grid): a row at one speed (rms: none). The
        optimiser differentiates these rows one speed at a time, in reverse
        (:func:`~mountopt.design.jacobian.point_jacobian`)."""
        if self.aggregate == "rms":
            return []
        lay = self.layout(ctx.model)
        counts = lay.counts if n is None else self._counts(ctx.model, int(n))
        ends = np.cumsum(np.r_[0, counts])
        return [(slice(int(a), int(b)),
                 lambda x, s=s: self._squares(ctx.model, ctx.p, [float(lay.orders[s])],
                                              x - s * SEGMENT_OFFSET, [int(lay.mounts[s])]))
                for s, (a, b) in enumerate(zip(ends[:-1], ends[1:]))]

    def numeric_samples(self, model: Any, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        lay = self.layout(model)
        pd = ca.DM(np.asarray(p, dtype=float))
        if self.aggregate == "rms":
            sq = self._squares(model, pd, self._rms_points(lay), lay.grid, [], lay.weights)
        else:
            x = np.asarray(f, dtype=float).ravel()
            ks, n, mts = self._decode(lay, x)
            if x.size <= FEW_POINTS:                   # a local search's points
                seg = np.floor(x / SEGMENT_OFFSET + 1e-9).astype(int)
                return np.array([float(f(pd, ni)[row]) for f, row, ni in
                                 ((*self._point_squares(model, int(sg)), ni)
                                  for sg, ni in zip(seg, n))])
            sq = self._squares(model, pd, ks, n, mts)
        return np.asarray(ca.DM(sq)).ravel()

    def point_sample(self, model: Any, p: np.ndarray, k: int) -> Any:
        """``x -> `` the squared level at the run-up coordinate x of segment ``k``: the
        one-point Function of its order, the numbers of :meth:`numeric_samples` at a point,
        without its conversions and checks at each call of a local search."""
        if self.aggregate == "rms":
            return super().point_sample(model, p, k)
        f, row = self._point_squares(model, int(k))
        pd = ca.DM(np.asarray(p, dtype=float))
        off = int(k) * SEGMENT_OFFSET
        return lambda x: float(f(pd, x - off)[row])

    def _point_squares(self, model: Any, sg: int) -> tuple[ca.Function, int]:
        """``(p, n) -> squared levels`` at one speed n [rpm] of segment ``sg``'s order, of
        every mount (one row for ``"net"`` / ``"moment"``), and the row of segment ``sg``:
        the graph of :meth:`_squares` made once per order into a Function (kept on the
        model, as :func:`~mountopt.physics.order_run_up.points_function` keeps its maps;
        the mounts of an order share it, as they share its response). The local searches of
        :meth:`check` call it a point at a time; building the squares from numbers each
        time costs about 20 times as much."""
        lay = self.layout(model)
        k = float(lay.orders[sg])
        cache = model.__dict__.setdefault("_order_point_squares", {})
        key = (self, k)
        if key not in cache:
            p = ca.MX.sym("p", len(model.parameter_names))
            n = ca.MX.sym("n")
            sq = self._squares(model, p, [k], n, None)
            cache[key] = ca.Function("order_point_squares", [p, n], [sq], ["p", "n"], ["sq"])
        return cache[key], max(int(lay.mounts[sg]), 0)

    # ---------------------------------------------------------------- the speed axis
    def fine_grid(self, lay: OrderLayout, grid: np.ndarray, factor: int) -> np.ndarray:
        """Each segment of ``grid`` refined ``factor`` times (segment end points kept)."""
        out = []
        for s in range(lay.orders.size):
            g = np.sort(grid[np.floor(grid / SEGMENT_OFFSET + 1e-9).astype(int) == s])
            t = np.linspace(0.0, 1.0, int(factor) + 1)[:-1]
            fine = (g[:-1, None] + np.diff(g)[:, None] * t[None, :]).ravel()
            out.append(np.append(fine, g[-1]))
        return np.concatenate(out)

    def refine_grid(self, model: Any, grid: np.ndarray, factor: int) -> np.ndarray:
        if self.aggregate == "rms":
            return grid
        return self.fine_grid(self.layout(model), grid, factor)

    def search_intervals(self, model: Any, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        """Each segment's stretch of ``fine`` (rms: none); the tolerance is 1e-3 Hz of
        the order frequency, in rpm."""
        if self.aggregate == "rms":
            return []
        lay = self.layout(model)
        seg = np.floor(fine / SEGMENT_OFFSET + 1e-9).astype(int)
        return [(np.flatnonzero(seg == sg), sg * SEGMENT_OFFSET + lay.lo[sg],
                 sg * SEGMENT_OFFSET + lay.hi[sg], 1e-3 * 60.0 / lay.orders[sg])
                for sg in range(lay.orders.size)]

    def peak_frequency(self, model: Any, x: float) -> float:
        """The order frequency k·n/60 [Hz] at the run-up coordinate ``x`` (rms: NaN)."""
        if self.aggregate == "rms":
            return math.nan
        lay = self.layout(model)
        sg = int(np.floor(x / SEGMENT_OFFSET + 1e-9))
        return float(lay.orders[sg] * (x - sg * SEGMENT_OFFSET) / 60.0)

    def point_label(self, model: Any, x: float) -> str:
        """``"order k at n rpm (f Hz)"`` (rms: the motor speed only)."""
        if self.aggregate == "rms":
            return f"{x:.0f} rpm"
        lay = self.layout(model)
        sg = int(np.floor(x / SEGMENT_OFFSET + 1e-9))
        return (f"order {lay.orders[sg]:g} at {x - sg * SEGMENT_OFFSET:.0f} rpm "
                f"({self.peak_frequency(model, x):.1f} Hz)")

    def movable(self, model: Any, grid: np.ndarray, found: list[tuple[float, float, int]]
                ) -> list[float]:
        return self._movable(self.layout(model), grid, [(x, sg) for _, x, sg in found])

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
