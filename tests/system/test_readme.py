"""The README's examples use names that exist: every import of its Python blocks works, and
every ``mountopt <command>`` of its shell blocks is a command of the CLI."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
PYTHON_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)
SHELL_BLOCKS = re.findall(r"```(?:bash|sh|console)\n(.*?)```", README, re.S)


def _imports() -> list[str]:
    out = []
    for block in PYTHON_BLOCKS:
        for node in ast.parse(block).body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                out.append(ast.unparse(node))
    return out


IMPORTS = _imports()


def test_the_readme_starts_with_the_two_commands():
    first = SHELL_BLOCKS[0].strip().splitlines()
    assert len(first) == 2
    assert "pip install" in first[0] and "mountopt reproduce" in first[0]
    assert first[1].strip() == "python -m pytest"


@pytest.mark.parametrize("statement", IMPORTS)
def test_every_readme_import_works(statement):
    if statement.startswith(("from distributed", "import distributed")):
        pytest.importorskip("distributed")
    exec(statement, {})  # noqa: S102 - the README's own import lines


def test_every_readme_command_is_a_cli_command():
    from mountopt.cli.main import build_parser
    parser = build_parser()
    choices = next(a.choices for a in parser._actions  # argparse keeps subparsers here
                   if getattr(a, "choices", None) and isinstance(a.choices, dict))
    used = {m.group(1) for block in SHELL_BLOCKS
            for m in re.finditer(r"(?:^|\s|&&\s*)mountopt\s+([a-z][a-z-]*)", block)}
    assert used, "the README shows no mountopt command"
    assert used <= set(choices), f"not CLI commands: {sorted(used - set(choices))}"
