"""Packages that are also their main function: ``mountopt.modes(model)``, ``mountopt.explore()``.

``mountopt.modes`` names both a subpackage and its function :func:`~mountopt.modes.modes`.
Python binds the package to the parent's attribute as soon as any of its modules is
imported, so without help ``mo.modes`` would be the function or the package depending on
what ran before. :func:`make_callable` makes the package call its function, so both
readings work at any time.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable
from typing import Any

__all__ = ["make_callable"]


class CallablePackage(types.ModuleType):
    """A package whose call is its main function (set by :func:`make_callable`)."""

    __main_function__: Callable[..., Any]

    def __call__(self, *args: Any, **kw: Any) -> Any:
        return self.__main_function__(*args, **kw)


def make_callable(package: str, function: Callable[..., Any]) -> None:
    """Make the already imported package ``package`` call ``function`` when called."""
    module = sys.modules[package]
    module.__class__ = CallablePackage
    module.__main_function__ = function
