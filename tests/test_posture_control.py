"""The four controllers, the episode runner and the DQN cache on crafted models."""

import os
import pickle
from dataclasses import asdict

import numpy as np
import pandas as pd
import pytest

from octolib.arm import (
    posture,
    posture_compare,
    posture_controllers,
    posture_dqn,
    posture_episodes,
    posture_oracle,
    posture_plants,
    posture_pool,
    servo,
)


def linear_arm(pulses_ms):
    pulls = servo.pulse_to_pull(np.asarray(pulses_ms))
    return np.tile(pulls, 5) * np.repeat(np.arange(1, 6), 3) / 5


def steep_arm(pulses_ms):
    """A crafted model on which a 1 mm lattice is too coarse: every marker moves 4 mm per mm
    of pull, so a target between lattice points stays > 3 mm away for one-step search."""
    return 4.0 * np.tile(servo.pulse_to_pull(np.asarray(pulses_ms)), 5)


def _pool(pulls, predict):
    pulls = np.asarray(pulls, float)
    y = np.asarray(predict(servo.pull_to_pulse(pulls)), float).reshape(len(pulls), 15)
    return posture_pool.TargetPool(pulls, y, y, np.array(["test"] * len(pulls)))


def test_greedy_fails_where_the_inverse_succeeds():
    pool = _pool([[5.0, 5.0, 5.0], [15.5, 20.5, 10.5]], steep_arm)
    ep = np.array([[0, 1]])
    plant = posture_plants.ModelPlant(steep_arm)
    greedy = posture_episodes.run_episodes(
        posture_controllers.GreedyController(steep_arm), plant, pool, ep, 1.0, 60
    ).iloc[0]
    assert not greedy.success and greedy.steps < 60  # it stops: holding is best
    assert greedy.final_error_mm > 3.0
    inverse = posture_episodes.run_episodes(
        posture_controllers.InverseController(steep_arm), plant, pool, ep, 1.0, 60
    ).iloc[0]
    assert inverse.success and inverse.steps == 1 and inverse.final_error_mm < 0.05


def test_greedy_and_inverse_solve_a_smooth_model_random_does_not():
    rng = np.random.default_rng(0)
    pool = _pool(rng.uniform(0, 32, (12, 3)), linear_arm)
    ep = posture_pool.episode_pairs(len(pool), 10, 0)
    res = posture_compare.compare_on_model(
        linear_arm,
        None,
        np.zeros(15),
        np.ones(15),
        pool,
        ep,
        posture.PostureTask(success_mm=1.0),
        seed=0,
    )
    s = posture_episodes.summary(res)
    assert s.loc["greedy", "success_rate"] == 1.0
    assert (
        s.loc["inverse", "success_rate"] == 1.0
        and (res[res.controller == "inverse"].steps <= 1).all()
    )
    assert s.loc["random", "success_rate"] < 0.5
    assert list(s.columns) == [
        "success_rate",
        "median_final_error_mm",
        "mean_steps",
        "median_ms_per_target",
        "episodes",
    ]


def test_budget_and_noise_are_applied():
    pool = _pool([[0.0, 0.0, 0.0], [30.0, 30.0, 30.0]], linear_arm)
    ep = np.array([[0, 1]])
    row = posture_episodes.run_episodes(
        posture_controllers.GreedyController(linear_arm),
        posture_plants.ModelPlant(linear_arm),
        pool,
        ep,
        0.5,
        8,
    ).iloc[0]
    assert row.steps == 8 and not row.success
    noisy = posture_plants.ModelPlant(linear_arm, noise_mm=0.3, seed=1)
    obs = noisy.reset(np.array([1.0, 2.0, 3.0]), 0)
    truth = noisy.truth(np.array([1.0, 2.0, 3.0]), obs)
    assert 0.05 < np.std(obs - truth) < 1.0
    with pytest.raises(ValueError, match="noise_mm"):
        posture_plants.ModelPlant(linear_arm, noise_mm=-1)


def test_success_is_judged_on_the_truth_not_the_noisy_observation():
    class Liar:
        """Observes the target exactly, whatever the pulls; the truth is elsewhere."""

        def reset(self, pulls, episode):
            return self.observe(pulls)

        def observe(self, pulls):
            return np.zeros(15)

        def truth(self, pulls, obs):
            return np.full(15, 5.0)

    row = posture_episodes.run_episode(
        posture_controllers.RandomController(), Liar(), np.zeros(3), np.zeros(15), 1.0, 10
    )
    assert row["steps"] == 0 and not row["success"] and row["observed_error_mm"] == 0


def test_stereo_rms_and_pairs():
    m = np.zeros((4, 15))
    t = np.zeros((4, 15))
    t[:, 0] = 2.0
    assert posture_pool.stereo_rms_mm(m, t) == pytest.approx(np.sqrt(4 / 5))
    pairs = posture_pool.episode_pairs(5, 50, 0)
    assert pairs.shape == (50, 2) and (pairs[:, 0] != pairs[:, 1]).all()
    with pytest.raises(ValueError):
        posture_pool.episode_pairs(1, 3, 0)


def _tiny_env():
    pool = np.random.default_rng(0).uniform(0, 32, (20, 3))
    return posture.PostureEnv(linear_arm, pool, None, np.zeros(15), np.full(15, 10.0))


TINY = posture_dqn.DQNConfig(
    timesteps=300,
    learning_starts=100,
    buffer_size=1000,
    batch_size=16,
    net_width=16,
    target_update_interval=100,
)


def test_dqn_training_in_an_executed_notebook_prints_plain_lines(tmp_path, monkeypatch, capsys):
    """Notebook 03's training bar: two text lines through octolib.core.progress, no widget."""
    from octolib.core import progress

    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    monkeypatch.setattr(progress, "papermill_run", lambda: True)
    posture_dqn.train_dqn(_tiny_env, TINY, {"test": "progress"}, progress=True)
    out = capsys.readouterr()
    assert "DQN training: 300 steps, running" in out.out
    assert "DQN training: done, 300/300 steps in " in out.out
    assert "%|" not in out.out + out.err


def test_qpolicy_matches_sb3(tmp_path, monkeypatch):
    import torch

    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    env = _tiny_env()
    sb3 = posture_dqn.fresh_policy(env, TINY)
    q = posture_controllers.QPolicy.from_state_dict(sb3.state_dict())
    obs = np.random.default_rng(1).normal(size=(5, 33)).astype(np.float32)
    with torch.no_grad():
        ref = sb3.q_net(torch.as_tensor(obs)).numpy()
    np.testing.assert_allclose(q.q_values(obs), ref, rtol=1e-5, atol=1e-5)


class _Evil:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


@pytest.mark.parametrize("kind", ["pickle", "torch-pickle", "truncated"])
def test_a_crafted_policy_file_runs_no_code_and_is_retrained(tmp_path, monkeypatch, capsys, kind):
    import torch

    from octolib.core import cache

    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    key = {"test": kind}
    q1, log1 = posture_dqn.train_dqn(_tiny_env, TINY, key, progress=False)
    entry = cache.entry("dqn_posture", {"dqn": asdict(TINY), **key}, "pt", system="arm")
    assert entry.exists()
    # the saved file is plain tensors: loads with weights_only
    state = torch.load(entry.path, weights_only=True)
    assert all(isinstance(v, torch.Tensor) for v in state.values())
    marker = tmp_path / "ran"
    if kind == "pickle":
        entry.path.write_bytes(pickle.dumps(_Evil(marker)))
    elif kind == "torch-pickle":
        torch.save({"q_net.q_net.0.weight": _Evil(marker)}, entry.path)
    else:
        entry.path.write_bytes(entry.path.read_bytes()[:100])
    q2, log2 = posture_dqn.train_dqn(_tiny_env, TINY, key, progress=False)
    assert not marker.exists()
    said = capsys.readouterr()
    # refused either by the cache's checksum (stderr) or by the weights-only load (stdout)
    assert "recomputing it" in said.err or "training again" in said.out
    # recomputed: the file loads again, the same deterministic policy
    state = torch.load(entry.path, weights_only=True)
    obs = np.zeros(33, np.float32)
    np.testing.assert_allclose(q2.q_values(obs), q1.q_values(obs), rtol=1e-6)
    q3, _ = posture_dqn.train_dqn(_tiny_env, TINY, key, progress=False)
    assert "training again" not in capsys.readouterr().out
    np.testing.assert_allclose(q3.q_values(obs), q1.q_values(obs), rtol=1e-6)


@pytest.mark.slow  # over 20 s on 2 cores
def test_closed_loop_through_the_stereo_chain_reaches_a_measured_target(tmp_path, monkeypatch):
    """Greedy search and the inverse on the twin, markers measured from rendered images."""
    from octolib.arm import dataset as arm_dataset
    from octolib.arm import twin as arm_twin

    setup = arm_dataset.setup_for("quick", 0)
    calib = arm_dataset.calibrate_setup(setup, 6).calib
    station = arm_dataset._station(setup, calib.to_arrays())
    try:
        plant = posture_plants.StereoPlant(station, seed=0)
        start, goal = np.array([2.0, 2.0, 2.0]), np.array([20.0, 6.0, 2.0])
        target = plant.reset(goal, 99)  # the target: the stereo measurement of a real pose
        assert np.isfinite(target).all() and plant.failed == 0
        other = arm_twin.ArmTwin()  # a model close to the twin: a second twin's true markers

        def model(x):
            return np.asarray(
                [other.settle(p).markers_mm.reshape(15) for p in np.atleast_2d(x)]
            ).reshape(np.shape(x)[:-1] + (15,))

        row = posture_episodes.run_episode(
            posture_controllers.InverseController(model), plant, start, target, 1.5, 5
        )
        assert row["steps"] == 1 and row["success"], row
        assert row["start_error_mm"] > 3.0
        # in the loop too, a swapped pair is refused and a pair of two poses is not measured
        a, b = np.array([5.0, 5.0, 25.0]), np.array([25.0, 5.0, 5.0])
        last = plant.observe(a)
        left_a, right_a = station.scene.render_pair()
        station.twin.settle_pull(b, from_rest=True)
        _, right_b = station.scene.render_pair()
        monkeypatch.setattr(station.scene, "render_pair", lambda: (right_a, left_a))
        with pytest.raises(ValueError, match="look swapped"):
            plant.observe(a)
        monkeypatch.setattr(station.scene, "render_pair", lambda: (left_a, right_b))
        failed = plant.failed
        mixed = plant.observe(a)
        assert plant.failed == failed + 1
        kept = (mixed.reshape(5, 3) == last.reshape(5, 3)).all(axis=1)
        assert kept.sum() >= 3 and kept[-1], kept  # the broken links keep their last ok value
        monkeypatch.undo()
    finally:
        station.close()
    # the sweep that runs every controller this way: one row per (controller, episode)
    import types

    from octolib.core import sweep

    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    pool = posture_pool.TargetPool(
        np.vstack([start, goal]),
        np.vstack([np.zeros(15), target]),
        np.vstack([np.zeros(15), target]),
        np.array(["test", "test"]),
    )
    lin = types.SimpleNamespace(predict=linear_arm, y_mean=np.zeros(15), y_std=np.ones(15))
    q = posture_controllers.QPolicy.from_state_dict(
        posture_dqn.fresh_policy(_tiny_env(), TINY).state_dict()
    )
    df = posture_compare.closed_loop(
        setup,
        calib.to_arrays(),
        lin,
        q,
        pool,
        np.array([[0, 1]]),
        posture.PostureTask(success_mm=1.0, max_steps=2),
        0,
        {"test": 1},
        executor=sweep.make("local", 1),
        progress=False,
    )
    assert list(df.controller) == ["random", "greedy", "inverse", "DQN"]
    assert (df.steps <= 2).all() and (df.failed_measurements == 0).all()
    assert np.isfinite(df.true_final_error_mm).all()


# ---- the lattice oracle, intervals, headroom ------------------------------------------------
def test_reachable_pulls_include_the_clipped_lattice_and_count_steps():
    pulls, steps = posture_oracle.reachable_pulls(np.array([0.5, 16.0, 31.7]), 1.0, 2)
    cable0 = sorted(set(pulls[:, 0]))
    # 0.5 -> 1.5, 2.5 or 0 (clipped), and from 0 one more step to 1.0
    assert cable0 == [0.0, 0.5, 1.0, 1.5, 2.5]
    assert sorted(set(pulls[:, 1])) == [14.0, 15.0, 16.0, 17.0, 18.0]
    assert sorted(set(pulls[:, 2])) == pytest.approx([29.7, 30.7, 31.0, 31.7, 32.0])
    assert len(pulls) == 5 * 5 * 5 and steps.max() == 2 and steps.min() == 0
    i = int(np.flatnonzero((pulls == [1.0, 16.0, 31.7]).all(axis=1))[0])
    assert steps[i] == 2
    full, _ = posture_oracle.reachable_pulls(np.array([10.3, 5.7, 20.2]), 1.0, 60)
    assert len(full) == 65**3  # per cable: 32 on its own lattice, 33 whole mm (via a bound)
    assert full.min() == 0 and full.max() == posture.PULL_MAX_MM


def test_oracle_is_a_ceiling_and_the_local_search_matches_the_full_one():
    """On a crafted model with a coarse lattice, the oracle succeeds wherever greedy does, and
    more often; the default local search finds the full search's best on every episode."""
    rng = np.random.default_rng(3)
    pool = _pool(rng.uniform(0, 32, (12, 3)), steep_arm)
    eps = posture_pool.episode_pairs(len(pool), 10, 1)
    task = posture.PostureTask(success_mm=1.2, max_steps=20)
    res = posture_compare.compare_on_model(
        steep_arm, None, None, None, pool, eps, task, oracle=False
    )
    local = posture_oracle.lattice_oracle(steep_arm, pool, eps, task)
    full = posture_oracle.lattice_oracle(steep_arm, pool, eps, task, radius_mm=None)
    np.testing.assert_allclose(local.final_error_mm, full.final_error_mm, atol=1e-12)
    greedy = res[res.controller == "greedy"].reset_index(drop=True)
    assert (full.final_error_mm <= greedy.final_error_mm + 1e-6).all()  # pulls rounded to 1e-9
    assert full.success.mean() >= greedy.success.mean()
    assert (full.steps <= task.max_steps).all()
    short = posture_oracle.lattice_oracle(steep_arm, pool, eps, task, max_steps=2)
    assert (short.steps <= 2).all() and (short.final_error_mm >= full.final_error_mm - 1e-9).all()
    # a short budget reaches few settings: all are scored, so no controller does better
    res2 = posture_compare.compare_on_model(
        steep_arm, None, None, None, pool, eps, task, max_steps=2, oracle=False
    )
    for name, g in res2[res2.controller != "inverse"].groupby("controller"):  # 27-move ones
        assert (short.final_error_mm <= g.reset_index(drop=True).final_error_mm + 1e-6).all(), name
    # rows judged again at another threshold, as the notebook reuses them
    again = posture_compare.compare_on_model(
        steep_arm,
        None,
        None,
        None,
        pool,
        eps,
        posture.PostureTask(success_mm=5.0, max_steps=20),
        oracle=full,
    )
    o = again[again.controller == "oracle"]
    assert (o.success == (o.final_error_mm < 5.0)).all()


def test_wilson_interval_and_twin_summary():
    lo, hi = posture_episodes.wilson_interval(20, 20)
    assert hi == 1.0 and 0.8 < lo < 0.85  # 20 of 20: 83.9-100 %
    lo, hi = posture_episodes.wilson_interval(0, 20)
    assert lo == 0.0 and 0.15 < hi < 0.17
    lo, hi = posture_episodes.wilson_interval(10, 20)
    assert lo == pytest.approx(0.299, abs=1e-3) and hi == pytest.approx(0.701, abs=1e-3)
    with pytest.raises(ValueError, match="3 successes of 2"):
        posture_episodes.wilson_interval(3, 2)
    df = pd.DataFrame(
        {
            "controller": ["greedy"] * 4 + ["inverse"] * 4,
            "success": [True, True, False, True, True, True, True, True],
            "final_error_mm": [0.5, 0.6, 2.0, 0.7, 0.1, 0.2, 0.1, 0.3],
            "true_final_error_mm": [0.5, 1.5, 2.0, 0.7, 0.1, 0.2, 0.1, 0.3],
            "steps": [10, 12, 60, 9, 1, 1, 1, 1],
            "failed_measurements": [0, 1, 0, 0, 0, 0, 0, 0],
        }
    )
    s = posture_episodes.twin_summary(df, 1.0)
    assert s.loc["greedy", "success_rate"] == 0.75 and s.loc["greedy", "true_success_rate"] == 0.5
    assert s.loc["inverse", "true_ci_high"] == 1.0 and s.loc["greedy", "failed_measurements"] == 1
    assert (
        posture_episodes.stuck_share(
            df.assign(success=[True, False, False, True] * 2), "greedy", 60
        )
        == 0.25
    )
