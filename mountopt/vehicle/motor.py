"""The electric motor as data: its orders, traction curve and speed tie (MODEL.md section 10).

A :class:`Motor` excites the powertrain at its orders: order k (cycles per
revolution) at f_k = k·n/60 Hz for a shaft speed n [rpm]. Each
:class:`MotorOrder` acts through the powertrain channels of MODEL.md section 5
with a complex amplitude:

- ``"moment"`` (torque ripple, reaction on the stator), a_M = r·T(n)·e^{iφ} [N m];
- ``"unbalance"`` (rotor unbalance U [kg m], order 1 only), a rotating force
  a_x = U·Ω²·e^{iφ}, a_y = −i·U·Ω²·e^{iφ} [N].

Entries with the same order number add coherently. The mean torque follows
the full-load traction curve T(n) = T_max up to n_base = (P_max/T_max)·60/(2π)
and P_max/Ω above, scaled by a load fraction λ ∈ [0, 1]. Road speed and motor
speed are tied by V = Ω·r_w/i.

Speeds are in rpm at this interface (the motor's own unit, as in MODEL.md
section 10); everything else is SI. The functions :func:`traction_torque` and
:func:`channel_weights` take floats, numpy arrays or CasADi symbols alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mountopt.errors import ParameterError
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    ORDER_F_MAX,
    check_choice,
    check_field,
    check_int,
    check_range,
)

__all__ = ["MotorOrder", "Motor", "CHANNELS", "ORDER_CHANNELS", "paper_motor", "check_load",
           "traction_torque", "channel_weights", "rpm_to_omega"]

CHANNELS = ("moment", "unbalance")
"""Kinds of :class:`MotorOrder`: a torque-ripple moment or a rotor unbalance."""
ORDER_CHANNELS = ("powertrain_fx", "powertrain_fy", "powertrain_moment")
"""The powertrain inputs (MODEL.md section 5) the orders act through."""
RPM = 2 * math.pi / 60
"""One rpm in rad/s."""


def rpm_to_omega(rpm: Any) -> Any:
    """Shaft angular speed Ω = 2πn/60 [rad/s] of a speed n [rpm]."""
    return rpm * RPM


def _number(owner: str, name: str, value: Any, unit: str = "", **_: Any) -> float:
    """A field of the motor checked against the one range table (``<owner>.<name>``)."""
    return check_field(owner, name, value)


def _count(owner: str, name: str, value: Any) -> int:
    rng = FIELD_RANGES[f"{owner}.{name}"]
    return check_int(f"{owner}: {name}", value, int(rng.lo), int(rng.hi))


@dataclass(frozen=True, kw_only=True)
class MotorOrder:
    """One excitation term of a motor: an order number, a channel and its amplitude.

    Parameters
    ----------
    order : float
        Order number k > 0 [cycles per revolution]; the frequency is k·n/60 Hz.
    channel : {"moment", "unbalance"}
        Torque ripple on the powertrain pitch (γ) or rotor unbalance (order 1 only).
    ratio : float
        Ripple ratio r >= 0 of a ``moment`` order [1]: amplitude r·T(n) [N m].
    unbalance : float
        Unbalance U >= 0 of an ``unbalance`` order [kg m]: force U·Ω² [N].
    phase : float
        Phase φ of the complex amplitude [rad], in [−2π, 2π].
    """

    order: float
    channel: str = "moment"
    ratio: float = 0.0
    unbalance: float = 0.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        o = "MotorOrder"
        object.__setattr__(self, "order", _number(o, "order", self.order))
        check_choice(f"{o}: channel", self.channel, CHANNELS)
        for name in ("ratio", "unbalance", "phase"):
            object.__setattr__(self, name, _number(o, name, getattr(self, name)))
        if self.channel == "moment" and self.unbalance != 0.0:
            raise ParameterError(f"{o}: a 'moment' order takes a ripple ratio, not an "
                                 f"unbalance; got unbalance = {self.unbalance!r} kg m.")
        if self.channel == "unbalance":
            if self.ratio != 0.0:
                raise ParameterError(f"{o}: an 'unbalance' order takes an unbalance [kg m], "
                                     f"not a ripple ratio; got ratio = {self.ratio!r}.")
            if self.order != 1.0:
                raise ParameterError(f"{o}: rotor unbalance acts at order 1 (once per "
                                     f"revolution); got order = {self.order!r}.")

    @property
    def needs_imaginary(self) -> bool:
        """Whether the amplitude vector has an imaginary part (a rotating force or φ ≠ 0, π)."""
        return self.channel == "unbalance" or abs(math.sin(self.phase)) > 1e-15


@dataclass(frozen=True, kw_only=True)
class Motor:
    """An electric traction motor: data of its excitation (MODEL.md section 10).

    Parameters
    ----------
    pole_pairs : int
        Number of pole pairs p >= 1 (electrical order = p × mechanical order).
    slots : int
        Number of stator slots >= 1.
    T_max : float
        Full-load torque up to the base speed [N m], > 0.
    P_max : float
        Full-load power above the base speed [W], > 0.
    n_max : float
        Highest shaft speed [rpm], > 0.
    reduction : float
        Overall reduction ratio i > 0 (motor revolutions per wheel revolution).
    rolling_radius : float
        Rolling radius of the rear tyre r_w [m], > 0.
    orders : tuple of MotorOrder
        The excitation terms, at least one.
    """

    pole_pairs: int
    slots: int
    T_max: float
    P_max: float
    n_max: float
    reduction: float
    rolling_radius: float
    orders: tuple[MotorOrder, ...]

    def __post_init__(self) -> None:
        o = "Motor"
        object.__setattr__(self, "pole_pairs", _count(o, "pole_pairs", self.pole_pairs))
        object.__setattr__(self, "slots", _count(o, "slots", self.slots))
        for name in ("T_max", "P_max", "n_max", "reduction", "rolling_radius"):
            object.__setattr__(self, name, _number(o, name, getattr(self, name)))
        given = self.orders
        if isinstance(given, MotorOrder):
            given = (given,)
        if isinstance(given, (str, bytes, dict)) or not hasattr(given, "__iter__"):
            raise ParameterError(f"{o}: orders must be a non-empty sequence of MotorOrder; "
                                 f"got {self.orders!r}.")
        orders = tuple(given)
        if not orders or not all(isinstance(k, MotorOrder) for k in orders):
            raise ParameterError(f"{o}: orders must be a non-empty sequence of MotorOrder; "
                                 f"got {self.orders!r}.")
        object.__setattr__(self, "orders", orders)
        top = max(k.order for k in orders)
        if top * self.n_max / 60.0 > ORDER_F_MAX:
            raise ParameterError(
                f"{o}: order {top:g} at n_max = {self.n_max:g} rpm is at "
                f"{top * self.n_max / 60.0:g} Hz, beyond the model's validity "
                f"({ORDER_F_MAX:g} Hz); was n_max given in rev/s or rad/s instead of rpm, "
                "or the order as an electrical one times the pole pairs?")

    # ---------------------------------------------------------------- speeds
    @property
    def n_base(self) -> float:
        """Base speed n_base = (P_max/T_max)·60/(2π) [rpm]: full torque below, full power above."""
        return self.P_max / self.T_max / RPM

    @property
    def order_numbers(self) -> tuple[float, ...]:
        """The distinct order numbers, ascending."""
        return tuple(sorted({k.order for k in self.orders}))

    def terms(self, order: float) -> tuple[MotorOrder, ...]:
        """The entries of order number ``order`` (they add coherently)."""
        out = tuple(k for k in self.orders if k.order == float(order))
        if not out:
            raise ParameterError(f"Motor: no order {order!r}; orders are "
                                 f"{list(self.order_numbers)}.")
        return out

    def check_rpm(self, rpm: Any) -> np.ndarray:
        """``rpm`` as a 1-D float array, each in (0, n_max] (ParameterError otherwise)."""
        from mountopt.vehicle.validation import Range, check_sequence
        seq = [rpm] if np.ndim(rpm) == 0 and not isinstance(rpm, (str, bytes)) else rpm
        return check_sequence("rpm", seq, Range("rpm", 0.0, self.n_max * (1 + 1e-12),
                                                why="n_max of the motor"))

    def road_speed(self, rpm: Any) -> Any:
        """Road speed V = Ω·r_w/i [m/s] at motor speed ``rpm`` [rpm], each in (0, n_max]."""
        if not isinstance(rpm, np.ndarray) and _symbolic(rpm):
            return rpm_to_omega(rpm) * self.rolling_radius / self.reduction
        n = self.check_rpm(rpm)
        V = rpm_to_omega(n) * self.rolling_radius / self.reduction
        return float(V[0]) if np.ndim(rpm) == 0 else V.reshape(np.shape(rpm))

    def rpm(self, speed: Any) -> Any:
        """Motor speed [rpm] at road speed ``speed`` [m/s] (the inverse of :meth:`road_speed`);
        a speed beyond that at n_max is a ParameterError."""
        if _symbolic(speed):
            return speed * self.reduction / self.rolling_radius / RPM
        top = self.n_max * RPM * self.rolling_radius / self.reduction
        from mountopt.vehicle.validation import Range, check_sequence
        seq = [speed] if np.ndim(speed) == 0 and not isinstance(speed, (str, bytes)) else speed
        V = check_sequence("speed", seq, Range("m/s", 0.0, top * (1 + 1e-12),
                                               why=f"the road speed at n_max = {self.n_max:g} "
                                                   "rpm"))
        n = V * self.reduction / self.rolling_radius / RPM
        return float(n[0]) if np.ndim(speed) == 0 else n.reshape(np.shape(speed))

    # ---------------------------------------------------------------- torque
    def torque(self, rpm: Any, load: float = 1.0) -> Any:
        """Mean torque λ·T(n) on the traction curve [N m] (see :func:`traction_torque`)."""
        T = traction_torque(self.check_rpm(rpm), self.T_max, self.P_max, check_load(load))
        return float(T[0]) if np.ndim(rpm) == 0 else T

    def power(self, rpm: Any, load: float = 1.0) -> Any:
        """Mechanical power λ·T(n)·Ω [W]."""
        n = self.check_rpm(rpm)
        P = self.torque(n, load) * rpm_to_omega(n)
        return float(P[0]) if np.ndim(rpm) == 0 else P


def check_load(load: Any) -> float:
    """The load fraction λ as a float in [0, 1] (ParameterError otherwise)."""
    return check_range("load", load, FIELD_RANGES["Motor.load"])


def _symbolic(x: Any) -> bool:
    return type(x).__module__.startswith("casadi")


def _fmin(a: Any, b: Any) -> Any:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) or (
            isinstance(a, (int, float)) and isinstance(b, (int, float))):
        return np.minimum(a, b)
    import casadi as ca
    return ca.fmin(a, b)


def traction_torque(rpm: Any, T_max: float, P_max: float, load: float = 1.0) -> Any:
    """λ·T(n): T_max up to n_base, P_max/Ω above [N m] (floats, arrays or CasADi)."""
    return load * _fmin(T_max, P_max / rpm_to_omega(rpm))


def channel_weights(motor: Motor, order: float, rpm: Any, load: float) -> tuple[list, list]:
    """Real and imaginary parts of the complex amplitude of one order, per channel.

    Returns
    -------
    (re, im) : lists of 3
        Weights of (F_x [N], F_y [N], M [N m]) at speed ``rpm``; the order's
        amplitude vector is re + i·im. Floats, arrays or CasADi alike.
    """
    re = [0.0, 0.0, 0.0]
    im = [0.0, 0.0, 0.0]
    T = traction_torque(rpm, motor.T_max, motor.P_max, load)
    w2 = rpm_to_omega(rpm) ** 2
    for term in motor.terms(order):
        c, s = math.cos(term.phase), math.sin(term.phase)
        if term.channel == "moment":
            a = term.ratio * T
            re[2], im[2] = re[2] + c * a, im[2] + s * a
        else:                        # rotating force U Ω² (e^{iφ}, −i e^{iφ})
            a = term.unbalance * w2
            re[0], im[0] = re[0] + c * a, im[0] + s * a
            re[1], im[1] = re[1] + s * a, im[1] - c * a
    return re, im


def paper_motor() -> Motor:
    """The preset motor of ``paper_2025`` (MODEL.md section 10); every value *assumed*.

    The paper gives no motor data. Assumed: a mid-size permanent-magnet
    synchronous motor with 4 pole pairs and 48 slots, T_max = 110 N m,
    P_max = 40 kW (n_base ≈ 3472 rpm), n_max = 6000 rpm, reduction 4.5,
    rolling radius 0.32 m (V ≈ 44.7 m/s at n_max); torque ripple at order 24
    (6th electrical harmonic, r = 0.02), 48 (12th electrical, cogging at
    lcm(48, 8), r = 0.01) and 96 (24th electrical, r = 0.003), all φ = 0; a rotor
    unbalance U = 4e-5 kg m (balance grade G 2.5 of a 10 kg rotor at 6000 rpm).
    """
    return Motor(pole_pairs=4, slots=48, T_max=110.0, P_max=40e3, n_max=6000.0,
                 reduction=4.5, rolling_radius=0.32,
                 orders=(MotorOrder(order=1, channel="unbalance", unbalance=4e-5),
                         MotorOrder(order=24, ratio=0.02),
                         MotorOrder(order=48, ratio=0.01),
                         MotorOrder(order=96, ratio=0.003)))
