"""The flat, named parameter vector of a vehicle: names, flatten/unflatten, views by name.

The numeric fields of a :class:`~mountopt.vehicle.params.Vehicle` are exposed as one
flat vector (:func:`flatten`), the vector the CasADi graph of
:class:`mountopt.physics.model.PlanarModel` is a function of, so any field can become
a design variable without rebuilding the graph. Names are dotted paths:
``"k_f"``, ``"mounts.front_vertical.D"``,
``"mounts.front_vertical.material.E0"``,
``"mounts.front_vertical.on_powertrain.x"``; :func:`match_paths` resolves ``*``
wildcards against them. :class:`ParameterView` reads such a vector by name, whether
it holds floats or CasADi symbols.

This module works on the dataclasses of :mod:`mountopt.vehicle.params` through their
fields only, and that module imports from this one (:data:`VEHICLE_SCALARS`).
"""

from __future__ import annotations

import dataclasses
import difflib
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mountopt.vehicle.validation import check_parameter, check_parameters

if TYPE_CHECKING:
    from mountopt.vehicle.params import Mount, Vehicle

__all__ = [
    "VEHICLE_SCALARS",
    "flatten",
    "unflatten",
    "parameter_names",
    "mount_fields",
    "match_paths",
    "close_names_hint",
    "ParameterView",
    "NumericParameters",
]

VEHICLE_SCALARS = ("p", "b", "m", "I", "m_f", "m_r", "m_p", "I_p", "k_f", "k_r", "c_f", "c_r",
                   "k_pf", "k_pr", "c_pf", "c_pr", "x_sa", "y_sa", "phi", "k_sa")
"""The scalar fields of Vehicle, in the order of the flat vector (ranges: validation.py)."""


_GEOMETRY_FIELDS = ("angle", "on_powertrain.x", "on_powertrain.y", "on_frame.x",
                    "on_frame.y", "D", "h")


def mount_fields(mount: Mount) -> tuple[str, ...]:
    """The flat-vector fields of ``mount`` (relative to ``"mounts.<name>."``), in order.

    Geometry, then the fields of its material's law (:func:`material_fields`),
    a bonded block's ``material.shape_k`` (pads have none: it would not act on
    the model), then the operating temperature.
    """
    block = ("material.shape_k",) if mount.block else ()
    return (*_GEOMETRY_FIELDS, *(f"material.{f}" for f in mount.material.fields), *block,
            "temperature")


def parameter_names(vehicle: Vehicle) -> list[str]:
    """Names of the flat parameter vector of ``vehicle``, in order."""
    names = list(VEHICLE_SCALARS)
    for mt in vehicle.mounts:
        names += [f"mounts.{mt.name}.{f}" for f in mount_fields(mt)]
    return names


def match_paths(pattern: str, names: Sequence[str]) -> list[str]:
    """The ``names`` matched by ``pattern``, where ``*`` matches one dotted segment.

    ``match_paths("mounts.*.temperature", names)`` gives every mount's temperature.
    """
    rx = re.compile("^" + ".".join("[^.]+" if s == "*" else re.escape(s)
                                   for s in pattern.split(".")) + "$")
    return [n for n in names if rx.match(n)]


def _get(obj: Any, dotted: str) -> float:
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return float(obj)


def flatten(vehicle: Vehicle) -> tuple[list[str], np.ndarray]:
    """Flatten every numeric field of ``vehicle`` into (names, values) [SI]."""
    names = parameter_names(vehicle)
    values = [getattr(vehicle, n) for n in VEHICLE_SCALARS]
    for mt in vehicle.mounts:
        values += [_get(mt, f) for f in mount_fields(mt)]
    return names, np.asarray(values, dtype=float)


def unflatten(template: Vehicle, values: Any) -> Vehicle:
    """Build a validated Vehicle with the structure of ``template`` and new ``values``.

    Parameters
    ----------
    template : Vehicle
        Gives the mounts (names, count); its numbers are replaced.
    values : array_like or dict
        The full flat vector in :func:`parameter_names` order, or a dict
        ``{name: value}`` of the entries to change.
    """
    names, base = flatten(template)
    if isinstance(values, dict):
        vec = base.copy()
        index = {n: i for i, n in enumerate(names)}
        for k, v in values.items():
            if k not in index:
                raise KeyError(f"unknown parameter {k!r}; known: {names}")
            vec[index[k]] = check_parameter(k, v, "unflatten: values")
    else:
        vec = check_parameters(names, values, "unflatten: values")
    val = dict(zip(names, vec.tolist()))
    mounts = []
    for mt in template.mounts:
        g = {f: val[f"mounts.{mt.name}.{f}"] for f in mount_fields(mt)}
        fields = (*mt.material.fields, *(("shape_k",) if mt.block else ()))
        mat = dataclasses.replace(mt.material, **{f: g[f"material.{f}"] for f in fields})
        mounts.append(dataclasses.replace(
            mt, angle=g["angle"], D=g["D"], h=g["h"], material=mat, temperature=g["temperature"],
            on_powertrain=dataclasses.replace(mt.on_powertrain, x=g["on_powertrain.x"],
                                              y=g["on_powertrain.y"]),
            on_frame=dataclasses.replace(mt.on_frame, x=g["on_frame.x"], y=g["on_frame.y"])))
    return dataclasses.replace(template, mounts=tuple(mounts),
                               **{n: val[n] for n in VEHICLE_SCALARS})


class ParameterView:
    """Read access by name to a flat parameter vector (:func:`flatten`), numeric or symbolic.

    The one named view of the parameter vector: the model's assembly, the
    statics and the metrics read ``P["m_p"]``, ``P["mounts.front_vertical.D"]``
    through it, whether ``p`` holds floats or CasADi symbols.

    Parameters
    ----------
    names : sequence of str
        The parameter names, in the order of ``p``.
    p : array-like or casadi.SX / casadi.MX
        The values.
    """

    def __init__(self, names: Sequence[str], p: Any) -> None:
        self.names = list(names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.p = p

    def __getitem__(self, name: str) -> Any:
        return self.p[self.index[name]]

    @property
    def mount_names(self) -> list[str]:
        """The names of the mounts, in the order of the vector."""
        return [n.split(".")[1] for n in self.names if n.startswith("mounts.") and n.endswith(".D")]


class NumericParameters(ParameterView):
    """A :class:`ParameterView` of a numeric vector; entries are returned as floats."""

    def __init__(self, names: Sequence[str], p: Any) -> None:
        super().__init__(names, np.asarray(p, dtype=float).ravel())

    def __getitem__(self, name: str) -> float:
        return float(self.p[self.index[name]])


def close_names_hint(pattern: str, names: Sequence[str]) -> str:
    """`` Did you mean [...]?`` with up to three parameter names close to ``pattern``, or ``""``.

    The suggestion every "matches no parameter" error carries.
    """
    close = difflib.get_close_matches(str(pattern), list(names), n=3, cutoff=0.6)
    return f" Did you mean {close}?" if close else ""
