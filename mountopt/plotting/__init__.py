"""Drawings of results. Plotting never computes; matplotlib is imported inside each function."""

from mountopt.plotting.draw import (
    plot_before_after,
    plot_convergence,
    plot_frequency_sensitivity,
    plot_frf,
    plot_modes,
    plot_order,
    plot_pareto,
    plot_sweep,
    plot_tornado,
    plot_transmitted_force,
)

__all__ = ["plot_frf", "plot_transmitted_force", "plot_sweep", "plot_pareto", "plot_convergence",
           "plot_order", "plot_modes", "plot_tornado", "plot_frequency_sensitivity",
           "plot_before_after"]
