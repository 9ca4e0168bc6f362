"""Where the workbook reads and writes: repository root, notebooks, data, figures, build.

Every location can be redirected with an environment variable, which is how the tests and
``octolib run --figures/--build`` keep a test run from overwriting a real one:
``OCTOLIB_DATA``, ``OCTOLIB_FIGURES``, ``OCTOLIB_BUILD``.
"""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _dir(env: str, default: Path) -> Path:
    path = Path(os.environ.get(env, default))
    path.mkdir(parents=True, exist_ok=True)
    return path


def notebooks_dir() -> Path:
    return Path(os.environ.get("OCTOLIB_NOTEBOOKS", ROOT / "notebooks"))


def data_dir() -> Path:
    return _dir("OCTOLIB_DATA", ROOT / "data")


def figures_dir() -> Path:
    return _dir("OCTOLIB_FIGURES", ROOT / "figures")


def claims_dir() -> Path:
    path = figures_dir() / "claims"
    path.mkdir(exist_ok=True)
    return path


def build_dir() -> Path:
    return _dir("OCTOLIB_BUILD", ROOT / "build")
