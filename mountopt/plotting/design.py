"""Drawing of a design solve: the before/after curves of each metric."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["Curve", "plot_before_after"]


Curve = tuple[np.ndarray, np.ndarray, str, str]
"""(frequency [Hz], values, y label, x scale) of one metric curve (``Metric.curve``)."""


def plot_before_after(curves: Sequence[tuple[str, Curve, Curve]], axes: Any = None,
                      success: bool = True) -> Any:
    """Overlay before/after curves, one Axes per metric (log y).

    Draws what :meth:`mountopt.design.optimization_result.OptimizationResult.plot` computed.

    Parameters
    ----------
    curves : sequence of (str, Curve, Curve)
        Per metric: its name (the title), the curve at the baseline and at
        the optimum.
    axes : array of matplotlib.axes.Axes, optional
        One Axes per curve; a new figure (one row per curve) if None.
    success : bool
        Whether the solve succeeded (a failed optimum is drawn in another
        colour and labelled ``"after (FAILED)"``).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(len(curves) or 1, 1, figsize=(7.5, 3.6 * max(1, len(curves))),
                               squeeze=False)
        axes = axes[:, 0]
    axes = np.atleast_1d(axes)
    for ax, (name, (f0, y0, lab, xscale), (f1, y1, _, _)) in zip(axes, curves):
        ax.plot(f0, y0, label="before", color="0.4")
        ax.plot(f1, y1, label="after" if success else "after (FAILED)",
                color="C3" if success else "C1")
        ax.set_yscale("log")
        ax.set_xscale(xscale)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(lab)
        ax.set_title(name)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    return axes
