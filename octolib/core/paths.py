"""Where the workbook reads and writes: the project folder, its notebooks, data, figures, build.

Outputs (``data/``, ``figures/``, ``build/``) go under the **project folder**, never next to
the installed package: ``$OCTOLIB_ROOT`` when set (``octolib --root DIR`` sets it, and
notebook kernels and sweep workers inherit it), else the nearest folder at or above the
current directory that holds a ``notebooks/`` folder, else the current directory itself. Run
from the checkout (or its ``notebooks/``, as JupyterLab does), that is the checkout.

Every location can also be redirected on its own, which is how the tests and
``octolib run --figures/--build`` keep a test run from overwriting a real one:
``OCTOLIB_DATA``, ``OCTOLIB_FIGURES``, ``OCTOLIB_BUILD``, ``OCTOLIB_NOTEBOOKS``.
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[2]  # the checkout the package came from
ROOT = PACKAGE_ROOT  # kept for git provenance (report.py)
ROOT_ENV = "OCTOLIB_ROOT"


def project_root() -> Path:
    """The folder outputs go under (see the module docstring)."""
    env = os.environ.get(ROOT_ENV)
    if env:
        return Path(env).expanduser().resolve()
    cwd = Path.cwd().resolve()
    for folder in (cwd, *cwd.parents):
        if (folder / "notebooks").is_dir():
            return folder
    return cwd


def _dir(env: str, default: Path) -> Path:
    value = os.environ.get(env)
    if value is not None and not value.strip():
        # Path("") is the current folder: results would land wherever the process happens to be
        raise ValueError(f"${env} is set but empty: unset it or give a folder")
    path = Path(value) if value is not None else default
    path.mkdir(parents=True, exist_ok=True)
    return path


def notebooks_dir() -> Path:
    """``$OCTOLIB_NOTEBOOKS``, else the project's ``notebooks/``, else the checkout's."""
    if os.environ.get("OCTOLIB_NOTEBOOKS"):
        return Path(os.environ["OCTOLIB_NOTEBOOKS"])
    own = project_root() / "notebooks"
    return own if own.is_dir() else PACKAGE_ROOT / "notebooks"


def data_dir() -> Path:
    return _dir("OCTOLIB_DATA", project_root() / "data")


def figures_dir() -> Path:
    return _dir("OCTOLIB_FIGURES", project_root() / "figures")


def claims_dir() -> Path:
    path = figures_dir() / "claims"
    path.mkdir(exist_ok=True)
    return path


def build_dir() -> Path:
    return _dir("OCTOLIB_BUILD", project_root() / "build")
