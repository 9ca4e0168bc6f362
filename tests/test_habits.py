"""The habits of a kept code base: lint in CI and before each commit, fast unit tests, the project
files, and no references to a tracker that is not in the repository."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_pre_commit_runs_ruff_and_nbstripout_from_the_venv_and_make_venv_installs_it():
    config = yaml.safe_load((ROOT / ".pre-commit-config.yaml").read_text())
    hooks = [h for repo in config["repos"] for h in repo["hooks"]]
    assert all(repo["repo"] == "local" for repo in config["repos"])  # nothing downloaded
    assert all(h["language"] == "system" and h["entry"].startswith(".venv/bin/") for h in hooks)
    entries = " ".join(h["entry"] for h in hooks)
    assert "ruff check" in entries and "ruff format" in entries and "nbstripout" in entries
    make = (ROOT / "Makefile").read_text()
    assert "pre-commit install" in make


def test_ci_runs_ruff_check_before_the_tests():
    ci = (ROOT / ".ci" / "run").read_text()
    assert ".venv/bin/ruff check" in ci and ci.index("ruff check") < ci.index("make test")


def test_make_unit_leaves_out_slow_tests_and_the_marker_is_registered():
    make = (ROOT / "Makefile").read_text()
    unit = make[make.index("\nunit:") :].split("\n\n")[0]
    assert "not slow" in unit
    markers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"][
        "markers"
    ]
    assert any(m.startswith("slow:") for m in markers)


def test_project_files_are_there():
    for name in ("LICENSE", "CITATION.cff", "CHANGELOG.md", "CONTRIBUTING.md"):
        assert (ROOT / name).is_file(), name
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    dois = {r["doi"] for r in cff["references"]}
    assert dois == {"10.3389/frobt.2022.815435", "10.3389/frobt.2023.1102854"}
    assert (ROOT / "octolib" / "py.typed").is_file()
    setup = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "py.typed" in setup["package-data"]["octolib"]
    contributing = (ROOT / "CONTRIBUTING.md").read_text()
    for part in ("## Adding a robot", "## Adding a notebook", "## Adding a claim"):
        assert part in contributing


TRACKER = re.compile(r"\bissues? ?#?\d+|\(issue\)", re.IGNORECASE)


def test_no_tracker_references_in_the_product():
    found = []
    for folder in ("octolib", "notebooks", "benchmarks"):
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in (".py", ".ipynb", ".md") and path.is_file():
                for n, line in enumerate(path.read_text().splitlines(), 1):
                    if TRACKER.search(line):
                        found.append(f"{path.relative_to(ROOT)}:{n}")
    assert not found, found


def test_notebook_cache_calls_name_their_system():
    """A result cached from a notebook's lambda would be keyed on every robot's code (its
    module is __main__), so an edit to another robot would mark the table stale."""
    import ast
    import json

    missing = []
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        src = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        src = "\n".join(ln for ln in src.splitlines() if not ln.lstrip().startswith(("%", "!")))
        for node in ast.walk(ast.parse(src)):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("frame", "arrays")
                and isinstance(node.func.value, ast.Name)
                and node.func.value.id == "cache"
                and not any(k.arg == "system" for k in node.keywords)
            ):
                missing.append(f"{nb.name}:{node.lineno}")
    assert not missing, f"cache.frame/arrays without system= in {missing}"
