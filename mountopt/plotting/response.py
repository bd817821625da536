"""Drawings of frequency responses: |X(f)| per DOF and the transmitted force."""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.plotting.axes import LABELS, axes, stacked_axes, unit

__all__ = ["plot_frf", "plot_transmitted_force", "plot_comparison"]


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


def plot_comparison(fr: Any, measured: Any, misfit: dict[str, float], ax: Any = None) -> Any:
    """Model against measurement: magnitude and phase of each measured channel.

    Parameters
    ----------
    fr : FrequencyResponse
        The model, on the measured frequencies (``fr.channel(name, quantity)``).
    measured : MeasuredFRF
    misfit : dict
        Misfit per channel label (shown in the legend).
    ax : pair of matplotlib Axes, optional
        (magnitude, phase); default a new figure.

    Returns
    -------
    numpy.ndarray of two Axes
    """
    ax = stacked_axes(ax, 2, (9, 7))
    f = measured.frequency
    for k, ch in enumerate(measured.channels):
        colour = f"C{k % 10}"
        z = fr.channel(ch.name, ch.quantity)
        lab = f"{ch.name} ({ch.quantity}), misfit {misfit.get(ch.label, float('nan')):.3g}"
        ax[0].loglog(f, np.abs(ch.values), ".", ms=2, color=colour)
        ax[0].loglog(f, np.abs(z), "-", color=colour, label=lab)
        ax[1].semilogx(f, np.degrees(np.angle(ch.values)), ".", ms=2, color=colour)
        ax[1].semilogx(f, np.degrees(np.angle(z)), "-", color=colour)
    ax[0].set_ylabel(f"|H| per unit {fr.excitation} [SI]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    ax[0].set_title("model (lines) against measurement (dots)")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize="small")
    return ax
