"""What a result was made with: the git commit (and whether the tree was dirty) and the
versions of the libraries that compute it. Used by cache sidecars and claims sidecars."""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata

from octolib.core import paths

VERSIONED = [
    "mujoco",
    "torch",
    "stable_baselines3",
    "gymnasium",
    "opencv-python-headless",
    "numpy",
    "pandas",
    "papermill",
]


def git_state() -> tuple[str, bool]:
    """(short commit of HEAD, whether tracked files differ from it); ("unknown", False)
    outside git."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=paths.ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=paths.ROOT,
            capture_output=True,
            text=True,
        ).stdout.strip()
        return out, bool(dirty)
    except (OSError, subprocess.CalledProcessError):
        return "unknown", False


def git_commit() -> str:
    commit, dirty = git_state()
    return commit + ("-dirty" if dirty else "")


def versions() -> dict[str, str]:
    found = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found
