"""Shared fixtures (the preset); tests/support (the oracle and helpers) on sys.path."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "support"))   # the oracle and the helpers

from mountopt import paper_2025  # noqa: E402


@pytest.fixture
def preset():
    return paper_2025()
