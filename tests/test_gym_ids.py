"""`import octolib.envs` registers the workbook's environments under Gymnasium ids; made with
``gym.make`` and rendering, they pass both checkers with warnings treated as errors, and the
README's SB3 example runs."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import octolib.envs  # noqa: F401  registers the ids

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize(
    "env_id, kwargs",
    [
        ("octolib/Posture-v0", {}),
        ("octolib/SnakeSwim-v2", {"robot": "soft", "reward": "R1", "episode_steps": 20}),
        (
            "octolib/SnakeSwim-v2",
            {"robot": "rigid", "reward": "R2", "target_speed_m_s": 0.02, "episode_steps": 20},
        ),
    ],
)
def test_registered_env_renders_and_passes_both_checkers(env_id, kwargs):
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    try:
        assert env.metadata["render_fps"] > 0
        env.reset(seed=0)
        frame = env.render()
        assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
        assert (
            env.action_space.low.min() == -1 and env.action_space.high.max() == 1
            if isinstance(env.action_space, gym.spaces.Box)
            else True
        )
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped)
            sb3_check_env(env.unwrapped)
    finally:
        env.close()


def test_snake_ids_carry_their_episode_length_and_v0_keeps_the_old_rewards():
    from octolib.snake import rl

    v2 = gym.make("octolib/SnakeSwim-v2", robot="rigid")
    assert v2.spec.max_episode_steps == rl.MAX_EPISODE_STEPS
    assert v2.unwrapped.reward_cfg == rl.default_reward("R1") and v2.unwrapped.energy == "control"
    with pytest.warns(DeprecationWarning, match="out of date"):
        v1 = gym.make("octolib/SnakeSwim-v1", robot="rigid")
    assert v1.unwrapped.reward_cfg == rl.default_reward("R1") and v1.unwrapped.energy == "step"
    with pytest.warns(DeprecationWarning, match="out of date"):
        v0 = gym.make("octolib/SnakeSwim-v0", robot="rigid")
    assert v0.spec.max_episode_steps == rl.MAX_EPISODE_STEPS
    assert v0.unwrapped.reward_cfg == rl.v0_reward("R1")
    v0.close()
    v1.close()
    v2.close()


@pytest.mark.slow  # over 20 s on 2 cores
def test_readme_sb3_example_runs(tmp_path, monkeypatch):
    block = re.search(r"```python\n(import gymnasium as gym\n.*?)```", README.read_text(), re.S)
    assert block, "README shows a gym.make + SB3 example"
    code = block.group(1)
    assert len([ln for ln in code.splitlines() if ln.strip()]) <= 7
    monkeypatch.chdir(tmp_path)
    exec(
        compile(code.replace("total_timesteps=2_000", "total_timesteps=256"), "README", "exec"), {}
    )


def test_posture_id_carries_the_envs_episode_length():
    from octolib.arm import posture

    assert gym.spec("octolib/Posture-v0").max_episode_steps == posture.MAX_EPISODE_STEPS
