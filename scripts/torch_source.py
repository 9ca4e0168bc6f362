"""Print the extra pip arguments that make `pip install -r environment.txt` take PyTorch's
CPU build: nothing where the configured sources already hold it, else PyTorch's own CPU
wheel index (never the CUDA build that plain PyPI serves for Linux x86_64).

``environment.txt`` pins ``torch==2.13.0``. Among the candidates of that pin pip takes the
highest version, and ``2.13.0+cpu`` sorts above ``2.13.0`` (PEP 440 local versions), so once a
source offers the CPU build pip takes it. This script asks pip (``--dry-run``, nothing is
installed) whether the configured sources (pip.conf, ``PIP_*`` variables: an index, a
``find-links`` folder of wheels) hold ``torch==2.13.0+cpu``; if they do not, it prints
``--extra-index-url`` with the CPU index. On macOS and Windows PyPI's torch is already a CPU
build and nothing is printed.

Usage (what `make venv` runs):  pip install -r environment.txt $(python scripts/torch_source.py)
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

CPU_INDEX = "https://download.pytorch.org/whl/cpu"
ROOT = Path(__file__).resolve().parents[1]


def pinned_torch(requirements: Path = ROOT / "environment.txt") -> str:
    """The version ``environment.txt`` pins torch at (``2.13.0``); ValueError naming the file
    where there is no ``torch==`` line."""
    for line in requirements.read_text().splitlines():
        m = re.match(r"^torch==([^\s;#]+)", line.strip())
        if m:
            return m.group(1)
    raise ValueError(f"{requirements}: no `torch==VERSION` line")


def cpu_build(version: str) -> str:
    """The CPU build's version of a pin: ``2.13.0`` -> ``2.13.0+cpu``."""
    return version if "+" in version else f"{version}+cpu"


def configured_sources_have(requirement: str, python: str = sys.executable) -> bool:
    """Whether pip, with its configured sources only, resolves ``requirement`` (a dry run,
    no dependencies, nothing installed)."""
    cmd = [python, "-m", "pip", "install", "--dry-run", "--quiet", "--no-deps"]
    cmd += ["--ignore-installed", requirement]
    return subprocess.run(cmd, capture_output=True, text=True).returncode == 0


def pip_args(found_cpu_build: bool, platform: str = sys.platform) -> list[str]:
    """The extra arguments: none where the sources hold the CPU build or off Linux (PyPI's
    torch is a CPU build there), else the CPU wheel index."""
    if found_cpu_build or not platform.startswith("linux"):
        return []
    return ["--extra-index-url", CPU_INDEX]


def main() -> int:
    version = cpu_build(pinned_torch())
    found = sys.platform.startswith("linux") and configured_sources_have(f"torch=={version}")
    print(" ".join(pip_args(found)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
