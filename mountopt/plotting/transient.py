"""Drawings of a transient response: road and excursions, transmitted force, seat acceleration."""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.plotting.axes import stacked_axes

__all__ = ["plot_time_response"]


def plot_time_response(tr: Any, axes: Any = None, t_max: float | None = None,
                       label: str | None = None, **kwargs: Any) -> Any:
    """Three panels over time: road and mount deflections [mm], |F_T| [N], a_w [m/s²].

    Parameters
    ----------
    tr : TimeResponse
    axes : sequence of 3 matplotlib Axes, optional
        Drawn into (e.g. to overlay two designs); default a new figure.
    t_max : float, optional
        Right end of the time axis [s] (default: where every deflection has
        decayed below 1 % of its peak, at least 0.5 s).
    label : str, optional
        Legend prefix (one design of several).

    Returns
    -------
    numpy.ndarray of matplotlib Axes
    """
    axes = stacked_axes(axes, 3, (8, 8))
    t = tr.time
    if t_max is None:
        last = 0.5
        for v in tr.deflections.values():
            big = np.flatnonzero(np.abs(v) > 0.01 * np.max(np.abs(v)))
            if big.size:
                last = max(last, float(t[big[-1]]) * 1.1)
        t_max = min(last, float(t[-1]))
    pre = f"{label}: " if label else ""
    if label is None:
        axes[0].plot(t, 1e3 * tr.road[0], "k-", lw=1.0, label="road, front tyre")
        axes[0].plot(t, 1e3 * tr.road[1], "k--", lw=1.0, label="road, rear tyre")
    for name, v in tr.deflections.items():
        axes[0].plot(t, 1e3 * v, label=f"{pre}δ {name}", **kwargs)
    axes[0].set_ylabel("height, deflection [mm]")
    axes[1].plot(t, tr.transmitted_force_norm, label=f"{pre}|F_T|", **kwargs)
    axes[1].set_ylabel("|F_T| [N]")
    axes[2].plot(t, tr.weighted_seat_acceleration, label=f"{pre}a_w (Wk)", **kwargs)
    axes[2].set_ylabel("seat a_w [m/s²]")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(f"{tr.event.describe()} at {tr.speed:g} m/s")
    for ax in axes:
        ax.set_xlim(0.0, t_max)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    return axes
