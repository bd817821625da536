"""The examples in the package's docstrings run and print what they show (doctest).

Every module of ``mountopt`` is imported and searched for ``>>>`` examples; each module
that has some is one test. An example that cannot run here (a full optimisation) is marked
``# doctest: +SKIP`` in its docstring, where a reader sees it.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import mountopt

OPTIONS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(mountopt.__path__, "mountopt."))


def _examples(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    return [t for t in finder.find(module, name, module=module) if t.examples]


WITH_EXAMPLES = [m for m in _modules() if _examples(m)]


def test_the_package_has_docstring_examples():
    assert len(WITH_EXAMPLES) >= 4


@pytest.mark.parametrize("name", WITH_EXAMPLES)
def test_docstring_examples(name):
    runner = doctest.DocTestRunner(optionflags=OPTIONS)
    for test in _examples(name):
        runner.run(test)
    summary = runner.summarize(verbose=False)
    assert summary.failed == 0, f"{name}: {summary.failed} docstring example(s) failed"
