"""octolib: the shared library behind the octopus-biped and soft-snake workbook.

Subpackages: :mod:`octolib.core` (shared machinery, no robot) and one per robot, each declared
by its ``manifest`` (:mod:`octolib.core.robots`): :mod:`octolib.arm`, :mod:`octolib.biped`,
:mod:`octolib.snake`.

Importing the package or anything in ``octolib.core`` imports neither MuJoCo nor Gymnasium
and changes no setting: a robot subpackage picks a headless OpenGL backend when it is
imported (its modules import MuJoCo, which reads ``MUJOCO_GL`` then), a robot's plots module
sets the figure style, and ``import octolib.envs`` registers the Gymnasium ids
``octolib/Posture-v0``, ``octolib/SnakeSwim-v1`` (and v0, its old rewards). Where Gymnasium is already imported
(``import gymnasium as gym; import octolib``), this import registers them too, at no cost.
"""

import sys as _sys

__version__ = "0.1.0"

if "gymnasium" in _sys.modules:  # registering costs nothing once Gymnasium is loaded
    import octolib.envs  # noqa: F401
