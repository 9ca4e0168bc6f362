"""Notebook 01 in a real JupyterLab, driven by headless Chromium (Debian's, no download).

Starts JupyterLab on loopback with a token over a temporary copy of the notebook (so the
committed one stays free of outputs) with its profile set to ``quick``, runs all cells from
the Run menu, and checks that no
cell shows an error and that a figure rendered. A screenshot goes to
``build/browser/01_calibration.png``. Outside CI the test is skipped when Chromium is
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
ERROR_SELECTOR = ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']:has(.ansi-red-fg)"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def lab(tmp_path):
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"Chromium not found at {CHROMIUM}: .ci/run should install 'chromium'")
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    root = tmp_path / "lab"
    root.mkdir()
    nb = nbformat.read(paths.notebooks_dir() / NOTEBOOK, as_version=4)
    params = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    params.source += '\nprofile = "quick"  # set by the browser test'
    nbformat.write(nb, root / NOTEBOOK)
    port, token = _free_port(), secrets.token_hex(16)
    env = {**os.environ, "OCTOLIB_FIGURES": str(tmp_path / "figures"),
           "OCTOLIB_BUILD": str(tmp_path / "build"), "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
           "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime")}
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip", "127.0.0.1",
           "--port", str(port), f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={root}", "--ServerApp.open_browser=False",
           "--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]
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


def test_notebook_01_runs_in_jupyterlab(lab):
    from playwright.sync_api import sync_playwright

    url, token = lab
    shots = paths.build_dir() / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    args = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"]
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=args)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        try:
            page.goto(f"{url}/lab/tree/{NOTEBOOK}?token={token}", timeout=120_000)
            page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
            # JupyterLab may ask which kernel to start (python3 and the project's are both
            # installed): keep the notebook's own
            try:
                page.locator(".jp-Dialog .jp-mod-accept").click(timeout=10_000)
            except Exception:
                pass
            page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']",
                                   timeout=120_000)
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
                }""", arg=[n_code, ERROR_SELECTOR], timeout=480_000)
            except Exception:
                page.screenshot(path=str(shots / "01_calibration_timeout.png"))
                raise AssertionError(f"cells did not all run; prompts: {page.evaluate(prompts_js)}")
            errors = page.locator(ERROR_SELECTOR)
            images = page.locator(".jp-OutputArea-output img")
            if images.count():
                images.first.scroll_into_view_if_needed()
            page.screenshot(path=str(shots / "01_calibration.png"))
            assert errors.count() == 0, errors.first.inner_text()[-2000:]
            assert images.count() >= 1, "no figure rendered"
        finally:
            browser.close()
