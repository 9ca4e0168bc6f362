"""Gymnasium's own MuJoCo Swimmer-v5 runs beside our swimmer (imageio is pinned), and our
info carries Swimmer-v5's reward key names beside our own."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest


def test_swimmer_v5_runs_beside_ours_and_shares_its_reward_keys():
    import octolib.envs  # noqa: F401  registers octolib/SnakeSwim-v2

    theirs = gym.make("Swimmer-v5")
    ours = gym.make("octolib/SnakeSwim-v2", robot="soft", reward="R1")
    try:
        theirs.reset(seed=0)
        _, _, _, _, their_info = theirs.step(theirs.action_space.sample())
        ours.reset(seed=0)
        _, reward, term, _, info = ours.step(np.full(5, 0.5, dtype=np.float32))
    finally:
        theirs.close()
        ours.close()
    for key in ("reward_forward", "reward_ctrl"):
        assert key in their_info and key in info and np.isfinite(info[key])
    assert not term
    assert info["reward_forward"] == info["speed_term"]
    assert info["reward_ctrl"] == -info["energy_term"]
    assert reward == pytest.approx(info["reward_forward"] + info["reward_ctrl"])  # as Swimmer's
