"""The suite's own layout: tests/ is no package, so the installed mountopt is the one tested."""

from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]


def test_no_init_files_under_tests():
    # an __init__.py would make pytest put the repository root first on sys.path, and the bare
    # source tree (which has no mountopt.problems) would shadow the installed package
    found = sorted(str(p.relative_to(TESTS)) for p in TESTS.rglob("__init__.py"))
    assert found == [], f"remove these (pytest runs in importlib mode): {found}"
