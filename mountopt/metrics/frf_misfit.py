"""The misfit between measured and modelled FRFs, as a metric (MODEL.md section 15).

:class:`FRFMisfit` is half the weighted sum of squares of the log residuals of
measured frequency response functions,

    J = ½ Σ_channels Σ_k w_k·[(ln|H_model| − ln|H_meas|)² + arg(H_model/H_meas)²],

the log-magnitude (a relative error) and the phase [rad] weighted alike, w_k
the frequency weight of :func:`mountopt.physics.uff_export.frequency_weights`
(each decade of a grid counts alike) times the coherence where measured.
Minimised over assumed parameters by :func:`mountopt.design.solve.solve`, it
updates the model to the measurement (:func:`mountopt.studies.model_update.update_model`).

A channel is one output of the model by its channel name (a DOF,
``F_Tx``/``F_Ty``, ``<mount>.P``/``<mount>.S``/``<mount>.force``, a block's
``<mount>.shear_force``; :mod:`mountopt.physics.uff_export`), as a
displacement, an acceleration (−ω² times it) or a force, per unit of one
excitation of the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import DESIGN_SPEED, GraphContext, Metric
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.physics.model import EXCITATIONS, PlanarModel
from mountopt.physics.topology import DOFS
from mountopt.physics.uff_export import frequency_weights, log_residuals
from mountopt.vehicle.validation import SPEED_RANGE, check_range

__all__ = ["FRFMisfit", "output_rows"]


def output_rows(model: PlanarModel, name: str) -> tuple[str, str, int, bool]:
    """(re output, im output, row, is a motion) of channel ``name`` in ``model.frf_1``."""
    if name in DOFS:
        return "X_re", "X_im", DOFS.index(name), True
    if name in ("F_Tx", "F_Ty"):
        return "FT_re", "FT_im", 0 if name == "F_Tx" else 1, False
    mount, _, end = name.rpartition(".")
    mounts = list(model.mounts)
    if mount in mounts and end in ("P", "S", "force"):
        pre = {"P": "qP", "S": "qS", "force": "FS"}[end]
        return f"{pre}_re", f"{pre}_im", mounts.index(mount), end != "force"
    blocks = list(getattr(model, "blocks", ()))
    if mount in blocks and end == "shear_force":
        return "Fsh_re", "Fsh_im", blocks.index(mount), False
    raise ParameterError(f"channel {name!r} is no output of the model: the names are the DOFs "
                         f"{list(DOFS)}, 'F_Tx', 'F_Ty', '<mount>.P', '<mount>.S', "
                         f"'<mount>.force' of the mounts {mounts}"
                         + (f" and '<block>.shear_force' of {blocks}" if blocks else "") + ".")


@dataclass(frozen=True, eq=False)
class FRFMisfit(Metric):
    """Weighted least-squares misfit of measured FRFs (module docstring).

    Parameters
    ----------
    measured : MeasuredFRF
        The measured channels (quantity displacement, acceleration or force,
        per unit of an excitation of the model).
    speed : float
        Forward speed V [m/s] of the model (enters only a road excitation).
    weight : {"coherence", "none"}
        Multiply the frequency weights by each channel's coherence where given.
    name : str
    """

    measured: MeasuredFRF
    speed: float = DESIGN_SPEED
    weight: str = "coherence"
    name: str = "frf_misfit"
    unit: str = ""
    weights: dict[str, np.ndarray] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.measured, MeasuredFRF):
            raise ParameterError(f"FRFMisfit: measured must be a MeasuredFRF; got "
                                 f"{type(self.measured).__name__}.")
        object.__setattr__(self, "speed", check_range("FRFMisfit: speed", self.speed,
                                                      SPEED_RANGE))
        if self.weight not in ("coherence", "none"):
            raise ParameterError(f"FRFMisfit: weight must be 'coherence' or 'none'; got "
                                 f"{self.weight!r}.")
        if not self.measured.channels:
            raise ParameterError("FRFMisfit: the measurement holds no channel.")
        wf = frequency_weights(self.measured.frequency)
        for c in self.measured.channels:
            if c.excitation not in EXCITATIONS:
                raise ParameterError(f"FRFMisfit: channel {c.label!r} is per unit of "
                                     f"{c.excitation!r}, not an excitation of the model "
                                     f"{EXCITATIONS}.")
            if c.quantity not in ("displacement", "acceleration", "force"):
                raise ParameterError(f"FRFMisfit: channel {c.label!r} is a {c.quantity}; the "
                                     "model gives displacements, accelerations and forces.")
            coh = c.coherence if (self.weight == "coherence" and c.coherence is not None) \
                else 1.0
            self.weights[c.label] = wf * coh

    @property
    def n_residuals(self) -> int:
        """Residuals: two (log-magnitude, phase) per channel and frequency."""
        return 2 * len(self.measured.channels) * self.measured.frequency.size

    def residuals(self, ctx: GraphContext) -> ca.MX:
        """The weighted residuals sqrt(w)·(r_mag, r_phase) of every channel (a column)."""
        f = self.measured.frequency
        w2 = (2 * math.pi * f) ** 2
        V = ctx.speed(self.speed)
        out = []
        for k, c in enumerate(self.measured.channels):
            o = ctx.response(f, V, c.excitation)
            re_k, im_k, row, motion = output_rows(ctx.model, c.name)
            if motion == (c.quantity == "force"):
                raise ParameterError(f"FRFMisfit: channel {c.label!r}: {c.name!r} is "
                                     f"{'a motion' if motion else 'a force'}, not a "
                                     f"{c.quantity}.")
            re, im = o[re_k][row, :].T, o[im_k][row, :].T
            if c.quantity == "acceleration":
                re, im = -ca.DM(w2) * re, -ca.DM(w2) * im
            # the measurement is an NLP parameter, not a constant of the graph: one built
            # (and compiled) NLP serves every data set of the same channels and grid
            d = np.asarray(c.values)
            q = ctx.parameter(ctx.scoped_name(f"measured.{k}"),
                              np.concatenate([d.real, d.imag, np.log(np.abs(d)),
                                              np.sqrt(self.weights[c.label])]))
            n = d.size
            dre, dim, lnd, sw = q[:n], q[n:2 * n], q[2 * n:3 * n], q[3 * n:]
            r_mag = 0.5 * ca.log(re ** 2 + im ** 2) - lnd
            r_ph = ca.atan2(im * dre - re * dim, re * dre + im * dim)
            out += [sw * r_mag, sw * r_ph]
        return ca.vertcat(*out)

    def symbolic(self, ctx: GraphContext) -> Any:
        r = self.residuals(ctx)
        return 0.5 * ca.dot(r, r)

    def numeric_residuals(self, model: PlanarModel, p: np.ndarray) -> np.ndarray:
        """:meth:`residuals` numerically, through the model's frequency responses."""
        f = self.measured.frequency
        by_exc: dict[str, Any] = {}
        out = []
        for c in self.measured.channels:
            if c.excitation not in by_exc:
                by_exc[c.excitation] = model.frequency_response(f, self.speed, c.excitation,
                                                                params=p)
            rm, rp = log_residuals(by_exc[c.excitation].channel(c.name, c.quantity), c.values)
            sw = np.sqrt(self.weights[c.label])
            out += [sw * rm, sw * rp]
        return np.concatenate(out)

    def numeric(self, model: PlanarModel, p: np.ndarray) -> float:
        r = self.numeric_residuals(model, p)
        return self.finite(0.5 * float(r @ r), model, p)

    def per_channel(self, model: PlanarModel, p: np.ndarray) -> dict[str, float]:
        """RMS misfit per channel label (as :meth:`FrequencyResponse.compare` gives it)."""
        r = self.numeric_residuals(model, p)
        n = self.measured.frequency.size
        out = {}
        for k, c in enumerate(self.measured.channels):
            w = self.weights[c.label]
            seg = r[2 * k * n: 2 * (k + 1) * n]
            out[c.label] = float(np.sqrt(np.sum(seg ** 2) / np.sum(w)))
        return out

    def at_speed(self, speed: float) -> FRFMisfit:
        return FRFMisfit(self.measured, speed=float(speed), weight=self.weight, name=self.name)
