"""Reading the ``[solver]`` table of a problem file: the keyword arguments of
:func:`mountopt.design.solve.solve` (IPOPT options, start values, run-time fixed
parameters and constraint limits), every entry checked and an error naming its key
and line. Functions of the reader's state (its text, path, units of the variables and its
checks), called by :class:`~mountopt.io.problem_reader.ProblemReader` for the table."""

from __future__ import annotations

import difflib
import inspect
import math
from typing import TYPE_CHECKING, Any

from mountopt.design.problem import DesignProblem
from mountopt.errors import ConfigError, ParameterError
from mountopt.io.problem_schema import SOLVER_KEYS, name_unit
from mountopt.io.vehicle_file import QuantityError, find_line, to_si
from mountopt.vehicle.parameter_vector import match_paths

if TYPE_CHECKING:
    from mountopt.io.problem_reader import ProblemReader

__all__ = ["read_solver_table"]


def read_solver_table(r: ProblemReader, raw: Any, problem: DesignProblem) -> dict[str, Any]:
    """The keyword arguments of ``solve`` that the ``[solver]`` table ``raw`` gives."""
    from mountopt.design.solve import solve
    t = r.keys(raw, "solver", SOLVER_KEYS)
    accepted = set(inspect.signature(solve).parameters)
    out: dict[str, Any] = {}
    for k in t:
        if k != "ipopt" and k not in accepted:
            raise r.error(f"solver.{k}", f"this version of mountopt.design.solve.solve() "
                                            f"does not take {k!r}.")
    if "ipopt" in t:
        out["options"] = _ipopt(r, t["ipopt"])
    for k in ("quiet", "refine"):
        if k in t:
            out[k] = r.typed(t[k], f"solver.{k}", bool, "true or false")
    if "jit" in t:
        jit = r.typed(t["jit"], "solver.jit", (bool, str), 'true, false or "auto"')
        if isinstance(jit, str) and jit != "auto":
            raise r.error("solver.jit", f'must be true, false or "auto"; got {jit!r}.')
        from mountopt.design.compiled import default_jit
        out["jit"] = default_jit(None if jit == "auto" else jit)
    for k in ("max_refinements", "verify_factor"):
        if k in t:
            v = r.typed(t[k], f"solver.{k}", int, "an integer")
            if v < (0 if k == "max_refinements" else 1):
                raise r.error(f"solver.{k}", f"must be >= "
                                 f"{0 if k == 'max_refinements' else 1}; got {v}.")
            out[k] = v
    if "peak_rtol" in t:
        v = r.q(t["peak_rtol"], "solver.peak_rtol", "")
        if not (math.isfinite(v) and v > 0):
            raise r.error("solver.peak_rtol", f"must be > 0; got {v!r}.")
        out["peak_rtol"] = v
    if "cache_dir" in t:
        out["cache_dir"] = str(r.base / r.typed(t["cache_dir"], "solver.cache_dir",
                                                      str, "a directory"))
    if "x0" in t:
        units = {b.var.label: r.var_units[b.var.label][0] for b in problem.bound}
        tab = r.keys(t["x0"], "solver.x0", tuple(units))
        out["x0"] = {n: r.q(v, f"solver.x0.{n}", units[n]) for n, v in tab.items()}
    if "fixed" in t:
        out["fixed"] = _fixed(r, t["fixed"], problem)
    if "limits" in t:
        out["limits"] = _limits(r, t["limits"], problem)
    return out

def _entry_error(r: ProblemReader, table: str, name: str, message: str) -> ConfigError:
    """An error at entry ``name`` of ``table`` (its line: the first one after the
    table's header that mentions the name's last segment)."""
    start = find_line(r.text, table)
    line = start
    if start is not None:
        last = name.rsplit(".", 1)[-1]
        for i, ln in enumerate(r.text.splitlines()[start:], start + 1):
            if ln.lstrip().startswith("["):
                break
            if last in ln.split("#", 1)[0]:
                line = i
                break
    return ConfigError(message, key=f'{table}."{name}"', line=line, path=r.path)

def _fixed(r: ProblemReader, raw: Any, problem: DesignProblem) -> dict[str, float]:
    out = {}
    for name, v in r.dotted(raw, "solver.fixed"):
        hit = match_paths(name, problem.names)
        units = {name_unit(n)[0] for n in hit}
        if len(units) != 1:
            raise _entry_error(r, "solver.fixed", name, (
                "matches no parameter of the vehicle (names of "
                "mountopt.vehicle.parameter_vector.parameter_names)." if not units else
                f"matches fields of different units {sorted(units)}."))
        try:
            out[name] = to_si(v, units.pop())
            problem.vehicle_at({}, problem.fixed_vector({name: out[name]})[1])
        except QuantityError as err:
            raise _entry_error(r, "solver.fixed", name, str(err)) from None
        except ParameterError as err:
            raise _entry_error(r, "solver.fixed", name, str(err)) from None
    try:                     # the overridden vehicle, at the start values of the design
        problem.vehicle_at({}, problem.fixed_vector(out)[1])
    except ParameterError as err:
        raise r.error("solver.fixed", str(err)) from None
    return out

def _limits(r: ProblemReader, raw: Any, problem: DesignProblem) -> dict[str, float]:
    from mountopt.design.limits import limit_map
    lmap = limit_map(problem.constraints)
    out = {}
    for name, v in r.dotted(raw, "solver.limits"):
        if name not in lmap or lmap[name][0] < 0:
            why = ("names several constraints; give them distinct names" if name in lmap
                   else f"unknown constraint label; labels are {problem.limit_labels()} "
                        "(MountSystemModeBounds take no run-time limits)")
            raise _entry_error(r, "solver.limits", name, f"{why}.")
        con = problem.constraints[lmap[name][0]]
        try:
            out[name] = to_si(v, "" if con.relative else str(con.metric.unit))
        except QuantityError as err:
            raise _entry_error(r, "solver.limits", name, str(err)) from None
    return out

def _ipopt(r: ProblemReader, raw: Any) -> dict[str, Any]:
    from mountopt.design.solver_options import ipopt_option_names
    if not isinstance(raw, dict):
        raise r.error("solver.ipopt", f"must be a table of IPOPT options; got {raw!r}.")
    names = set(ipopt_option_names()) | {"sb"}
    out = {}
    for k, v in raw.items():
        if len(names) > 100 and k not in names:
            close = difflib.get_close_matches(k, sorted(names), n=3)
            raise r.error(f"solver.ipopt.{k}", "unknown IPOPT option."
                             + (f" Did you mean {close}?" if close else "")
                             + " See https://coin-or.github.io/Ipopt/OPTIONS.html.")
        if isinstance(v, bool):
            v = "yes" if v else "no"
        out[k] = r.typed(v, f"solver.ipopt.{k}", (int, float, str),
                            "a number, a string or true/false")
    return out
