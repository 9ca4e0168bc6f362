"""Small promises of the package's surface: each pytest marker declared once, the sweep
module's re-exports limited to its public API, the Gymnasium ids registered after
``import octolib`` whichever of octolib and Gymnasium is imported first."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

from octolib.core import sweep

ROOT = Path(__file__).resolve().parents[1]


def test_every_pytest_marker_is_declared_once():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    names = [m.split(":")[0].strip() for m in config["tool"]["pytest"]["ini_options"]["markers"]]
    assert sorted(names) == sorted(set(names)), names


def test_sweep_reexports_only_public_names_that_exist():
    assert all(not n.startswith("_") for n in sweep.__all__), sweep.__all__
    assert all(hasattr(sweep, n) for n in sweep.__all__)
    # the part-file machinery and the Ray address checks stay with their own modules
    for private in ("_on_loopback", "items_digest", "check_part", "SWEEP_FORMAT"):
        assert private not in sweep.__all__


_ORDER = r"""
import json, sys
first = sys.argv[1]
if first == "gymnasium":
    import gymnasium as gym
    import octolib
else:
    import octolib
    loaded = "gymnasium" in sys.modules
    import gymnasium as gym
    assert not loaded, "import octolib loaded gymnasium"
ids = sorted(k for k in gym.registry if k.startswith("octolib/"))
env = gym.make("octolib/Posture-v0")
print(json.dumps({"ids": ids, "env": type(env.unwrapped).__name__}))
"""


def test_gymnasium_ids_are_registered_whichever_is_imported_first():
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    for first in ("gymnasium", "octolib"):
        out = subprocess.run(
            [sys.executable, "-c", _ORDER, first],
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert out.returncode == 0, out.stderr[-2000:]
        seen = json.loads(out.stdout.strip().splitlines()[-1])
        assert seen["ids"] == [
            "octolib/Posture-v0",
            "octolib/SnakeSwim-v0",
            "octolib/SnakeSwim-v1",
            "octolib/SnakeSwim-v2",
        ]
        assert seen["env"] == "PostureEnv", first


def test_core_is_type_checked_in_lint_and_ci():
    """The package ships py.typed: mypy checks octolib/core in `make lint` and in .ci/run,
    with a pinned mypy (the check itself runs there, not here: it takes a minute cold)."""
    assert (ROOT / "octolib" / "py.typed").is_file()
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    assert config["files"] == ["octolib/core"]
    lint = (ROOT / "Makefile").read_text().split("\nlint:")[1].split("\n\n")[0]
    assert "$(VENV)/bin/mypy" in lint
    assert ".venv/bin/mypy" in (ROOT / ".ci" / "run").read_text()
    pins = (ROOT / "environment.txt").read_text().splitlines()
    assert any(p.startswith("mypy==") for p in pins), "mypy is not pinned"
