"""IPOPT options of the design solves: one defaults dict, user options merged, names checked.

The defaults (:data:`DEFAULT_IPOPT_OPTIONS`) are the result of trials on the
problems of ``problems/``: ``hessian_approximation="limited-memory"`` (about
ten design variables; the exact Hessian of the 500-frequency graph would cost
far more than it saves); the adaptive barrier update with the *probing* oracle
(iterations on ``hf_force`` / ``ride_comfort``, N = 80, 500 frequencies:
probing 113 / 50, quality-function 50 / 136, monotone 132 / 94, to the same
optima); and ``honor_original_bounds``, so a returned design never leaves its
bounds. A run from an infeasible start switches to a monotone barrier from 10⁻³
(:data:`INFEASIBLE_START_OPTIONS`, :func:`start_options`). Unknown option names
are rejected against the option list that the linked IPOPT itself documents,
and values against the type and range it documents.
"""

from __future__ import annotations

import contextlib
import difflib
import io
import math
import os
import re
import tempfile
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import OptionError

__all__ = ["DEFAULT_IPOPT_OPTIONS", "SUCCESS_STATUSES", "INFEASIBLE_START_OPTIONS",
           "INFEASIBLE_START_VIOLATION", "ipopt_option_names", "ipopt_options",
           "check_option_value", "options_for_start", "start_options", "start_violation",
           "user_option_names"]

DEFAULT_IPOPT_OPTIONS: dict[str, Any] = {
    "hessian_approximation": "limited-memory",
    "limited_memory_max_history": 10,
    "tol": 1e-8,
    "acceptable_tol": 1e-6,
    "acceptable_iter": 10,
    "max_iter": 300,
    "mu_strategy": "adaptive",
    "mu_oracle": "probing",
    "honor_original_bounds": "yes",
    "print_level": 5,
}
"""IPOPT options of every solve; the user's ``options`` are merged over these."""

SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

INFEASIBLE_START_OPTIONS: dict[str, Any] = {"mu_strategy": "monotone", "mu_init": 1e-3}
"""Barrier strategy from an infeasible start (unless the user sets ``mu_strategy``/``mu_*``)."""

INFEASIBLE_START_VIOLATION = 1e-4
"""Largest row violation of a start point still taken as feasible (IPOPT's default
``constr_viol_tol``; the rows are scaled by their baselines)."""

_BARRIER_OPTIONS = ("mu_strategy", "mu_oracle", "mu_init")


def start_violation(x: np.ndarray, g: np.ndarray, lbx: np.ndarray, ubx: np.ndarray,
                    lbg: np.ndarray, ubg: np.ndarray) -> float:
    """Largest violation of a point's bounds and rows (0 for a feasible point)."""
    parts = [np.zeros(1), lbx - x, x - ubx, lbg - g, g - ubg]
    return float(np.nanmax(np.concatenate([np.asarray(a, dtype=float).ravel()
                                           for a in parts])))


def start_options(opts: Mapping[str, Any], user: set[str], violation: float
                  ) -> dict[str, Any]:
    """``opts`` with :data:`INFEASIBLE_START_OPTIONS` when the start is infeasible and
    the user chose no barrier option (names in ``user``, without the prefix).

    A warm start (``warm_start_init_point``) is left alone: it hands IPOPT the
    previous multipliers, and the probing oracle then picks a small μ itself.
    """
    out = dict(opts)
    if (violation > INFEASIBLE_START_VIOLATION and not user & set(_BARRIER_OPTIONS)
            and opts.get("warm_start_init_point") != "yes"):
        out.pop("mu_oracle", None)
        out.update(INFEASIBLE_START_OPTIONS)
    return out


def options_for_start(opts: Mapping[str, Any], user: set[str], fun: Any, x: np.ndarray,
                      p: np.ndarray, bounds: tuple[np.ndarray, ...]) -> dict[str, Any]:
    """:func:`start_options` for the start x of the NLP ``fun(x, p) -> (f, g)`` with
    ``bounds = (lbx, ubx, lbg, ubg)``."""
    g0 = np.array(fun(x, p)[1], dtype=float).ravel()
    return start_options(opts, user, start_violation(x, g0, *bounds))


def user_option_names(options: Mapping[str, Any] | None) -> set[str]:
    """The option names the user gave, without the ``"ipopt."`` prefix."""
    return {k[len("ipopt."):] if k.startswith("ipopt.") else k for k in (options or {})}


_IPOPT_NAMES: list[str] | None = None
_IPOPT_SPECS: dict[str, tuple[str, float, bool, float, bool]] = {}
_NUMERIC_SPEC = re.compile(r"^([a-z][a-z0-9_]+) {2,}(\S+) (<=?) +\( *(\S+)\) (<=?) +(\S+)", re.M)


def ipopt_option_names() -> list[str]:
    """All option names of the linked IPOPT, read from its own documentation output.

    IPOPT prints the documentation of every option (``print_options_documentation``);
    it is captured from the C-level stdout once and cached.
    """
    global _IPOPT_NAMES
    if _IPOPT_NAMES is None:
        x = ca.MX.sym("x")
        opts = {"ipopt.print_options_documentation": "yes",
                "ipopt.print_advanced_options": "yes", "ipopt.max_iter": 0,
                "print_time": False}
        # IPOPT prints the documentation while the solver is created, from C++.
        text = _capture_output(lambda: ca.nlpsol("doc", "ipopt", {"x": x, "f": x**2},
                                                 opts)(x0=1.0))
        _IPOPT_NAMES = sorted(set(re.findall(r"^([a-z][a-z0-9_]+) {2,}", text, re.M)))
        # the plain text gives the ranges, the doxygen text the types: an integer-looking
        # default (mu_max's 100000) does not make an option an integer one
        dox = _capture_output(lambda: ca.nlpsol(
            "doc", "ipopt", {"x": x, "f": x**2},
            {**opts, "ipopt.print_options_mode": "doxygen"})(x0=1.0))
        integer = set(re.findall(r"<strong>([a-z][a-z0-9_]+)</strong>(?:(?!<strong>).)*?"
                                 r"this integer option", dox, re.S))
        for name, lo, lo_op, default, hi_op, hi in _NUMERIC_SPEC.findall(text):
            if integer:
                kind = "integer" if name in integer else "number"
            else:                            # no doxygen text: guess from the default
                kind = "integer" if re.fullmatch(r"-?\d+", default) else "number"
            _IPOPT_SPECS[name] = (kind, float(lo), lo_op == "<", float(hi), hi_op == "<")
    return list(_IPOPT_NAMES)


def check_option_value(name: str, value: Any) -> None:
    """Check an IPOPT option value against the type and range IPOPT documents for it.

    Raises
    ------
    OptionError
        Naming the option, the value, the expected type and the range.
    """
    ipopt_option_names()
    spec = _IPOPT_SPECS.get(name)
    if spec is None:                         # a string option (or the list was not read)
        if name in (_IPOPT_NAMES or []) and not isinstance(value, str) and name != "sb":
            raise OptionError(f"IPOPT option {name!r} takes a string; got {value!r}.")
        return
    kind, lo, lo_open, hi, hi_open = spec
    ok_type = (not isinstance(value, bool) and isinstance(value, (int, float, np.integer,
                                                                  np.floating))
               and (kind == "number" or float(value).is_integer()))
    rng = (f"{lo:g} {'<' if lo_open else '<='} {name} {'<' if hi_open else '<='} {hi:g}")
    if not ok_type:
        want = "an integer" if kind == "integer" else "a number"
        raise OptionError(f"IPOPT option {name!r} takes {want} with {rng}; got {value!r} "
                          f"({type(value).__name__}).")
    v = float(value)
    if (not math.isfinite(v) or (v <= lo if lo_open else v < lo)
            or (v >= hi if hi_open else v > hi)):
        raise OptionError(f"IPOPT option {name!r} must satisfy {rng}; got {value!r}.")


def _capture_output(fn: Any) -> str:
    """Run ``fn()`` and return what it printed: CasADi routes IPOPT's journal through
    Python's ``sys.stdout``; anything written by C stdio to descriptor 1 is caught too."""
    import ctypes
    import sys
    try:
        libc = ctypes.CDLL(None)
    except OSError:  # pragma: no cover - no C library handle (e.g. Windows)
        libc = None
    sys.stdout.flush()
    buf = io.StringIO()
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = os.dup(1)
        try:
            os.dup2(tmp.fileno(), 1)
            with contextlib.redirect_stdout(buf):
                fn()
        finally:
            if libc is not None:
                libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        return buf.getvalue() + tmp.read().decode(errors="replace")


def ipopt_options(options: Mapping[str, Any] | None, quiet: bool) -> dict[str, Any]:
    """Defaults merged with the user's IPOPT options; unknown names rejected.

    Parameters
    ----------
    options : mapping, optional
        IPOPT options, names with or without the ``"ipopt."`` prefix.
    quiet : bool
        Silence IPOPT (``print_level`` 0, no banner).

    Raises
    ------
    OptionError
        For a name IPOPT does not document (with close matches). If the list
        could not be read, CasADi's own check at solver creation still rejects
        unknown names.
    """
    merged = dict(DEFAULT_IPOPT_OPTIONS)
    if quiet:
        merged["print_level"] = 0
        merged["sb"] = "yes"
    for k, v in (options or {}).items():
        name = k[len("ipopt."):] if k.startswith("ipopt.") else k
        merged[name] = v
    user = {k[len("ipopt."):] if k.startswith("ipopt.") else k for k in (options or {})}
    names = set(ipopt_option_names()) | {"sb"} if user else set()
    if len(names) > 100:                    # the documentation was read
        unknown = sorted(user - names)
        if unknown:
            hints = {u: difflib.get_close_matches(u, sorted(names), n=3) for u in unknown}
            raise OptionError(
                "unknown IPOPT option(s): " + "; ".join(
                    f"{u!r}" + (f" (did you mean {h}?)" if h else "") for u, h in hints.items())
                + ". See https://coin-or.github.io/Ipopt/OPTIONS.html.")
        for name in sorted(user):
            check_option_value(name, merged[name])
    return merged
