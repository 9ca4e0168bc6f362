"""A complete package: pyproject.toml declares every third-party package octolib imports
(found by an ast scan), with a range the exact pins of environment.txt satisfy."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
# import name -> distribution name, where they differ
DISTRIBUTION = {
    "cv2": "opencv-python-headless",
    "PIL": "pillow",
    "mpl_toolkits": "matplotlib",  # ships with matplotlib
    "IPython": "ipython",
    "stable_baselines3": "stable-baselines3",
    "yaml": "pyyaml",
}
RUNTIME_ONLY = {"ipykernel", "jupyterlab", "imageio", "pytest", "pytest-xdist"}
# declared, not imported: the kernel papermill starts; JupyterLab (the `lab` extra) to open
# the notebooks; imageio, which Gymnasium's own MuJoCo envs import; the `test` extra


def imported_packages(folder: Path = ROOT / "octolib") -> dict[str, set[str]]:
    """Top-level third-party modules imported anywhere under ``folder`` -> the files."""
    found: dict[str, set[str]] = {}
    for src in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(src.read_text(), str(src))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "octolib":
                    found.setdefault(top, set()).add(str(src.relative_to(ROOT)))
    return found


def _declared() -> tuple[dict[str, Requirement], dict[str, Requirement]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    main = {canonicalize_name(r.name): r for r in map(Requirement, project["dependencies"])}
    extra = {
        canonicalize_name(r.name): r
        for reqs in project.get("optional-dependencies", {}).values()
        for r in map(Requirement, reqs)
    }
    return main, extra


def _pins() -> dict[str, str]:
    pins = {}
    for name in ("environment.txt", "environment-ray.txt"):
        for line in (ROOT / name).read_text().splitlines():
            m = re.match(r"^([A-Za-z0-9_.\-]+)==(\S+)", line.strip())
            if m:
                pins[canonicalize_name(m.group(1))] = m.group(2)
    return pins


def test_every_imported_package_is_declared():
    main, extra = _declared()
    missing = {
        mod: sorted(files)[:2]
        for mod, files in imported_packages().items()
        if canonicalize_name(DISTRIBUTION.get(mod, mod)) not in main | extra
    }
    assert not missing, f"imported but not in pyproject.toml dependencies: {missing}"


def test_every_declared_package_is_imported_or_needed_at_run_time():
    main, extra = _declared()
    used = {canonicalize_name(DISTRIBUTION.get(m, m)) for m in imported_packages()}
    stale = set(main | extra) - used - set(RUNTIME_ONLY)
    assert not stale, f"declared but never imported: {sorted(stale)}"


def test_declared_ranges_hold_the_pinned_versions():
    main, extra = _declared()
    pins = _pins()
    for name, req in (main | extra).items():
        assert str(req.specifier), f"{name}: give a version range"
        assert name in pins, f"{name}: no exact pin in environment.txt"
        version = pins[name].split("+")[0]
        assert req.specifier.contains(version, prereleases=True), (
            f"{name}: pinned {pins[name]} is outside the declared range {req.specifier}"
        )


def test_the_scan_sees_the_packages_the_issue_named():
    found = imported_packages()
    for mod in (
        "torch",
        "stable_baselines3",
        "gymnasium",
        "cv2",
        "scipy",
        "ipywidgets",
        "IPython",
        "PIL",
    ):
        assert mod in found


def test_pyproject_has_the_metadata_of_a_published_package():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT" and (ROOT / project["license-files"][0]).is_file()
    assert project["authors"] and project["classifiers"] and project["urls"]
    assert "Programming Language :: Python :: 3.11" in project["classifiers"]
    assert all(url.startswith("https://") for url in project["urls"].values())


def test_the_make_targets_and_the_extras_agree_on_the_test_tools():
    """`pip install .[lab,test]` and `make venv` install the same pytest and pytest-xdist."""
    _, extra = _declared()
    pins = _pins()
    for name in ("pytest", "pytest-xdist", "jupyterlab"):
        assert name in extra and extra[name].specifier.contains(pins[name])
    assert "-n 2" in (ROOT / "Makefile").read_text()


def test_a_venv_link_is_ignored_like_a_venv_folder():
    """`.venv` may be a symlink to a shared environment: git must ignore it too."""
    import subprocess

    # with no .venv here, git takes the path for a file: `.venv/` alone would not match it
    out = subprocess.run(
        ["git", "check-ignore", "--no-index", "-q", ".venv"],
        cwd=ROOT,
        capture_output=True,
    )
    assert out.returncode == 0, ".venv (a file or link, not a folder) is not ignored"
