"""Drawings of a yield check: one histogram per metric with its limits."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["check_histograms"]


def check_histograms(metrics: Mapping[str, np.ndarray],
                     limits: Mapping[str, tuple[float | None, float | None]],
                     yield_: float, n: int, axes: Any = None, bins: int = 30) -> Any:
    """Histogram of every metric over the samples, its bounds as red lines.

    Parameters
    ----------
    metrics : dict of str to array
        Values per sample [their units].
    limits : dict of str to (lower, upper)
        Bounds of the constrained metrics (None: none on that side).
    yield_, n
        The yield and the number of samples (in the title).
    axes : sequence of matplotlib Axes, optional
        One per metric; default a new figure.
    """
    import matplotlib.pyplot as plt

    names = list(metrics)
    if axes is None:
        cols = min(3, len(names))
        rows = math.ceil(len(names) / cols)
        fig, ax = plt.subplots(rows, cols, figsize=(4 * cols, 3 * rows), squeeze=False)
        axes = list(ax.ravel())
        for extra in axes[len(names):]:
            extra.set_visible(False)
    else:
        axes = list(np.ravel(axes))
        fig = axes[0].figure
    for a, name in zip(axes, names):
        v = np.asarray(metrics[name], dtype=float)
        a.hist(v, bins=bins, color="0.6")
        for b in limits.get(name, (None, None)):
            if b is not None:
                a.axvline(b, color="tab:red", lw=1.5)
        a.set_title(name, fontsize=9)
        a.set_ylabel("samples")
    fig.suptitle(f"yield {100 * yield_:.1f} % of {n} samples")
    fig.tight_layout()
    return fig
