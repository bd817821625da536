"""TOML files with units <-> :class:`~mountopt.vehicle.Vehicle` (SI inside, units at the edge).

A vehicle file holds one ``[vehicle]`` table; every quantity is a string with its
unit, as people write it, or a plain number taken as SI::

    [vehicle]
    p = "1.4 m"              # wheelbase
    m = "200 kg"
    I = "38 kg*m^2"
    k_f = "15 kN/m"
    c_f = "1.0 kN*s/m"
    phi = "10 deg"
    ...

    [[vehicle.mounts]]
    name = "front_vertical"
    angle = "90 deg"
    on_powertrain = { x = "325 mm", y = "20 mm" }
    on_frame = { x = "325 mm", y = "0 mm" }
    D = "40 mm"
    h = "40 mm"

    [vehicle.mounts.material]   # the material of the mount above
    E0 = "5.5 MPa"
    E_alpha = "0.23 MPa"
    E_beta = "331 MPa"
    tau = "1e-9 s"
    alpha = 0.1
    beta = 0.3
    rho = "1100 kg/m^3"

Quantities are parsed with pint and converted to the SI unit of their field.
Other top-level tables are left alone (a study file may carry its own sections
beside ``[vehicle]``); inside ``[vehicle]`` every key must be known.

Every error is a :class:`ConfigError` that names the key path
(``vehicle.mounts[1].material.E0``) and, when it can be found, the line.

Besides its public API (``__all__``), the module lends its TOML-with-units
machinery to :mod:`mountopt.io.problem_file` (package-internal, not in ``__all__``):
:func:`parse_toml`, :class:`TableReader`, :func:`find_line`, :func:`to_si`,
:class:`QuantityError`, :func:`quantity_str`, :func:`unit_registry` and the
field-unit tables ``VEHICLE_UNITS``, ``MOUNT_UNITS``, ``POINT_UNITS``,
``MATERIAL_UNITS`` (field -> (SI unit, unit written)).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import re
from pathlib import Path
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from mountopt.errors import ConfigError, ParameterError
from mountopt.io.files import read_text
from mountopt.vehicle.frame import DEFAULT_RECEIVERS, BeamFrame, FrameModes
from mountopt.vehicle.motor import Motor, MotorOrder
from mountopt.vehicle.params import (
    LAWS,
    PRESET_WLF,
    SHAPE_K_DEFAULT,
    Material,
    Mount,
    Point,
    Vehicle,
    material_fields,
)
from mountopt.vehicle.presets import PRESET_DIR
from mountopt.vehicle.validation import check_choice

__all__ = ["load_vehicle", "loads_vehicle", "dump_vehicle", "save_vehicle",
           "preset_path", "dump_material", "temperature_to_si"]

# field -> (SI unit, unit written by dump_vehicle); "" means dimensionless (plain number).
VEHICLE_UNITS: dict[str, tuple[str, str]] = {
    "p": ("m", "m"), "b": ("m", "m"),
    "m": ("kg", "kg"), "I": ("kg*m^2", "kg*m^2"),
    "m_f": ("kg", "kg"), "m_r": ("kg", "kg"), "m_p": ("kg", "kg"),
    "I_p": ("kg*m^2", "kg*m^2"),
    "k_f": ("N/m", "kN/m"), "k_r": ("N/m", "kN/m"),
    "c_f": ("N*s/m", "kN*s/m"), "c_r": ("N*s/m", "kN*s/m"),
    "k_pf": ("N/m", "kN/m"), "k_pr": ("N/m", "kN/m"),
    "c_pf": ("N*s/m", "N*s/m"), "c_pr": ("N*s/m", "N*s/m"),
    "x_sa": ("m", "mm"), "y_sa": ("m", "mm"),
    "phi": ("rad", "deg"),
    "k_sa": ("N/m", "N/m"),
}
MOUNT_UNITS: dict[str, tuple[str, str]] = {
    "angle": ("rad", "deg"), "D": ("m", "mm"), "h": ("m", "mm"),
}
POINT_UNITS: dict[str, tuple[str, str]] = {"x": ("m", "mm"), "y": ("m", "mm")}
MATERIAL_UNITS: dict[str, tuple[str, str]] = {
    "E0": ("Pa", "MPa"), "E_alpha": ("Pa", "MPa"), "E_beta": ("Pa", "MPa"),
    "tau": ("s", "s"), "alpha": ("", ""), "beta": ("", ""), "rho": ("kg/m^3", "kg/m^3"),
    "E_inf": ("Pa", "MPa"), "T_ref": ("K", "K"), "C1": ("", ""), "C2": ("K", "K"),
    "shape_k": ("", ""),
}
ABSOLUTE_TEMPERATURES = ("T_ref", "temperature")
"""Fields that are absolute temperatures: "23 degC" / "-20 °C" / "253.15 K" all read
(C2 is a temperature *difference*: K or delta_degC)."""
_MOUNT_KEYS = ("name", "angle", "on_powertrain", "on_frame", "D", "h", "material")
MOTOR_UNITS: dict[str, tuple[str, str]] = {
    "T_max": ("N*m", "N*m"), "P_max": ("W", "kW"), "n_max": ("rpm", "rpm"),
    "reduction": ("", ""), "rolling_radius": ("m", "m"),
}
ORDER_UNITS: dict[str, tuple[str, str]] = {
    "order": ("", ""), "ratio": ("", ""), "unbalance": ("kg*m", "kg*m"), "phase": ("rad", "deg"),
}
_MOTOR_COUNTS = ("pole_pairs", "slots")
BEAM_UNITS: dict[str, tuple[str, str]] = {
    "f1": ("Hz", "Hz"), "zeta": ("", ""), "mass": ("kg", "kg"), "length": ("m", "m"),
}
"""The beam preset's fields in ``[vehicle.frame]`` (with ``preset = "uniform_beam"`` and the
count ``n_modes``), MODEL.md section 14."""
_FRAME_KEYS = ("preset", "n_modes", *BEAM_UNITS, "file", "nodes", "points", "modes")
FRAME_PRESETS = ("uniform_beam",)


@functools.lru_cache(maxsize=1)
def unit_registry() -> Any:
    """The module's pint UnitRegistry, created on first use.

    Its parsed definitions are kept on disk (pint's ``cache_folder``, in ``pint/`` of
    the compiled-NLP cache directory, :func:`mountopt.design.compiled.cache_directory`):
    parsing pint's definition files costs ~0.5 s of every process that reads a vehicle
    or problem file, loading them ~0.04 s. A cache that cannot be used (unwritable,
    half-written by a concurrent process) falls back to parsing."""
    import pint

    try:
        from mountopt.design.compiled import cache_directory
        return pint.UnitRegistry(cache_folder=cache_directory() / "pint")
    except Exception:  # noqa: BLE001 - any failure of the cache: parse the definitions
        return pint.UnitRegistry()


# --------------------------------------------------------------------------- reading

class TableReader:
    """Walks the parsed TOML document, keeping the source text to find lines."""

    def __init__(self, text: str, path: str | None) -> None:
        self.text, self.path = text, path

    def error(self, key: str, message: str) -> ConfigError:
        return ConfigError(message, key=key, line=find_line(self.text, key), path=self.path)

    def known_keys(self, value: Any, key: str, known: tuple[str, ...] | list[str]) -> dict:
        """``value``, checked to be a table whose keys are all in ``known``.

        ``key`` is the table's key path (``""`` for the top level of the document).
        """
        if not isinstance(value, dict):
            raise self.error(key, f"must be a table; got {value!r}.")
        for k in value:
            if k not in known:
                close = difflib.get_close_matches(k, known, n=1)
                hint = f" Did you mean {close[0]!r}?" if close else ""
                raise self.error(f"{key}.{k}" if key else k, f"unknown key.{hint} Known keys: "
                                 f"{', '.join(known)}.")
        return value

    def table(self, value: Any, key: str, known: tuple[str, ...] | list[str]) -> dict:
        """``value``, checked to be a table with exactly the keys ``known``."""
        self.known_keys(value, key, known)
        for k in known:
            if k not in value:
                raise self.error(f"{key}.{k}", f"missing field ({_example(k)}).")
        return value

    def quantity(self, table: dict, name: str, key: str, si: str) -> float:
        key = f"{key}.{name}"
        try:
            if name in ABSOLUTE_TEMPERATURES:
                return temperature_to_si(table[name])
            return to_si(table[name], si)
        except QuantityError as err:
            raise self.error(key, str(err)) from None

    def scalars(self, table: dict, units: dict[str, tuple[str, str]], key: str) -> dict:
        return {f: self.quantity(table, f, key, si) for f, (si, _) in units.items()}

    def validated(self, key: str, build: Any, **kwargs: Any) -> Any:
        try:
            return build(**kwargs)
        except ParameterError as err:
            raise self.error(_blame(key, str(err), kwargs), str(err)) from None

    def vehicle(self, doc: dict) -> Vehicle:
        for k in doc:
            if k != "vehicle" and difflib.get_close_matches(k, ["vehicle"], n=1, cutoff=0.7):
                raise self.error(k, "unknown table; did you mean 'vehicle'?")
        if "vehicle" not in doc:
            raise self.error("vehicle", "missing [vehicle] table.")
        veh, motor, frame, extra = doc["vehicle"], None, None, {}
        if isinstance(veh, dict) and "motor" in veh:      # the optional [vehicle.motor]
            veh = dict(veh)
            motor = self.motor(veh.pop("motor"), "vehicle.motor")
        if isinstance(veh, dict) and "receivers" in veh:  # the optional [vehicle.receivers]
            veh = dict(veh)
            extra["receivers"] = self.receivers(veh.pop("receivers"), "vehicle.receivers")
        if isinstance(veh, dict) and "frame" in veh:      # the optional [vehicle.frame]
            veh = dict(veh)
            frame = veh.pop("frame")
        veh = self.table(veh, "vehicle", [*VEHICLE_UNITS, "mounts"])
        raw = veh["mounts"]
        if not isinstance(raw, list):
            raise self.error("vehicle.mounts", "must be an array of tables "
                             "([[vehicle.mounts]]).")
        mounts = tuple(self.mount(m, f"vehicle.mounts[{i}]") for i, m in enumerate(raw))
        vehicle = self.validated("vehicle", Vehicle, mounts=mounts, motor=motor,
                                 **self.scalars(veh, VEHICLE_UNITS, "vehicle"), **extra)
        if frame is None:
            return vehicle
        modes = self.frame(frame, "vehicle.frame", vehicle)
        try:
            return dataclasses.replace(vehicle, frame=modes)
        except ParameterError as err:
            raise self.error("vehicle.frame", str(err)) from None

    def receivers(self, raw: Any, key: str) -> dict[str, Point]:
        """``[vehicle.receivers]``: ``name = { x = "600 mm", y = "450 mm" }`` per point."""
        if not isinstance(raw, dict):
            raise self.error(key, f"must be a table of points; got {raw!r}.")
        out = {}
        for name, pt in raw.items():
            tab = self.table(pt, f"{key}.{name}", list(POINT_UNITS))
            out[name] = self.validated(f"{key}.{name}", Point,
                                       **self.scalars(tab, POINT_UNITS, f"{key}.{name}"))
        return out

    def frame(self, raw: Any, key: str, vehicle: Vehicle) -> FrameModes:
        """``[vehicle.frame]``: the beam preset, a modal-data file, or modes written inline.

        ``preset = "uniform_beam"`` with optional f1, n_modes, zeta, mass, length (the
        defaults of :func:`~mountopt.vehicle.frame.uniform_beam_frame`); or
        ``file = "modes.csv"`` (:meth:`FrameModes.from_csv`) or ``file = "modes.uff"``
        with ``nodes = { <point> = <node number>, ... }`` (:meth:`FrameModes.from_uff`,
        the points at the vehicle's coordinates), relative to the vehicle file; or
        ``points = { <point> = { x = ..., y = ... } }`` and ``[[vehicle.frame.modes]]``
        tables with ``frequency``, ``damping`` and ``shapes = { <point> = [phi_x, phi_y] }``
        [1/sqrt(kg)] (what :func:`dump_vehicle` writes for modal data).
        """
        self.known_keys(raw, key, _FRAME_KEYS)
        given = [k for k in ("preset", "file", "modes") if k in raw]
        if len(given) != 1:
            raise self.error(key, "must give exactly one of preset = \"uniform_beam\", file = "
                             f"\"<modes.csv or .uff>\" or [[{key}.modes]]; got {given or 'none'}.")
        if "preset" in raw:
            check_choice("preset", raw["preset"], FRAME_PRESETS,
                         error=lambda m: self.error(f"{key}.preset", m))
            vals = {f: self.quantity(raw, f, key, si) for f, (si, _) in BEAM_UNITS.items()
                    if f in raw}
            if "n_modes" in raw:
                vals["n_modes"] = raw["n_modes"]
            beam = self.validated(key, BeamFrame, **vals)
            return beam.modes({})
        if "file" in raw:
            path = Path(str(raw["file"]))
            if not path.is_absolute() and self.path is not None:
                path = Path(self.path).parent / path
            try:
                if path.suffix.lower() in (".uff", ".unv"):
                    nodes = raw.get("nodes")
                    if not isinstance(nodes, dict):
                        raise self.error(f"{key}.nodes", "a UFF file needs nodes = { <point> = "
                                         "<node number>, ... } for every frame point.")
                    return FrameModes.from_uff(path, {int(v): k for k, v in nodes.items()},
                                               vehicle.frame_points())
                return FrameModes.from_csv(path)
            except ParameterError as err:
                if isinstance(err, ConfigError):
                    raise
                raise self.error(f"{key}.file", str(err)) from None
        pts = raw.get("points")
        if not isinstance(pts, dict):
            raise self.error(f"{key}.points", "inline modes need points = { <name> = { x = "
                             "..., y = ... } }.")
        coords = {}
        for name, pt in pts.items():
            tab = self.table(pt, f"{key}.points.{name}", list(POINT_UNITS))
            sc = self.scalars(tab, POINT_UNITS, f"{key}.points.{name}")
            coords[name] = (sc["x"], sc["y"])
        modes = raw["modes"]
        if not isinstance(modes, list):
            raise self.error(f"{key}.modes", "must be an array of tables.")
        freqs, zetas = [], []
        shapes: dict[str, tuple[list, list]] = {n: ([], []) for n in coords}
        for i, md in enumerate(modes):
            k = f"{key}.modes[{i}]"
            md = self.table(md, k, ["frequency", "damping", "shapes"])
            freqs.append(self.quantity(md, "frequency", k, "Hz"))
            zetas.append(self.quantity(md, "damping", k, ""))
            sh = md["shapes"]
            if not isinstance(sh, dict) or set(sh) != set(coords):
                raise self.error(f"{k}.shapes", f"must give [phi_x, phi_y] for exactly the "
                                 f"points {list(coords)}.")
            for name, pair in sh.items():
                if not (isinstance(pair, list) and len(pair) == 2):
                    raise self.error(f"{k}.shapes.{name}", "must be [phi_x, phi_y] "
                                     "[1/sqrt(kg)].")
                shapes[name][0].append(pair[0])
                shapes[name][1].append(pair[1])
        try:
            return FrameModes.from_arrays(freqs, zetas, shapes, coords,
                                          source=self.path or "vehicle file")
        except ParameterError as err:
            raise self.error(key, str(err)) from None

    def motor(self, raw: Any, key: str) -> Motor:
        """The ``[vehicle.motor]`` table and its ``[[vehicle.motor.orders]]``."""
        mt = self.table(raw, key, [*_MOTOR_COUNTS, *MOTOR_UNITS, "orders"])
        if not isinstance(mt["orders"], list) or not mt["orders"]:
            raise self.error(f"{key}.orders", "must be a non-empty array of tables "
                             "([[vehicle.motor.orders]]).")
        orders = []
        for i, od in enumerate(mt["orders"]):
            k = f"{key}.orders[{i}]"
            self.known_keys(od, k, [*ORDER_UNITS, "channel"])
            if "order" not in od:
                raise self.error(f"{k}.order", "missing field (e.g. order = 24).")
            vals = {f: self.quantity(od, f, k, si) for f, (si, _) in ORDER_UNITS.items()
                    if f in od}
            orders.append(self.validated(k, MotorOrder, channel=od.get("channel", "moment"),
                                         **vals))
        counts = {c: mt[c] for c in _MOTOR_COUNTS}
        return self.validated(key, Motor, orders=tuple(orders), **counts,
                              **self.scalars(mt, MOTOR_UNITS, key))

    def mount(self, raw: Any, key: str) -> Mount:
        self.known_keys(raw, key, [*_MOUNT_KEYS, "temperature", "block"])
        mt = self.table({k: v for k, v in raw.items() if k not in ("temperature", "block")},
                        key, _MOUNT_KEYS)
        points = {}
        for side in ("on_powertrain", "on_frame"):
            pt = self.table(mt[side], f"{key}.{side}", list(POINT_UNITS))
            points[side] = self.validated(f"{key}.{side}", Point,
                                          **self.scalars(pt, POINT_UNITS, f"{key}.{side}"))
        material = self.material(mt["material"], f"{key}.material")
        extra = {}
        if "temperature" in raw:                       # optional; default the material's T_ref
            extra["temperature"] = self.quantity(raw, "temperature", key, "K")
        if "block" in raw:                             # optional; default the paper's pad
            if not isinstance(raw["block"], bool):
                raise self.error(f"{key}.block", "must be true (a bonded rubber block, "
                                 f"MODEL.md section 13) or false (a pad); got {raw['block']!r}.")
            extra["block"] = raw["block"]
        return self.validated(key, Mount, name=mt["name"], material=material, **points,
                              **self.scalars(mt, MOUNT_UNITS, key), **extra)

    def material(self, raw: Any, key: str) -> Material:
        """A ``[vehicle.mounts.material]`` table: the fields of its ``law``; T_ref, C1, C2
        optional (default the assumed :data:`~mountopt.vehicle.params.PRESET_WLF`)."""
        law = raw.get("law", "two_fractional") if isinstance(raw, dict) else None
        check_choice("law", law, list(LAWS), error=lambda m: self.error(f"{key}.law", m))
        fields = material_fields(law)
        self.known_keys(raw, key, ["law", *fields, "shape_k"])
        for f in fields:
            if f not in raw and f not in PRESET_WLF:
                raise self.error(f"{key}.{f}", f"missing field of law {law!r} ({_example(f)}).")
        vals = {f: self.quantity(raw, f, key, MATERIAL_UNITS[f][0])
                for f in (*fields, "shape_k") if f in raw}     # shape_k: optional, assumed 1
        return self.validated(key, Material, law=law, **vals)


class QuantityError(Exception):
    """A value is not a quantity of the field's unit (the message says why, without key)."""


def to_si(value: Any, si: str) -> float:
    """Convert a TOML value (quantity string or plain SI number) to a float in ``si``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise QuantityError(f"must be a quantity string such as {_example_value(si)!r} or "
                            f"a plain number in SI [{si or 'dimensionless'}]; got {value!r}.")
    if not isinstance(value, str):
        return float(value)
    return _string_to_si(value, si)


@functools.lru_cache(maxsize=4096)
def _string_to_si(value: str, si: str) -> float:
    """:func:`to_si` of a quantity string, remembered: a pure function of the two strings,
    and pint's parse is the cost of reading a file (the shipped problems' files read the
    same few hundred quantities again for every problem built from them)."""
    ureg = unit_registry()
    if not value.strip():
        raise QuantityError(f"empty quantity string; expected e.g. {_example_value(si)!r}.")
    if si == "rpm":                       # "rev" for revolution (pint does not know it)
        value = re.sub(r"\brev\b", "revolution", value)
    try:
        q = ureg.parse_expression(value)
    except Exception as err:  # pint raises many kinds (UndefinedUnitError, tokenizer errors)
        detail = f" ({err})" if str(err) else ""
        raise QuantityError(f"cannot parse quantity {value!r}{detail}; expected e.g. "
                            f"{_example_value(si)!r}.") from None
    if not isinstance(q, ureg.Quantity):
        q = ureg.Quantity(q)
    if si == "rpm":
        _check_revolutions(value, q)
    try:
        mag = q.to(si or "dimensionless").magnitude
    except Exception:  # DimensionalityError, or an offset unit
        raise QuantityError(
            f"{value!r} has dimension {q.dimensionality}, but this field is in "
            f"[{si or 'dimensionless'}] with dimension "
            f"{ureg.Quantity(1, si or 'dimensionless').dimensionality}; "
            f"e.g. {_example_value(si)!r}.") from None
    try:
        return float(mag)
    except (TypeError, ValueError):
        raise QuantityError(f"{value!r} is not a real number.") from None


_REVOLUTIONS = ("revolutions_per_minute", "revolutions_per_second", "turn")


def _check_revolutions(text: str, q: Any) -> None:
    """A rotational speed must say revolutions (rpm, rps, rev/s, turn/min): Hz, 1/s and rad/s
    are refused as ambiguous (pint reads Hz as rad/s: "6000 Hz" would be 57 296 rpm, while
    6000 rev/s is 360 000 rpm)."""
    names = dict(q.units._units)
    if any(names.get(n) == 1 for n in _REVOLUTIONS):
        return
    raise QuantityError(
        f"{text!r} is ambiguous for a rotational speed (Hz or 1/s could mean rev/s or rad/s); "
        "give revolutions, e.g. '6000 rpm' or '100 rev/s' (a plain number is rpm).")


_NUMBER_UNIT = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(\S.*?)\s*$")


def temperature_to_si(value: Any) -> float:
    """An absolute temperature (``"-20 degC"``, ``"23 °C"``, ``"253.15 K"``, or K) in K.

    Offset units (°C, °F) cannot be multiplied in pint, so ``"<number> <unit>"``
    is read as ``Quantity(number, unit)``. Their conversion is rounded to 12
    significant digits, so ``"-20 degC"`` gives 253.15 K, not 253.14999999999998.
    """
    if isinstance(value, str):
        m = _NUMBER_UNIT.match(value.replace("\u2212", "-"))
        if m:
            ureg = unit_registry()
            try:
                q = ureg.Quantity(float(m.group(1)), m.group(2))
                offset = ureg.Quantity(0.0, m.group(2)).to("K").magnitude != 0.0
                mag = float(q.to("K").magnitude)
            except Exception:  # undefined unit, wrong dimension: say so below
                pass
            else:
                return float(f"{mag:.12g}") if offset else mag
            raise QuantityError(f"{value!r} is not an absolute temperature; write e.g. "
                                "'-20 degC', '23 °C' or '253.15 K'.")
    return to_si(value, "K")


def _example_value(si: str) -> str:
    return {"m": "40 mm", "kg": "200 kg", "kg*m^2": "38 kg*m^2", "N/m": "15 kN/m",
            "N*s/m": "1.0 kN*s/m", "rad": "10 deg", "Pa": "5.5 MPa", "s": "1e-9 s",
            "kg/m^3": "1100 kg/m^3", "": "0.1", "N*m": "110 N*m", "W": "40 kW",
            "rpm": "6000 rpm", "kg*m": "4e-5 kg*m"}.get(si, f"1 {si}")


def _example(field: str) -> str:
    for units in (VEHICLE_UNITS, MOUNT_UNITS, POINT_UNITS, MATERIAL_UNITS, MOTOR_UNITS):
        if field in units:
            si = units[field][0]
            return f"e.g. {field} = {_example_value(si)!r}, in [{si or 'dimensionless'}]"
    return {"name": 'e.g. name = "front_vertical"',
            "mounts": "one [[vehicle.mounts]] table per mount",
            "orders": "one [[vehicle.motor.orders]] table per order",
            "pole_pairs": "e.g. pole_pairs = 4", "slots": "e.g. slots = 48",
            "on_powertrain": 'e.g. on_powertrain = { x = "325 mm", y = "20 mm" }',
            "on_frame": 'e.g. on_frame = { x = "325 mm", y = "0 mm" }',
            "material": "a [vehicle.mounts.material] table after the mount"}.get(field, "")


_OWNER = re.compile(r"^(?:Vehicle|Material|Point|Motor|MotorOrder|Mount(?: '[^']*')?): (\w+)\b")


def _blame(key: str, message: str, fields: dict) -> str:
    """Key path of the field a ParameterError message names (else the table's)."""
    m = _OWNER.match(message)
    if m and m.group(1) in fields:
        return f"{key}.{m.group(1)}"
    if key == "vehicle" and "mount" in message:
        return "vehicle.mounts"
    return key


_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]*?)\s*\]")
_PART = re.compile(r"([^.\[]+)(?:\[(\d+)\])?")


def find_line(text: str, key: str) -> int | None:
    """1-based line of a key path such as ``vehicle.mounts[1].material.E0`` (a scan)."""
    lines = [ln.split("#", 1)[0] for ln in text.splitlines()]
    lo, hi, found, prefix = 0, len(lines), None, ""
    for name, idx in _PART.findall(key):
        full = f"{prefix}.{name}" if prefix else name
        hit, end = None, hi
        if idx:
            heads = [i for i in range(lo, hi) if (h := _HEADER.match(lines[i]))
                     and h.group(1) == "[[" and h.group(2).replace(" ", "") == full]
            if int(idx) < len(heads):
                hit = heads[int(idx)]
                end = heads[int(idx) + 1] if int(idx) + 1 < len(heads) else hi
        else:
            pat = re.compile(rf"(^|[\s{{,.]){re.escape(name)}\s*[=.]")
            for i in range(lo, hi):
                h = _HEADER.match(lines[i])
                if (h.group(2).replace(" ", "") == full) if h else pat.search(lines[i]):
                    hit = i
                    break
        if hit is None:
            break
        found, lo, hi, prefix = hit + 1, hit, end, full
    return found


def loads_vehicle(text: str, *, path: str | None = None) -> Vehicle:
    """Read a vehicle from TOML text.

    Parameters
    ----------
    text : str
        The TOML document, with a ``[vehicle]`` table (see the module docstring).
    path : str, optional
        File name used in error messages.

    Raises
    ------
    ConfigError
        Naming the key path and line, for a TOML syntax error, a missing or
        unknown key, an unparseable quantity, a wrong unit dimension, or a
        value the dataclasses reject.
    """
    return TableReader(text, path).vehicle(parse_toml(text, path))


def parse_toml(text: str, path: str | None = None) -> dict[str, Any]:
    """The parsed TOML document; a syntax error is a :class:`ConfigError` with its line."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        m = re.search(r"line (\d+)", str(err))
        raise ConfigError(f"invalid TOML: {err}", line=int(m.group(1)) if m else None,
                          path=path) from None


def load_vehicle(path: str | Path) -> Vehicle:
    """Read a vehicle from a TOML file (see :func:`loads_vehicle`)."""
    path = Path(path)
    return loads_vehicle(read_text(path, "vehicle file"), path=str(path))


def preset_path(name: str) -> Path:
    """Path of a vehicle file shipped with the package, e.g. ``preset_path("paper_2025")``."""
    p = PRESET_DIR / f"{name}.toml"
    if not p.is_file():
        known = sorted(f.stem for f in p.parent.glob("*.toml"))
        raise KeyError(f"no preset {name!r}; presets are {known}")
    return p


# --------------------------------------------------------------------------- writing

def _fmt(x: float) -> str:
    """Shortest exact text of ``x``: ``40``, ``0.325``, ``1e8``, ``1.5e-09``."""
    if not (x.is_integer() and abs(x) < 1e17):
        return repr(x)
    digits = str(abs(int(x)))
    mant = digits.rstrip("0")
    zeros = len(digits) - len(mant)
    if zeros < 6:
        return str(int(x))
    sign = "-" if x < 0 else ""
    return f"{sign}{mant[0]}{'.' + mant[1:] if len(mant) > 1 else ''}e{zeros + len(mant) - 1}"


def quantity_str(value: float, si: str, unit: str) -> str:
    """TOML text of ``value`` [si], in ``unit`` when that reads back exactly."""
    value = float(value)
    if not si:
        return repr(value)
    if unit != si:
        scale = float(unit_registry().Quantity(1.0, unit).to(si).magnitude)
        d = value / scale
        for cand in (d, math.nextafter(d, math.inf), math.nextafter(d, -math.inf)):
            s = f"{_fmt(cand)} {unit}"
            if to_si(s, si) == value:
                return f'"{s}"'
    s = f"{_fmt(value)} {si}"
    return f'"{s}"' if to_si(s, si) == value else repr(value)


def _lines(obj: Any, units: dict[str, tuple[str, str]]) -> list[str]:
    return [f"{f} = {quantity_str(getattr(obj, f), si, u)}" for f, (si, u) in units.items()]


def _point(pt: Point) -> str:
    return "{ " + ", ".join(_lines(pt, POINT_UNITS)) + " }"


def _material_lines(material: Material) -> list[str]:
    k = ([f"shape_k = {quantity_str(material.shape_k, '', '')}"]
         if material.shape_k != SHAPE_K_DEFAULT else [])       # a pad's files unchanged
    return [f'law = "{material.law}"',
            *_lines(material, {f: MATERIAL_UNITS[f] for f in material.fields}), *k]


def dump_material(material: Material, comment: str = "") -> str:
    """TOML text of ``material`` as a ``[vehicle.mounts.material]`` table (a snippet to
    paste after a ``[[vehicle.mounts]]`` of a vehicle file); ``comment`` lines go first."""
    head = [f"# {ln}" if ln else "#" for ln in comment.splitlines()]
    return "\n".join([*head, "[vehicle.mounts.material]", *_material_lines(material)]) + "\n"


def dump_vehicle(vehicle: Vehicle) -> str:
    """TOML text of ``vehicle``, with units, such that ``loads_vehicle(text) == vehicle``.

    Values are written in readable units (mm, kN/m, MPa, deg, ...) with full
    float precision; a value that would not read back bit-exactly in that
    unit is written in SI instead.
    """
    out = ["# mountopt vehicle file: quantities are strings with units (plain numbers are SI).",
           "", "[vehicle]", *_lines(vehicle, VEHICLE_UNITS)]
    for mt in vehicle.mounts:
        name = mt.name.replace("\\", "\\\\").replace('"', '\\"')
        out += ["", "[[vehicle.mounts]]", f'name = "{name}"',
                f"angle = {quantity_str(mt.angle, *MOUNT_UNITS['angle'])}",
                f"on_powertrain = {_point(mt.on_powertrain)}",
                f"on_frame = {_point(mt.on_frame)}",
                f"D = {quantity_str(mt.D, *MOUNT_UNITS['D'])}",
                f"h = {quantity_str(mt.h, *MOUNT_UNITS['h'])}",
                f"temperature = {quantity_str(mt.temperature, 'K', 'K')}",
                *(["block = true"] if mt.block else []),
                "", "[vehicle.mounts.material]", *_material_lines(mt.material)]
    out += _receiver_lines(vehicle) + _frame_lines(vehicle.frame)
    if vehicle.motor is not None:
        mo = vehicle.motor
        out += ["", "[vehicle.motor]", *(f"{c} = {getattr(mo, c)}" for c in _MOTOR_COUNTS),
                *_lines(mo, MOTOR_UNITS)]
        for od in mo.orders:
            out += ["", "[[vehicle.motor.orders]]", f'channel = "{od.channel}"',
                    *_lines(od, ORDER_UNITS)]
    return "\n".join(out) + "\n"


def _receiver_lines(vehicle: Vehicle) -> list[str]:
    """``[vehicle.receivers]`` when they are not the default ones (preset files unchanged)."""
    default = tuple((n, Point(x=a, y=b)) for n, (a, b) in DEFAULT_RECEIVERS)
    if vehicle.receivers == default:
        return []
    return ["", "[vehicle.receivers]", *(f"{n} = {_point(pt)}" for n, pt in vehicle.receivers)]


def _frame_lines(frame: FrameModes | None) -> list[str]:
    """``[vehicle.frame]``: the beam preset's fields, or the modal data written inline."""
    if frame is None:
        return []
    if frame.beam is not None:
        bm = frame.beam
        return ["", "[vehicle.frame]", 'preset = "uniform_beam"', f"n_modes = {bm.n_modes}",
                *_lines(bm, BEAM_UNITS)]
    out = ["", "[vehicle.frame]", "points = { " + ", ".join(
        f"{n} = {_point(Point(x=a, y=b))}" for n, (a, b) in zip(frame.points, frame.coordinates))
        + " }"]
    for j in range(frame.n_modes):
        shapes = ", ".join(f"{n} = [{frame.shapes_x[i][j]!r}, {frame.shapes_y[i][j]!r}]"
                           for i, n in enumerate(frame.points))
        out += ["", "[[vehicle.frame.modes]]",
                f"frequency = {quantity_str(frame.frequencies[j], 'Hz', 'Hz')}",
                f"damping = {frame.damping[j]!r}", f"shapes = {{ {shapes} }}"]
    return out


def save_vehicle(vehicle: Vehicle, path: str | Path) -> None:
    """Write ``vehicle`` to a TOML file (see :func:`dump_vehicle`)."""
    Path(path).write_text(dump_vehicle(vehicle), encoding="utf-8")
