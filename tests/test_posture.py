import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import octolib.envs  # noqa: F401  registers the Gymnasium ids
from octolib.arm import posture, posture_controllers, posture_episodes, servo


def linear_arm(pulses_ms):
    """A stand-in forward model: markers move linearly with the pulls (mm)."""
    pulls = servo.pulse_to_pull(np.asarray(pulses_ms))
    return np.tile(pulls, 5) * np.repeat(np.arange(1, 6), 3) / 5


@pytest.fixture
def env():
    pool = np.random.default_rng(0).uniform(0, 32, (40, 3))
    return posture.PostureEnv(linear_arm, pool, None, np.zeros(15), np.full(15, 10.0))


def _no_warnings(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fn(*args, **kwargs)


def test_env_passes_both_checkers_without_warnings(env):
    _no_warnings(check_env, env, skip_render_check=True)
    _no_warnings(sb3_check_env, env)


ENV_ID = "octolib/Posture-v0"


def test_default_env_renders_and_passes_both_checkers():
    import gymnasium as gym

    if ENV_ID not in gym.registry:  # the package registers it; this test needs only the class
        gym.register(ENV_ID, entry_point="octolib.arm.posture:PostureEnv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(ENV_ID, render_mode="rgb_array").unwrapped
    assert env.metadata["render_fps"] > 0 and "rgb_array" in env.metadata["render_modes"]
    _no_warnings(check_env, env)
    _no_warnings(sb3_check_env, env)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 5  # an image, not a blank
    env.close()


def test_default_env_is_constructible_without_arguments():
    env = posture.PostureEnv()
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert info["error_mm"] > 0
    assert env.render() is None  # no render mode: nothing rendered


def test_actions_cover_every_cable_move():
    assert posture.ACTIONS.shape == (27, 3)
    assert {tuple(a) for a in posture.ACTIONS} >= {(1, 0, 0), (0, -1, 0), (0, 0, 0)}
    assert (posture.ACTIONS[posture.HOLD] == 0).all()


def test_targets_come_from_the_pool_and_are_reachable(env):
    _, info = env.reset(seed=1)
    assert any(np.allclose(info["target_pulls_mm"], p) for p in env.pulls_pool)
    done = False
    while not done:
        delta = np.sign(np.round(env.target_pulls - env.pulls))
        action = int(np.flatnonzero((posture.ACTIONS == delta).all(axis=1))[0])
        _, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    assert terminated and info["is_success"] and reward > env.task.success_bonus - 1


def test_targets_are_the_given_measured_postures():
    pool = np.random.default_rng(0).uniform(0, 32, (10, 3))
    measured = linear_arm(servo.pull_to_pulse(pool)) + 3.0  # off the model everywhere
    e = posture.PostureEnv(linear_arm, pool, measured)
    _, info = e.reset(seed=0)
    j = int(np.flatnonzero((pool == info["target_pulls_mm"]).all(axis=1))[0])
    np.testing.assert_allclose(e.target, measured[j])


def test_reward_is_progress_minus_step_cost(env):
    env.reset(seed=2)
    before = env.error_mm
    _, reward, terminated, _, info = env.step(posture.HOLD)
    assert not terminated
    assert info["error_mm"] == pytest.approx(before)
    assert reward == pytest.approx(-env.task.step_cost)


def test_pulls_stay_in_range_and_episode_truncates(env):
    env.reset(seed=3)
    done, n = False, 0
    while not done:
        _, _, terminated, truncated, info = env.step(26)  # +step on all cables
        done, n = terminated or truncated, n + 1
    assert info["pulls_mm"].max() <= posture.PULL_MAX_MM
    assert n <= env.task.max_steps


def test_misuse_raises(env):
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(27)


def test_bad_pool_is_named():
    with pytest.raises(ValueError, match=r"expected \(n >= 2, 3\)"):
        posture.PostureEnv(linear_arm, np.zeros((5, 2)))
    with pytest.raises(ValueError, match="0-32 mm"):
        posture.PostureEnv(linear_arm, np.full((5, 3), 40.0))
    with pytest.raises(ValueError, match="targets_mm"):
        posture.PostureEnv(linear_arm, np.zeros((5, 3)), np.zeros((4, 15)))
    with pytest.raises(ValueError, match="render_mode"):
        posture.PostureEnv(linear_arm, np.zeros((5, 3)), render_mode="human")


def test_inverse_solve_recovers_pulls():
    target_pulls = np.array([5.0, 20.0, 12.0])
    target = linear_arm(servo.pull_to_pulse(target_pulls))
    pulls, err = posture_controllers.inverse_solve(linear_arm, target, np.array([16.0, 16.0, 16.0]))
    np.testing.assert_allclose(pulls, target_pulls, atol=1e-3)
    assert err < 1e-3


def test_success_vs_threshold():
    rates = posture_episodes.success_vs_threshold(np.array([0.5, 1.0, 3.0]), np.array([0.6, 2, 5]))
    np.testing.assert_allclose(rates, [1 / 3, 2 / 3, 1.0])


def test_reset_seed_seeds_the_start_and_info_carries_the_reward_terms(env):
    starts = [env.reset(seed=s)[1]["pulls_mm"] for s in (5, 5, 6)]
    np.testing.assert_array_equal(starts[0], starts[1])
    assert not np.array_equal(starts[0], starts[2])
    _, info = env.reset(seed=5)
    assert info["reward_progress"] == info["reward_step"] == info["reward_success"] == 0.0
    for a in (0, 26, posture.HOLD, 13, 4):
        _, reward, terminated, truncated, info = env.step(a)
        terms = info["reward_progress"] + info["reward_step"] + info["reward_success"]
        assert reward == pytest.approx(terms)
        assert info["reward_step"] == -env.task.step_cost
        assert (info["reward_success"] > 0) == terminated
        if terminated or truncated:
            break


@pytest.mark.parametrize(
    "action", [np.nan, 3.0, -1, 27, np.array([1, 2, 3]), np.array([0.5]), "1", None]
)
def test_actions_outside_the_space_are_refused_by_name(env, action):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"is not in Discrete\(27\): expected one integer 0-26"):
        env.step(action)
    env.step(np.int64(posture.HOLD))  # numpy integers are actions too


def test_default_horizon_is_the_module_constant():
    assert posture.PostureTask().max_steps == posture.MAX_EPISODE_STEPS == 60
    for word in ("Action space", "Observation space", "Rewards", "Version history", "Discrete(27)"):
        assert word in posture.__doc__
