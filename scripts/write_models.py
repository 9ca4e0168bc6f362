"""Write each twin's MuJoCo model as MJCF (``spec.to_xml()``) for MuJoCo's viewer:
``build/models/<robot>_<variant>.xml``. Run ``make models``, then for example
``python -m mujoco.viewer --mjcf=build/models/arm_water.xml``.

The files hold what the spec holds: bodies, joints with their stiffness and damping,
tendons, actuators, masses and inertias (saved explicitly, so the added-mass bodies keep
theirs), MuJoCo's fluid options (density, viscosity: the drag of every twin), cameras and
lights. What the runtime applies each step is not in the XML: the biped's sand forces, the
servo schedules and the gait torques; in the viewer the actuators are driven by hand.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

import mujoco

from octolib.arm import twin as arm_twin
from octolib.biped import build as biped_build
from octolib.snake import twin as snake_twin

# name -> a fresh spec with the twin's default parameters
SPECS: dict[str, Callable[[], mujoco.MjSpec]] = {
    "arm_air": lambda: arm_twin.build_spec(medium_name="air")[0],
    "arm_water": lambda: arm_twin.build_spec(medium_name="water")[0],
    "biped_flat": lambda: biped_build.build_spec(floor="flat")[0],
    "biped_sand": lambda: biped_build.build_spec(floor="sand")[0],
    "snake_soft": lambda: snake_twin.build_spec("soft"),
    "snake_rigid": lambda: snake_twin.build_spec("rigid"),
}


def model_xml(spec: mujoco.MjSpec) -> str:
    """The MJCF text of ``spec``, inertias saved explicitly (MjSpec leaves them out by
    default, and a body whose mass comes from ``explicitinertial`` would then load with
    none)."""
    spec.compiler.saveinertial = True
    spec.compile()  # to_xml writes what the last compile checked
    return spec.to_xml()


def write_models(folder: Path, names: list[str] | None = None) -> list[Path]:
    """Write ``folder/<name>.xml`` for each of ``names`` (default all of :data:`SPECS`);
    returns the paths. ``ValueError`` naming an unknown model."""
    unknown = sorted(set(names or []) - set(SPECS))
    if unknown:
        raise ValueError(f"unknown model(s) {', '.join(unknown)}: expected {', '.join(SPECS)}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for name in names or list(SPECS):
        path = folder / f"{name}.xml"
        path.write_text(model_xml(SPECS[name]()))
        out.append(path)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", nargs="?", default="build/models", type=Path)
    ap.add_argument("--only", nargs="*", help=f"some of: {', '.join(SPECS)}")
    args = ap.parse_args(argv)
    for path in write_models(args.folder, args.only):
        print(f"models: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
