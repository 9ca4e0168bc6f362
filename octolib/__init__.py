"""octolib: the shared library behind the octopus-biped and soft-snake workbook.

Importing the package picks a headless OpenGL backend for MuJoCo (see :mod:`octolib.core.gl`)
before any submodule imports ``mujoco``, and registers the Gymnasium ids
``octolib/Posture-v0`` and ``octolib/SnakeSwim-v0``. Subpackages: :mod:`octolib.core` (shared
machinery, no robot), :mod:`octolib.arm`, :mod:`octolib.biped`, :mod:`octolib.snake`.
"""

from octolib.core import gl as _gl

_gl.select_backend()


def _register_envs() -> None:
    """Gymnasium ids for the workbook's environments (entry points load lazily)."""
    from gymnasium.envs.registration import register, registry

    for env_id, entry in (
        ("octolib/Posture-v0", "octolib.arm.posture:PostureEnv"),
        ("octolib/SnakeSwim-v0", "octolib.snake.rl:SnakeSwimEnv"),
    ):
        if env_id not in registry:
            register(id=env_id, entry_point=entry)


_register_envs()

__version__ = "0.1.0"
