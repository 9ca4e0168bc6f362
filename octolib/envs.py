"""Importing this module registers every robot's Gymnasium ids (from the robots' manifests,
:class:`octolib.core.robots.GymEnv`), with their ``max_episode_steps``; an env's module is
imported only when the env is made. Gymnasium 1.x loads no plugin entry points, so::

    import gymnasium as gym
    import octolib.envs

    gym.register_envs(octolib.envs)  # a no-op that keeps the import in use
    env = gym.make("octolib/SnakeSwim-v2", robot="soft", reward="R1")
"""

from __future__ import annotations

from octolib.core import robots


def register() -> list[str]:
    """Register the ids not registered yet; returns every robot's ids."""
    return robots.register_envs()


IDS = register()
