"""Matplotlib drawings of results. Imported lazily; never computes a response.

Every drawing of the package lives here: frequency responses, sweeps and
Pareto fronts, the N-convergence studies (:mod:`mountopt.analysis.convergence`), the modes
(:mod:`mountopt.modes.solver`), sensitivities (:mod:`mountopt.analysis.sensitivity`,
:mod:`mountopt.design.optimum`) and the before/after curves of a design solve
(:mod:`mountopt.design.result`). The result classes' ``.plot()`` methods delegate
here. Only numpy is imported at module level; matplotlib inside the functions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from mountopt.analysis.convergence import ConvergenceResult, OrderResult
    from mountopt.modes.solver import ModalResult

__all__ = ["plot_frf", "plot_transmitted_force", "plot_sweep", "plot_pareto",
           "plot_convergence", "plot_order", "plot_modes", "plot_tornado",
           "plot_frequency_sensitivity", "plot_before_after"]

_LABEL = {"y": "sprung bounce y", "theta": "sprung pitch θ", "y_f": "front hop y_f",
          "x_r": "rear axle x_r", "y_r": "rear hop y_r", "x_p": "powertrain x_p",
          "y_p": "powertrain y_p", "gamma": "powertrain pitch γ"}


def _axes(ax: Any, figsize: tuple[float, float] | None = (7, 4.5)) -> Any:
    """``ax``, or the Axes of a new figure (``figsize`` None: matplotlib's default)."""
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=figsize)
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


def _log_axis(v: np.ndarray) -> bool:
    """Log scale for a positive axis spanning more than a decade."""
    v = np.asarray(v, dtype=float)
    return bool(v.size > 1 and np.all(v > 0) and v.max() / v.min() > 10)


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
    ax = _axes(ax)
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
        if _log_axis(a):
            ax.set_xscale("log")
    elif kind == "lines":
        a0, a1 = (result.axes[n] for n in names)
        for j, v in enumerate(a1):
            ax.plot(a0, Z[:, j], "o-", ms=3, label=f"{names[1]} = {v:.4g}", **kwargs)
        ax.set_xlabel(names[0])
        ax.legend(fontsize=8)
        if _log_axis(a0):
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
            if _log_axis(a):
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
    ax = _axes(ax)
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
    if _log_axis(xs[ok]) or front.log_x:
        ax.set_xscale("log")
    ax.set_xlabel(front.constraint_label)
    ax.set_ylabel(front.objective_label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


# --------------------------------------------------------------------------- studies


def plot_convergence(result: ConvergenceResult, ax: Any = None) -> Any:
    """Plot change and error against the rod over N (log-log), with the criterion.

    Parameters
    ----------
    result : ConvergenceResult
        From :func:`mountopt.analysis.convergence.convergence`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure if None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, figsize=None)
    n = result.n
    ok = np.isfinite(result.change)
    ax.loglog(n[ok], 100 * result.change[ok], "o-", label="change from previous N")
    if np.isfinite(result.error).any():
        ax.loglog(n, 100 * result.error, "s-", label="error vs rod (exact)")
    ax.axhline(100 * result.criterion, color="k", ls="--", lw=1, label="criterion")
    if result.n_converged is not None:
        ax.axvline(result.n_converged, color="C2", ls=":", lw=1,
                   label=f"accepted N = {result.n_converged}")
    ax.set_xlabel("number of chain masses N per mount")
    ax.set_ylabel(f"|F_T| deviation, {result.metric} [%]")
    ax.set_title(f"{result.excitation}, {result.band[0]:g}-{result.band[1]:g} Hz")
    ax.legend()
    return ax


def plot_order(result: OrderResult, ax: Any = None) -> Any:
    """Plot the chain's error against the rod over N (log-log), with slopes 1 and 2.

    Parameters
    ----------
    result : OrderResult
        From :func:`mountopt.analysis.convergence.convergence_order`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure if None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, figsize=None)
    n = result.n.astype(float)
    e = 100 * result.error
    ax.loglog(n, e, "o-", label=f"chain vs rod (p = {result.order:.2f})")
    for p, ls in ((1, ":"), (2, "--")):
        ax.loglog(n, e[0] * (n / n[0]) ** (-p), "k" + ls, lw=1, label=f"N^-{p}")
    ax.set_xlabel("number of chain masses N per mount")
    ax.set_ylabel(f"|F_T| error vs rod, {result.metric} [%]")
    ax.legend()
    return ax


# --------------------------------------------------------------------------- modes


def plot_modes(result: ModalResult, ax: Any = None) -> Any:
    """Damping ratio against natural frequency (log axis), each mode labelled.

    Parameters
    ----------
    result : ModalResult
        From :func:`mountopt.modes.solver.modes`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure if None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax, figsize=None)
    f, z = result.frequencies, result.damping_ratios
    internal = np.array([m.label.startswith("mount internal") for m in result.modes],
                        dtype=bool)
    ax.semilogx(f[~internal], z[~internal], "o", label="rigid-body modes")
    if internal.any():
        ax.semilogx(f[internal], z[internal], "s", label="mount internal modes")
    done: list[tuple[str, float]] = []
    for m in result.modes:
        text = m.label
        if m.label.startswith("mount internal"):     # clusters of near-equal internal modes
            text = " ".join(m.label.split()[:3])
            k = sum(1 for o in result.modes if o.label.startswith(text + " ")
                    and abs(o.frequency / m.frequency - 1) < 0.01)
            text += f" (x{k})" if k > 1 else ""
        if any(t == text and abs(f / m.frequency - 1) < 0.01 for t, f in done):
            continue
        done.append((text, m.frequency))
        ax.annotate(text, (m.frequency, m.damping_ratio), fontsize=7, rotation=30,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("natural frequency |λ|/2π [Hz]")
    ax.set_ylabel("damping ratio ζ [-]")
    ax.legend()
    return ax


# --------------------------------------------------------------------------- sensitivities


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
    ax = _axes(ax, figsize=(6.0, 0.35 * n + 1.2))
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
    from mountopt.vehicle.params import ParameterError

    f = np.asarray(f_hz, dtype=float).ravel()
    S = np.asarray(sensitivity, dtype=float)
    if S.shape != (f.size, len(names)):
        raise ParameterError(f"sensitivity must have shape (n_f, n_params) = "
                             f"({f.size}, {len(names)}); got {S.shape}.")
    ax = _axes(ax, figsize=None)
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


# --------------------------------------------------------------------------- design solves


Curve = tuple[np.ndarray, np.ndarray, str, str]
"""(frequency [Hz], values, y label, x scale) of one metric curve (``Metric.curve``)."""


def plot_before_after(curves: Sequence[tuple[str, Curve, Curve]], axes: Any = None,
                      success: bool = True) -> Any:
    """Overlay before/after curves, one Axes per metric (log y).

    Draws what :meth:`mountopt.design.result.OptimizationResult.plot` computed.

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
