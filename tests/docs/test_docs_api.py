"""Every public name of ``import mountopt as mo`` has a page in the API reference.

The pages are written by the manual's extension (``docs/_ext/mountopt_docs.py``) from the
package at build time; here they are written into a temporary directory and read back
independently: each page's directive (``autoclass``, ``autofunction``, ``automodule``,
``py:data``) is resolved by import, and every name of ``mo.__all__`` and of each
subpackage's ``__all__`` must be the very object one of the pages documents.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

import pytest

pytest.importorskip("sphinx")
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "_ext"))

import mountopt as mo  # noqa: E402

DIRECTIVE = re.compile(r"^\.\. (currentmodule|auto\w+|py:data):: (\S+)", re.M)


def _resolve(dotted: str):
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


@pytest.fixture(scope="module")
def documented(tmp_path_factory):
    import mountopt_docs
    api = tmp_path_factory.mktemp("api")
    written = mountopt_docs.write_api(mountopt_docs.public_face(), api)
    objects, modules, pages = {}, set(), set()
    for path in written:
        pages.add(path.relative_to(api).as_posix())
        current = ""
        for kind, target in DIRECTIVE.findall(path.read_text(encoding="utf-8")):
            if kind == "currentmodule":
                current = target
            elif kind == "automodule":
                modules.add(target)
            else:          # the name in its module: mountopt.design's solve, not the module
                obj = getattr(_resolve(current), target) if current else _resolve(target)
                objects[id(obj)] = f"{current}.{target}"
    return objects, modules, pages


def _is_documented(obj, documented) -> bool:
    objects, modules, _ = documented
    if inspect.ismodule(obj):
        return obj.__name__ in modules
    return id(obj) in objects


def test_every_top_level_name_has_a_page(documented):
    names = [n for n in mo.__all__ if n != "__version__"]
    missing = [n for n in names if not _is_documented(getattr(mo, n), documented)]
    assert not missing, f"mo names without an API page: {missing}"


def test_every_subpackage_name_has_a_page(documented):
    missing = []
    for short in mo.__all__:
        pkg = getattr(mo, short)
        if not (inspect.ismodule(pkg) and pkg.__name__ == f"mountopt.{short}"):
            continue
        assert _is_documented(pkg, documented), f"no page for {pkg.__name__}"
        missing += [f"{pkg.__name__}.{n}" for n in getattr(pkg, "__all__", [])
                    if not _is_documented(getattr(pkg, n), documented)]
    assert not missing, f"public names without an API page: {missing}"


def test_pages_are_in_the_api_index(documented):
    _, _, pages = documented
    assert "index.rst" in pages and "mountopt.rst" in pages
    assert {"mountopt.physics.rst", "mountopt.design.rst"} <= pages


def test_the_cli_reference_has_every_command_with_its_flags():
    import argparse

    import mountopt_docs

    from mountopt.cli.main import build_parser
    text = mountopt_docs.cli_text()
    sub = next(a for a in build_parser()._actions
               if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        assert f"``mountopt {name}``" in text, name
        for action in parser._actions:
            for flag in action.option_strings:
                assert flag in text, f"mountopt {name} {flag}"
