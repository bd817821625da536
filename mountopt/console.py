"""The ``mountopt`` console script: Ctrl-C at any moment, even while the imports run.

The script's entry point lives here, apart from :mod:`mountopt.cli.main`, because the
command line's imports (NumPy, CasADi, ...) take seconds: a SIGINT during them must
also end the command with one line and exit status 130, not a traceback. SIGINT is
reset to Python's handler first, so a command started with SIGINT ignored (a
background job of a shell script) still stops on it. The relay that makes a SIGINT
stick through CasADi's own polling is :mod:`mountopt.interrupts`.
"""

from __future__ import annotations

import signal
import sys

from mountopt.interrupts import INTERRUPTED, interrupt_taken, relay_interrupts

__all__ = ["run"]


def run() -> None:
    """Run ``mountopt`` with ``sys.argv``; exit with its status (130 on Ctrl-C)."""
    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        relay_interrupts()
        from mountopt.cli.main import main
        code = main()
        signal.signal(signal.SIGINT, signal.SIG_IGN)    # the work is done: exit with its status
    except KeyboardInterrupt:
        sys.stderr.write("mountopt: interrupted\n")
        code = INTERRUPTED
    if code == INTERRUPTED:
        interrupt_taken()
    sys.exit(code)
