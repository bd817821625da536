"""Progress of an IPOPT solve, read from IPOPT's own log file while it runs.

:func:`mountopt.design.solve.solve` blocks until IPOPT returns and IPOPT
prints to the C stream, not to Python. IPOPT can also write its iteration log
to a file (options ``output_file`` and ``file_print_level``); a daemon thread
reads the new lines of that file every ``interval`` seconds and reports the
latest iteration and objective. Nothing of the solve changes: the options
only add a log file.
"""

from __future__ import annotations

import re
import tempfile
import threading
import weakref
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

__all__ = ["IpoptProgress", "parse_iterations"]

_ITERATION = re.compile(r"^\s*(\d+)r?\s+([-+]?\d+\.\d+[eE][-+]\d+)\s+\d")
"""An IPOPT iteration line: iteration number (r: restoration), objective, inf_pr, ..."""


def parse_iterations(text: str) -> list[tuple[int, float]]:
    """(iteration, objective) of every iteration line of an IPOPT log."""
    out = []
    for line in text.splitlines():
        m = _ITERATION.match(line)
        if m:
            out.append((int(m.group(1)), float(m.group(2))))
    return out


class IpoptProgress:
    """Context manager: the IPOPT options of a log file and a thread that follows it.

    Parameters
    ----------
    callback : callable or None
        ``callback(iteration, objective)`` for the latest iteration seen, at
        most once per ``interval``; None: no log file (``options`` is empty).
    path : path, optional
        The log file (default a file in a temporary directory kept for the
        object's life). IPOPT keeps it open across solves of a cached solver
        and appends, so only lines written after entering are read.
    interval : float
        Seconds between reads.
    """

    def __init__(self, callback: Callable[[int, float], None] | None,
                 path: str | Path | None = None, interval: float = 0.25) -> None:
        self.callback = callback
        if path is None:
            tmp = tempfile.TemporaryDirectory(prefix="mountopt-ipopt-")
            self._tmp = tmp
            weakref.finalize(self, tmp.cleanup)
            path = Path(tmp.name) / "ipopt.log"
        self.path = Path(path)
        self.interval = float(interval)
        self.iterations: list[tuple[int, float]] = []
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._offset = 0
        self._partial = ""

    @property
    def options(self) -> dict[str, Any]:
        """IPOPT options that write the iteration log to :attr:`path`."""
        if self.callback is None:
            return {}
        return {"output_file": str(self.path), "file_print_level": 5}

    def _read(self) -> None:
        try:
            with open(self.path, encoding="utf-8", errors="replace") as fh:
                fh.seek(self._offset)
                text = fh.read()
                self._offset = fh.tell()
        except FileNotFoundError:
            return
        text = self._partial + text
        complete, _, self._partial = text.rpartition("\n")
        new = parse_iterations(complete)
        if new:
            self.iterations += new
            if self.callback is not None:
                self.callback(*new[-1])

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            self._read()

    def __enter__(self) -> IpoptProgress:
        if self.callback is not None:
            self._offset = self.path.stat().st_size if self.path.exists() else 0
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="ipopt-progress",
                                            daemon=True)
            self._thread.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            self._thread = None
            self._read()
