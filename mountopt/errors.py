"""The exceptions of mountopt: one base, :class:`MountoptError`, and its children.

Errors about a value (a parameter, a file entry, an option, an argument) derive
from :class:`ValueError` too, so ``except ValueError`` keeps working; the message
always names the parameter, the value, the accepted range and the unit.
"""

from __future__ import annotations

__all__ = [
    "MountoptError",
    "ParameterError",
    "ConfigError",
    "DesignError",
    "OptionError",
    "NotRepresentable",
    "SweepError",
    "ParetoError",
    "ExecutorError",
    "CompileError",
    "MissingDependencyError",
    "NonFiniteError",
    "BudgetError",
    "FitError",
    "MountoptWarning",
    "ShapeFactorWarning",
]


class MountoptError(Exception):
    """Base class of every error raised by mountopt."""


class ParameterError(MountoptError, ValueError):
    """A parameter is outside its physical range (the message names it)."""


class ConfigError(ParameterError):
    """A file is malformed; the message names the file, the key path and the line.

    Attributes
    ----------
    key : str or None
        Dotted key path, e.g. ``"vehicle.mounts[1].material.E0"``.
    line : int or None
        1-based line of the key in the file, when found.
    path : str or None
        The file, when read from one.
    """

    def __init__(self, message: str, *, key: str | None = None, line: int | None = None,
                 path: str | None = None) -> None:
        self.key, self.line, self.path, self.reason = key, line, path, message
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        elif line is not None:
            where = f"line {line}: "
        super().__init__(f"{where}{key + ': ' if key else ''}{message}")


class DesignError(ParameterError):
    """A design variable or problem is ill-posed (the message names the path)."""


class OptionError(MountoptError, ValueError):
    """An IPOPT option name or value is not accepted (the message names the option)."""


class NotRepresentable(MountoptError, ValueError):
    """A design problem (or solve option) has no problem-file form; the message says why."""


class SweepError(MountoptError, ValueError):
    """A sweep that cannot run as given (the message says what to change)."""


class ParetoError(MountoptError, ValueError):
    """A Pareto study that cannot run as given."""


class ExecutorError(MountoptError, ValueError):
    """An executor argument that is none of the accepted kinds."""


class CompileError(MountoptError, RuntimeError):
    """The C compiler is missing or failed."""


class MissingDependencyError(MountoptError, ImportError):
    """An optional dependency is not installed (the message says which extra to install)."""


class NonFiniteError(MountoptError, ArithmeticError):
    """A computed response, metric or result holds NaN or inf (the message says where)."""


class BudgetError(ParameterError):
    """Work estimated above the memory or time budget, refused before it starts."""


class FitError(ParameterError):
    """Data that the model cannot be fitted to (too few points, no passive law fits)."""


class MountoptWarning(UserWarning):
    """Base class of the warnings of mountopt: a value is accepted, but outside the range
    where the model is known to hold (the message says which and why)."""


class ShapeFactorWarning(MountoptWarning):
    """A bonded block's shape factor S = D/(4h) lies outside 0.1 <= S <= 2, the range of
    the Gent–Lindley apparent modulus (MODEL.md section 13)."""
