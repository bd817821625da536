"""Scenarios: the fixed-parameter values a design must also hold under.

A :class:`Scenario` is a name and changes of the vehicle's flat parameters
(names of :func:`mountopt.vehicle.parameter_vector.parameter_names`, ``*`` wildcards for
one name segment): ``values`` (set), ``scale`` (multiply the nominal value),
``add`` (add to it), ``temperature`` (every mount's temperature [K]) and
``speed`` (the forward speed of every metric [m/s]). Changes are applied in
the order values, scale, add.

A scale or an addition may act on a field driven by a design variable (a part
tolerance: ``scale={"mounts.*.material.E0": 0.85}`` is the produced part whose
E0 is 15 % below the designed one). It then acts on the variable itself,
v -> a·v + b, which needs every field of the variable to change alike.

:func:`resolve_scenario` validates a scenario against a problem's parameter
vector (unknown path, a value outside the range table of
:mod:`mountopt.vehicle.validation`, a set value on a design-driven field) with
errors naming the scenario and the path. Helpers build the usual sets:
:func:`temperature_scenarios`, :func:`tolerance_corners`, :func:`scenario_product`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import KW_ONLY, dataclass, field
from typing import Any

import numpy as np

from mountopt.design.variables import matching_paths
from mountopt.errors import DesignError, ParameterError
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    SPEED_RANGE,
    Range,
    check_parameter,
    check_range,
    check_sequence,
)

__all__ = ["Scenario", "ResolvedScenario", "TEMPERATURE_PATH", "resolve_scenario",
           "temperature_scenarios", "tolerance_corners", "scenario_product"]

TEMPERATURE_PATH = "mounts.*.temperature"
"""The parameters that :attr:`Scenario.temperature` sets."""

ZERO_CELSIUS = 273.15


def _real(scenario: str, what: str, key: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v):
        raise DesignError(f"scenario {scenario!r}: {what} of {key!r} must be a finite real "
                          f"number; got {value!r}.")
    return v


@dataclass(frozen=True)
class Scenario:
    """One operating / production scenario of a design problem.

    Parameters
    ----------
    name : str
        Unique within a problem.
    values : dict, optional
        ``{path or wildcard: value}`` [SI] of non-design parameters.
    scale : dict, optional
        ``{path or wildcard: factor}``: the nominal value times the factor.
    add : dict, optional
        ``{path or wildcard: amount}`` [SI] added to the nominal value
        (e.g. ``{"m": 80.0}``, a pillion).
    temperature : float, optional
        Every mount's temperature [K] (``values={"mounts.*.temperature": T}``).
    speed : float, optional
        The forward speed of every metric that has one [m/s].
    """

    name: str
    _: KW_ONLY
    values: Mapping[str, float] = field(default_factory=dict)
    scale: Mapping[str, float] = field(default_factory=dict)
    add: Mapping[str, float] = field(default_factory=dict)
    temperature: float | None = None
    speed: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise DesignError(f"Scenario: name must be a non-empty string; got {self.name!r}.")
        for what in ("values", "scale", "add"):
            given = getattr(self, what)
            if not isinstance(given, Mapping):
                raise DesignError(f"scenario {self.name!r}: {what} must be a mapping "
                                  f"{{path: number}}; got {given!r}.")
            clean = {str(k): _real(self.name, what, str(k), v) for k, v in given.items()}
            object.__setattr__(self, what, clean)
        if self.temperature is not None:
            object.__setattr__(self, "temperature", check_range(
                f"scenario {self.name!r}: temperature", self.temperature,
                FIELD_RANGES["Scenario.temperature"]))
        if self.speed is not None:
            object.__setattr__(self, "speed", check_range(
                f"scenario {self.name!r}: speed", self.speed, SPEED_RANGE))
        for k, v in self.scale.items():
            if v <= 0:
                raise ParameterError(f"scenario {self.name!r}: scale of {k!r} = {v!r} must be "
                                     "> 0 (a factor on the nominal value).")

    def to_dict(self) -> dict[str, Any]:
        """The fields with a value (the problem file's ``[[scenarios]]`` table, SI)."""
        out: dict[str, Any] = {"name": self.name}
        for what in ("values", "scale", "add"):
            if getattr(self, what):
                out[what] = dict(getattr(self, what))
        for what in ("temperature", "speed"):
            if getattr(self, what) is not None:
                out[what] = getattr(self, what)
        return out


@dataclass(frozen=True)
class ResolvedScenario:
    """A scenario against one problem's parameter vector.

    Attributes
    ----------
    scenario : Scenario
    fixed : dict
        ``fixed=`` overrides of non-design parameters [SI] (and ``"speed"``).
    design : dict
        ``{variable label: (a, b)}``: the design variable is seen as a·v + b.
    """

    scenario: Scenario
    fixed: dict[str, float]
    design: dict[str, tuple[float, float]]
    is_nominal: bool = False
    """Every number equals the nominal one (no change at all)."""

    @property
    def name(self) -> str:
        return self.scenario.name


def _match(scenario: str, pattern: str, names: Sequence[str]) -> list[str]:
    return matching_paths(f"scenario {scenario!r}", pattern, names)


def resolve_scenario(scenario: Scenario, names: Sequence[str], p0: np.ndarray,
                     bound: Sequence[Any]) -> ResolvedScenario:
    """Validate ``scenario`` against a problem's flat parameters and design variables.

    Parameters
    ----------
    scenario : Scenario
    names, p0
        The problem's flat parameter names and nominal values.
    bound : sequence of Bound
        The problem's resolved design variables.

    Raises
    ------
    DesignError
        Unknown path, a set value on a design-driven field, a scale / addition
        that changes the fields of one design variable unequally.
    ParameterError
        A resulting value outside the field's physical range (naming the
        scenario, the path, the value, the range and the unit).
    """
    sname = scenario.name
    driven = {i: k for k, b in enumerate(bound) for i in b.index}
    index = {n: i for i, n in enumerate(names)}
    mult = np.ones(len(names))
    shift = np.zeros(len(names))
    setv: dict[int, float] = {}
    values = dict(scenario.values)
    if scenario.temperature is not None:
        values[TEMPERATURE_PATH] = scenario.temperature
    for pat, val in values.items():
        for n in _match(sname, pat, names):
            if index[n] in driven:
                raise DesignError(f"scenario {sname!r}: {n!r} is driven by the design variable "
                                  f"{bound[driven[index[n]]].var.label!r}; a scenario may "
                                  "only scale or add to a design field (a tolerance), not "
                                  "set it.")
            setv[index[n]] = val
    for pat, val in scenario.scale.items():
        for n in _match(sname, pat, names):
            mult[index[n]] *= val
            shift[index[n]] *= val
    for pat, val in scenario.add.items():
        for n in _match(sname, pat, names):
            shift[index[n]] += val
    where = f"scenario {sname!r}"
    fixed: dict[str, float] = {}
    for i, n in enumerate(names):
        if i in driven:
            continue
        base = setv.get(i, float(p0[i]))
        v = mult[i] * base + shift[i]
        if i in setv or mult[i] != 1.0 or shift[i] != 0.0:
            fixed[n] = check_parameter(n, v, where)
    design: dict[str, tuple[float, float]] = {}
    for b in bound:
        a = {float(mult[i]) for i in b.index}
        if len(a) > 1:
            raise DesignError(f"{where}: the fields of the design variable {b.var.label!r} "
                              f"({[names[i] for i in b.index]}) are scaled unequally; scale "
                              "all of them alike (a wildcard) or none.")
        ai = a.pop()
        betas = [((o * (ai - 1.0)) + shift[i]) / c for i, o, c in zip(b.index, b.offset, b.coef)]
        if max(betas) - min(betas) > 1e-12 * max(1.0, max(abs(x) for x in betas)):
            raise DesignError(f"{where}: the fields of the design variable {b.var.label!r} "
                              "change unequally; change all of them alike or none.")
        if ai != 1.0 or betas[0] != 0.0:
            design[b.var.label] = (ai, float(betas[0]))
            for i, o, c in zip(b.index, b.offset, b.coef):   # at the baseline and both bounds
                for v in (b.baseline, b.var.lower, b.var.upper):
                    check_parameter(names[i], o + c * (ai * v + betas[0]),
                                    f"{where} (design variable {b.var.label!r} at {v:g})")
    nominal = not design and all(v == float(p0[index[n]]) for n, v in fixed.items())
    if scenario.speed is not None:
        fixed["speed"] = scenario.speed
        nominal = False
    return ResolvedScenario(scenario=scenario, fixed=fixed, design=design, is_nominal=nominal)


def temperature_scenarios(temperatures: Sequence[float], unit: str = "degC") -> list[Scenario]:
    """One scenario per mount temperature, named like ``"T=-20C"``.

    Parameters
    ----------
    temperatures : sequence of float
        In ``unit``.
    unit : {"degC", "K"}
        Degrees Celsius (default) or kelvin. Inside, every temperature is kelvin.
    """
    if unit not in ("degC", "K"):
        raise DesignError(f"temperature_scenarios: unit must be 'degC' or 'K'; got {unit!r}.")
    lo = FIELD_RANGES["Scenario.temperature"]
    rng = lo if unit == "K" else Range("degC", lo.lo - ZERO_CELSIUS, lo.hi - ZERO_CELSIUS,
                                       lo_open=False, lo_why=lo.lo_why)
    out = []
    for t in check_sequence("temperature_scenarios: temperatures", temperatures, rng):
        t = float(t)
        kelvin = round(t + ZERO_CELSIUS, 9) if unit == "degC" else t   # -20 °C: 253.15 K
        label = f"T={t:g}C" if unit == "degC" else f"T={t:g}K"
        out.append(Scenario(label, temperature=kelvin))
    return out


def tolerance_corners(fields: Mapping[str, Sequence[float]]) -> list[Scenario]:
    """Every corner of scale tolerances, ``{path: (low factor, high factor)}``.

    ``tolerance_corners({"mounts.*.material.E0": (0.85, 1.15)})`` gives two
    scenarios, ``"E0x0.85"`` and ``"E0x1.15"``; n fields give 2^n.
    """
    axes = []
    for path, pair in fields.items():
        if len(pair) != 2:
            raise DesignError(f"tolerance_corners: {path!r} needs (low, high) factors; "
                              f"got {pair!r}.")
        axes.append([(path, float(f)) for f in pair])
    out = []
    for combo in itertools.product(*axes):
        name = ",".join(f"{p.split('.')[-1]}x{f:g}" for p, f in combo)
        out.append(Scenario(name, scale=dict(combo)))
    return out


def scenario_product(*sets: Sequence[Scenario]) -> list[Scenario]:
    """Every combination of one scenario from each set, named ``"a/b"``.

    Raises DesignError when two combined scenarios change the same path or
    both set the temperature or the speed.
    """
    out = []
    for combo in itertools.product(*sets):
        merged: dict[str, Any] = {"values": {}, "scale": {}, "add": {}}
        single: dict[str, Any] = {"temperature": None, "speed": None}
        for sc in combo:
            for what in ("values", "scale", "add"):
                for k, v in getattr(sc, what).items():
                    if k in merged[what]:
                        raise DesignError(f"scenario_product: {sc.name!r} and another scenario "
                                          f"both give {what} of {k!r}.")
                    merged[what][k] = v
            for what in single:
                if getattr(sc, what) is not None:
                    if single[what] is not None:
                        raise DesignError(f"scenario_product: two scenarios of "
                                          f"{[s.name for s in combo]} set the {what}.")
                    single[what] = getattr(sc, what)
        out.append(Scenario("/".join(s.name for s in combo), **merged, **single))
    return out
