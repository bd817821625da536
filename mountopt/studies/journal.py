"""The JSON-lines journal of a sweep: one header line, then one record per finished point.

The header (``{"kind": "mountopt-sweep", "signature": ..., "axes": ...}``) identifies
the sweep by a signature of its target, axes, chain layout, solver options and the
mountopt version, so a journal cannot be resumed by a different sweep by mistake.
Records are appended as chains finish; a last line cut off by an interruption is
skipped on reading (its point is computed again) and terminated before new records
are appended.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mountopt.errors import SweepError
from mountopt.io.files import read_text

__all__ = ["sweep_signature", "journal_head", "read_journal", "start_journal",
           "append_records", "end_broken_line", "jsonable"]


def sweep_signature(target: Any, axes: dict[str, np.ndarray], extra: Any) -> str:
    """A short hash naming a sweep: its target, axes, ``extra`` settings and the version."""
    from mountopt.design.problem import DesignProblem
    from mountopt.version import __version__
    if isinstance(target, DesignProblem):
        desc = repr((target.vehicle, target.variables, target.objective, target.constraints,
                     target.mount_model, target.n_elements))
    else:
        desc = repr(target)
    blob = json.dumps({"target": desc, "axes": {k: v.tolist() for k, v in axes.items()},
                       "extra": repr(extra), "version": __version__}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def jsonable(v: Any) -> Any:
    """A record value as JSON can hold it (NumPy scalars as Python ones, NaN as null)."""
    if isinstance(v, (np.floating, float)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def journal_head(path: Path, lines: list[str]) -> dict:
    """The header (line 1) of a sweep journal; SweepError naming the file otherwise."""
    try:
        head = json.loads(lines[0])
    except json.JSONDecodeError as err:
        raise SweepError(f"{str(path)}:1: not a mountopt sweep journal (the header is not "
                         f"JSON: {err.msg}; truncated or another file).") from None
    if not isinstance(head, dict) or head.get("kind") != "mountopt-sweep" \
            or "signature" not in head or not isinstance(head.get("axes"), dict):
        raise SweepError(f"{str(path)}:1: not a mountopt sweep journal (no mountopt-sweep "
                         "header with signature and axes).")
    return head


def end_broken_line(path: Path) -> None:
    """Terminate a last line cut off by an interruption, so the next record starts afresh."""
    with path.open("rb+") as fh:
        fh.seek(0, 2)
        if fh.tell() == 0:
            return
        fh.seek(-1, 2)
        if fh.read(1) != b"\n":
            fh.write(b"\n")


def read_journal(path: Path, signature: str) -> dict[int, dict]:
    """The records of a journal by point index (null read back as NaN); SweepError if
    the journal holds a sweep of another signature."""
    done: dict[int, dict] = {}
    lines = read_text(path, "sweep journal").splitlines()
    if not lines:
        return done
    head = journal_head(path, lines)
    if head.get("signature") != signature:
        raise SweepError(f"store {str(path)!r} holds another sweep (signature "
                         f"{head.get('signature')} != {signature}); give a new path, or "
                         "resume=False to overwrite it.")
    for line in lines[1:]:
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:       # a line cut by an interruption
            continue
        if not isinstance(rec, dict) or not isinstance(rec.get("index"), int):
            continue                       # not a record of this journal: recomputed
        rec = {k: (math.nan if v is None else v) for k, v in rec.items()}
        done[int(rec["index"])] = rec
    return done


def start_journal(path: Path, signature: str, axes: dict[str, np.ndarray], kind: str) -> None:
    """Write a new journal holding only its header (any file at ``path`` is replaced)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    head = {"kind": "mountopt-sweep", "signature": signature,
            "axes": {k: v.tolist() for k, v in axes.items()}, "target_kind": kind,
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    from mountopt.version import __version__
    head["mountopt_version"] = __version__
    path.write_text(json.dumps(head) + "\n")


def append_records(path: Path, records: Sequence[dict]) -> None:
    """Append records to a journal, one JSON line each (keys starting with ``_`` left out)."""
    with path.open("a") as fh:
        for r in records:
            fh.write(json.dumps({k: jsonable(v) for k, v in r.items()
                                 if not k.startswith("_")}) + "\n")
