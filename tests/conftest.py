"""Shared fixtures. The workbook fixture runs every notebook once at profile quick, with
figures and executed copies in a temporary folder so a test run never overwrites real ones."""
from __future__ import annotations

import os

import octolib  # noqa: F401  first, so MuJoCo gets the headless GL backend before any test imports it

import pytest


@pytest.fixture(scope="session")
def quick_workbook(tmp_path_factory) -> dict:
    from octolib.core import workbook

    out = tmp_path_factory.mktemp("workbook")
    old = {k: os.environ.get(k) for k in ("OCTOLIB_FIGURES", "OCTOLIB_BUILD")}
    try:
        runs = workbook.run("quick", seed=0, figures=out / "figures", build=out / "build",
                            progress=False)
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return {"runs": runs, "figures": out / "figures", "build": out / "build"}
