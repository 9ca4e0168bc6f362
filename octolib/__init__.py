"""octolib: the shared library behind the octopus-biped and soft-snake workbook.

Importing the package picks a headless OpenGL backend for MuJoCo (see :mod:`octolib.core.gl`)
before any submodule imports ``mujoco``, and registers the Gymnasium ids
``octolib/Posture-v0``, ``octolib/SnakeSwim-v1`` (and v0, its old rewards). Subpackages: :mod:`octolib.core` (shared
machinery, no robot), :mod:`octolib.arm`, :mod:`octolib.biped`, :mod:`octolib.snake`.
"""

from octolib.core import gl as _gl

_gl.select_backend()


def _register_envs() -> None:
    """Gymnasium ids for the workbook's environments (entry points load lazily)."""
    from gymnasium.envs.registration import register, registry

    for env_id, entry, max_steps in (
        ("octolib/Posture-v0", "octolib.arm.posture:PostureEnv", None),
        # max_episode_steps: octolib.snake.rl.MAX_EPISODE_STEPS (a test keeps them equal)
        ("octolib/SnakeSwim-v0", "octolib.snake.rl:make_v0", 1000),  # old rewards
        ("octolib/SnakeSwim-v1", "octolib.snake.rl:SnakeSwimEnv", 1000),
    ):
        if env_id not in registry:
            register(id=env_id, entry_point=entry, max_episode_steps=max_steps)


_register_envs()

__version__ = "0.1.0"
