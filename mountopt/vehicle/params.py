"""Parameter containers of the planar model: frozen, keyword-only dataclasses.

Every quantity is SI (m, kg, s, N, rad, Pa). Variants are made with
:func:`dataclasses.replace`, which re-runs the validation. The field names are
those of ``MODEL.md`` section 7.

The numeric fields are also exposed as one flat, named parameter vector
(:func:`flatten`), the vector the CasADi graph of
:class:`mountopt.physics.model.PlanarModel` is a function of, so any field can become
a design variable without rebuilding the graph. Names are dotted paths:
``"k_f"``, ``"mounts.front_vertical.D"``,
``"mounts.front_vertical.material.E0"``,
``"mounts.front_vertical.on_powertrain.x"``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mountopt.errors import ParameterError
from mountopt.vehicle.validation import check_field, check_parameter, check_parameters

__all__ = [
    "ParameterError",
    "Point",
    "Material",
    "Mount",
    "Vehicle",
    "flatten",
    "unflatten",
    "parameter_names",
    "ParameterView",
    "NumericParameters",
]


@dataclass(frozen=True, kw_only=True)
class Point:
    """A point in body coordinates, measured from the body's centre of mass.

    Attributes
    ----------
    x : float
        Forward coordinate [m].
    y : float
        Upward coordinate [m].
    """

    x: float
    y: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", check_field("Point", "x", self.x))
        object.__setattr__(self, "y", check_field("Point", "y", self.y))


def _as_point(owner: str, name: str, value: Any) -> Point:
    if isinstance(value, Point):
        return value
    try:
        x, y = value
    except (TypeError, ValueError):
        raise ParameterError(f"{owner}: {name} must be a Point or an (x, y) pair [m]; "
                             f"got {value!r}.") from None
    try:
        return Point(x=x, y=y)
    except ParameterError as err:
        raise ParameterError(f"{owner}: {name}: {err}") from None


@dataclass(frozen=True, kw_only=True)
class Material:
    """Two-fractional-element complex modulus E(ω) = E0 + Eα(iωτ)^α + Eβ(iωτ)^β.

    Attributes
    ----------
    E0 : float
        Equilibrium (static) modulus [Pa], > 0.
    E_alpha, E_beta : float
        Non-equilibrium moduli of the two fractional elements [Pa], >= 0.
    tau : float
        Relaxation time [s], > 0.
    alpha, beta : float
        Fractional orders, in (0, 1).
    rho : float
        Density [kg/m^3], > 0.
    """

    E0: float
    E_alpha: float
    E_beta: float
    tau: float
    alpha: float
    beta: float
    rho: float

    def __post_init__(self) -> None:
        for name in ("E0", "E_alpha", "E_beta", "tau", "alpha", "beta", "rho"):
            object.__setattr__(self, name, check_field("Material", name, getattr(self, name)))


@dataclass(frozen=True, kw_only=True)
class Mount:
    """A cylindrical elastomer mount between the powertrain and the sprung mass.

    Attributes
    ----------
    name : str
        Unique name, used in parameter paths (``"mounts.<name>.D"``).
    angle : float
        Direction of the mount axis e from +x, counter-clockwise [rad]:
        π/2 vertical, 0 horizontal.
    on_powertrain : Point
        Attachment P on the powertrain, from its centre of mass [m].
    on_frame : Point
        Attachment S on the sprung mass, from its centre of mass [m].
    D : float
        Diameter of the cylinder [m], > 0.
    h : float
        Height (length along e) of the cylinder [m], > 0.
    material : Material
        Its complex modulus and density.
    """

    name: str
    angle: float
    on_powertrain: Point
    on_frame: Point
    D: float
    h: float
    material: Material

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"Mount: name must be a non-empty identifier string "
                                 f"(letters, digits, underscores); got {self.name!r}.")
        o = f"Mount '{self.name}'"
        object.__setattr__(self, "angle", check_field("Mount", "angle", self.angle, o))
        object.__setattr__(self, "on_powertrain",
                           _as_point(o, "on_powertrain", self.on_powertrain))
        object.__setattr__(self, "on_frame", _as_point(o, "on_frame", self.on_frame))
        object.__setattr__(self, "D", check_field("Mount", "D", self.D, o))
        object.__setattr__(self, "h", check_field("Mount", "h", self.h, o))
        if not isinstance(self.material, Material):
            raise ParameterError(f"{o}: material must be a Material; got {self.material!r}.")

    @property
    def area(self) -> float:
        """Cross-section A = πD²/4 [m²]."""
        return math.pi * self.D**2 / 4.0

    @property
    def mass(self) -> float:
        """Mount mass m_e = ρAh [kg]."""
        return self.material.rho * self.area * self.h

    @property
    def static_stiffness(self) -> float:
        """Static axial stiffness A·E0/h [N/m]."""
        return self.area * self.material.E0 / self.h

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector e = (cos angle, sin angle)."""
        return (math.cos(self.angle), math.sin(self.angle))


_VEHICLE_SCALARS = ("p", "b", "m", "I", "m_f", "m_r", "m_p", "I_p", "k_f", "k_r", "c_f", "c_r",
                    "k_pf", "k_pr", "c_pf", "c_pr", "x_sa", "y_sa", "phi", "k_sa")
"""The scalar fields of Vehicle, in the order of the flat vector (ranges: validation.py)."""


@dataclass(frozen=True, kw_only=True)
class Vehicle:
    """The planar motorcycle: four rigid bodies, suspension, tyres, swing arm, mounts.

    Attributes
    ----------
    p : float
        Wheelbase [m].
    b : float
        Distance from the sprung centre of mass back to the rear contact [m], 0 < b < p.
    m, I : float
        Sprung mass [kg] and its pitch inertia [kg m²].
    m_f, m_r : float
        Front and rear unsprung masses [kg].
    m_p, I_p : float
        Powertrain mass [kg] and pitch inertia [kg m²].
    k_f, k_r : float
        Front and rear suspension stiffness [N/m].
    c_f, c_r : float
        Front and rear suspension damping [N s/m], >= 0.
    k_pf, k_pr : float
        Front and rear tyre radial stiffness [N/m].
    c_pf, c_pr : float
        Front and rear tyre damping [N s/m], >= 0.
    x_sa, y_sa : float
        Swing-arm pivot on the powertrain, at (−x_sa, −y_sa) from its centre of mass [m].
    phi : float
        Swing-arm angle, direction from axle towards pivot [rad], in (−π/2, π/2).
    k_sa : float
        Axial stiffness of the pin-jointed swing arm [N/m].
    mounts : tuple of Mount
        The engine mounts, any number, unique names.
    """

    p: float
    b: float
    m: float
    I: float  # noqa: E741 - the paper's name for the pitch inertia
    m_f: float
    m_r: float
    m_p: float
    I_p: float
    k_f: float
    k_r: float
    c_f: float
    c_r: float
    k_pf: float
    k_pr: float
    c_pf: float
    c_pr: float
    x_sa: float
    y_sa: float
    phi: float
    k_sa: float
    mounts: tuple[Mount, ...] = field(default=())

    def __post_init__(self) -> None:
        for name in _VEHICLE_SCALARS:
            object.__setattr__(self, name, check_field("Vehicle", name, getattr(self, name)))
        if self.b >= self.p:
            raise ParameterError(f"Vehicle: b must be < p = {self.p:g} m (the sprung centre "
                                 f"of mass lies between the contacts); got {self.b!r} m.")
        mounts = tuple(self.mounts)
        for mt in mounts:
            if not isinstance(mt, Mount):
                raise ParameterError(f"Vehicle: mounts must hold Mount objects; got {mt!r}.")
        names = [mt.name for mt in mounts]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"Vehicle: mount names must be unique; duplicated: {dup}.")
        object.__setattr__(self, "mounts", mounts)
        self._check_load_path()

    def _check_load_path(self) -> None:
        """Reject a powertrain that its mounts and swing arm cannot hold statically."""
        if not any(abs(math.sin(mt.angle)) > 1e-6 for mt in self.mounts):
            raise ParameterError(
                "Vehicle: mounts: no vertical load path for the powertrain: no mount has a "
                "vertical component (|sin(angle)| > 0), so the swing arm alone would carry "
                f"its weight. Mount angles [rad]: {[mt.angle for mt in self.mounts]}.")
        # Static stiffness of the powertrain on its mounts and swing arm, far ends fixed.
        rows, weights = [], []
        for mt in self.mounts:
            ex, ey = mt.direction
            a, bb = mt.on_powertrain.x, mt.on_powertrain.y
            rows.append((ex, ey, a * ey - bb * ex))
            weights.append(mt.static_stiffness)
        ex, ey = math.cos(self.phi), math.sin(self.phi)
        rows.append((ex, ey, -self.x_sa * ey + self.y_sa * ex))
        weights.append(self.k_sa)
        G = np.array(rows)
        # Scale the rotation column by a body length so the rank test is unit-free.
        L = max(1e-3, float(np.max(np.abs(G[:, 2]))))
        G[:, 2] /= L
        sv = np.linalg.svd(G * np.sqrt(np.array(weights) / max(weights))[:, None],
                           compute_uv=False)
        if sv.size < 3 or sv[-1] < 1e-9 * sv[0]:
            raise ParameterError(
                "Vehicle: mounts: the mounts and the swing arm do not restrain the powertrain "
                "in all of x_p, y_p and gamma (singular static stiffness); add or move a mount.")

    def mount(self, name: str) -> Mount:
        """Return the mount called ``name`` (KeyError naming the known ones otherwise)."""
        for mt in self.mounts:
            if mt.name == name:
                return mt
        raise KeyError(f"no mount {name!r}; mounts are {[m.name for m in self.mounts]}")

    @property
    def mount_names(self) -> tuple[str, ...]:
        return tuple(mt.name for mt in self.mounts)


# --------------------------------------------------------------------------- flatten

_MATERIAL_FIELDS = ("E0", "E_alpha", "E_beta", "tau", "alpha", "beta", "rho")
_MOUNT_FIELDS = ("angle", "on_powertrain.x", "on_powertrain.y", "on_frame.x",
                 "on_frame.y", "D", "h") + tuple(f"material.{f}" for f in _MATERIAL_FIELDS)


def parameter_names(vehicle: Vehicle) -> list[str]:
    """Names of the flat parameter vector of ``vehicle``, in order."""
    names = list(_VEHICLE_SCALARS)
    for mt in vehicle.mounts:
        names += [f"mounts.{mt.name}.{f}" for f in _MOUNT_FIELDS]
    return names


def _get(obj: Any, dotted: str) -> float:
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return float(obj)


def flatten(vehicle: Vehicle) -> tuple[list[str], np.ndarray]:
    """Flatten every numeric field of ``vehicle`` into (names, values) [SI]."""
    names = parameter_names(vehicle)
    values = [getattr(vehicle, n) for n in _VEHICLE_SCALARS]
    for mt in vehicle.mounts:
        values += [_get(mt, f) for f in _MOUNT_FIELDS]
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
            vec[index[k]] = check_parameter(k, v, "unflatten")
    else:
        vec = check_parameters(names, values, "unflatten")
    val = dict(zip(names, vec.tolist()))
    mounts = []
    for mt in template.mounts:
        g = {f: val[f"mounts.{mt.name}.{f}"] for f in _MOUNT_FIELDS}
        mat = Material(**{f: g[f"material.{f}"] for f in _MATERIAL_FIELDS})
        mounts.append(dataclasses.replace(
            mt, angle=g["angle"], D=g["D"], h=g["h"], material=mat,
            on_powertrain=Point(x=g["on_powertrain.x"], y=g["on_powertrain.y"]),
            on_frame=Point(x=g["on_frame.x"], y=g["on_frame.y"])))
    return dataclasses.replace(template, mounts=tuple(mounts),
                               **{n: val[n] for n in _VEHICLE_SCALARS})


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
