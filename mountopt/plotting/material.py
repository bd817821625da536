"""Drawings of a material fit: the master curve and the WLF shift factors; a mount's
measured and fitted blocked transfer stiffness."""

from __future__ import annotations

from typing import Any

import numpy as np

from mountopt.plotting.axes import stacked_axes

__all__ = ["plot_material_fit", "plot_modulus_curves", "plot_force_by_temperature",
           "plot_mount_fit"]


def plot_material_fit(fit: Any, ax: Any = None, quantity: str = "moduli") -> Any:
    """Master curve against reduced frequency a_T·f, and a_T against temperature.

    Parameters
    ----------
    fit : MaterialFit
        Anything with ``to_frame()`` (columns of :meth:`MaterialFit.to_frame`)
        and ``shift_factor(temperature_c)``.
    ax : pair of matplotlib Axes, optional
        (master curve, shift factors); default a new figure with both.
    quantity : {"moduli", "magnitude"}
        E′ and E″, or |E| and the loss factor E″/E′.

    Returns
    -------
    numpy.ndarray of two Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [2, 1]})
    ax = np.asarray(ax).ravel()
    d = fit.to_frame().sort_values("reduced_frequency_hz")
    temps = np.unique(d["temperature_c"])
    colours = plt.cm.coolwarm(np.linspace(0, 1, temps.size))
    if quantity == "magnitude":
        first = np.hypot(d["storage_pa"], d["loss_pa"])
        second = d["loss_pa"] / d["storage_pa"]
        m1 = np.hypot(d["model_storage_pa"], d["model_loss_pa"])
        m2 = d["model_loss_pa"] / d["model_storage_pa"]
        names = ("|E|", "loss factor")
    else:
        first, second = d["storage_pa"], d["loss_pa"]
        m1, m2 = d["model_storage_pa"], d["model_loss_pa"]
        names = ("E′", "E″")
    for T, c in zip(temps, colours):
        sel = d["temperature_c"].to_numpy() == T
        fr = d["reduced_frequency_hz"].to_numpy()[sel]
        ax[0].loglog(fr, np.asarray(first)[sel], "o", ms=3, color=c, label=f"{T:g} °C")
        ax[0].loglog(fr, np.asarray(second)[sel], "s", ms=3, color=c, mfc="none")
    fr = d["reduced_frequency_hz"].to_numpy()
    ax[0].loglog(fr, m1, "k-", lw=1, label=f"fit {names[0]}")
    ax[0].loglog(fr, m2, "k--", lw=1, label=f"fit {names[1]} (open marks)")
    ax[0].set_xlabel("reduced frequency a_T·f [Hz]")
    ax[0].set_ylabel("modulus [Pa]" if quantity != "magnitude" else "|E| [Pa], loss factor [-]")
    law = getattr(getattr(fit, "material", None), "law", "")
    ax[0].set_title(f"master curve, {law}")
    ax[0].grid(True, which="both", alpha=0.3)
    ax[0].legend(fontsize=7)
    Tg = np.linspace(temps.min(), temps.max(), 100)
    ax[1].semilogy(Tg, fit.shift_factor(Tg), "k-", lw=1, label="fitted WLF")
    ax[1].semilogy(temps, fit.shift_factor(temps), "o", color="C3")
    ax[1].set_xlabel("temperature [°C]")
    ax[1].set_ylabel("shift factor a_T [-]")
    ax[1].grid(True, which="both", alpha=0.3)
    return ax


def plot_modulus_curves(f_hz: Any, curves: dict[str, Any], ax: Any = None,
                        what: str = "storage") -> Any:
    """Curves of a complex modulus over frequency, one per label (E′, E″ or |E|).

    Parameters
    ----------
    f_hz : array
        Frequencies [Hz].
    curves : dict of str to complex array
        E(f) [Pa] per label.
    what : {"storage", "loss", "magnitude", "loss_factor"}
    """
    from mountopt.plotting.axes import axes

    ax = axes(ax)
    for lab, E in curves.items():
        E = np.asarray(E)
        y = {"storage": E.real, "loss": E.imag, "magnitude": np.abs(E),
             "loss_factor": E.imag / E.real}[what]
        ax.loglog(f_hz, y, label=lab)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel({"storage": "E′ [Pa]", "loss": "E″ [Pa]", "magnitude": "|E| [Pa]",
                   "loss_factor": "loss factor [-]"}[what])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_force_by_temperature(f_hz: Any, curves: dict[float, Any], ax: Any = None,
                              unit: str = "N/N") -> Any:
    """|F_T|(f) at several temperatures, cold in blue to hot in red.

    Parameters
    ----------
    f_hz : array
        Frequencies [Hz].
    curves : dict of float to array
        |F_T| per temperature [°C].
    unit : str
        Unit of |F_T| for the axis label (per unit input).
    """
    import matplotlib.pyplot as plt

    from mountopt.plotting.axes import axes

    ax = axes(ax)
    temps = sorted(curves)
    colours = plt.cm.coolwarm(np.linspace(0, 1, len(temps)))
    for T, c in zip(temps, colours):
        ax.semilogy(f_hz, curves[T], color=c, label=f"{T:g} °C")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"|F_T| [{unit}]")
    ax.set_title("Transmitted force above 1 kHz at mount temperatures")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_mount_fit(fit: Any, ax: Any = None) -> Any:
    """|k_21| and its phase over frequency: the measurement, the fit, the resonances marked.

    Parameters
    ----------
    fit : MountFit
        Anything with ``frequency``, ``measured``, ``model_stiffness(f)`` and
        ``resonances()``.
    ax : pair of matplotlib Axes, optional
        (magnitude, phase); default a new figure with both.

    Returns
    -------
    numpy.ndarray of two Axes
    """
    ax = stacked_axes(ax, 2, (8, 6))
    f = fit.frequency
    fine = np.geomspace(f[0], f[-1], 2000)
    k = fit.model_stiffness(fine)
    ax[0].loglog(f, np.abs(fit.measured), ".", ms=3, label="measured")
    ax[0].loglog(fine, np.abs(k), "-", label=f"fit ({fit.representation})")
    ax[1].semilogx(f, np.degrees(np.angle(fit.measured)), ".", ms=3, label="measured")
    ax[1].semilogx(fine, np.degrees(np.angle(k)), "-", label="fit")
    for i, fr in enumerate(fit.resonances()):
        for a in ax:
            a.axvline(fr, color="grey", ls=":", lw=1,
                      label="internal resonance" if (i == 0 and a is ax[0]) else None)
    ax[0].set_ylabel("|k_21| [N/m]")
    ax[1].set_ylabel("phase of k_21 [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    ax[0].legend()
    return ax
