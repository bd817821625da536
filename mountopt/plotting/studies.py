"""Drawings of studies: sweeps (lines, contours, carpets) and Pareto fronts."""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.plotting.axes import axes, log_axis

__all__ = ["plot_sweep", "plot_pareto"]


def plot_sweep(result: Any, column: str | None = None, kind: str = "auto", ax: Any = None,
               x: str | None = None, y: str | None = None, levels: int = 15,
               **kwargs: Any) -> Any:
    """Draw a :class:`~mountopt.studies.sweep.SweepResult`.

    Parameters
    ----------
    result : SweepResult
    column : str, optional
        The value to draw (default the first value column).
    kind : {"auto", "line", "lines", "contour", "carpet"}
        ``line``: the column against the one axis (failed points marked ×);
        ``lines``: a two-axis sweep as one line per value of the second axis;
        ``contour``: filled contours over the two axes (failed points ×);
        ``carpet``: two columns ``x`` and ``y`` against each other, with the
        lines of constant first and of constant second axis (the design grid
        mapped into the plane of the two metrics). ``auto``: line for one
        axis, contour for two.
    ax : matplotlib Axes, optional
    x, y : str
        The columns of a carpet plot.
    levels : int
        Contour levels.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = axes(ax)
    names = list(result.axes)
    if kind == "auto":
        kind = "line" if len(names) == 1 else "contour"
    if kind == "carpet":
        if x is None or y is None or len(names) != 2:
            raise ValueError("plot_sweep: a carpet plot needs a two-axis sweep and the two "
                             "columns x= and y=.")
        X, Y = result.values(x), result.values(y)
        a0, a1 = (result.axes[n] for n in names)
        for i, v in enumerate(a0):
            ax.plot(X[i], Y[i], "-", color="C0", lw=1)
            ax.annotate(f"{v:.3g}", (X[i, -1], Y[i, -1]), fontsize=7, color="C0")
        for j, v in enumerate(a1):
            ax.plot(X[:, j], Y[:, j], "-", color="C1", lw=1)
            ax.annotate(f"{v:.3g}", (X[-1, j], Y[-1, j]), fontsize=7, color="C1")
        ax.plot([], [], color="C0", label=f"constant {names[0]}")
        ax.plot([], [], color="C1", label=f"constant {names[1]}")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        return ax
    column = column or result.columns[0]
    Z = result.values(column)
    ok = result.success
    if kind == "line":
        if len(names) != 1:
            raise ValueError("plot_sweep: kind='line' needs a one-axis sweep; use 'lines' or "
                             "'contour'.")
        a = result.axes[names[0]]
        ax.plot(a, Z, "o-", **kwargs)
        if (~ok).any():
            ax.plot(a[~ok], np.full((~ok).sum(), np.nanmin(Z) if np.isfinite(Z).any() else 0),
                    "x", color="C3", label="failed")
            ax.legend()
        ax.set_xlabel(names[0])
        if log_axis(a):
            ax.set_xscale("log")
    elif kind == "lines":
        a0, a1 = (result.axes[n] for n in names)
        for j, v in enumerate(a1):
            ax.plot(a0, Z[:, j], "o-", ms=3, label=f"{names[1]} = {v:.4g}", **kwargs)
        ax.set_xlabel(names[0])
        ax.legend(fontsize=8)
        if log_axis(a0):
            ax.set_xscale("log")
    elif kind == "contour":
        if len(names) != 2:
            raise ValueError("plot_sweep: kind='contour' needs a two-axis sweep.")
        a0, a1 = (result.axes[n] for n in names)
        A1, A0 = np.meshgrid(a1, a0)
        cs = ax.contourf(A1, A0, np.ma.masked_invalid(Z), levels=levels, **kwargs)
        ax.figure.colorbar(cs, ax=ax, label=column)
        if (~ok).any():
            ax.plot(A1[~ok], A0[~ok], "x", color="k", label="failed")
            ax.legend()
        ax.set_xlabel(names[1])
        ax.set_ylabel(names[0])
        for setter, a in ((ax.set_xscale, a1), (ax.set_yscale, a0)):
            if log_axis(a):
                setter("log")
        return ax
    else:
        raise ValueError(f"plot_sweep: kind must be auto, line, lines, contour or carpet; "
                         f"got {kind!r}.")
    ax.set_ylabel(column)
    ax.grid(True, which="both", alpha=0.3)
    return ax


def plot_pareto(front: Any, ax: Any = None, annotate: bool = True, **kwargs: Any) -> Any:
    """Draw a :class:`~mountopt.studies.pareto.ParetoFront`: the constrained metric against the
    objective, the baseline design, failed points and dominated points marked."""
    ax = axes(ax)
    f = front.frame
    ok = f["success"].to_numpy(bool)
    dom = f["dominated"].to_numpy(bool) if "dominated" in f else np.zeros(len(f), bool)
    xs, ys = f[front.constraint_metric].to_numpy(float), f["objective"].to_numpy(float)
    good = ok & ~dom
    order = np.argsort(xs[good])
    ax.plot(xs[good][order], ys[good][order], "o-", color="C3", label="Pareto optima",
            **kwargs)
    if (ok & dom).any():
        ax.plot(xs[ok & dom], ys[ok & dom], "o", mfc="none", color="C7",
                label="dominated (not on the front)")
    if annotate:
        for i in np.flatnonzero(ok):
            ax.annotate(str(i), (xs[i], ys[i]), textcoords="offset points", xytext=(4, 4),
                        fontsize=7)
    if front.baseline is not None:
        ax.plot(*front.baseline, "ks", label="baseline design")
    if (~ok).any():
        lim = f["limit_value"].to_numpy(float)[~ok]
        ax.plot(lim, np.full(lim.size, np.nanmax(ys) if np.isfinite(ys).any() else 1.0), "x",
                color="k", label="failed (at its limit)")
    if log_axis(xs[ok]) or front.log_x:
        ax.set_xscale("log")
    ax.set_xlabel(front.constraint_label)
    ax.set_ylabel(front.objective_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax
