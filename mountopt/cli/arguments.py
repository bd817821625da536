"""Command-line arguments that fail in one line: the parser and the checked value types.

:class:`ArgumentParser` reports a bad argument as one line, ``<prog>: error:
argument --rows: must be an integer >= 1; got '0'``, and exits with status 2
(no usage block, no traceback). The types :func:`integer`, :func:`real` and
:func:`in_range` check a value as it is parsed, so the message names the flag;
:func:`in_range` takes a :class:`mountopt.vehicle.validation.Range`, the same
table as the API. :func:`real_list` parses ``v1,v2,...``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from typing import Any, NoReturn

from mountopt.errors import ParameterError
from mountopt.vehicle.validation import Range, check_range

__all__ = ["ArgumentParser", "integer", "real", "in_range", "real_list", "flag_error"]


class ArgumentParser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def flag_error(flag: str, message: str) -> ParameterError:
    """A ParameterError whose message starts with the flag, e.g. ``--f-min: ...``."""
    return ParameterError(f"{flag}: {message}")


def integer(lo: int | None = None, hi: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer with lo <= n <= hi."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None
        if (lo is not None and n < lo) or (hi is not None and n > hi):
            want = " and ".join(s for s in (f">= {lo}" if lo is not None else "",
                                            f"<= {hi}" if hi is not None else "") if s)
            raise argparse.ArgumentTypeError(f"must be an integer {want}; got {text!r}")
        return n
    parse.__name__ = "integer"
    return parse


def _number(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number; got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite; got {text!r}")
    return v


def real(lo: float | None = None, hi: float | None = None, unit: str = "", *,
         lo_open: bool = True) -> Callable[[str], float]:
    """An argparse type: a finite number in (lo, hi] (``lo_open=False``: [lo, hi])."""
    return in_range(Range(unit, lo, hi, lo_open=lo_open))


def in_range(rng: Range) -> Callable[[str], float]:
    """An argparse type checking a number against a :class:`Range` of the validation table."""
    def parse(text: str) -> float:
        v = _number(text)
        try:
            return check_range("value", v, rng)
        except ParameterError as err:
            msg = str(err).split("; got", 1)[0].removeprefix("value ")
            raise argparse.ArgumentTypeError(f"{msg}; got {text!r}") from None
    parse.__name__ = "number"
    return parse


def real_list(flag: str, text: str, parse: Any = None) -> list[float]:
    """``v1,v2,...`` as floats; ParameterError naming ``flag`` and the bad entry."""
    out = []
    for item in text.split(","):
        try:
            out.append(_number(item.strip()) if parse is None else parse(item.strip()))
        except argparse.ArgumentTypeError as err:
            raise flag_error(flag, f"each comma-separated value {err}") from None
    return out
