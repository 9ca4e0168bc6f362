"""Shared fixtures. Every test session computes in a fresh, empty ``OCTOLIB_DATA``, so a warm
``data/`` never lets ``make test`` check results of older code. The workbook fixture runs every
notebook once at profile quick, with figures and executed copies in a temporary folder so a
test run never overwrites real ones.

``make test`` runs the suite on two pytest-xdist workers with ``--dist loadgroup``: each
worker has its own temporary folders (so its own ``OCTOLIB_DATA``), and
:func:`pytest_collection_modifyitems` keeps together on one worker what must not run twice or
side by side: every test of the quick workbook (its session fixture then runs the notebooks
once), the browser tests (one JupyterLab, one ``build/browser/``) and the Ray tests (one
local Ray)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from octolib.core import gl

# before any test module imports mujoco, which reads MUJOCO_GL once, at its first import
gl.select_backend()


def xdist_group_of(item) -> str | None:
    """The pytest-xdist group of a test: ``workbook``, ``browser``, ``ray`` or None (any
    worker)."""
    if "quick_workbook" in getattr(item, "fixturenames", ()):
        return "workbook"
    if item.get_closest_marker("browser") is not None or item.path.name == "test_browser.py":
        return "browser"
    if item.get_closest_marker("ray") is not None:
        return "ray"
    return None


# tryfirst: pytest-xdist's worker reads the xdist_group markers in its own
# pytest_collection_modifyitems (turning them into the "@group" suffix of the node id that
# --dist loadgroup schedules by); run after it, the markers added here are ignored and every
# worker runs the quick workbook (seen: both workers ran all six notebooks side by side)
@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        group = xdist_group_of(item)
        if group is not None and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="session", autouse=True)
def fresh_data_dir(tmp_path_factory):
    """A new, empty data folder for the whole session (tests may still point elsewhere)."""
    old = os.environ.get("OCTOLIB_DATA")
    os.environ["OCTOLIB_DATA"] = str(tmp_path_factory.mktemp("data"))
    yield Path(os.environ["OCTOLIB_DATA"])
    if old is None:
        os.environ.pop("OCTOLIB_DATA", None)
    else:
        os.environ["OCTOLIB_DATA"] = old


@pytest.fixture(scope="session")
def quick_workbook(tmp_path_factory) -> dict:
    from octolib.core import workbook

    out = tmp_path_factory.mktemp("workbook")
    old = {k: os.environ.get(k) for k in ("OCTOLIB_FIGURES", "OCTOLIB_BUILD")}
    try:
        runs = workbook.run(
            "quick", seed=0, figures=out / "figures", build=out / "build", progress=False
        )
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return {"runs": runs, "figures": out / "figures", "build": out / "build"}
