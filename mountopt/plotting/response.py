"""Drawings of frequency responses: |X(f)| per DOF and the transmitted force."""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.plotting.axes import LABELS, axes, unit

__all__ = ["plot_frf", "plot_transmitted_force"]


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
    ax = axes(ax)
    if names is None:
        names = ["y", "y_f", "y_r", "y_p"]
    elif isinstance(names, str):
        names = [names]
    for n in names:
        z = fr.acceleration(n) if quantity == "acceleration" else fr[n]
        lab = f"{label} {n}" if label else LABELS.get(n, n)
        ax.loglog(fr.frequency, np.abs(z), label=lab, **kwargs)
    ax.set_xlabel("frequency [Hz]")
    units = sorted({unit(fr, n, quantity) for n in names})
    ax.set_ylabel(f"|{quantity}| per unit input [{', '.join(units)}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def plot_transmitted_force(fr: Any, ax: Any = None, label: str | None = None,
                           scale: float = 1.0, **kwargs: Any) -> Any:
    """|F_T| over frequency (log-log), per unit input times ``scale``."""
    ax = axes(ax)
    ax.loglog(fr.frequency, scale * fr.transmitted_force_norm,
              label=label or "|F_T|", **kwargs)
    ax.set_xlabel("frequency [Hz]")
    per = "m" if fr.excitation == "road" else "N"
    ax.set_ylabel(f"|F_T| [N/{per}]" if scale == 1.0 else "|F_T| [N]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax
