"""Mutation check: does the suite notice a wrong number? (issue 28; not in CI, too slow)

Each entry of :data:`MUTATIONS` is a one-line error a hand could make in the
physics, the metrics, the design layer, the studies or the presets: a file, the
exact original text (which must occur exactly once in that file, so the list
cannot silently rot when the code moves), its replacement, and the test node
ids that should notice it. For each mutation the script

1. copies the repository's working tree (without .git, virtual environments and
   caches) to a temporary directory, so the real tree is never touched;
2. applies the one replacement in the copy;
3. runs the named tests inside the copy, in a fresh interpreter whose
   ``sys.path`` starts with the copy (``PYTHONPATH``, the copy as working
   directory), after asserting in that same interpreter that ``mountopt`` is
   imported from the copy;
4. reports *caught* (a named test fails) or *survived* (all pass).

A survivor that cannot change any user-visible number carries its argument in
the list (``argument``); the target is every other mutation caught.

Before the mutations, the named tests run once on the unmutated copy (the
baseline): a test that fails anyway would make every mutation look caught.

Usage (from the repository root, in the project's virtual environment)::

    python scripts/mutation_check.py --list
    python scripts/mutation_check.py --jobs 2
    python scripts/mutation_check.py --only M07 --only M12
    python scripts/mutation_check.py --check     # every original matches once; no test run

Run it before a stop that touches those layers and paste the table in the note.
Keep ``--jobs`` at 1 or 2 on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_IGNORE = shutil.ignore_patterns(".git", ".venv", "venv", "__pycache__", "*.egg-info",
                                 ".pytest_cache", ".ruff_cache", "out", "results", "build",
                                 "dist", "*.pyc")
TIMEOUT = 900.0
"""Seconds one mutation's tests may take before the run is called a timeout."""


@dataclass(frozen=True)
class Mutation:
    """One one-line error: ``original`` replaced by ``replacement`` in ``file``.

    Attributes
    ----------
    id : str
        Short name, e.g. ``"M07"``.
    file : str
        Path from the repository root.
    original, replacement : str
        The exact text (must occur once in ``file``) and what it becomes.
    tests : tuple of str
        Pytest node ids (from the repository root) that should fail.
    description : str
        What a user would get.
    argument : str or None
        For a mutation allowed to survive: why it cannot change any
        user-visible number.
    """

    id: str
    file: str
    original: str
    replacement: str
    tests: tuple[str, ...]
    description: str
    argument: str | None = None


def M(id: str, file: str, original: str, replacement: str, tests: str | tuple[str, ...],
      description: str, argument: str | None = None) -> Mutation:
    return Mutation(id, file, original, replacement,
                    (tests,) if isinstance(tests, str) else tuple(tests), description, argument)


# ----------------------------------------------------------------------------- the list
# Test files (the mirrored layout of tests/<subpackage>/).
T_MUT = "tests/physics/test_wrong_numbers.py"          # issue 28's physics tests
T_MUTD = "tests/design/test_wrong_numbers_design.py"
T_MUTS = "tests/studies/test_wrong_numbers_studies.py"

MUTATIONS: tuple[Mutation, ...] = ()   # filled below


# ----------------------------------------------------------------------------- machinery
def check_list(mutations: tuple[Mutation, ...], root: Path = ROOT) -> list[str]:
    """Problems of the list: unknown files, originals not found exactly once, duplicate ids."""
    errors = []
    seen: set[str] = set()
    for m in mutations:
        if m.id in seen:
            errors.append(f"{m.id}: duplicate id")
        seen.add(m.id)
        path = root / m.file
        if not path.is_file():
            errors.append(f"{m.id}: no file {m.file}")
            continue
        n = path.read_text().count(m.original)
        if n != 1:
            errors.append(f"{m.id}: the original text occurs {n} times in {m.file} "
                          f"(must be once): {m.original!r}")
        if m.original == m.replacement:
            errors.append(f"{m.id}: replacement equals the original")
        if "\n" in m.original or "\n" in m.replacement:
            errors.append(f"{m.id}: a mutation is one line")
        if not m.tests:
            errors.append(f"{m.id}: names no test")
        for t in m.tests:
            if not (root / t.split("::")[0]).is_file():
                errors.append(f"{m.id}: no test file {t.split('::')[0]}")
    return errors


def copy_tree(dest: Path, root: Path = ROOT) -> Path:
    """The working tree of ``root`` copied to ``dest/repo`` (no .git, venvs, caches)."""
    target = dest / "repo"
    shutil.copytree(root, target, ignore=_IGNORE, symlinks=True)
    return target


_RUNNER = (
    "import os, sys\n"
    "copy = os.path.realpath(sys.argv[1])\n"
    "import mountopt\n"
    "got = os.path.realpath(mountopt.__file__)\n"
    "assert got.startswith(copy + os.sep), ('mountopt imported from ' + got + ', not from the "
    "mutated copy ' + copy)\n"
    "import pytest\n"
    "sys.exit(pytest.main(sys.argv[2:]))\n"
)


def run_tests(copy: Path, tests: tuple[str, ...], first_failure: bool = True
              ) -> tuple[int, str, float]:
    """Run ``tests`` inside ``copy`` with the copy first on sys.path: (returncode, output, s)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy) + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.pop("PYTEST_ADDOPTS", None)
    args = [sys.executable, "-c", _RUNNER, str(copy), "-q", "-p", "no:cacheprovider", "-rf",
            "--no-header", *(["-x"] if first_failure else []), *tests]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(args, cwd=copy, env=env, capture_output=True, text=True,
                              timeout=TIMEOUT)
        rc, out = proc.returncode, proc.stdout + proc.stderr
    except subprocess.TimeoutExpired as err:
        rc, out = -9, f"timeout after {TIMEOUT:g} s\n{err.stdout or ''}"
    return rc, out, time.perf_counter() - t0


def _failed_test(out: str) -> str:
    m = re.search(r"^(?:FAILED|ERROR) (\S+)", out, flags=re.MULTILINE)
    return m.group(1) if m else ""


@dataclass
class Outcome:
    mutation: Mutation
    result: str          # caught, survived, argued, error
    catcher: str
    seconds: float
    detail: str = ""


def apply_mutation(copy: Path, m: Mutation) -> None:
    path = copy / m.file
    text = path.read_text()
    if text.count(m.original) != 1:
        raise SystemExit(f"{m.id}: the original text occurs {text.count(m.original)} times in "
                         f"{m.file}; fix the list.")
    path.write_text(text.replace(m.original, m.replacement))


def run_one(m: Mutation) -> Outcome:
    with tempfile.TemporaryDirectory(prefix=f"mutation_{m.id}_") as tmp:
        copy = copy_tree(Path(tmp))
        apply_mutation(copy, m)
        rc, out, secs = run_tests(copy, m.tests)
    if "not from the mutated copy" in out:
        raise SystemExit(f"{m.id}: the tests did not import the mutated copy:\n{out[-2000:]}")
    if rc == 0:
        res = "argued" if m.argument else "SURVIVED"
        return Outcome(m, res, "", secs)
    if rc == 1:
        return Outcome(m, "caught", _failed_test(out), secs)
    if rc == 5:
        return Outcome(m, "error", "", secs, "no tests collected: check the test ids")
    if rc == -9:
        return Outcome(m, "caught (timeout)", "", secs, "the tests hung")
    # 2: collection error / interrupted (e.g. the mutation breaks an import): still noticed
    return Outcome(m, f"caught (rc {rc})", _failed_test(out) or "collection/import error", secs,
                   out.strip().splitlines()[-1] if out.strip() else "")


def baseline(mutations: tuple[Mutation, ...]) -> None:
    """The union of the named tests on the unmutated copy: they must pass."""
    tests = tuple(dict.fromkeys(t for m in mutations for t in m.tests))
    with tempfile.TemporaryDirectory(prefix="mutation_baseline_") as tmp:
        copy = copy_tree(Path(tmp))
        rc, out, secs = run_tests(copy, tests, first_failure=False)
    print(f"baseline: {len(tests)} test ids on the unmutated copy, {secs:.0f} s, rc {rc}")
    if rc != 0:
        print(out[-4000:])
        raise SystemExit("baseline failed: a named test fails without any mutation.")


def table(outcomes: list[Outcome]) -> str:
    rows = [("id", "file", "description", "result", "catching test", "s")]
    for o in outcomes:
        m = o.mutation
        rows.append((m.id, m.file.removeprefix("mountopt/"), m.description, o.result,
                     (o.catcher or o.detail).removeprefix("tests/"), f"{o.seconds:.0f}"))
    w = [min(max(len(r[i]) for r in rows), cap) for i, cap in enumerate((5, 28, 60, 16, 90, 5))]

    def fmt(r: tuple) -> str:
        return " | ".join(str(c)[:w[i]].ljust(w[i]) for i, c in enumerate(r))

    lines = [fmt(rows[0]), "-+-".join("-" * x for x in w)]
    lines += [fmt(r) for r in rows[1:]]
    n = len(outcomes)
    caught = sum(o.result.startswith("caught") for o in outcomes)
    argued = sum(o.result == "argued" for o in outcomes)
    surv = sum(o.result == "SURVIVED" for o in outcomes)
    err = sum(o.result == "error" for o in outcomes)
    lines.append(f"{n} mutations: {caught} caught, {argued} survived with an argument, "
                 f"{surv} survived, {err} errors")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", default=[], metavar="ID",
                    help="run only this mutation (repeatable, or comma-separated)")
    ap.add_argument("--list", action="store_true", help="print the list and exit")
    ap.add_argument("--check", action="store_true",
                    help="check that every original text matches once, run nothing")
    ap.add_argument("--jobs", type=int, default=1, help="mutations run in parallel (1-2)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the run of the named tests on the unmutated copy")
    a = ap.parse_args(argv)
    errors = check_list(MUTATIONS)
    if errors:
        print("\n".join(errors), file=sys.stderr)
        return 2
    chosen = MUTATIONS
    if a.only:
        ids = {s.strip() for o in a.only for s in o.split(",") if s.strip()}
        unknown = ids - {m.id for m in MUTATIONS}
        if unknown:
            print(f"unknown mutation id(s): {sorted(unknown)}", file=sys.stderr)
            return 2
        chosen = tuple(m for m in MUTATIONS if m.id in ids)
    if a.list or a.check:
        if a.list:
            for m in chosen:
                print(f"{m.id}  {m.file}\n    - {m.original}\n    + {m.replacement}\n"
                      f"    {m.description}\n    tests: {', '.join(m.tests)}"
                      + (f"\n    argued: {m.argument}" if m.argument else ""))
        print(f"{len(chosen)} mutations, every original text found exactly once.")
        return 0
    if not a.no_baseline:
        baseline(chosen)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        outcomes = []
        for o in pool.map(run_one, chosen):
            outcomes.append(o)
            print(f"{o.mutation.id}: {o.result} {o.catcher} ({o.seconds:.0f} s)", flush=True)
    print()
    print(table(outcomes))
    print(f"total {time.perf_counter() - t0:.0f} s with --jobs {a.jobs}")
    return 0 if all(o.result.startswith("caught") or o.result == "argued"
                    for o in outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
