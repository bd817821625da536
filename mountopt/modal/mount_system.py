"""Mount-system modes: the rigid-body modes of the powertrain on its mounts, frame held.

These are the modes a powertrain-mount engineer tabulates (the usual
"mount-system modes" of an engine on its mounts, here the planar three:
fore-aft, bounce and pitch of the powertrain) and the modes that
:class:`~mountopt.design.constraints.MountSystemModeBounds` keeps inside a
window. They are not modes of the whole vehicle: the frame (sprung mass) is
held, the unsprung masses, the tyres, the suspensions and the swing arm are
left out, the mounts are massless axial springs A·E/h and damping is ignored
(the static model of :mod:`mountopt.physics.statics`). The modes that
:func:`mountopt.modal.solver.modes` reports are those of the full vehicle,
mount internal DOFs and damping included; its labels ``"powertrain x"``,
``"powertrain y"``, ``"powertrain pitch"`` mark the full-vehicle modes whose
kinetic energy sits mostly in the powertrain, and their frequencies differ
from the held-frame ones (the frame and the swing arm move with them).

With ``modulus="storage"`` each mode is consistent with its own frequency,
f_j = eig_j(K(Re E(2π f_j)), M), as in :func:`mode_frequencies`,
which gives the frequencies: the table and the constraint read one function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from mountopt.errors import ParameterError
from mountopt.modal.modal_result import ModeTable
from mountopt.physics.model import PlanarModel
from mountopt.physics.statics import (
    coupling_coefficients,
    elastic_centre,
    powertrain_mass,
    powertrain_stiffness,
)
from mountopt.physics.topology import POWERTRAIN_DOFS, mount_elements
from mountopt.vehicle.parameter_vector import NumericParameters, flatten
from mountopt.vehicle.params import Vehicle

__all__ = ["mode_frequencies", "MOUNT_SYSTEM_LABELS",
           "MountSystemMode", "MountSystemModes", "mount_system_modes"]

MOUNT_SYSTEM_LABELS = {"x_p": "powertrain fore-aft", "y_p": "powertrain bounce",
                       "gamma": "powertrain pitch"}
"""Label of the held-frame mode dominated by each powertrain DOF."""
DECOUPLED_SHARE = 0.9
"""A mode is decoupled when one DOF holds at least this kinetic-energy fraction (MODEL.md 16)."""


def mode_frequencies(model_or_names: Any, p: Any, modulus: str = "static",
                     iterations: int = 60, rtol: float = 1e-12) -> np.ndarray:
    """Mount-system mode frequencies [Hz] (powertrain on its mounts, frame held), ascending.

    Parameters
    ----------
    model_or_names : PlanarModel or sequence of str
        A model (for its parameter names) or the parameter names.
    p : array_like
        Numeric flat parameter vector.
    modulus : {"static", "storage"}
        ``"storage"`` solves f = eig(K(Re E(2πf)), M) by fixed-point iteration
        for each mode.
    """
    names = getattr(model_or_names, "parameter_names", model_or_names)
    P = NumericParameters(names, p)
    M = np.diag(powertrain_mass(P))
    els = [el for name in P.mount_names for el in mount_elements(P, name)]   # once

    def eig(modulus_: str, f: float | None) -> np.ndarray:
        K = np.array(powertrain_stiffness(P, P.mount_names, modulus_, f, elements=els),
                     dtype=float)
        return np.sqrt(np.maximum(scipy.linalg.eigh(K, M, eigvals_only=True), 0.0)) / (2 * np.pi)

    f0 = eig("static", None)
    if modulus == "static":
        return f0
    out = []
    for j in range(3):
        f = f0[j]
        for _ in range(iterations):
            f_new = eig("storage", f)[j]
            if abs(f_new - f) <= rtol * f:
                f = f_new
                break
            f = f_new
        out.append(f)
    return np.array(out)



@dataclass(frozen=True)
class MountSystemMode:
    """One undamped rigid-body mode of the powertrain on its mounts, frame held.

    Attributes
    ----------
    frequency : float
        Natural frequency [Hz].
    label : str
        The powertrain DOF with the largest kinetic-energy share
        (:data:`MOUNT_SYSTEM_LABELS`).
    energy : dict of str to float
        Kinetic-energy share M_ii·φ_i²/φᵀMφ of x_p, y_p and γ, summing to 1.
    shape : numpy.ndarray
        (x_p [m], y_p [m], γ [rad]), scaled so the DOF with the largest
        kinetic energy is 1.
    """

    frequency: float
    label: str
    energy: dict[str, float]
    shape: np.ndarray

    @property
    def dominant_share(self) -> float:
        """The largest kinetic-energy fraction [-] (decoupled: >= 0.9)."""
        return max(self.energy.values())


@dataclass(frozen=True)
class MountSystemModes(ModeTable):
    """The three held-frame powertrain modes, by increasing frequency.

    Attributes
    ----------
    modes : tuple of MountSystemMode
    modulus : {"storage", "static"}
        Mount modulus: Re E at each mode's own frequency, or E0.
    coupling : dict of str to float
        The coupling coefficients c_xy, c_xγ, c_yγ of the static K_p (E0; MODEL.md
        section 16), keys ``"xy"``, ``"xgamma"``, ``"ygamma"``.
    elastic_centre : (float, float)
        (a_e, b_e) = (K_yγ/K_yy, −K_xγ/K_xx) from the powertrain's centre of mass [m].
    """

    modes: tuple[MountSystemMode, ...]
    modulus: str
    coupling: dict[str, float] = field(default_factory=dict)
    elastic_centre: tuple[float, float] = (math.nan, math.nan)

    @property
    def energy_table(self) -> np.ndarray:
        """The modal kinetic-energy distribution (Jeong & Singh 2000): row r = mode r,
        columns x_p, y_p, γ, m_k·ψ_rk²/Σ_l m_l·ψ_rl² (each row sums to 1)."""
        return np.array([[m.energy[d] for d in POWERTRAIN_DOFS] for m in self.modes])

    @property
    def decoupled(self) -> list[bool]:
        """Per mode: its largest kinetic-energy fraction is at least 0.9 (MODEL.md 16)."""
        return [m.dominant_share >= DECOUPLED_SHARE for m in self.modes]

    def table(self) -> str:
        """Plain-text table: frequency, label and kinetic-energy shares; the coupling
        coefficients and the elastic centre of the static K_p (MODEL.md section 16)."""
        E = "Re E(own frequency)" if self.modulus == "storage" else "E0"
        lines = [f"Mount-system modes (powertrain on its mounts, frame held; E = {E})",
                 f"{'#':>3} {'f [Hz]':>10}  {'label':<20}  KE share x_p / y_p / gamma"]
        for k, (m, ok) in enumerate(zip(self.modes, self.decoupled, strict=True), 1):
            shares = " / ".join(f"{100 * m.energy[d]:.0f} %" for d in POWERTRAIN_DOFS)
            mark = "  decoupled" if ok else ""
            lines.append(f"{k:>3} {m.frequency:>10.4g}  {m.label:<20}  {shares}{mark}")
        if self.coupling:
            c = self.coupling
            a, b = self.elastic_centre
            lines.append(f"Coupling (static K_p): c_xy = {c['xy']:+.3f}, c_xgamma = "
                         f"{c['xgamma']:+.3f}, c_ygamma = {c['ygamma']:+.3f}; elastic centre "
                         f"a_e = {1e3 * a:+.1f} mm, b_e = {1e3 * b:+.1f} mm")
        return "\n".join(lines)


def mount_system_modes(vehicle_or_model: Vehicle | PlanarModel, modulus: str = "storage",
                       p: Any = None) -> MountSystemModes:
    """The rigid-body modes of the powertrain on its mounts with the frame held.

    Parameters
    ----------
    vehicle_or_model : Vehicle or PlanarModel
        The vehicle (a model gives its parameter names and, by default, ``p0``).
    modulus : {"storage", "static"}
        Re E at each mode's own frequency (the default of
        :class:`~mountopt.design.constraints.MountSystemModeBounds`), or E0.
    p : array_like, optional
        A flat parameter vector (with a model) instead of its ``p0``.

    Returns
    -------
    MountSystemModes
    """
    if modulus not in ("storage", "static"):
        raise ParameterError(f"modulus must be 'storage' or 'static'; got {modulus!r}.")
    if isinstance(vehicle_or_model, PlanarModel):
        names = vehicle_or_model.parameter_names
        vec = vehicle_or_model.p0 if p is None else p
    elif isinstance(vehicle_or_model, Vehicle):
        if p is not None:
            raise ParameterError("mount_system_modes: p= needs a PlanarModel (for its "
                                 "parameter names); got a Vehicle.")
        names, vec = flatten(vehicle_or_model)
    else:
        raise ParameterError(f"expected a Vehicle or a PlanarModel; got {vehicle_or_model!r}.")
    freqs = mode_frequencies(names, vec, modulus)
    P = NumericParameters(names, vec)
    M = np.array(powertrain_mass(P), dtype=float)
    out = []
    for j, f in enumerate(freqs):
        K = np.array(powertrain_stiffness(P, P.mount_names, modulus,
                                          float(f) if modulus == "storage" else None),
                     dtype=float)
        _, vecs = scipy.linalg.eigh(K, np.diag(M))
        phi = vecs[:, j]
        ke = M * phi**2
        energy = {d: float(e) for d, e in zip(POWERTRAIN_DOFS, ke / ke.sum(), strict=True)}
        top = int(np.argmax(ke))
        out.append(MountSystemMode(frequency=float(f),
                                   label=MOUNT_SYSTEM_LABELS[POWERTRAIN_DOFS[top]],
                                   energy=energy, shape=phi / phi[top]))
    if not all(math.isfinite(m.frequency) for m in out):
        raise ParameterError("mount_system_modes: a mode frequency is not finite (is every "
                             "mount stiffness > 0?).")
    coupling = {k: float(v) for k, v in coupling_coefficients(P, P.mount_names).items()}
    centre = tuple(float(v) for v in elastic_centre(P, P.mount_names))
    return MountSystemModes(modes=tuple(out), modulus=modulus, coupling=coupling,
                            elastic_centre=centre)
