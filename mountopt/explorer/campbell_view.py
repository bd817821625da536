"""The explorer's Campbell view: the motor's orders over a run-up, coloured by the frame force.

Shown when the vehicle has a motor and the model computes order responses
(:meth:`PlanarModel.order_response`, MODEL.md section 10); otherwise
:func:`campbell_view` returns None and the view says so. One call evaluates
every order at ``n_speeds`` motor speeds with the explorer's parameter vector
(no rebuild), so the view follows the sliders like the others.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["campbell_view", "N_SPEEDS"]

N_SPEEDS = 30
"""Motor speeds of the explorer's run-up (evenly spaced up to n_max)."""


def campbell_view(model: Any, p: np.ndarray, speed: float, band: tuple[float, float],
                  n_speeds: int = N_SPEEDS) -> dict[str, Any] | None:
    """The data of the Campbell view, or None without a motor.

    Parameters
    ----------
    model : PlanarModel
    p : numpy.ndarray
        The flat parameter vector of the explored design.
    speed : float
        The explorer's road speed [m/s] (marked in the view).
    band : (float, float)
        The band [Hz] whose worst order force is reported.

    Returns
    -------
    dict or None
        ``frequency`` f_k = k·n/60 [Hz] and ``level`` (the largest mount force
        |F_S,i| on the frame [N]), both (orders × speeds); ``road_speed`` [m/s]
        and ``rpm`` of the run-up; ``orders``; ``resonances``, the mounts'
        clamped internal resonances [Hz] (sorted); ``speed``; ``band_peak``, the
        largest level of an order inside ``band`` [N] (0 if none is), with its
        ``band_peak_order`` and ``band_peak_rpm``.
    """
    motor = getattr(model.vehicle, "motor", None)
    if motor is None or not hasattr(model, "order_response"):
        return None
    rpm = np.linspace(motor.n_max / n_speeds, motor.n_max, int(n_speeds))
    res = model.order_response(rpm=rpm, params=p)
    level = np.asarray(res.level("mount"))
    f = np.asarray(res.frequency)
    inside = (f >= band[0]) & (f <= band[1])
    masked = np.where(inside, level, -np.inf)
    k, j = np.unravel_index(int(np.argmax(masked)), masked.shape)
    found = bool(inside.any())
    resonances = sorted({float(x) for r in res.resonances.values() for x in r})
    return {"frequency": f, "level": level, "road_speed": np.asarray(res.road_speed),
            "rpm": np.asarray(res.rpm), "orders": np.asarray(res.orders),
            "resonances": np.array(resonances), "speed": float(speed), "band": tuple(band),
            "band_peak": float(level[k, j]) if found else 0.0,
            "band_peak_order": float(res.orders[k]) if found else float("nan"),
            "band_peak_rpm": float(res.rpm[j]) if found else float("nan")}
