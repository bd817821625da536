"""Problem files: a design problem (vehicle, variables, objective, constraints, solver) in TOML.

A problem file is a TOML document; quantities are strings with units, as people
write them, or plain numbers taken as SI (the machinery of :mod:`mountopt.io.vehicle_file`)::

    name = "hf_force"
    vehicle = "paper_2025"      # a preset, a vehicle file relative to this one, or [vehicle]
    mount_model = "chain"       # or a table by mount name
    n_elements = 80             # or a table by mount name

    [[variables]]
    path = "mounts.front_vertical.D"         # '*' matches one name segment
    ties = ["mounts.rear_vertical.D"]
    lower = "20 mm"
    upper = "80 mm"
    name = "D_vertical"                      # also: initial, scale, tie

    [[variables]]
    position = { mount = "front_vertical", axis = "x" }
    lower = "250 mm"
    upper = "400 mm"

    [objective]                              # one metric, or terms = [{weight, metric}]
    type = "PeakForce"
    band = ["1 kHz", "5 kHz"]
    n_frequencies = 500

    [[constraints]]
    type = "at_most"                    # at_least, not_worse_than, range, MountSystemModeBounds
    metric = "StaticSag"                     # a type name, or a table with type and fields
    upper = "5 mm"

    [solver]                                 # keyword arguments of mountopt.design.solve.solve
    jit = false                              # or true, "auto" (on when gcc exists)
    refine = true                            # also quiet, max_refinements, peak_rtol, ...
    [solver.ipopt]                           # IPOPT options (names checked)
    max_iter = 300
    [solver.x0]                              # start values by variable name
    D_vertical = "45 mm"
    [solver.fixed]                           # solve(fixed=): non-design parameters
    m_p = "130 kg"
    [solver.limits]                          # solve(limits=): constraint limits by label
    static_sag = "4 mm"                      # in the metric's unit (relative: plain number)

Keys of the top level: name, description, vehicle (required), mount_model,
n_elements, variables (required), objective (required), constraints, solver,
scenarios, aggregate, nominal_only, uncertain, yield.

The spread of the vehicles produced and driven, stated once for
:func:`~mountopt.studies.yield_check.robust_check` and
:func:`~mountopt.studies.yield_design.solve_for_yield`, and the yield they are held to::

    [yield]
    target = 0.95                            # 0 < target < 1

    [[uncertain]]                            # one draw for every field the path matches
    path = "mounts.*.material.E0"            # (one compound: correlated mounts)
    kind = "normal"                          # normal (mean, sd), uniform (low, high),
    a = 1.0                                  # lognormal (median, sigma of the log)
    b = 0.05                                 # factors on the design's value...

    [[uncertain]]
    path = "mounts.*.temperature"
    kind = "uniform"
    a = "-20 degC"                           # ...or values (relative = false) with units
    b = "60 degC"
    relative = false
A variable has ``path`` (with ``ties``, ``tie`` = equal / shift / scale,
``scale`` = log / linear / a quantity) or ``position``, and ``lower``,
``upper`` (required), ``initial``, ``name``, all in the unit of the field.
Constraint types: ``at_most`` (metric, upper), ``at_least`` (metric, lower),
``not_worse_than`` (metric, fraction), ``range`` (metric, lower, upper,
relative) and ``MountSystemModeBounds`` (f_min, f_max, modulus, name); all take ``name``.
A weighted objective is ``[[objective.terms]]`` tables with ``weight`` and
``metric``.

Metric types are the dataclasses :class:`~mountopt.metrics.force.PeakForce`,
:class:`~mountopt.metrics.ride.RideComfort`, :class:`~mountopt.metrics.closed_form.StaticSag`,
:class:`~mountopt.metrics.closed_form.MountMass`,
:class:`~mountopt.metrics.closed_form.ParameterCombination`,
any other imported :class:`~mountopt.metrics.base.Metric` dataclass by its class name,
or ``"package.module:Class"``. Their fields are the dataclass fields; the SI unit
of a field comes from :data:`METRIC_FIELD_UNITS` or a ``field_units`` class
attribute of the metric (``{"band": ("Hz", "Hz")}``: SI unit, unit written).
Fields without a unit take plain TOML values; ``"none"`` gives None where the
field admits it. Constraint bounds are in the metric's unit (``relative``
bounds are plain fractions).

:func:`dump_problem` writes a :class:`~mountopt.design.problem.DesignProblem` built in
Python back to this format, so that ``loads_problem(dump_problem(p)).problem``
is the same problem (:func:`problems_equal`); a problem that holds something
else (a Python function, an unknown constraint type) raises
:class:`NotRepresentable`. Every malformed file raises
:class:`~mountopt.errors.ConfigError` naming the key path
(``constraints[2].metric.band``) and its line.

This module is the public face; the work is done by :mod:`mountopt.io.problem_reader`
(TOML -> problem), :mod:`mountopt.io.problem_writer` (problem -> TOML) and
:mod:`mountopt.io.problem_schema` (metric types and field units, shared by both).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mountopt.design.problem import DesignProblem
from mountopt.io.files import read_text
from mountopt.io.problem_reader import ProblemReader
from mountopt.io.problem_writer import dump_problem
from mountopt.io.vehicle_file import parse_toml

__all__ = ["ProblemSpec", "load_problem_file", "problem_from_file", "loads_problem",
           "problems_equal", "shipped_problem_files", "find_problem_file", "is_problem_file"]


@dataclass(frozen=True)
class ProblemSpec:
    """A problem file read: the design problem and the keyword arguments of ``solve``.

    Attributes
    ----------
    problem : DesignProblem
    solve_options : dict
        Keyword arguments of :func:`mountopt.design.solve.solve` (``options`` holds
        the IPOPT options).
    path : Path or None
        The file, when read from one.
    description : str
    """

    problem: DesignProblem
    solve_options: Mapping[str, Any] = field(default_factory=dict)
    path: Path | None = None
    description: str = ""

    def solve(self, **overrides: Any) -> Any:
        """Solve with the file's options; ``overrides`` win (``options`` are merged)."""
        from mountopt.design.solve import solve
        kw = dict(self.solve_options)
        opts = {**(kw.pop("options", None) or {}), **(overrides.pop("options", None) or {})}
        kw.update(overrides)
        return solve(self.problem, options=opts, **kw)

    def dumps(self) -> str:
        """The TOML text of this problem (see :func:`dump_problem`)."""
        return dump_problem(self.problem, self.solve_options, description=self.description)


def loads_problem(text: str, path: str | Path | None = None) -> ProblemSpec:
    """Read a problem file from TOML text (see the module docstring).

    Parameters
    ----------
    text : str
    path : str or Path, optional
        File name for messages; a relative vehicle path is relative to its folder.

    Raises
    ------
    ConfigError
        Naming the key path and line, for any malformed entry.
    """
    path = None if path is None else str(path)
    doc = parse_toml(text, path)
    problem, options, description = ProblemReader(text, path).problem(
        doc, Path(path).stem if path else "design")
    return ProblemSpec(problem, options, Path(path) if path else None, description)


def load_problem_file(path: str | Path) -> ProblemSpec:
    """Read a problem file (see :func:`loads_problem`): a path, or the bare name of a
    file shipped in ``mountopt.problems`` (``"hf_force.toml"``)."""
    path = Path(find_problem_file(str(path)))
    return loads_problem(read_text(path, "problem file"), path)


def problem_from_file(path: str | Path, vehicle: Any = None, *, n_elements: int | None = None,
                      sizes: Mapping[str, Mapping[str, Any]] | None = None,
                      **changes: Any) -> DesignProblem:
    """The design problem of a problem file with the changes a ``make_problem()`` offers:
    the one definition of a shipped problem is its file.

    Parameters
    ----------
    path : str or Path
        The problem file.
    vehicle : Vehicle, optional
        Replaces the file's vehicle.
    n_elements : int, optional
        Replaces the file's ``n_elements``.
    sizes : dict, optional
        ``{metric type: {field: value}}``: fields of every objective and
        constraint metric of that type (``{"PeakForce": {"n_frequencies": 200}}``);
        a value None keeps the file's.
    **changes
        Other :class:`~mountopt.design.problem.DesignProblem` fields (``aggregate=``).
    """
    from mountopt.design.constraints import Constraint
    from mountopt.metrics.base import Metric

    problem = load_problem_file(path).problem

    def resized(m: Any) -> Any:
        kw = {k: v for k, v in (sizes or {}).get(type(m).__name__, {}).items()
              if v is not None}
        return dataclasses.replace(m, **kw) if kw else m

    obj = problem.objective
    kw: dict[str, Any] = dict(changes)
    terms = [(w, resized(m)) for w, m in problem.terms]
    if any(r is not m for (_, m), (_, r) in zip(problem.terms, terms)):
        kw["objective"] = terms[0][1] if isinstance(obj, Metric) else terms
    cons = []
    for c in problem.constraints:
        m = resized(c.metric) if isinstance(c, Constraint) else None
        cons.append(c if m is None or m is c.metric else dataclasses.replace(c, metric=m))
    if any(r is not c for c, r in zip(problem.constraints, cons)):
        kw["constraints"] = cons
    if vehicle is not None:
        kw["vehicle"] = vehicle
    if n_elements is not None:
        kw["n_elements"] = n_elements
    # the file's problem is this call's own: unchanged, it is not validated a second time
    return dataclasses.replace(problem, **kw) if kw else problem


def shipped_problem_files() -> dict[str, Path]:
    """The problem files shipped in ``mountopt.problems``, by stem."""
    try:
        import mountopt.problems as pkg
        folders = [Path(p) for p in pkg.__path__]
    except ImportError:
        folders = [Path(__file__).resolve().parents[2] / "problems"]
    return {f.stem: f for d in folders for f in sorted(d.glob("*.toml"))}


def problems_equal(a: DesignProblem, b: DesignProblem) -> bool:
    """Whether two design problems pose the same NLP: vehicle, model options, variables,
    objective terms, constraints, scenarios and name (all numbers compared exactly), and
    state the same spread and yield target."""
    return (a.name == b.name and a.vehicle == b.vehicle and a.mount_model == b.mount_model
            and a.n_elements == b.n_elements and tuple(a.variables) == tuple(b.variables)
            and [(float(w), m) for w, m in a.terms] == [(float(w), m) for w, m in b.terms]
            and tuple(a.constraints) == tuple(b.constraints)
            and tuple(a.scenarios) == tuple(b.scenarios) and a.aggregate == b.aggregate
            and tuple(a.nominal_only) == tuple(b.nominal_only)
            and dict(a.uncertain) == dict(b.uncertain) and a.yield_target == b.yield_target)


def is_problem_file(name: str) -> bool:
    """Whether ``mountopt optimize NAME`` means a problem file (``*.toml`` or a path)."""
    return str(name).endswith(".toml") or os.path.exists(name)


def find_problem_file(name: str) -> str:
    """The path of problem file ``name``: an existing path, or a file shipped in
    ``mountopt.problems`` by its name (``"hf_force.toml"``); FileNotFoundError otherwise."""
    if os.path.exists(name):
        return name
    shipped = shipped_problem_files()
    if os.path.basename(name) == name and name[:-len(".toml")] in shipped:
        return str(shipped[name[:-len(".toml")]])
    raise FileNotFoundError(f"no problem file {name!r} (shipped problem files: "
                            f"{sorted(f + '.toml' for f in shipped)}).")
