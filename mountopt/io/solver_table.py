"""Reading the ``[solver]`` table of a problem file: the keyword arguments of
:func:`mountopt.design.solve.solve` (IPOPT options, start values, run-time fixed
parameters and constraint limits), every entry checked and an error naming its key
and line (a part of :class:`~mountopt.io.problem_reader.ProblemReader`)."""

from __future__ import annotations

import difflib
import inspect
import math
from typing import Any

from mountopt.design.problem import DesignProblem
from mountopt.errors import ParameterError
from mountopt.io.problem_schema import SOLVER_KEYS, name_unit
from mountopt.io.vehicle_file import ConfigError, QuantityError, find_line, to_si
from mountopt.vehicle.parameter_vector import match_paths

__all__ = ["SolverTableReader"]


class SolverTableReader:
    """The ``[solver]`` methods of the problem reader (it gives ``keys``, ``typed``,
    ``q``, ``error``, ``var_units``, ``base``, ``text`` and ``path``)."""

    keys: Any
    typed: Any
    q: Any
    error: Any
    var_units: dict
    base: Any
    text: str
    path: Any

    def solver(self, raw: Any, problem: DesignProblem) -> dict[str, Any]:
        from mountopt.design.solve import solve
        t = self.keys(raw, "solver", SOLVER_KEYS)
        accepted = set(inspect.signature(solve).parameters)
        out: dict[str, Any] = {}
        for k in t:
            if k != "ipopt" and k not in accepted:
                raise self.error(f"solver.{k}", f"this version of mountopt.design.solve.solve() "
                                                f"does not take {k!r}.")
        if "ipopt" in t:
            out["options"] = self.ipopt(t["ipopt"])
        for k in ("quiet", "refine"):
            if k in t:
                out[k] = self.typed(t[k], f"solver.{k}", bool, "true or false")
        if "jit" in t:
            jit = self.typed(t["jit"], "solver.jit", (bool, str), 'true, false or "auto"')
            if isinstance(jit, str) and jit != "auto":
                raise self.error("solver.jit", f'must be true, false or "auto"; got {jit!r}.')
            from mountopt.design.compiled import default_jit
            out["jit"] = default_jit(None if jit == "auto" else jit)
        for k in ("max_refinements", "verify_factor"):
            if k in t:
                v = self.typed(t[k], f"solver.{k}", int, "an integer")
                if v < (0 if k == "max_refinements" else 1):
                    raise self.error(f"solver.{k}", f"must be >= "
                                     f"{0 if k == 'max_refinements' else 1}; got {v}.")
                out[k] = v
        if "peak_rtol" in t:
            v = self.q(t["peak_rtol"], "solver.peak_rtol", "")
            if not (math.isfinite(v) and v > 0):
                raise self.error("solver.peak_rtol", f"must be > 0; got {v!r}.")
            out["peak_rtol"] = v
        if "cache_dir" in t:
            out["cache_dir"] = str(self.base / self.typed(t["cache_dir"], "solver.cache_dir",
                                                          str, "a directory"))
        if "x0" in t:
            units = {b.var.label: self.var_units[b.var.label][0] for b in problem.bound}
            tab = self.keys(t["x0"], "solver.x0", tuple(units))
            out["x0"] = {n: self.q(v, f"solver.x0.{n}", units[n]) for n, v in tab.items()}
        if "fixed" in t:
            out["fixed"] = self.fixed(t["fixed"], problem)
        if "limits" in t:
            out["limits"] = self.limits(t["limits"], problem)
        return out

    def dotted(self, raw: Any, key: str) -> list[tuple[str, Any]]:
        """(dotted name, value) of a table whose keys are dotted names, quoted or not."""
        if not isinstance(raw, dict):
            raise self.error(key, f"must be a table; got {raw!r}.")
        out = []
        for k, v in raw.items():
            if isinstance(v, dict):
                out += [(f"{k}.{n}", x) for n, x in self.dotted(v, key)]
            else:
                out.append((k, v))
        return out

    def entry_error(self, table: str, name: str, message: str) -> ConfigError:
        """An error at entry ``name`` of ``table`` (its line: the first one after the
        table's header that mentions the name's last segment)."""
        start = find_line(self.text, table)
        line = start
        if start is not None:
            last = name.rsplit(".", 1)[-1]
            for i, ln in enumerate(self.text.splitlines()[start:], start + 1):
                if ln.lstrip().startswith("["):
                    break
                if last in ln.split("#", 1)[0]:
                    line = i
                    break
        return ConfigError(message, key=f'{table}."{name}"', line=line, path=self.path)

    def fixed(self, raw: Any, problem: DesignProblem) -> dict[str, float]:
        out = {}
        for name, v in self.dotted(raw, "solver.fixed"):
            hit = match_paths(name, problem.names)
            units = {name_unit(n)[0] for n in hit}
            if len(units) != 1:
                raise self.entry_error("solver.fixed", name, (
                    "matches no parameter of the vehicle (names of "
                    "mountopt.vehicle.parameter_vector.parameter_names)." if not units else
                    f"matches fields of different units {sorted(units)}."))
            try:
                out[name] = to_si(v, units.pop())
                problem.vehicle_at({}, problem.fixed_vector({name: out[name]})[1])
            except QuantityError as err:
                raise self.entry_error("solver.fixed", name, str(err)) from None
            except ParameterError as err:
                raise self.entry_error("solver.fixed", name, str(err)) from None
        try:                     # the overridden vehicle, at the start values of the design
            problem.vehicle_at({}, problem.fixed_vector(out)[1])
        except ParameterError as err:
            raise self.error("solver.fixed", str(err)) from None
        return out

    def limits(self, raw: Any, problem: DesignProblem) -> dict[str, float]:
        from mountopt.design.limits import limit_map
        lmap = limit_map(problem.constraints)
        out = {}
        for name, v in self.dotted(raw, "solver.limits"):
            if name not in lmap or lmap[name][0] < 0:
                why = ("names several constraints; give them distinct names" if name in lmap
                       else f"unknown constraint label; labels are {problem.limit_labels()} "
                            "(MountSystemModeBounds take no run-time limits)")
                raise self.entry_error("solver.limits", name, f"{why}.")
            con = problem.constraints[lmap[name][0]]
            try:
                out[name] = to_si(v, "" if con.relative else str(con.metric.unit))
            except QuantityError as err:
                raise self.entry_error("solver.limits", name, str(err)) from None
        return out

    def ipopt(self, raw: Any) -> dict[str, Any]:
        from mountopt.design.solver_options import ipopt_option_names
        if not isinstance(raw, dict):
            raise self.error("solver.ipopt", f"must be a table of IPOPT options; got {raw!r}.")
        names = set(ipopt_option_names()) | {"sb"}
        out = {}
        for k, v in raw.items():
            if len(names) > 100 and k not in names:
                close = difflib.get_close_matches(k, sorted(names), n=3)
                raise self.error(f"solver.ipopt.{k}", "unknown IPOPT option."
                                 + (f" Did you mean {close}?" if close else "")
                                 + " See https://coin-or.github.io/Ipopt/OPTIONS.html.")
            if isinstance(v, bool):
                v = "yes" if v else "no"
            out[k] = self.typed(v, f"solver.ipopt.{k}", (int, float, str),
                                "a number, a string or true/false")
        return out
