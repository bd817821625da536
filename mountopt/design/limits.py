"""Run-time limits of constraints: which keys ``limits=`` accepts and what each names.

A one-sided :class:`~mountopt.design.constraints.Constraint` takes its label
as key; every constraint also takes ``"label.lower"`` / ``"label.upper"``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mountopt.design.constraints import Constraint
from mountopt.errors import DesignError

__all__ = ["parameter_index", "constraint_sides", "limit_keys", "limit_map", "limit_value",
           "real_value"]


def parameter_index(items: Sequence[Any], obj: Any) -> int:
    """Position of ``obj`` in ``items`` by identity (equal constraints may repeat)."""
    for i, c in enumerate(items):
        if c is obj:
            return i
    raise ValueError(f"{obj!r} is not one of the problem's constraints")


def constraint_sides(con: Any) -> list[str]:
    """The sides (``"lower"``, ``"upper"``) on which ``con`` has a bound."""
    return [s for s in ("lower", "upper") if getattr(con, s) is not None]


def limit_keys(cons: Sequence[Any]) -> list[str]:
    """The keys of the effective limits: ``label`` (one-sided) or ``label.lower/upper``."""
    out = []
    for c in cons:
        if isinstance(c, Constraint):
            sides = constraint_sides(c)
            out += [c.label] if len(sides) == 1 else [f"{c.label}.{s}" for s in sides]
    return out


def limit_map(cons: Sequence[Any]) -> dict[str, tuple[int, str]]:
    """Accepted limit keys -> (constraint index or -1 if ambiguous, side)."""
    out: dict[str, tuple[int, str]] = {}
    for ci, c in enumerate(cons):
        if not isinstance(c, Constraint):
            continue
        sides = constraint_sides(c)
        keys = [(f"{c.label}.{s}", s) for s in sides]
        if len(sides) == 1:
            keys.insert(0, (c.label, sides[0]))
        for k, side in keys:
            out[k] = (-1, side) if k in out else (ci, side)
    return out


def limit_value(con: Constraint, side: str) -> float:
    """The constraint's own bound ``side`` (a multiple of the baseline if relative)."""
    return float(getattr(con, side))


def real_value(where: str, key: Any, value: Any, unit: str = "") -> float:
    """``float(value)`` of an override given by name, or a DesignError saying which.

    Parameters
    ----------
    where : str
        The keyword the override came in (``"limits"``, ``"fixed"``).
    key : Any
        The name (label or path pattern) it was given under.
    value : Any
        The value given.
    unit : str, optional
        Appended to "a real number" in the message (e.g. ``" [SI]"``).
    """
    try:
        return float(value)
    except (TypeError, ValueError):
        raise DesignError(f"{where}: the value of {key!r} must be a real number{unit}; got "
                          f"{value!r}.") from None
