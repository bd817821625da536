"""Ctrl-C that sticks: the exit status of an interrupted command, the relay that re-raises
a SIGINT in the main thread until it is taken, and whether an error was caused by one.

CasADi polls for Ctrl-C inside its own calls (``PyOS_InterruptOccurred``), which
clears Python's flag, so a SIGINT that lands in a graph build or an evaluation
was lost (5 of 6 trials). :func:`relay_interrupts` makes it stick: the signal's
byte on a wake-up pipe (written by the C handler whatever clears the flag) is
read by a thread that re-raises the interrupt in the main thread every
0.2 s until the main thread has taken it (:func:`interrupt_taken`).

It imports only the standard library, so the lowest layers (a sweep) and the console
script (:mod:`mountopt.console`) share it.
"""

from __future__ import annotations

import os
import signal
import threading

__all__ = ["INTERRUPTED", "relay_interrupts", "interrupt_taken", "caused_by_interrupt",
           "die_with_parent"]

_PR_SET_PDEATHSIG = 1

INTERRUPTED = 130
"""Exit status of an interrupted command (128 + SIGINT, as a shell reports it)."""


_TAKEN = threading.Event()


def caused_by_interrupt(err: BaseException | None) -> bool:
    """Whether a Ctrl-C is in the chain of ``err`` (e.g. CasADi's SystemError or
    RuntimeError around a KeyboardInterrupt it saw first)."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return True
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return False


def interrupt_taken() -> None:
    """Tell the relay that the main thread has taken the interrupt (stop re-raising it)."""
    _TAKEN.set()


def _relay(fd: int) -> None:
    while True:
        try:
            data = os.read(fd, 64)
        except OSError:
            return
        if not data:
            return
        if signal.SIGINT in data:
            while not _TAKEN.is_set():
                import _thread
                _thread.interrupt_main()
                _TAKEN.wait(0.2)
            return


def relay_interrupts() -> None:
    """Re-raise a SIGINT in the main thread until it is taken (see the module notes)."""
    r, w = os.pipe()
    os.set_blocking(w, False)
    signal.set_wakeup_fd(w, warn_on_full_buffer=False)
    threading.Thread(target=_relay, args=(r,), daemon=True, name="mountopt-sigint").start()


def die_with_parent(parent: int | None = None) -> None:
    """Have this process killed (SIGKILL) when its parent dies (Linux; else nothing).

    Here, in a module of the standard library only, so a spawned pool worker runs it
    before its first heavy import (mountopt.studies would import the sweep machinery).

    ``parent``: the pid the parent had when it started this process; if the
    parent is already gone (a race with the kill), exit at once.
    """
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):            # pragma: no cover - not Linux
        return
    if parent is not None and os.getppid() != parent:
        os._exit(1)
