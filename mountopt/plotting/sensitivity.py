"""Drawings of sensitivities: tornado charts and sensitivity over frequency."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mountopt.plotting.axes import axes

__all__ = ["plot_tornado", "plot_frequency_sensitivity"]


def plot_tornado(names: Sequence[str], elasticity: np.ndarray, ax: Any = None, n: int = 12,
                 title: str = "", xlabel: str = "elasticity ∂ln J / ∂ln p [-]") -> Any:
    """Tornado chart of the ``n`` first entries with a finite elasticity.

    Used by :meth:`mountopt.analysis.sensitivity.SensitivityResult.plot` and
    :meth:`mountopt.design.optimum.OptimumSensitivity.plot`.

    Parameters
    ----------
    names : sequence of str
        Entry names, ranked (largest |elasticity| first).
    elasticity : numpy.ndarray
        Elasticities [-] in the order of ``names``; NaN entries (a parameter
        of value 0) are omitted.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure if None.
    n : int
        Number of bars.
    title, xlabel : str
        Axes title and x label.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = axes(ax, figsize=(6.0, 0.35 * n + 1.2))
    elasticity = np.asarray(elasticity, dtype=float)
    ok = [i for i in range(len(names)) if not math.isnan(elasticity[i])][:n]
    e = elasticity[ok][::-1]
    labels = [names[i] for i in ok][::-1]
    ax.barh(np.arange(len(ok)), e, color=["tab:red" if x > 0 else "tab:blue" for x in e])
    ax.set_yticks(np.arange(len(ok)), labels)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    return ax


def plot_frequency_sensitivity(f_hz: Any, sensitivity: Any, names: Sequence[str],
                               ax: Any = None, n: int | None = 8, **kwargs: Any) -> Any:
    """Lines of ∂ln|H|/∂ln p over frequency (log x), one per parameter.

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz] (rows of ``sensitivity``).
    sensitivity : array_like
        (n_f, n_params) from :func:`mountopt.analysis.sensitivity.frequency_sensitivity`.
    names : sequence of str
        Parameter names (columns).
    ax : matplotlib Axes, optional
        Axes to draw in (a new figure otherwise).
    n : int or None
        Draw the ``n`` parameters of largest max |elasticity| (``None``: all).
    **kwargs
        Passed to ``ax.semilogx``.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    ParameterError
        ``sensitivity`` is not of shape (len(f_hz), len(names)).
    """
    from mountopt.errors import ParameterError

    f = np.asarray(f_hz, dtype=float).ravel()
    S = np.asarray(sensitivity, dtype=float)
    if S.shape != (f.size, len(names)):
        raise ParameterError(f"sensitivity must have shape (n_f, n_params) = "
                             f"({f.size}, {len(names)}); got {S.shape}.")
    ax = axes(ax, figsize=None)
    order = np.argsort(-np.nanmax(np.abs(S), axis=0))
    if n is not None:
        order = order[:n]
    for j in order:
        ax.semilogx(f, S[:, j], label=names[j], **kwargs)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("∂ln|H| / ∂ln p [-]")
    ax.legend(fontsize="small")
    return ax
