"""Notebook 01 and an explorer in a real JupyterLab, driven by headless Chromium (Debian's,
no download).

Starts JupyterLab on loopback with a token over a temporary copy of notebook 01 (so the
committed one stays free of outputs; its interactive default profile is ``quick``), runs all
cells from the Run menu, and checks that no cell shows an error and that a figure rendered.
A second, small notebook shows the snake's gait explorer: one live figure and its clip in the
cell, the printed V and P there too, no stray value, and moving a slider redraws the figure.
Screenshots go to ``build/browser/``. Outside CI the test is skipped when Chromium is
missing; under CI (``CI=true``) a missing browser fails it, since ``.ci/run`` installs it.
"""

from __future__ import annotations

import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

from octolib.core import paths

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
NOTEBOOK = "01_calibration.ipynb"
pytestmark = pytest.mark.browser
# how JupyterLab 4 renders an exception's traceback in an output area
# (checked against a notebook with a failing cell: the traceback is a stderr output with
# ANSI-coloured spans)
ERROR_SELECTOR = (
    ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']:has(.ansi-red-fg)"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


EXPLORER = "explorer.ipynb"
EXPLORER_CELLS = [
    "import pandas as pd\n"
    "from octolib.snake import twin, widgets\n"
    "grid = pd.DataFrame({'robot': ['soft', 'rigid'], 'speed_m_s': [0.01, 0.02],\n"
    "                     'power_w': [1e-5, 2e-5], 'unstable': [False, False]})",
    "explorer = widgets.snake_explorer(grid, twin.SnakeParams(), 60, 'clip.gif')\nexplorer.show()",
]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("browser")
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"Chromium not found at {CHROMIUM}: .ci/run should install 'chromium'")
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    root = tmp_path / "lab"
    root.mkdir()
    nb = nbformat.read(paths.notebooks_dir() / NOTEBOOK, as_version=4)
    nbformat.write(nb, root / NOTEBOOK)
    small = nbformat.v4.new_notebook(metadata=nb.metadata)
    small.cells = [nbformat.v4.new_code_cell(src) for src in EXPLORER_CELLS]
    nbformat.write(small, root / EXPLORER)
    port, token = _free_port(), secrets.token_hex(16)
    env = {
        **os.environ,
        "OCTOLIB_FIGURES": str(tmp_path / "figures"),
        "OCTOLIB_BUILD": str(tmp_path / "build"),
        "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime"),
    }
    cmd = [
        sys.executable,
        "-m",
        "jupyterlab",
        "--no-browser",
        "--ip",
        "127.0.0.1",
        "--port",
        str(port),
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={root}",
        "--ServerApp.open_browser=False",
        "--LabApp.news_url=",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
    ]
    if os.geteuid() == 0:
        cmd.append("--allow-root")
    log = open(tmp_path / "lab.log", "w")
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2)
                break
            except OSError:
                if proc.poll() is not None:
                    pytest.fail(f"JupyterLab exited: {(tmp_path / 'lab.log').read_text()[-2000:]}")
                time.sleep(0.5)
        else:
            pytest.fail("JupyterLab did not answer on loopback within 60 s")
        yield url, token
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _open_and_run_all(page, url: str, token: str, notebook: str, shots: Path) -> None:
    """Open ``notebook`` in Lab, Run All Cells, wait until every code cell has run (or one
    shows an error)."""
    # a workspace of its own, so that no notebook an earlier test opened is restored beside it
    page.goto(
        f"{url}/lab/workspaces/{Path(notebook).stem}/tree/{notebook}?reset&token={token}",
        timeout=120_000,
    )
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
    # the notebooks name the project's kernel; should Lab still ask, keep the notebook's own
    try:
        page.locator(".jp-Dialog .jp-mod-accept").click(timeout=5_000)
    except Exception:
        pass
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=120_000)
    page.click("li.lm-MenuBar-item:has-text('Run')")
    page.click("li.lm-Menu-item:has-text('Run All Cells')")
    n_code = page.locator(".jp-CodeCell").count()
    # every code cell shows an execution count, none is still running ("[*]")
    prompts_js = """() => [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]
        .map(e => e.textContent.trim())"""
    try:
        page.wait_for_function(
            """([n, errSel]) => {
            if (document.querySelector(errSel)) return true;  // Run All stops here
            const p = [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]
                .map(e => e.textContent.trim());
            return p.length === n && p.every(t => /^\\[\\d+\\]:$/.test(t));
        }""",
            arg=[n_code, ERROR_SELECTOR],
            timeout=480_000,
        )
    except Exception as err:
        page.screenshot(path=str(shots / f"{Path(notebook).stem}_timeout.png"))
        raise AssertionError(
            f"cells did not all run; prompts: {page.evaluate(prompts_js)}"
        ) from err


def test_notebook_01_runs_in_jupyterlab(lab):
    from playwright.sync_api import sync_playwright

    url, token = lab
    shots = paths.build_dir() / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        try:
            _open_and_run_all(page, url, token, NOTEBOOK, shots)
            first = page.locator(".jp-CodeCell").nth(1).locator(".jp-OutputArea-output")
            assert (
                "profile `quick`, the default of an interactive run" in first.first.text_content()
            )
            errors = page.locator(ERROR_SELECTOR)
            images = page.locator(".jp-OutputArea-output img")
            if images.count():
                images.first.scroll_into_view_if_needed()
            page.screenshot(path=str(shots / "01_calibration.png"))
            assert errors.count() == 0, errors.first.inner_text()[-2000:]
            assert images.count() >= 1, "no figure rendered"
        finally:
            browser.close()


def test_explorer_slider_redraws_its_one_figure_in_jupyterlab(lab):
    from playwright.sync_api import sync_playwright

    url, token = lab
    shots = paths.build_dir() / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        try:
            _open_and_run_all(page, url, token, EXPLORER, shots)
            assert page.locator(ERROR_SELECTOR).count() == 0, page.locator(
                ERROR_SELECTOR
            ).first.inner_text()[-2000:]
            cell = page.locator(".jp-CodeCell").nth(1)
            out = cell.locator(".widget-output")
            page.wait_for_function(  # the figure, then the clip
                """() => document.querySelectorAll('.jp-CodeCell')[1]
                    ?.querySelectorAll('.widget-output img').length >= 2""",
                timeout=120_000,
            )
            page.wait_for_selector(
                ".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=120_000
            )
            page.screenshot(path=str(shots / "explorer_before.png"))
            images = cell.locator(".jp-OutputArea-output img")
            assert images.count() == 2, "one figure and one clip, each shown once"
            assert out.locator("img").count() == 2, "the figure and clip live in the Output"
            text = cell.locator(".jp-Cell-outputArea").inner_text()
            assert "V = " in text and "P = " in text, "the printed values belong in the cell"
            assert "PosixPath" not in text and "Figure(" not in text
            sliders = cell.locator(".widget-slider")
            assert sliders.count() == 3
            for i in range(3):
                box = sliders.nth(i).locator(".slider-container").bounding_box()
                assert box["width"] >= 150, f"slider track {box['width']:.0f} px wide"
            figure = out.locator("img").first
            before = figure.get_attribute("src")
            printed = out.inner_text()
            readout = sliders.nth(1).locator(".widget-readout")  # omega, rad/s
            readout.click()
            page.keyboard.press("Control+A")
            page.keyboard.type("8.1")
            page.keyboard.press("Enter")
            page.wait_for_function(
                """([sel, old]) => { const i = document.querySelectorAll(sel)[1]
                        ?.querySelector('.widget-output img');
                    return i && i.getAttribute('src') !== old; }""",
                arg=[".jp-CodeCell", before],
                timeout=120_000,
            )
            page.wait_for_function(  # and the new clip; then still one of each
                """() => document.querySelectorAll('.jp-CodeCell')[1]
                    ?.querySelectorAll('.widget-output img').length >= 2""",
                timeout=120_000,
            )
            page.screenshot(path=str(shots / "explorer_after.png"))
            assert out.inner_text() != printed, "the printed V and P follow the slider"
            assert images.count() == 2
        finally:
            browser.close()
