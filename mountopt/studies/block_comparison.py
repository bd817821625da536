"""Pads against bonded blocks: one vehicle's mounts both ways (MODEL.md section 13).

:func:`compare_pads_blocks` evaluates a vehicle with every mount a pad (the paper's
element, E along the axis only) and with every mount a bonded block (compression
and shear from one part), nothing else changed, and tabulates what an NVH engineer
compares: the peak |F_T| and the largest mount force |F_S,i| (the norm of a block's
compression and shear) above 1 kHz per unit vertical powertrain force, the first
compression and shear internal resonances of each mount (both plates held), the
static sag, the mount-system modes and the coupling coefficients (section 16).
``mountopt reproduce --preset blocks`` prints the table and draws the curves.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mountopt.modal.mount_system import mount_system_modes
from mountopt.physics.model import PlanarModel
from mountopt.physics.order_run_up import internal_resonances
from mountopt.physics.statics import static_deflection
from mountopt.vehicle.parameter_vector import NumericParameters
from mountopt.vehicle.params import Vehicle

__all__ = ["BlockComparison", "compare_pads_blocks", "as_pads", "as_blocks"]

HF_BAND = (1000.0, 5000.0)
"""The band above 1 kHz [Hz]."""


def as_pads(vehicle: Vehicle) -> Vehicle:
    """``vehicle`` with every mount the paper's pad (``block=False``)."""
    return dataclasses.replace(vehicle, mounts=tuple(dataclasses.replace(m, block=False)
                                                     for m in vehicle.mounts))


def as_blocks(vehicle: Vehicle) -> Vehicle:
    """``vehicle`` with every mount a bonded block (``block=True``)."""
    return dataclasses.replace(vehicle, mounts=tuple(dataclasses.replace(m, block=True)
                                                     for m in vehicle.mounts))


@dataclass
class BlockComparison:
    """The numbers of :func:`compare_pads_blocks`, per variant ``"pads"`` and ``"blocks"``.

    Attributes
    ----------
    frequency : numpy.ndarray
        The frequency grid of the curves [Hz].
    force, mount_force : dict of str to numpy.ndarray
        |F_T| and max_i |F_S,i| per unit vertical powertrain force [N/N].
    peak_force, peak_mount_force : dict of str to (float, float)
        Their peaks above 1 kHz: (value [N/N], frequency [Hz]).
    resonances : dict of str to dict
        First clamped internal resonance of each mount element [Hz]
        (``"<mount>"`` compression or axial, ``"<mount>.shear"``).
    sag : dict of str to float
        Static sag of the powertrain's centre of mass [m].
    modes : dict of str to MountSystemModes
        The held-frame powertrain modes (storage modulus) with the coupling coefficients.
    """

    frequency: np.ndarray
    force: dict[str, np.ndarray] = field(default_factory=dict)
    mount_force: dict[str, np.ndarray] = field(default_factory=dict)
    peak_force: dict[str, tuple[float, float]] = field(default_factory=dict)
    peak_mount_force: dict[str, tuple[float, float]] = field(default_factory=dict)
    resonances: dict[str, dict[str, float]] = field(default_factory=dict)
    sag: dict[str, float] = field(default_factory=dict)
    modes: dict[str, Any] = field(default_factory=dict)

    def table(self) -> str:
        """Plain-text table, pads against blocks."""
        v = ("pads", "blocks")
        lines = ["Pads against bonded blocks (MODEL.md section 13), per unit vertical "
                 "powertrain force", "-" * 88, f"{'':<56}{'pads':>16}{'blocks':>16}"]

        def row(label: str, vals: list[str]) -> None:
            lines.append(f"{label:<56}{vals[0]:>16}{vals[1]:>16}")

        row("peak |F_T| 1-5 kHz [N/N] (at Hz)",
            [f"{self.peak_force[k][0]:.3g} ({self.peak_force[k][1]:.0f})" for k in v])
        row("peak max |F_S,i| 1-5 kHz [N/N] (at Hz)",
            [f"{self.peak_mount_force[k][0]:.3g} ({self.peak_mount_force[k][1]:.0f})"
             for k in v])
        row("static sag [mm]", [f"{1e3 * self.sag[k]:.2f}" for k in v])
        for i in range(3):
            row(f"mount-system mode {i + 1} [Hz] ({self.modes['pads'][i].label})",
                [f"{self.modes[k][i].frequency:.2f}" for k in v])
        for c in ("xy", "xgamma", "ygamma"):
            row(f"coupling c_{c}", [f"{self.modes[k].coupling[c]:+.3f}" for k in v])
        names = sorted({n for k in v for n in self.resonances[k]},
                       key=lambda n: (n.endswith(".shear"), n))
        for n in names:
            part = "shear" if n.endswith(".shear") else "axial/compression"
            row(f"1st internal resonance [Hz] {n.removesuffix('.shear')} {part}",
                [f"{self.resonances[k][n]:.0f}" if n in self.resonances[k] else "-"
                 for k in v])
        return "\n".join(lines)


def compare_pads_blocks(vehicle: Vehicle, n_elements: int = 80, n_freq: int = 1500,
                        jit: bool = False) -> BlockComparison:
    """Evaluate ``vehicle``'s mounts as pads and as bonded blocks (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        Either variant; the other is made by switching ``block`` on every mount.
    n_elements : int
        N of the chain mounts.
    n_freq : int
        Frequencies of the curves, linear over 0.2-5 kHz.
    jit : bool
        Compile the models with gcc.
    """
    f = np.linspace(200.0, HF_BAND[1], int(n_freq))
    sel = f >= HF_BAND[0]
    out = BlockComparison(frequency=f)
    for key, veh in (("pads", as_pads(vehicle)), ("blocks", as_blocks(vehicle))):
        model = PlanarModel(veh, "chain", n_elements, jit=jit)
        fr = model.frequency_response(f, 20.0, "powertrain_fy")
        out.force[key] = fr.transmitted_force_norm
        out.mount_force[key] = np.max(np.stack(list(fr.mount_force_norm().values())), axis=0)
        for store, y in ((out.peak_force, out.force[key]),
                         (out.peak_mount_force, out.mount_force[key])):
            i = int(np.argmax(np.where(sel, y, -np.inf)))
            store[key] = (float(y[i]), float(f[i]))
        res = internal_resonances(model, model.p0, f_max=2e4, n_modes=1)
        out.resonances[key] = {n: r[0] for n, r in res.items() if r}
        P = NumericParameters(model.parameter_names, model.p0)
        out.sag[key] = -float(static_deflection(P, P.mount_names)[1])
        out.modes[key] = mount_system_modes(model, "storage")
    return out
