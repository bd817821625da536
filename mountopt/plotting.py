"""Matplotlib drawings of results. Imported lazily; never computes a response."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_frf", "plot_transmitted_force"]

_LABEL = {"y": "sprung bounce y", "theta": "sprung pitch θ", "y_f": "front hop y_f",
          "x_r": "rear axle x_r", "y_r": "rear hop y_r", "x_p": "powertrain x_p",
          "y_p": "powertrain y_p", "gamma": "powertrain pitch γ"}


def _axes(ax: Any) -> Any:
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(7, 4.5))
    return ax


def _unit(fr: Any, name: str, quantity: str) -> str:
    per = {"road": "m", "powertrain_fx": "N", "powertrain_fy": "N",
           "powertrain_moment": "N m"}[fr.excitation]
    num = "rad" if name in ("theta", "gamma") else "m"
    if quantity == "acceleration":
        num += "/s²"
    return f"{num}/{per}"


def plot_frf(fr: Any, names: Any = None, quantity: str = "displacement", ax: Any = None,
             label: str | None = None, **kwargs: Any) -> Any:
    """Magnitude of DOF responses over frequency, log-log.

    Parameters
    ----------
    fr : FrequencyResponse
    names : str or list of str, optional
        DOFs to draw (default: the vertical ones, y, y_f, y_r, y_p).
    quantity : {"displacement", "acceleration"}
    ax : matplotlib Axes, optional
    label : str, optional
        Legend label prefix.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    if names is None:
        names = ["y", "y_f", "y_r", "y_p"]
    elif isinstance(names, str):
        names = [names]
    for n in names:
        z = fr.acceleration(n) if quantity == "acceleration" else fr[n]
        lab = f"{label} {n}" if label else _LABEL.get(n, n)
        ax.loglog(fr.frequency, np.abs(z), label=lab, **kwargs)
    ax.set_xlabel("frequency [Hz]")
    units = sorted({_unit(fr, n, quantity) for n in names})
    ax.set_ylabel(f"|{quantity}| per unit input [{', '.join(units)}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def plot_transmitted_force(fr: Any, ax: Any = None, label: str | None = None,
                           scale: float = 1.0, **kwargs: Any) -> Any:
    """|F_T| over frequency (log-log), per unit input times ``scale``."""
    ax = _axes(ax)
    ax.loglog(fr.frequency, scale * fr.transmitted_force_norm,
              label=label or "|F_T|", **kwargs)
    ax.set_xlabel("frequency [Hz]")
    per = "m" if fr.excitation == "road" else "N"
    ax.set_ylabel(f"|F_T| [N/{per}]" if scale == 1.0 else "|F_T| [N]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax
