"""Drawings of a motor run-up: Campbell diagram, order cuts, overall level.

Each function takes an :class:`~mountopt.physics.order_response.OrderResponse`
(duck-typed: ``rpm``, ``orders``, ``frequency``, ``road_speed``, ``level()``,
``overall_level()``, ``resonances``, ``motor``) and ``ax=None``, and returns the Axes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_campbell", "plot_order_cut", "plot_overall"]

_LABEL = {"mount": "largest mount force |F_S,i|", "net": "net force |F_T|",
          "moment": "net moment |M_T|"}


def _unit(quantity: str) -> str:
    return "N m" if quantity == "moment" else "N"


def _db(x: np.ndarray) -> np.ndarray:
    return 20 * np.log10(np.maximum(np.asarray(x, dtype=float), 1e-12))


def _axes(ax: Any) -> Any:
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(7, 4.5))
    return ax


def _finish(ax: Any, ylabel: str, motor: Any) -> Any:
    """Labels, grid, legend and a second x axis on top in road speed [m/s] (V = Ω·r_w/i)."""
    ax.set_xlabel("motor speed [rpm]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    tie = motor.rolling_radius / motor.reduction * 2 * np.pi / 60    # V per rpm (any axis
    sec = ax.secondary_xaxis("top", functions=(lambda n: n * tie,    # value, unchecked)
                                               lambda V: V / tie))
    sec.set_xlabel("road speed [m/s]")
    return ax


def plot_campbell(res: Any, quantity: str = "mount", ax: Any = None,
                  band: Any = (1000.0, 5000.0), **kwargs: Any) -> Any:
    """Campbell diagram: motor speed [rpm] against frequency [Hz], colour the level in dB.

    The order lines f = k·n/60 are drawn, coloured by |quantity| in dB re 1 N
    (N m for ``"moment"``); the band is shaded and the mounts' internal
    resonances are dashed vertical lines.
    """
    ax = _axes(ax)
    L = _db(res.level(quantity))
    f_top = float(np.max(res.frequency)) * 1.05
    lo, hi = band
    ax.axvspan(lo, hi, color="0.92", zorder=0, label=f"{lo / 1e3:g}-{hi / 1e3:g} kHz band")
    seen = set()
    for fr in res.resonances.values():
        for j, f in enumerate(fr):
            if f > f_top or round(f, 3) in seen:
                continue
            seen.add(round(f, 3))
            ax.axvline(f, color="0.4", ls="--", lw=0.8,
                       label="mount internal resonance" if not j and len(seen) == 1 else None)
    n = res.rpm
    for i, k in enumerate(res.orders):
        ax.plot(res.frequency[i], n, color="0.6", lw=0.6, zorder=1)
        ax.annotate(f"{k:g}", (res.frequency[i, -1], n[-1]), fontsize=7, ha="left",
                    va="bottom")
    fk = res.frequency.ravel()
    nk = np.tile(n, len(res.orders))
    sc = ax.scatter(fk, nk, c=L.ravel(), s=kwargs.pop("s", 14), cmap=kwargs.pop("cmap",
                                                                                 "viridis"),
                    zorder=2, **kwargs)
    ax.figure.colorbar(sc, ax=ax, label=f"{_LABEL.get(quantity, quantity)} "
                                        f"[dB re 1 {_unit(quantity)}]")
    ax.set_xscale("log")
    ax.set_xlim(max(1.0, float(np.min(res.frequency)) * 0.8), f_top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("motor speed [rpm]")
    ax.set_title("Campbell diagram of the motor orders")
    ax.legend(loc="lower right", fontsize=8)
    return ax


def plot_order_cut(res: Any, orders: Any, quantity: str = "mount", ax: Any = None,
                   **kwargs: Any) -> Any:
    """|quantity| of the given orders against motor speed, in dB, road speed on top."""
    ax = _axes(ax)
    L = _db(res.level(quantity))
    for k in orders:
        i = int(np.flatnonzero(res.orders == float(k))[0])
        ax.plot(res.rpm, L[i], label=f"order {k:g}", **kwargs)
    return _finish(ax, f"{_LABEL.get(quantity, quantity)} [dB re 1 {_unit(quantity)}]",
                   res.motor)


def plot_overall(res: Any, quantity: str = "mount", ax: Any = None, **kwargs: Any) -> Any:
    """The overall level (power sum over the orders) against motor speed, in dB."""
    ax = _axes(ax)
    ax.plot(res.rpm, _db(res.overall_level(quantity)), label="overall (power sum)", **kwargs)
    return _finish(ax, f"overall {_LABEL.get(quantity, quantity)} [dB re 1 {_unit(quantity)}]",
                   res.motor)
