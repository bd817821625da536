"""Every code block of the manual (``docs/**/*.md``) runs, and says what the page says.

- ``python`` blocks of a page run in order in one namespace, in a temporary directory,
  headless. Their ``assert`` lines are the page's claims (the optimum improves on the
  start, a sweep has one row per point, ...), so a wrong page fails here.
- ``bash`` / ``sh`` / ``console`` blocks: every ``mountopt ...`` line is parsed by the
  CLI's own parser (``build_parser().parse_args``), so a flag the manual shows exists and
  takes the value shown; they are not run (the CLI's tests run the commands).
- ``toml`` blocks: a problem file is read by :func:`mountopt.io.loads_problem` (every key
  known, every unit understood), any other by the TOML parser.

The pages keep their examples small (few frequencies, few chain elements) so that all of
them run in about a minute.
"""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:                                   # pragma: no cover - Python 3.10
    import tomli as tomllib

DOCS = Path(__file__).resolve().parents[2] / "docs"
SKIP_DIRS = {"_build", "api", "gallery", "_ext"}
PAGES = sorted(p for p in DOCS.rglob("*.md")
               if not SKIP_DIRS & set(p.relative_to(DOCS).parts))
FENCE = re.compile(r"^(`{3,})\s*\{?(?:code-block\}\s*)?([\w-]*)\}?[^\n]*\n(.*?)^\1\s*$",
                   re.S | re.M)


def blocks(page: Path, *languages: str) -> list[str]:
    """The fenced code blocks of ``page`` in the given languages, in order."""
    text = page.read_text(encoding="utf-8")
    return [m.group(3) for m in FENCE.finditer(text) if m.group(2) in languages]


def _ids(pages: list[Path]) -> list[str]:
    return [p.relative_to(DOCS).as_posix() for p in pages]


def test_the_manual_has_pages_with_examples():
    names = _ids(PAGES)
    assert "getting-started.md" in names and "model.md" in names
    assert sum(bool(blocks(p, "python")) for p in PAGES) >= 10


PYTHON_PAGES = [p for p in PAGES if blocks(p, "python")]


@pytest.mark.parametrize("page", PYTHON_PAGES, ids=_ids(PYTHON_PAGES))
def test_python_blocks_run(page, tmp_path, monkeypatch):
    source = blocks(page, "python")
    if any("distributed" in b for b in source):
        pytest.importorskip("distributed")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    try:
        for i, code in enumerate(source):
            exec(compile(code, f"{page.name}[block {i + 1}]", "exec"), namespace)  # noqa: S102
    finally:
        plt.close("all")


def _command_lines(block: str) -> list[str]:
    text = re.sub(r"\\\n\s*", " ", block)            # continuation lines
    out = []
    for line in text.splitlines():
        line = line.split(" #", 1)[0].strip().removeprefix("$ ")
        for part in line.split("&&"):
            part = part.strip()
            if part.startswith("mountopt "):
                out.append(part)
    return out


SHELL_PAGES = [p for p in PAGES if blocks(p, "bash", "sh", "console")]


@pytest.mark.parametrize("page", SHELL_PAGES, ids=_ids(SHELL_PAGES))
def test_shell_commands_parse(page):
    from mountopt.cli.main import build_parser
    commands = [c for b in blocks(page, "bash", "sh", "console") for c in _command_lines(b)]
    for command in commands:
        argv = shlex.split(command)[1:]
        try:
            build_parser().parse_args(argv)
        except SystemExit as exc:
            pytest.fail(f"{page.name}: `{command}` is not a valid command (exit {exc.code})")


TOML_PAGES = [p for p in PAGES if blocks(p, "toml")]


@pytest.mark.parametrize("page", TOML_PAGES, ids=_ids(TOML_PAGES))
def test_toml_blocks_read(page):
    from mountopt.io import loads_problem
    for text in blocks(page, "toml"):
        data = tomllib.loads(text)
        if "objective" in data:
            spec = loads_problem(text)
            assert spec.problem.variables
