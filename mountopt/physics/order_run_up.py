"""The motor's orders on the model graph (MODEL.md section 10).

Order k at shaft speed n excites the powertrain at f_k = k·n/60 with the
complex amplitude vector a_k(n) = a_re + i·a_im over the channels
(F_x, F_y, M). The model is linear and its Function ``frf_1(p, f, V, u)``
takes real weights u, so the response to a complex amplitude is
Y_k = Y(a_re) + i·Y(a_im): one evaluation of ``frf_1`` for an order whose
amplitudes are all real (a ripple moment of phase 0 or π), two otherwise (a
rotating unbalance). Every (order, speed) point of a run-up is a column of
one call of ``frf_1`` mapped over f, V and u (:func:`points_function`), with
V = Ω·r_w/i the road speed of the speed tie.

:func:`order_columns` builds those columns for numbers or CasADi symbols
alike (the optimiser's speed grid is an NLP parameter);
:func:`combine` forms the complex order responses as (re, im) pairs;
:func:`order_response` returns an :class:`~mountopt.physics.order_response.OrderResponse`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import NonFiniteError, ParameterError
from mountopt.physics.mount_resonances import internal_resonances
from mountopt.physics.numeric_call import call_numeric
from mountopt.physics.order_response import OrderResponse
from mountopt.physics.topology import DOFS, shear_name
from mountopt.vehicle.motor import Motor, channel_weights, check_load
from mountopt.vehicle.parameter_vector import ParameterView
from mountopt.vehicle.validation import FIELD_RANGES, check_budget, check_sequence

__all__ = ["points_function", "order_columns", "combine", "frame_moment_arms",
           "order_response"]

_OUTPUTS = ("X", "FT", "FS", "RX", "RY", "FB")
"""The outputs :func:`combine` forms (those of every model), then a block model's ``Fsh``
and ``FBsh``."""


def points_function(model: Any, n: int) -> ca.Function:
    """``model.frf_1`` mapped over n columns of (f, V, u), p shared (cached on the model)."""
    cache = model.__dict__.setdefault("_points_maps", {})
    if n not in cache:
        cache[n] = model.frf(int(n), points=True)
    return cache[n]


def order_columns(motor: Motor, orders: Sequence[float], rpm: Any, load: float
                  ) -> tuple[Any, Any, Any, list[int], list[int]]:
    """Columns (f, V, u) of the points (orders[j], rpm[j]) and where each point's parts are.

    Parameters
    ----------
    motor : Motor
    orders : sequence of float
        Order number of each point (points of one order should be contiguous).
    rpm : numpy array or casadi.MX
        Motor speed of each point [rpm], length = len(orders).
    load : float
        Load fraction λ.

    Returns
    -------
    f, V, u : numpy arrays, or casadi MX for a symbolic ``rpm``
        1×P, 1×P and 4×P (P >= number of points).
    re, im : lists of int
        Column of the real and of the imaginary part of each point (-1: none).
    """
    n_pts = len(orders)
    sym = isinstance(rpm, ca.MX)
    n_row = ca.reshape(rpm, 1, n_pts) if sym else np.asarray(rpm, dtype=float).reshape(1, n_pts)
    if sym:
        def vcat(xs: list) -> Any:
            return ca.vertcat(*xs)

        def hcat(xs: list) -> Any:
            return ca.horzcat(*xs)
    else:
        vcat, hcat = np.vstack, np.hstack
    f_cols, V_cols, u_cols = [], [], []
    re_idx, im_idx = [-1] * n_pts, [-1] * n_pts
    col = 0
    j = 0
    while j < n_pts:                               # contiguous runs of one order
        k = float(orders[j])
        e = j
        while e < n_pts and float(orders[e]) == k:
            e += 1
        n = n_row[:, j:e]
        wre, wim = channel_weights(motor, k, n, load)
        parts = [wre] + ([wim] if any(t.needs_imaginary for t in motor.terms(k)) else [])
        for part_no, w in enumerate(parts):
            zero = 0 * n
            u_cols.append(vcat([zero, *[zero + c for c in w]]))
            f_cols.append(k * n / 60.0)
            V_cols.append(motor.road_speed(n))
            target = re_idx if part_no == 0 else im_idx
            target[j:e] = range(col, col + (e - j))
            col += e - j
        j = e
    return hcat(f_cols), hcat(V_cols), hcat(u_cols), re_idx, im_idx


def combine(out: dict[str, Any], re_idx: list[int], im_idx: list[int]) -> dict[str, tuple]:
    """(re, im) of X, FT and FS per point from the outputs of :func:`points_function`.

    Y = Y(a_re) + i·Y(a_im): re = Y_re(a_re) − Y_im(a_im), im = Y_im(a_re) + Y_re(a_im).
    Numeric outputs give numpy arrays, symbolic ones MX; ``out`` may hold a part of the
    outputs (those a caller reads), and the result has those.
    """
    res = {}
    has_im = [i for i, c in enumerate(im_idx) if c >= 0]
    cols = [im_idx[i] for i in has_im]
    sym = isinstance(next(iter(out.values())), ca.MX)
    S = None
    if sym and has_im:           # sparse selection: imaginary column i adds to point has_im[i]
        S = ca.DM.triplet(list(range(len(has_im))), has_im, ca.DM.ones(len(has_im)),
                          len(has_im), len(re_idx))
    extra = tuple(k for k in ("Fsh", "FBsh") if k + "_re" in out)       # blocks' shear
    for name in (*(k for k in _OUTPUTS if k + "_re" in out), *extra):
        yr, yi = out[name + "_re"], out[name + "_im"]
        if not sym:
            yr, yi = np.asarray(yr), np.asarray(yi)
        re, im = yr[:, re_idx], yi[:, re_idx]
        if has_im and yr.shape[0]:
            if sym:
                re = re - ca.mtimes(yi[:, cols], S)
                im = im + ca.mtimes(yr[:, cols], S)
            else:
                re[:, has_im] -= yi[:, cols]
                im[:, has_im] += yr[:, cols]
        res[name] = (re, im)
    return res


def frame_moment_arms(P: ParameterView, mounts: Sequence[str], part: str = "axial"
                      ) -> list[Any]:
    """(S_i × e_i)_z = S_x·sin(angle) − S_y·cos(angle) of each mount [m]: M_T = Σ arm_i·F_S,i.

    ``part="shear"``: the arm (S_i × t_i)_z = S_x·cos(angle) + S_y·sin(angle) of a bonded
    block's shear force along t_i (MODEL.md section 13).
    """
    out = []
    for name in mounts:
        pre = f"mounts.{name}."
        ang = P[pre + "angle"]
        if part == "shear":
            out.append(P[pre + "on_frame.x"] * ca.cos(ang) + P[pre + "on_frame.y"] * ca.sin(ang))
        else:
            out.append(P[pre + "on_frame.x"] * ca.sin(ang) - P[pre + "on_frame.y"] * ca.cos(ang))
    return out


def _check_orders(motor: Motor, orders: Any) -> tuple[float, ...]:
    if orders is None:
        return motor.order_numbers
    seq = [orders] if np.ndim(orders) == 0 and not isinstance(orders, (str, bytes)) else orders
    ks = tuple(float(k) for k in check_sequence("orders", seq, FIELD_RANGES["MotorOrder.order"]))
    for k in ks:
        motor.terms(k)                                   # raises for an unknown order
    return ks


BYTES_PER_POINT = 4096
"""Bytes an (order, speed) point of a run-up holds (one or two columns of the model's
outputs, as a frequency of a transient:
:data:`mountopt.physics.road_transient.BYTES_PER_FREQUENCY`)."""


def order_response(model: Any, motor: Motor | None, rpm: Any, load: float = 1.0,
                   orders: Any = None, params: Any = None) -> OrderResponse:
    """The run-up of ``motor`` on ``model``: every order at every speed, in one call.

    Parameters
    ----------
    model : PlanarModel
    motor : Motor or None
        None: the model's vehicle's motor.
    rpm : array_like
        Motor speeds [rpm], each in (0, n_max]; sorted ascending for the caller
        (duplicates dropped), so the rows of the response follow the run-up.
    load : float
        Load fraction λ ∈ [0, 1] of the traction curve.
    orders : sequence of float, optional
        Order numbers to evaluate (default all of the motor's).
    params : optional
        Parameter values other than the model's vehicle (as in
        :meth:`PlanarModel.frequency_response`).
    """
    motor = _motor_of(model, motor)
    n = np.unique(motor.check_rpm(rpm))
    lam = check_load(load)
    ks = _check_orders(motor, orders)
    check_budget(f"the run-up of {len(ks)} orders at {n.size} speeds", nbytes=BYTES_PER_POINT
                 * 2 * len(ks) * n.size, reduce="take fewer speeds (a larger rpm step) or "
                 "fewer orders")
    p = model.parameters(params)
    pts_k = [k for k in ks for _ in n]
    pts_n = np.tile(n, len(ks))
    f, V, u, ri, ii = order_columns(motor, pts_k, pts_n, lam)
    fun = points_function(model, f.shape[1])
    out = dict(zip(model.frf_1.name_out(), call_numeric(fun, [p, f, V, u])))
    pairs = combine(out, ri, ii)
    shape = (len(ks), n.size)

    def cplx(name: str) -> np.ndarray:
        re, im = pairs[name]
        z = np.asarray(re) + 1j * np.asarray(im)
        return z.reshape(z.shape[0], *shape)

    X, FT, FS = cplx("X"), cplx("FT"), cplx("FS")
    bad = ~(np.isfinite(X).all(axis=0) & np.isfinite(FS).all(axis=0))
    if bad.any():
        i, j = (int(a[0]) for a in np.nonzero(bad))
        raise NonFiniteError(f"order_response: the response of order {ks[i]:g} at "
                             f"{n[j]:g} rpm ({ks[i] * n[j] / 60:g} Hz) is not finite.")
    names = list(model.mounts)
    P = ParameterView(model.parameter_names, p)
    arms = np.array([float(a) for a in frame_moment_arms(P, names)])
    forces = {m: FS[i] for i, m in enumerate(names)}
    moment = sum(a * z for a, z in zip(arms, FS))
    blocks = tuple(getattr(model, "blocks", ()))
    if blocks:                          # bonded blocks: their shear along t_i
        Fsh = cplx("Fsh")
        forces.update({shear_name(m): Fsh[i] for i, m in enumerate(blocks)})
        arms_t = [float(a) for a in frame_moment_arms(P, blocks, "shear")]
        moment = moment + sum(a * z for a, z in zip(arms_t, Fsh))
    dofs = getattr(model, "dofs", DOFS)
    FB = cplx("FB") if "FB" in pairs else FS
    blocked = {m: FB[i] for i, m in enumerate(names)}
    if blocks:
        FBsh = cplx("FBsh") if "FBsh" in pairs else cplx("Fsh")
        blocked.update({shear_name(m): FBsh[i] for i, m in enumerate(blocks)})
    receivers = {}
    if "RX" in pairs:
        RX, RY = cplx("RX"), cplx("RY")
        receivers = {r: np.stack([RX[i], RY[i]], axis=-1)
                     for i, r in enumerate(getattr(model, "receivers", ()))}
    return OrderResponse(
        rpm=n, orders=np.array(ks), load=lam, motor=motor,
        frequency=np.outer(ks, n) / 60.0, road_speed=np.asarray(motor.road_speed(n)),
        torque=np.asarray(motor.torque(n, lam)),
        responses={d: X[i] for i, d in enumerate(dofs)},
        mount_forces=forces, net_force=np.moveaxis(FT, 0, -1), net_moment=moment,
        resonances=internal_resonances(model, p), receivers=receivers,
        blocked_forces=blocked)


def _motor_of(model: Any, motor: Motor | None) -> Motor:
    if motor is None:
        motor = getattr(model.vehicle, "motor", None)
        if motor is None:
            raise ParameterError("order_response: the vehicle has no motor; pass motor= or "
                                 "give the vehicle one (Vehicle(motor=...), [vehicle.motor]).")
    if not isinstance(motor, Motor):
        raise ParameterError(f"motor must be a Motor; got {motor!r}.")
    return motor
