"""Shared fixtures (the preset); tests/support (the oracle and helpers) on sys.path."""

import sys
from pathlib import Path

import pytest

# The suite tests the installed package (``pip install .`` or ``-e .``), never the bare source
# tree that ``python -m pytest`` puts first on sys.path from the repository root: that tree has
# no ``mountopt.problems`` (the installed package maps it from ``problems/``).
_ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _ROOT]
sys.path.insert(0, str(Path(__file__).parent / "support"))   # the oracle and the helpers

from mountopt import paper_2025  # noqa: E402


@pytest.fixture
def preset():
    return paper_2025()
