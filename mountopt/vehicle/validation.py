"""The physical range and unit of every numeric field: one table, one check.

Every path into numbers goes through :func:`check_field` (the dataclasses'
``__post_init__``) or :func:`check_parameter` (a flat parameter name, as in
``params=`` overrides of :class:`mountopt.physics.model.PlanarModel`, design
bounds, sweep axes, CLI values), so a field is checked the same way however
it arrives, and the message names the field, the value, the allowed range and
the unit.

The table :data:`FIELD_RANGES` maps ``"<Class>.<field>"`` to a :class:`Range`.
A new numeric field is one line here. The upper limits are hard limits of what
the model describes, not design advice (values beyond them are rejected,
never silently accepted):

* moduli (E0, E_alpha, E_beta) at most 2.1e11 Pa, the modulus of steel: an
  engine mount is an elastomer; beyond that the 8×8 system is so ill-conditioned
  that the static limits are lost (E0 = 1e20 Pa gave |F_T|/F_y = 1.016, not 1);
* masses at most 1000 kg (a tonne) and pitch inertias at most 1000 kg m²;
* lengths: wheelbase at most 10 m, mount diameter and height at most 1 m,
  attachment coordinates within ±10 m of a centre of mass;
* stiffnesses at most 1e10 N/m, dampings at most 1e8 N s/m;
* relaxation time at most 1e6 s, density at most 22 600 kg/m³ (osmium);
* mount angles within ±2π rad.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mountopt.errors import ParameterError

__all__ = ["Range", "FIELD_RANGES", "GRAVITY_RANGE", "SPEED_RANGE", "check_range",
           "check_field", "check_parameter", "check_parameters", "check_real", "field_key",
           "parameter_range"]


@dataclass(frozen=True)
class Range:
    """Allowed interval and unit of one field.

    Attributes
    ----------
    unit : str
        SI unit, ``""`` for dimensionless.
    lo, hi : float or None
        Bounds (None: unbounded on that side).
    lo_open, hi_open : bool
        Whether the bound itself is excluded.
    why : str
        What the upper limit stands for, quoted when it is exceeded.
    """

    unit: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = True
    hi_open: bool = False
    why: str = ""

    def describe(self) -> str:
        """The interval as text, e.g. ``"0 < x <= 1000 kg"``."""
        parts = []
        if self.lo is not None:
            parts.append(f"{self.lo:g} {'<' if self.lo_open else '<='} x")
        if self.hi is not None:
            sign = "<" if self.hi_open else "<="
            parts.append(f"x {sign} {self.hi:g}" if not parts else f"{sign} {self.hi:g}")
        text = " ".join(parts) if parts else "any finite x"
        return f"{text} {self.unit}".rstrip()


_STEEL = "the modulus of steel; a mount is an elastomer"
_TONNE = "a tonne"
_K = Range("N/m", 0.0, 1e10, why="a stiffness beyond any vehicle component")
_C = Range("N s/m", 0.0, 1e8, lo_open=False, why="a damping beyond any vehicle component")
_MASS = Range("kg", 0.0, 1e3, why=_TONNE)
_INERTIA = Range("kg m^2", 0.0, 1e3, why="that of a tonne at 1 m")
_COORD = Range("m", -10.0, 10.0, lo_open=False, why="10 m from a centre of mass")
_MODULUS = Range("Pa", 0.0, 2.1e11, lo_open=False, why=_STEEL)

FIELD_RANGES: dict[str, Range] = {
    # Vehicle (MODEL.md section 7)
    "Vehicle.p": Range("m", 0.0, 10.0, why="a 10 m wheelbase"),
    "Vehicle.b": Range("m", 0.0, 10.0, why="a 10 m wheelbase"),
    "Vehicle.m": _MASS,
    "Vehicle.I": _INERTIA,
    "Vehicle.m_f": _MASS,
    "Vehicle.m_r": _MASS,
    "Vehicle.m_p": _MASS,
    "Vehicle.I_p": _INERTIA,
    "Vehicle.k_f": _K,
    "Vehicle.k_r": _K,
    "Vehicle.c_f": _C,
    "Vehicle.c_r": _C,
    "Vehicle.k_pf": _K,
    "Vehicle.k_pr": _K,
    "Vehicle.c_pf": _C,
    "Vehicle.c_pr": _C,
    "Vehicle.x_sa": _COORD,
    "Vehicle.y_sa": _COORD,
    "Vehicle.phi": Range("rad", -math.pi / 2, math.pi / 2, hi_open=True),
    "Vehicle.k_sa": _K,
    # Mount
    "Mount.angle": Range("rad", -2 * math.pi, 2 * math.pi, lo_open=False),
    "Mount.D": Range("m", 0.0, 1.0, why="a 1 m mount"),
    "Mount.h": Range("m", 0.0, 1.0, why="a 1 m mount"),
    # Point (attachments, from a centre of mass)
    "Point.x": _COORD,
    "Point.y": _COORD,
    # Material
    "Material.E0": Range("Pa", 0.0, 2.1e11, why=_STEEL),
    "Material.E_alpha": _MODULUS,
    "Material.E_beta": _MODULUS,
    "Material.tau": Range("s", 0.0, 1e6, why="11 days"),
    "Material.alpha": Range("", 0.0, 1.0),
    "Material.beta": Range("", 0.0, 1.0),
    "Material.E_inf": Range("Pa", 0.0, 2.1e11, why=_STEEL),
    "Material.T_ref": Range("K", 0.0, 1000.0, why="1000 K; an elastomer decomposes far below"),
    "Material.C1": Range("", 0.0, 100.0, lo_open=False, why="a WLF constant beyond any polymer"),
    "Material.C2": Range("K", 0.0, 1000.0, why="a WLF constant beyond any polymer"),
    "Mount.temperature": Range("K", 0.0, 1000.0,
                               why="1000 K; an elastomer decomposes far below"),
    "Material.rho": Range("kg/m^3", 0.0, 22600.0, why="osmium, the densest element"),
}
"""``"<Class>.<field>"`` -> :class:`Range` of every numeric field of the vehicle layer."""

GRAVITY_RANGE = Range("m/s^2", 0.0, 100.0, why="ten times the Earth's")
"""Gravitational acceleration of a static load case."""
SPEED_RANGE = Range("m/s", 0.0, 150.0, why="540 km/h")
"""Forward speed of the vehicle."""


def check_real(where: str, value: Any, unit: str = "") -> float:
    """``value`` as a finite float, or ParameterError naming ``where``, the value and unit."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        if isinstance(value, np.ndarray) and value.size == 1 and value.dtype.kind in "iuf":
            value = value.item()
        else:
            raise ParameterError(f"{where} must be a real number [{unit or 'dimensionless'}]; "
                                 f"got {value!r} of type {type(value).__name__}.")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"{where} must be finite [{unit or 'dimensionless'}]; got {v!r}.")
    return v


def check_range(where: str, value: Any, rng: Range) -> float:
    """Check ``value`` against ``rng``; return it as float.

    The message states the whole interval (``"must be > 0 and < 1"``) when both
    bounds are physical, and the violated side with its reason when the upper
    bound is a plausibility limit (``"must be <= 2.1e+11 Pa, the modulus of steel"``).
    """
    v = check_real(where, value, rng.unit)
    unit = f" {rng.unit}" if rng.unit else ""
    low = (f"{'>' if rng.lo_open else '>='} {rng.lo:g}" if rng.lo is not None else None)
    high = (f"{'<' if rng.hi_open else '<='} {rng.hi:g}" if rng.hi is not None else None)
    below = rng.lo is not None and (v <= rng.lo if rng.lo_open else v < rng.lo)
    above = rng.hi is not None and (v >= rng.hi if rng.hi_open else v > rng.hi)
    if not (below or above):
        return v
    if rng.why:
        text = f"{low}{unit}" if below else f"{high}{unit}, {rng.why}"
    else:
        text = " and ".join(s for s in (low, high) if s) + unit
    raise ParameterError(f"{where} must be {text}; got {v!r} (allowed: {rng.describe()}). "
                         f"Give it in SI units ({rng.unit or 'dimensionless'}).")


def check_field(cls: str, name: str, value: Any, owner: str | None = None) -> float:
    """Validate field ``name`` of dataclass ``cls`` (e.g. ``"Material"``, ``"E0"``).

    The message starts with ``owner`` (default ``cls``), e.g. ``"Mount 'front': D"``.
    """
    return check_range(f"{owner or cls}: {name}", value, FIELD_RANGES[f"{cls}.{name}"])


def field_key(name: str) -> str:
    """The :data:`FIELD_RANGES` key of a flat parameter name.

    ``"k_f"`` -> ``"Vehicle.k_f"``, ``"mounts.a.D"`` -> ``"Mount.D"``,
    ``"mounts.a.material.E0"`` -> ``"Material.E0"``, ``"mounts.a.on_frame.x"`` -> ``"Point.x"``.
    """
    parts = name.split(".")
    if parts[0] == "mounts" and len(parts) >= 3:
        rest = parts[2:]
        if rest[0] == "material" and len(rest) == 2:
            return f"Material.{rest[1]}"
        if rest[0] in ("on_powertrain", "on_frame") and len(rest) == 2:
            return f"Point.{rest[1]}"
        if len(rest) == 1:
            return f"Mount.{rest[0]}"
    elif len(parts) == 1:
        return f"Vehicle.{name}"
    raise KeyError(name)


def parameter_range(name: str) -> Range:
    """The :class:`Range` of a flat parameter name (KeyError for an unknown name)."""
    key = field_key(name)
    if key not in FIELD_RANGES:
        raise KeyError(name)
    return FIELD_RANGES[key]


def check_parameter(name: str, value: Any, where: str = "") -> float:
    """Validate a value of the flat parameter ``name`` (e.g. a ``params=`` entry).

    Parameters
    ----------
    name : str
        Flat parameter name (:func:`mountopt.vehicle.parameters.parameter_names`).
    value : float
        The value [SI].
    where : str
        Prefix of the message, e.g. ``"params"``.

    Raises
    ------
    ParameterError
        Naming the parameter, the value, the allowed range and the unit.
    KeyError
        For a name that is no parameter.
    """
    rng = parameter_range(name)
    return check_range(f"{where + ': ' if where else ''}{name}", value, rng)


def check_parameters(names: Sequence[str], values: Any, where: str = "params") -> np.ndarray:
    """Validate a whole flat vector entry by entry; return it as a float array."""
    vec = np.asarray(values, dtype=object).ravel()
    if vec.size != len(names):
        raise ParameterError(f"{where}: must have {len(names)} entries (one per parameter); "
                             f"got {vec.size}.")
    return np.array([check_parameter(n, v, where) for n, v in zip(names, vec)], dtype=float)
