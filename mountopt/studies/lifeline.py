"""Child processes that do not outlive their parent: worker pools and the explorer's server.

A SIGKILL cannot be caught, so a killed ``mountopt robust-check --workers 2`` or
``mountopt explore`` cannot stop its children itself. Two measures:

- :func:`mountopt.interrupts.die_with_parent` asks the Linux kernel to send a child SIGKILL when its
  parent dies (``prctl(PR_SET_PDEATHSIG)``); pool workers call it as their
  initializer and the explorer's server before it starts.
- :func:`record_group` keeps the process-group id of a server in a file named by
  its port; :func:`reap_stale` (called by the next start on that port) stops a
  group left behind, e.g. the server's kernel when the server itself was killed.

On systems without ``prctl`` the first is a no-op and the second still works.
"""

from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import time
from pathlib import Path

__all__ = ["record_group", "reap_stale", "group_file"]

def group_file(name: str) -> Path:
    """The file that records the process group of ``name`` (e.g. ``"explore-8866"``)."""
    uid = os.getuid() if hasattr(os, "getuid") else 0
    return Path(tempfile.gettempdir()) / f"mountopt-{uid}-{name}.pgid"


def record_group(name: str, pgid: int) -> None:
    """Remember the process group ``pgid`` of ``name`` (see :func:`reap_stale`)."""
    group_file(name).write_text(str(int(pgid)))


def _alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def reap_stale(name: str, timeout: float = 5.0) -> bool:
    """Stop the process group recorded for ``name`` if it still runs; True if one was.

    SIGTERM first, SIGKILL after ``timeout`` s. The record is removed.
    """
    path = group_file(name)
    try:
        pgid = int(path.read_text().strip())
    except (OSError, ValueError):
        return False
    found = pgid > 1 and pgid != os.getpgrp() and _alive(pgid)
    if found:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, signal.SIGTERM)
        t_end = time.monotonic() + timeout
        while _alive(pgid) and time.monotonic() < t_end:
            time.sleep(0.1)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, signal.SIGKILL)
    with contextlib.suppress(OSError):
        path.unlink()
    return found
