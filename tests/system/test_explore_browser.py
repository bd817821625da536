"""The explorer in a real browser: ``mountopt explore`` serves the page, headless Chromium
(Debian's ``chromium``, driven by playwright) moves a slider, and the number on the page is
the one the model gives for the slider's new value; "save design" then writes that design.

Skipped only when no Chromium is installed (``.ci/run`` installs it). The screenshot is
written to the test's temporary directory.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine "
                                 "(Debian: apt-get install chromium; .ci/run installs it)"),
              pytest.mark.slow]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def served(tmp_path):
    """The explorer served by the CLI on a free port: (url, process)."""
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "mountopt.cli.main", "explore", "--port",
                             str(port), "--save", str(tmp_path / "saved.toml")],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    url, lines, t_end = None, [], time.monotonic() + 120
    while time.monotonic() < t_end and url is None:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            break
        lines.append(line)
        if "serving the explorer at" in line:
            url = line.split(" at ")[1].split()[0]
    try:
        assert url is not None, "no address printed:\n" + "".join(lines[-30:])
        yield url, proc
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.stdout.close()


def _number(page, name: str) -> float:
    return float(page.locator(f".mo-value[data-name='{name}']").inner_text())


def test_moving_a_slider_shows_the_models_number(served, tmp_path):
    from playwright.sync_api import sync_playwright

    from mountopt.explorer.state import ExplorerState
    from mountopt.io.vehicle_file import load_vehicle
    from mountopt.metrics.closed_form import StaticSag
    from mountopt.vehicle.parameter_vector import flatten
    url, _ = served
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1300, "height": 1400})
            page.goto(url)
            sag = page.locator(".mo-value[data-name='static_sag']")
            try:
                sag.wait_for(timeout=180_000)
            except Exception:                       # say what the page shows instead
                pytest.fail("the explorer did not appear; the page says:\n"
                            + page.inner_text("body")[-3000:])
            before = _number(page, "static_sag")
            slider = page.locator(".widget-slider", has_text="D_vertical")
            handle = slider.locator(".noUi-handle")
            box = handle.bounding_box()
            page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
            page.mouse.down()
            page.mouse.move(box["x"] + box["width"] / 2 + 60, box["y"] + box["height"] / 2,
                            steps=6)
            page.mouse.up()
            page.wait_for_function(
                "([sel, v]) => { const e = document.querySelector(sel);"
                " return e && parseFloat(e.innerText) !== v; }",
                arg=[".mo-value[data-name='static_sag']", before], timeout=60_000)
            shown_mm = float(slider.locator(".widget-readout").inner_text())
            after = _number(page, "static_sag")
            page.locator("button", has_text="save design").click()
            page.wait_for_function("() => { const e = document.querySelector('.mo-status');"
                                   " return e && e.innerText.startsWith('saved'); }",
                                   timeout=60_000)
            page.wait_for_timeout(300)
            page.screenshot(path=str(tmp_path / "explore.png"), full_page=True)
        finally:
            browser.close()
    state = ExplorerState()
    assert shown_mm * 1e-3 > state.values["D_vertical"]          # the drag went right
    state.set("D_vertical", shown_mm * 1e-3)
    expected = StaticSag().numeric(state.model(), state.parameters()) * 1e3
    assert after == pytest.approx(expected, rel=5e-4)             # 4 significant digits shown
    assert after < before                                         # stiffer mounts sag less
    saved = dict(zip(*flatten(load_vehicle(tmp_path / "saved.toml"))))   # "save design"
    assert saved["mounts.front_vertical.D"] == pytest.approx(shown_mm * 1e-3, rel=1e-9)
    print(f"screenshot: {tmp_path / 'explore.png'}")
