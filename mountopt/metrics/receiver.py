"""What the rider feels: the response of a receiver point of the frame (MODEL.md section 14).

A *receiver* is a named point of the sprung mass (``handlebar``, ``footpeg``,
``seat``, any point of ``Vehicle.receivers``); its displacement (u_x, u_y) per
unit input is an output of the model (rigid kinematics plus the frame's modes,
section 14). Two metrics read it:

:class:`ReceiverResponse`
    Per unit input of one excitation, over a frequency band: the peak of |Y(f)|
    (``aggregate="peak"``, a :class:`~mountopt.metrics.base.BandPeak`), or the
    RMS sqrt(∫_band |Y(f)|² df) (``"rms"``: the RMS response to a white input of
    unit spectral density, the quadrature of :func:`mountopt.metrics.comfort.band_weights`).
:class:`OrderReceiver`
    Along the motor's orders over a run-up (section 10): the worst order crossing
    max over (k, n) of |Y_k(n)| (``"peak"``) or the RMS over the run-up (``"rms"``), as
    :class:`~mountopt.metrics.order_force.OrderForce` does for the mount forces.

Y is the displacement u or the acceleration a = −ω²·u (``quantity``) along x, y or
both (``direction="both"``: the norm sqrt(|Y_x|² + |Y_y|²) of the complex 2-vector),
optionally weighted by the ISO 5349-1 hand-arm weighting W_h (``weighting="Wh"``,
:mod:`mountopt.physics.iso5349`): |W_h(f)·Y(f)|.

The symbolic samples use the squared closed form of |W_h|² and ω⁴|u|²; the
numeric re-evaluation of :class:`ReceiverResponse` goes through
:meth:`~mountopt.physics.frequency_response.FrequencyResponse.receiver` and the
complex filter :func:`~mountopt.physics.iso5349.hand_arm_weighting` (another route).

Modes of the frame above the highest one given are left out (no residual
flexibility), so a receiver's response near and above that mode is low.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics import comfort
from mountopt.metrics.base import DESIGN_SPEED, BandPeak, GraphContext, refined_grid
from mountopt.metrics.order_force import OrderForce
from mountopt.physics.iso5349 import (
    check_hand_arm_weighting,
    hand_arm_weighting,
    hand_arm_weighting_squared,
)
from mountopt.physics.model import EXCITATIONS, PlanarModel
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    SPEED_RANGE,
    check_choice,
    check_int,
    check_interval,
    check_range,
)

__all__ = ["ReceiverResponse", "OrderReceiver", "RECEIVER_QUANTITIES", "RECEIVER_DIRECTIONS",
           "receiver_index"]

RECEIVER_QUANTITIES = ("acceleration", "displacement")
"""What of a receiver's motion a metric reads."""
RECEIVER_DIRECTIONS = ("x", "y", "both")
"""Along which axis (``"both"``: the norm of the complex 2-vector)."""


def receiver_index(model: Any, point: str, where: str = "receiver") -> int:
    """The row of receiver ``point`` in the model's receiver outputs.

    Raises
    ------
    ParameterError
        Naming the point and the model's receivers when it has no such point.
    """
    names = list(getattr(model, "receivers", ()))
    if point not in names:
        raise ParameterError(f"{where}: no receiver point {point!r} on this model; its "
                             f"receivers are {names} (add a point with Vehicle(receivers="
                             f"{{name: (x, y)}}) or [vehicle.receivers] in its file).")
    return names.index(point)


def _check_point(where: str, point: Any) -> str:
    if not isinstance(point, str) or not point.strip():
        raise ParameterError(f"{where}: point must be the name of a receiver point (a "
                             f"non-empty string, e.g. 'handlebar'); got {point!r}.")
    return point


def _squares(ux: tuple, uy: tuple, f: Any, quantity: str, direction: str,
             weighting: str | None) -> Any:
    """|Y|² (1 × n) from the (re, im) rows of u_x, u_y at the frequencies ``f`` (1 × n)."""
    sx = ux[0] * ux[0] + ux[1] * ux[1]
    sy = uy[0] * uy[0] + uy[1] * uy[1]
    s = {"x": sx, "y": sy, "both": sx + sy}[direction]
    if quantity == "acceleration":                       # |a|² = ω⁴ |u|²
        w2 = (2.0 * math.pi * f) ** 2
        s = s * w2 * w2
    if weighting is not None:
        s = s * hand_arm_weighting_squared(f)
    return s


def _unit(quantity: str, weighting: str | None) -> tuple[str, str]:
    what = "m/s^2" if quantity == "acceleration" else "m"
    return what, ("" if weighting is None else f" ({weighting}-weighted)")


@dataclass(frozen=True)
class ReceiverResponse(BandPeak):
    """Peak (or RMS) over a band of a receiver point's response per unit input.

    Parameters
    ----------
    point : str
        A receiver of the model (``model.receivers``: ``"handlebar"``, ``"footpeg"``,
        ``"seat"`` or a point of ``Vehicle.receivers``).
    band : (float, float)
        Frequency band [Hz]; default 1-5 kHz.
    quantity : {"acceleration", "displacement"}
        a = −ω² u [m/s² per unit input] or u [m per unit input].
    direction : {"y", "x", "both"}
        The axis, or ``"both"``: sqrt(|Y_x|² + |Y_y|²).
    weighting : {None, "Wh"}
        None (unweighted) or the ISO 5349-1 hand-arm weighting W_h.
    aggregate : {"peak", "rms"}
        Max over the band, or sqrt(∫_band |Y|² df) (the RMS for a white input of unit
        spectral density).
    n_frequencies : int
        Grid points in the band.
    excitation : str
        One of :data:`mountopt.physics.model.EXCITATIONS`; default ``"powertrain_fy"``.
    speed : float
        Forward speed [m/s] (enters only the road excitation's wheelbase delay).
    spacing : {"linear", "log"}
        Grid spacing.
    name : str
        Label; default ``"<point>_<quantity>"``.
    """

    point: str = "handlebar"
    band: tuple[float, float] = (1000.0, 5000.0)
    quantity: str = "acceleration"
    direction: str = "y"
    weighting: str | None = None
    aggregate: str = "peak"
    n_frequencies: int = 200
    excitation: str = "powertrain_fy"
    speed: float = DESIGN_SPEED
    spacing: str = "linear"
    name: str = ""

    field_units: ClassVar[dict[str, tuple[str, str]]] = {"band": ("Hz", "Hz"),
                                                         "speed": ("m/s", "m/s")}

    def __post_init__(self) -> None:
        w = "ReceiverResponse"
        _check_point(w, self.point)
        object.__setattr__(self, "band", check_interval(f"{w}: band", self.band,
                                                        FIELD_RANGES["ReceiverResponse.band"]))
        check_choice(f"{w}: quantity", self.quantity, RECEIVER_QUANTITIES)
        check_choice(f"{w}: direction", self.direction, RECEIVER_DIRECTIONS)
        object.__setattr__(self, "weighting", check_hand_arm_weighting(self.weighting,
                                                                       f"{w}: weighting"))
        check_choice(f"{w}: aggregate", self.aggregate, ("peak", "rms"))
        lo = 8 if self.aggregate == "rms" else 2          # the band quadrature's minimum
        object.__setattr__(self, "n_frequencies", check_int(f"{w}: n_frequencies",
                                                            self.n_frequencies, lo, 100000))
        check_choice(f"{w}: excitation", self.excitation, EXCITATIONS)
        object.__setattr__(self, "speed", check_range(f"{w}: speed", self.speed, SPEED_RANGE))
        check_choice(f"{w}: spacing", self.spacing, ("linear", "log"))
        if not self.name:
            object.__setattr__(self, "name", f"{self.point}_{self.quantity}")

    @property
    def unit(self) -> str:  # type: ignore[override]
        what, _ = _unit(self.quantity, self.weighting)
        per = {"road": "m", "powertrain_moment": "(N m)"}.get(self.excitation, "N")
        if self.aggregate == "rms":
            per = f"({per}/sqrt(Hz))"
        return f"{what}/{per}"

    def at_speed(self, speed: float) -> ReceiverResponse:
        return dataclasses.replace(self, speed=float(speed))

    # ------------------------------------------------------------ the grid
    def sample_grid(self, model: PlanarModel) -> np.ndarray:
        """The band's grid [Hz] (rms: one sample, the mean square; nothing to refine)."""
        return np.zeros(1) if self.aggregate == "rms" else self.grid

    def refine_grid(self, model: PlanarModel, grid: np.ndarray, factor: int) -> np.ndarray:
        if self.aggregate == "rms":
            return grid
        return super().refine_grid(model, grid, factor)

    def search_intervals(self, model: PlanarModel, fine: np.ndarray
                         ) -> list[tuple[np.ndarray, float, float, float]]:
        return [] if self.aggregate == "rms" else super().search_intervals(model, fine)

    def peak_frequency(self, model: PlanarModel, x: float) -> float:
        return math.nan if self.aggregate == "rms" else float(x)

    def _weights(self) -> np.ndarray:
        return comfort.band_weights(self.grid, None)

    # ------------------------------------------------------------ samples
    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        i = receiver_index(ctx.model, self.point, "ReceiverResponse")
        if self.aggregate == "rms":
            f = self.grid
        o = ctx.response(f, ctx.speed(self.speed), self.excitation)
        n = int(o["RX_re"].shape[1])
        frow = ca.reshape(f, 1, n) if isinstance(f, ca.MX) else ca.DM(
            np.asarray(f, dtype=float).reshape(1, n))
        s = _squares((o["RX_re"][i, :], o["RX_im"][i, :]), (o["RY_re"][i, :], o["RY_im"][i, :]),
                     frow, self.quantity, self.direction, self.weighting)
        if self.aggregate == "rms":
            return ca.mtimes(s, ca.DM(self._weights()[:, None]))
        return ca.vec(s)

    def curve_values(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        """|Y(f)|² at the frequencies ``f`` [Hz] through :class:`FrequencyResponse`
        (the numeric route: its receiver and the complex W_h)."""
        receiver_index(model, self.point, "ReceiverResponse")
        fr = model.frequency_response(np.asarray(f, dtype=float), self.speed, self.excitation,
                                      params=p)
        dirs = ("x", "y") if self.direction == "both" else (self.direction,)
        s = sum(np.abs(fr.receiver(self.point, self.quantity, d)) ** 2 for d in dirs)
        if self.weighting is not None:
            s = s * np.abs(hand_arm_weighting(f)) ** 2
        return np.asarray(s, dtype=float)

    def numeric_samples(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        if self.aggregate == "rms":
            return np.array([float(self._weights() @ self.curve_values(model, p, self.grid))])
        return self.curve_values(model, p, f)

    def curve(self, model: PlanarModel, p: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, str, str]:
        f = refined_grid(self.grid, 2, self.spacing == "log")
        what, wtd = _unit(self.quantity, self.weighting)
        return (f, np.sqrt(self.curve_values(model, p, f)),
                f"|{self.point} {self.quantity}|{wtd} [{what} per unit input]",
                "log" if self.spacing == "log" else "linear")


@dataclass(frozen=True)
class OrderReceiver(OrderForce):
    """Worst (or RMS) response of a receiver point along the motor's orders over a run-up.

    As :class:`~mountopt.metrics.order_force.OrderForce` (its ``motor``, ``rpm``,
    ``band``, ``orders``, ``aggregate``, ``n_speeds``, ``load`` and ``spacing``), with the
    level of order k at speed n the receiver's |W_h(f_k)·Y_k(n)| instead of a force:
    one grid segment per order.

    Parameters
    ----------
    point : str
        A receiver of the model (``model.receivers``).
    quantity : {"acceleration", "displacement"}
        a = −ω² u [m/s²] or u [m] (amplitudes: divide by √2 for RMS).
    direction : {"y", "x", "both"}
        The axis, or ``"both"``: sqrt(|Y_x|² + |Y_y|²) per order.
    weighting : {None, "Wh"}
        None (unweighted) or the ISO 5349-1 hand-arm weighting W_h at f_k.
    """

    point: str = "handlebar"
    quantity: str = "acceleration"
    direction: str = "y"
    weighting: str | None = None
    name: str = ""

    quantities: ClassVar[tuple[str, ...]] = RECEIVER_QUANTITIES

    def __post_init__(self) -> None:
        _check_point("OrderReceiver", self.point)
        check_choice("OrderReceiver: direction", self.direction, RECEIVER_DIRECTIONS)
        object.__setattr__(self, "weighting", check_hand_arm_weighting(
            self.weighting, "OrderReceiver: weighting"))
        super().__post_init__()
        if not self.name:
            object.__setattr__(self, "name", f"order_{self.point}_{self.quantity}")

    @property
    def unit(self) -> str:  # type: ignore[override]
        return _unit(self.quantity, self.weighting)[0]

    def order_outputs(self) -> tuple[str, ...]:
        """The receivers' motions ``RX``, ``RY`` (what :meth:`order_squares` reads)."""
        return ("RX", "RY")

    def order_squares(self, model: Any, p: Any, pr: dict[str, tuple], ks: list[float],
                      n: Any) -> Any:
        """|Y_k(n)|² (1 × points) of the receiver from the order responses ``pr``."""
        i = receiver_index(model, self.point, "OrderReceiver")
        P = len(ks)
        nrow = ca.reshape(n if isinstance(n, ca.MX) else ca.DM(np.asarray(n, dtype=float)),
                          1, P)
        f = ca.DM(np.asarray(ks, dtype=float)[None, :] / 60.0) * nrow
        rx, ix = pr["RX"]
        ry, iy = pr["RY"]
        return _squares((rx[i, :], ix[i, :]), (ry[i, :], iy[i, :]), f, self.quantity,
                        self.direction, self.weighting)
