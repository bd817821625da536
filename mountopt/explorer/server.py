"""The explorer as a page on localhost, served by Voilà (``mountopt explore``).

Voilà runs a notebook in a kernel and shows only its widget outputs, with the
ipywidgets front end it ships (no CDN): the page is the same
:class:`~mountopt.explorer.app.ExplorerApp` as in a notebook, not a second
implementation. :func:`app_notebook` writes the one-cell notebook that opens
the app; :func:`serve` starts Voilà on it and prints the address.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

from mountopt.errors import ConfigError, ParameterError

__all__ = ["app_notebook", "voila_command", "serve", "wait_until_serving"]


def app_notebook(path: str | Path, vehicle_file: str | Path | None = None,
                 save_path: str | Path = "explored_vehicle.toml") -> Path:
    """Write the notebook that opens the explorer (on ``vehicle_file`` if given)."""
    import nbformat
    args = [f"save_path={str(Path(save_path).resolve())!r}"]
    head = "import mountopt\n"
    if vehicle_file is not None:
        head += f"vehicle = mountopt.load_vehicle({str(Path(vehicle_file).resolve())!r})\n"
        args.insert(0, "vehicle=vehicle")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(head + f"mountopt.explore({', '.join(args)})")]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    path = Path(path)
    nbformat.write(nb, path)
    return path


def voila_command(notebook: str | Path, port: int) -> list[str]:
    """The command line that serves ``notebook`` on 127.0.0.1:``port``."""
    return [sys.executable, "-m", "voila", str(notebook), f"--port={int(port)}", "--no-browser",
            "--Voila.ip=127.0.0.1", "--show_tracebacks=True", "--Voila.port_retries=0"]


def _check_voila() -> None:
    try:
        import voila  # noqa: F401
    except ImportError:
        raise ConfigError("mountopt explore needs Voilà and ipywidgets: pip install "
                          "'mountopt[explore]'.") from None


def wait_until_serving(url: str, timeout: float = 60.0,
                       process: subprocess.Popen | None = None) -> None:
    """Return when ``url`` answers HTTP; ConfigError after ``timeout`` s or if ``process``
    exits first."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if process is not None and process.poll() is not None:
            raise ConfigError(f"the server exited with status {process.returncode} before "
                              f"serving {url}.")
        try:
            with urllib.request.urlopen(url, timeout=2.0):
                return
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            time.sleep(0.3)
    raise ConfigError(f"no answer from {url} within {timeout:g} s.")


def serve(vehicle_file: str | Path | None = None, port: int = 8866,
          save_path: str | Path = "explored_vehicle.toml") -> int:
    """Serve the explorer on http://localhost:``port``/ until interrupted; returns 0."""
    _check_voila()
    if not 0 < int(port) < 65536:
        raise ConfigError(f"--port must be in 1...65535; got {port!r}.")
    with socket.socket() as probe:          # Voilà would move to another port: refuse instead
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as the server binds
        try:
            probe.bind(("127.0.0.1", int(port)))
        except OSError:
            raise ConfigError(f"--port {port}: the port is in use on localhost; give "
                              "another one.") from None
    from mountopt.explorer.state import writable_path
    from mountopt.interrupts import die_with_parent
    from mountopt.studies.lifeline import reap_stale, record_group
    try:
        writable_path("--save", save_path)
    except ParameterError as err:
        raise ConfigError(str(err)) from None
    tag = f"explore-{int(port)}"
    if reap_stale(tag):                     # a server (and kernel) left by a killed start
        print(f"mountopt explore: stopped a server left running on port {port}",
              file=sys.stderr)
    tmp = Path(tempfile.mkdtemp(prefix="mountopt-explore-"))
    try:
        nb = app_notebook(tmp / "explore.ipynb", vehicle_file, save_path)
        parent = os.getpid()
        # its own process group (Voilà and its kernels), killed with us: a SIGKILLed
        # explore takes the server along (PDEATHSIG), and the group file lets the next
        # start stop a kernel that outlived it
        proc = subprocess.Popen(voila_command(nb, port), cwd=tmp, start_new_session=True,
                                preexec_fn=lambda: die_with_parent(parent))
        record_group(tag, proc.pid)
        url = f"http://localhost:{int(port)}/"

        def stop(signum: int, frame: object) -> None:
            raise KeyboardInterrupt          # SIGTERM: stop Voilà too, as Ctrl-C does

        previous = signal.signal(signal.SIGTERM, stop)
        try:
            wait_until_serving(url, process=proc)
            print(f"mountopt explore: serving the explorer at {url} (Ctrl-C stops it)",
                  flush=True)
            proc.wait()
        except KeyboardInterrupt:
            pass
        finally:
            signal.signal(signal.SIGTERM, previous)
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
            reap_stale(tag, timeout=2.0)          # the kernels of the group, if any is left
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
