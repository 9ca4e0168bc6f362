"""Robots register themselves (a manifest per subpackage), cache keys follow the code of every
module a system depends on and skip declared presentation modules, and importing core has no
side effects."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import octolib
from octolib.core import cache, codehash, profiles, robots

ROOT = Path(octolib.__file__).resolve().parents[1]


@pytest.fixture
def fresh(monkeypatch):
    """Discovery, import graph and code versions computed anew, and restored afterwards."""
    monkeypatch.setattr(robots, "_FOUND", None)
    monkeypatch.setattr(cache, "_versions", {})
    monkeypatch.setattr(profiles, "PROFILES", profiles._Profiles())
    codehash.imports_of.cache_clear()
    before = set(sys.modules)
    yield monkeypatch
    codehash.imports_of.cache_clear()
    for name in set(sys.modules) - before:
        if name.startswith("octolib.quad"):
            del sys.modules[name]


QUAD_MANIFEST = """
from dataclasses import dataclass
from octolib.core.robots import Robot

@dataclass(frozen=True)
class QuadSizes:
    legs: int

ROBOT = Robot(
    name="quad",
    title="a throwaway four-legged robot",
    sizes={p: {"quad": QuadSizes(n)} for p, n in (("quick", 4), ("standard", 4), ("paper", 8))},
    presentation=("plots",),
    notebooks={"07_quad": {"quick": 1.0}},
)
"""


def _throwaway_robot(tmp_path: Path, monkeypatch) -> Path:
    """``octolib/quad/`` in a temporary folder on ``octolib.__path__``: a manifest, a physics
    module that imports core, and a plots module."""
    quad = tmp_path / "octolib" / "quad"
    quad.mkdir(parents=True)
    (quad / "__init__.py").write_text('"""A throwaway robot."""\n')
    (quad / "manifest.py").write_text(QUAD_MANIFEST)
    (quad / "physics.py").write_text("from octolib.core import fluid\n\nGAIN = 1.0\n")
    (quad / "plots.py").write_text("COLOR = 'red'\n")
    monkeypatch.setattr(octolib, "__path__", [*octolib.__path__, str(tmp_path / "octolib")])
    return quad


def test_a_new_robot_is_one_folder_and_its_key_follows_its_code(tmp_path, fresh):
    quad = _throwaway_robot(tmp_path, fresh)
    assert robots.names() == ("arm", "biped", "quad", "snake")
    assert profiles.get("paper").quad.legs == 8  # its sizes reach the profiles
    assert robots.notebook_minutes()["quick"]["07"] == 1.0
    assert "octolib.core.fluid" in codehash.system_modules("quad")  # followed through imports
    assert "octolib.quad.plots" not in codehash.system_modules("quad")

    def key() -> str:
        cache._versions.clear()
        return cache.entry("quad_walk", {"legs": 4}, "parquet", system="quad").key

    first, others = key(), {s: cache.code_version(s) for s in ("arm", "biped", "snake")}
    (quad / "plots.py").write_text("COLOR = 'blue'\n")  # presentation: same key
    assert key() == first
    (quad / "physics.py").write_text("from octolib.core import fluid\n\nGAIN = 2.0\n")
    assert key() != first  # its physics changed: its results are recomputed
    assert {s: cache.code_version(s) for s in others} == others  # no other robot's


def test_system_of_a_result_is_its_compute_functions_module_not_the_stack():
    ns = {"__name__": "octolib.snake.analysis"}
    exec("def f():\n    return 1\n", ns)
    assert cache.system_of(ns["f"]) == "snake"
    assert cache.system_of(lambda: 1) == "all"  # a test's function
    assert cache.entry("x", {}, "parquet", system="octolib.biped.walking").system == "biped"
    with pytest.raises(ValueError, match="__main__.*system="):
        cache.entry("x", {}, "parquet", system="__main__")
    main = {"__name__": "__main__"}
    exec("def g():\n    return 1\n", main)
    assert cache.system_of(main["g"]) == "__main__"
    with pytest.raises(ValueError, match="pass system="):
        cache.frame("y", {}, main["g"])
    assert cache.entry("x", {}, "parquet").system == "all"
    # a module with a declared scope keys its results on that scope's code only
    from octolib.snake import grid

    assert cache.system_of(grid._grid_chunk) == "snake:grid"
    assert "octolib.snake.analysis" not in codehash.system_modules("snake:grid")
    assert "octolib.snake.twin" in codehash.system_modules("snake:grid")
    # V and P come from the rollouts through metrics; the reference run's budget is not the grid's
    assert "octolib.snake.metrics" in codehash.system_modules("snake:grid")
    assert "octolib.snake.budget" not in codehash.system_modules("snake:grid")
    with pytest.raises(ValueError, match="unknown scope 'snake:plots'"):
        cache.code_version("snake:plots")


@pytest.fixture
def tree_copy(tmp_path, fresh):
    """A copy of the package whose sources the code hash reads instead of this checkout's."""
    copy = tmp_path / "octolib"
    shutil.copytree(ROOT / "octolib", copy, ignore=shutil.ignore_patterns("__pycache__"))
    fresh.setattr(octolib, "__path__", [str(copy)])
    return copy


def _versions() -> dict[str, str]:
    cache._versions.clear()
    return {s: cache.code_version(s) for s in ("arm", "biped", "snake", "snake:grid", "all")}


@pytest.mark.parametrize(
    "edit, changed",
    [
        ("snake/twin.py", {"snake", "snake:grid", "all"}),  # a physics module: its system's keys
        ("snake/grid.py", {"snake", "snake:grid", "all"}),
        ("snake/metrics.py", {"snake", "snake:grid", "all"}),  # eqs. 5-6: the grid's V and P
        ("snake/budget.py", {"snake", "all"}),  # the reference run: outside the grid's scope
        ("snake/analysis.py", {"snake", "all"}),  # outside the grid's scope: the grids are kept
        ("snake/convergence.py", {"snake", "all"}),
        ("arm/twin.py", {"arm", "biped", "all"}),  # the biped's legs are arms
        ("core/fluid.py", {"arm", "biped", "snake", "snake:grid", "all"}),  # every twin's
        ("core/sweep_model.py", {"arm", "biped", "snake", "snake:grid", "all"}),
        ("snake/plots.py", set()),  # presentation, declared in the manifest
        ("arm/claims.py", set()),
        ("core/report.py", set()),  # core presentation
        ("arm/sizes.py", set()),  # sizes reach the keys through the configuration
        # where a result ran and how it is stored never change its numbers (issue 42)
        ("core/executor_ray.py", set()),
        ("core/executor_local.py", set()),
        ("core/provenance.py", set()),
        ("core/cache.py", set()),
        ("core/sweep.py", set()),
    ],
)
def test_editing_a_module_changes_exactly_the_keys_that_depend_on_it(tree_copy, edit, changed):
    before = _versions()
    path = tree_copy / edit
    path.write_text(path.read_text() + "\n# an edit\n")
    after = _versions()
    assert {s for s in before if before[s] != after[s]} == changed


def test_all_covers_a_new_subpackage_without_a_manifest(tree_copy):
    """A function in a package without a manifest is keyed on ``all``: editing it must
    recompute its result (before issue 42 the hash of ``all`` left such a package out)."""
    extra = tree_copy / "extra"
    extra.mkdir()
    (extra / "__init__.py").write_text("")
    (extra / "calc.py").write_text("def value():\n    return 1.0\n")
    before = _versions()
    assert "octolib.extra.calc" in codehash.system_modules("all")
    (extra / "calc.py").write_text("def value():\n    return 2.0\n")
    after = _versions()
    assert {s for s in before if before[s] != after[s]} == {"all"}


def test_paper_grid_record_uses_the_same_hash():
    from octolib.snake import paper_grid

    mods = codehash.closure(
        [f"octolib.snake.{m}" for m in paper_grid.TWIN_MODULES], codehash.presentation()
    )
    import mujoco

    assert paper_grid.twin_version() == codehash.modules_version(mods, mujoco.__version__)


CHECK = r"""
import importlib, json, os, pkgutil, sys
import octolib.core
mods = sorted(m.name for m in pkgutil.iter_modules(octolib.core.__path__))
for m in mods:
    importlib.import_module("octolib.core." + m)
import matplotlib
style = importlib.import_module("octolib.core.plots").STYLE
changed = [k for k, v in style.items() if matplotlib.rcParams[k] != matplotlib.rcParamsDefault[k]]
print(json.dumps({"modules": mods, "gl": os.environ.get("MUJOCO_GL"),
                  "gymnasium": "gymnasium" in sys.modules, "mujoco": "mujoco" in sys.modules,
                  "robots": sorted(m for m in sys.modules if m.split(".")[1:2] in
                                   (["arm"], ["biped"], ["snake"])), "rc": changed}))
"""


def test_importing_core_selects_no_gl_imports_no_gymnasium_and_sets_no_style():
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["PYTHONPATH"] = str(ROOT)
    env["MPLBACKEND"] = "Agg"
    out = subprocess.run(
        [sys.executable, "-c", CHECK], env=env, capture_output=True, text=True, check=True
    )
    seen = json.loads(out.stdout.strip().splitlines()[-1])
    assert {"cache", "sweep", "stats", "plots", "robots"} <= set(seen["modules"])
    assert seen["gl"] is None and not seen["gymnasium"] and not seen["mujoco"]
    assert seen["robots"] == [] and seen["rc"] == []


def test_gymnasium_ids_come_from_the_manifests_with_their_episode_length():
    import gymnasium as gym

    import octolib.envs

    gym.register_envs(octolib.envs)
    assert set(octolib.envs.IDS) == {
        "octolib/Posture-v0",
        "octolib/SnakeSwim-v2",
        "octolib/SnakeSwim-v1",
        "octolib/SnakeSwim-v0",
    }
    assert gym.spec("octolib/SnakeSwim-v2").max_episode_steps == 1000
    assert gym.spec("octolib/Posture-v0").max_episode_steps == 60  # posture.MAX_EPISODE_STEPS
