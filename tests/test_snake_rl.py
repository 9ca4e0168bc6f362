"""Snake PPO environment (issue 19 item 1) and policies stored without pickle (issue 15 item 3)."""

from __future__ import annotations

import pickle
import warnings
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

import octolib.envs  # noqa: F401  registers the Gymnasium ids
from octolib.core import sweep
from octolib.snake import rl, twin

P = twin.SnakeParams()
ENV_ID = "octolib/SnakeSwim-v0"


def _make(**kw):
    if ENV_ID not in gym.registry:  # the lead registers it in octolib/__init__.py
        gym.register(ENV_ID, entry_point="octolib.snake.rl:SnakeSwimEnv")
    return gym.make(ENV_ID, **kw)


@pytest.mark.parametrize("robot", ["soft", "rigid"])
def test_env_passes_both_checkers_without_any_warning(robot):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = _make(
        robot=robot, reward="R2", target_speed_m_s=0.024, episode_steps=20, render_mode="rgb_array"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env.unwrapped)
        sb3_check(env.unwrapped)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (15,) and env.observation_space.contains(obs)
    img = env.render()
    assert img.shape == (240, 480, 3) and img.dtype == np.uint8 and img.std() > 0
    assert env.metadata["render_fps"] == 50
    assert (
        env.action_space.low.tolist() == [-1.0] * 5 and env.action_space.high.tolist() == [1.0] * 5
    )
    _, _, term, trunc, info = env.step(np.ones(5, np.float32))
    assert not term and not trunc and info["power_w"] > 0
    u = env.unwrapped
    assert u.torques_nm(np.ones(5)) == pytest.approx(np.full(5, u.limit * P.torque_scale_nm))
    assert u.limit == (1.0 if robot == "soft" else 12.0)
    env.close()


def test_env_kwargs_are_checked():
    with pytest.raises(ValueError, match="robot"):
        rl.SnakeSwimEnv("worm")
    with pytest.raises(ValueError, match="reward"):
        rl.SnakeSwimEnv("soft", "R3")
    with pytest.raises(ValueError, match="target_speed_m_s"):
        rl.SnakeSwimEnv("soft", "R2", target_speed_m_s=-1.0)
    assert rl.SnakeSwimEnv("rigid", "R2", target_speed_m_s=0.03).reward_cfg.mu_m_s == 0.03


def test_ppo_runs_are_the_same_in_process_and_on_two_workers(tmp_path, monkeypatch):
    """PPO seeds as a sweep: a tiny training per (robot, reward) gives the same curves, test
    metrics and policy files whichever executor ran it; the policies are cache entries with a
    sidecar and load back into a fresh policy that acts like the trained one."""
    sizes = SimpleNamespace(ppo_seeds=1, ppo_timesteps=128, ppo_episode_steps=32, control_steps=32)
    tables, models = [], []
    for name, ex in (("inline", sweep.LocalExecutor(1)), ("two", sweep.LocalExecutor(2))):
        monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / name))
        tables.append(rl.ppo_results(sizes, P, seed=3, executor=ex, progress=False))
        ex.close()
        models.append(sorted(p.name for p in (tmp_path / name).glob("snake_ppo_model-*.pt")))
        assert all((tmp_path / name / m).with_suffix(".json").exists() for m in models[-1])
        assert not list((tmp_path / name).glob("*.incoming"))
    timing = [t.pop("env_steps_per_s") for t in tables]  # wall-clock, differs
    assert all((x[tables[0].what == "test"] > 0).all() for x in timing)
    pd.testing.assert_frame_equal(*tables)
    assert len(models[0]) == 4 and models[0] == models[1]
    t = tables[0]
    assert (
        set(t["seed"]) == {3}
        and len(t[t.what == "test"]) == 4
        and len(t[t.what == "untrained"]) == 4
    )
    policy = rl.saved_policy(("rigid", "R1", 3), sizes, P)
    test = rl.test_policy(policy, "rigid", P, 32)
    row = t[(t.what == "test") & (t.robot == "rigid") & (t.reward == "R1")].iloc[0]
    assert test["speed_m_s"] == pytest.approx(row.speed_m_s, rel=1e-6)


class _Exploit:
    def __reduce__(self):
        import os

        return (os.system, (f"touch {_Exploit.marker}",))


def test_a_crafted_pickle_in_place_of_a_policy_runs_no_code(tmp_path):
    _Exploit.marker = tmp_path / "pwned"
    bad = tmp_path / "snake_ppo_model-x.pt"
    bad.write_bytes(pickle.dumps({"obs_mean": _Exploit()}))
    with pytest.raises(pickle.UnpicklingError):
        rl.load_policy(bad, "rigid", P)
    assert not _Exploit.marker.exists()
    import torch

    torch.save({"obs_mean": _Exploit()}, tmp_path / "zip.pt")  # torch's own zip format
    with pytest.raises(pickle.UnpicklingError):
        rl.load_policy(tmp_path / "zip.pt", "rigid", P)
    assert not _Exploit.marker.exists()
