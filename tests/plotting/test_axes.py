"""The drawings' shared Axes helpers (plotting/axes.py)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mountopt.plotting.axes import stacked_axes  # noqa: E402


def test_stacked_axes_new_figure_shares_one_x_axis():
    ax = stacked_axes(None, 3, (4, 5))
    assert ax.shape == (3,)
    fig = ax[0].figure
    assert all(a.figure is fig for a in ax)
    assert tuple(fig.get_size_inches()) == (4, 5)
    ax[2].set_xlim(2.0, 7.0)
    assert ax[0].get_xlim() == (2.0, 7.0)           # sharex: one x axis for the stack
    plt.close(fig)


def test_stacked_axes_given_axes_are_drawn_into_flat():
    fig, given = plt.subplots(1, 2)
    before = plt.get_fignums()
    ax = stacked_axes(given, 2, (4, 5))
    assert list(ax) == list(np.ravel(given))
    assert plt.get_fignums() == before              # no new figure
    plt.close(fig)
