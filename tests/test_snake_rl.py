"""Snake PPO and the SnakeSwim env: the env's rewards,
info, seeding and doors; training that resumes; the plateau test; the record on disk; policies
stored without pickle."""

from __future__ import annotations

import json
import pickle
import warnings
from types import SimpleNamespace

import gymnasium as gym
import mujoco
import numpy as np
import pandas as pd
import pytest

import octolib.envs  # noqa: F401  registers the Gymnasium ids
from octolib.core import sidecar, sweep
from octolib.snake import budget, ppo_record, ppo_sweep, ppo_train, rl, twin
from octolib.snake import claims_ppo as cp

P = twin.SnakeParams()


@pytest.mark.parametrize("robot", ["soft", "rigid"])
def test_env_passes_both_checkers_without_any_warning(robot):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(rl.ENV_ID, robot=robot, reward="R2", episode_steps=20, render_mode="rgb_array")
    assert env.spec.max_episode_steps == rl.MAX_EPISODE_STEPS == 1000
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env.unwrapped)
        sb3_check(env.unwrapped)
    obs, info = env.reset(seed=1)
    assert obs.shape == (15,) and env.observation_space.contains(obs)
    assert set(info) == {"x_position_m", "y_position_m"}
    img = env.render()
    assert img.shape == (240, 480, 3) and img.dtype == np.uint8 and img.std() > 0
    assert env.metadata["render_fps"] == 50
    assert env.action_space.low.tolist() == [-1.0] * 5
    assert env.action_space.high.tolist() == [1.0] * 5
    _, _, term, trunc, info = env.step(np.ones(5, np.float32))
    assert not term and not trunc and info["power_w"] > 0
    u = env.unwrapped
    assert u.torques_nm(np.ones(5)) == pytest.approx(np.full(5, u.limit * P.torque_scale_nm))
    assert u.limit == (1.0 if robot == "soft" else 12.0)
    env.close()
    depth = gym.make(rl.ENV_ID, robot=robot, episode_steps=5, render_mode="depth_array")
    depth.reset(seed=0)
    d = depth.render()
    assert d.shape == (240, 480) and d.dtype == np.float32 and d.std() > 0
    depth.close()


def test_reset_seed_sets_the_initial_state():
    env = rl.SnakeSwimEnv("soft", "R2", episode_steps=5)
    a, _ = env.reset(seed=1)
    q1 = env.data.qpos.copy()
    b, _ = env.reset(seed=2)
    c, _ = env.reset(seed=1)
    assert not np.allclose(a, b) and np.array_equal(a, c) and np.array_equal(q1, env.data.qpos)
    span = env._hinge_span * env.reset_noise_scale
    assert np.all(np.abs(env.data.qpos[env._hinges]) <= span + 1e-12)
    still = rl.SnakeSwimEnv("soft", "R2", episode_steps=5, reset_noise_scale=0.0)
    o1, _ = still.reset(seed=1)
    o2, _ = still.reset(seed=2)
    assert np.array_equal(o1, o2) and not np.any(still.data.qpos[still._hinges])


@pytest.mark.parametrize("kind", ["R1", "R2"])
def test_info_carries_the_reward_terms(kind):
    env = rl.SnakeSwimEnv("rigid", kind, episode_steps=5)
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.full(5, 0.5, np.float32))
    for key in rl.REWARD_INFO_KEYS:
        assert key in info and np.isfinite(info[key])
    cfg = env.reward_cfg
    assert r == pytest.approx(info["speed_term"] - info["energy_term"])
    assert info["energy_term"] == pytest.approx(cfg.beta * info["energy_j"])
    assert info["speed_term"] == pytest.approx(cfg.speed_term(info["vel_x_m_s"]))
    assert info["target_error_m_s"] == pytest.approx(info["vel_x_m_s"] - 0.024)
    assert info["energy_j"] == pytest.approx(info["power_w"] * twin.CONTROL_DT_S)


def test_reward_scales_are_the_stated_ones():
    r1, r2 = rl.default_reward("R1"), rl.default_reward("R2")
    assert r1.speed_term(0.024) == pytest.approx(1.0) and r2.speed_term(0.024) == 1.0
    assert r2.speed_term(0.027) == pytest.approx(0.1) == r2.speed_term(0.021)  # Fig. 3's margin
    assert rl.SIGMA_R2 == pytest.approx(1.398e-3, rel=1e-3)
    # energy term half the speed term at the grid's contour power (16.4 uW) at 0.024 m/s
    e_ref = rl.P_REF_W * twin.CONTROL_DT_S
    assert r1.energy_term(e_ref) == pytest.approx(0.5) == r2.energy_term(e_ref)
    assert r2.alpha_paper() == pytest.approx(rl.SIGMA_R2 * np.sqrt(2 * np.pi))
    assert rl.default_reward("R2", 0.03).mu_m_s == 0.03
    with pytest.raises(ValueError, match="beta"):
        rl.RewardConfig("R1", beta=-1.0)
    with pytest.raises(ValueError, match="kind"):
        rl.RewardConfig("R3")


def test_reference_power_is_the_current_records_contour():
    """P_REF_W is the geometric mean of both robots' lower contours at 0.024 m/s on the full
    grid on record; a record of another twin cannot tell, so the check needs a current one."""
    from octolib.snake import analysis, paper_grid

    rec = paper_grid.load()
    if rec is None or not rec.current:
        pytest.skip("no full-grid record of this checkout's twin")
    c = rec.contours()
    p = [analysis.contour_power(c[k], rl.V_REF_M_S)[0] for k in ("soft", "rigid")]
    assert rl.P_REF_W == pytest.approx(float(np.sqrt(p[0] * p[1])), rel=0.01)


def test_v0_keeps_the_old_rewards():
    env = gym.make("octolib/SnakeSwim-v0", robot="rigid", reward="R2", episode_steps=5)
    cfg = env.unwrapped.reward_cfg
    assert cfg.beta == 1e5 and cfg.speed_term(0.024) == pytest.approx(2.4)
    assert cfg.sigma_m_s == pytest.approx(7.2e-4, rel=0.01)
    assert env.unwrapped.reset_noise_scale == 0.0
    env.close()


@pytest.mark.parametrize(
    "action, match",
    [
        ([np.nan] * 5, "finite"),
        ([0.0, 0.0, np.inf, 0.0, 0.0], "finite"),
        (np.zeros(6), r"shape \(5,\)"),
        (np.zeros(3), r"shape \(5,\)"),
        (0.5, r"shape \(5,\)"),
        (np.zeros((1, 5)), r"shape \(5,\)"),
        ("go", "5 numbers"),
    ],
)
def test_bad_actions_are_refused_with_a_clear_message(action, match):
    env = rl.SnakeSwimEnv("rigid", "R1", episode_steps=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


def test_mujoco_log_goes_under_build_not_the_current_folder(tmp_path, monkeypatch):
    cwd, build = tmp_path / "cwd", tmp_path / "build"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("OCTOLIB_BUILD", str(build))
    env = rl.SnakeSwimEnv("rigid", "R1", episode_steps=5)
    env.reset(seed=0)
    env.data.qvel[:] = np.nan  # MuJoCo warns (bad qvel) and resets the data
    _, r, term, _, info = env.step(np.zeros(5))
    assert term and info["unstable"] and r == rl.UNSTABLE_REWARD
    assert not (cwd / "MUJOCO_LOG.TXT").exists()
    assert "unstable" in (build / "MUJOCO_LOG.TXT").read_text()
    assert mujoco.MjLogConfig.get().logfile == str(build / "MUJOCO_LOG.TXT")


def test_env_kwargs_are_checked():
    with pytest.raises(ValueError, match="robot"):
        rl.SnakeSwimEnv("worm")
    with pytest.raises(ValueError, match="reward"):
        rl.SnakeSwimEnv("soft", "R3")
    with pytest.raises(ValueError, match="target_speed_m_s"):
        rl.SnakeSwimEnv("soft", "R2", target_speed_m_s=-1.0)
    with pytest.raises(ValueError, match="render_mode"):
        rl.SnakeSwimEnv("soft", render_mode="human")
    with pytest.raises(ValueError, match="reset_noise_scale"):
        rl.SnakeSwimEnv("soft", reset_noise_scale=np.nan)
    assert rl.SnakeSwimEnv("rigid", "R2", target_speed_m_s=0.03).reward_cfg.mu_m_s == 0.03


def test_baselines_score_like_the_grid():
    zero, rand = rl.baselines("rigid", P, 50, seed=0)
    assert zero["what"] == "zero torque" and zero["speed_m_s"] == 0 and zero["power_w"] == 0
    assert zero["return_R1"] == 0 and zero["return_R2"] == pytest.approx(0.0, abs=1e-30)
    assert rand["power_w"] > 0 and rand["return_R1"] < 0  # exploring costs energy
    assert rl.baselines("rigid", P, 50, seed=0)[1] == rand  # seeded


def _curve(returns):
    return pd.DataFrame({"iteration": np.arange(1, len(returns) + 1), "mean_return": returns})


def test_plateau_criterion():
    flat = ppo_train.plateau(_curve(np.r_[np.linspace(-100, 400, 50), np.full(50, 400.0)]))
    assert flat["converged"] and abs(flat["rel_rise"]) < 1e-9
    rising = ppo_train.plateau(_curve(np.linspace(-100, 400, 100)))
    assert not rising["converged"] and rising["rel_rise"] > 0.05
    assert not ppo_train.plateau(_curve(np.full(5, 1.0)))["converged"]  # too short to judge
    worse = ppo_train.plateau(_curve(np.r_[np.full(80, 400.0), np.full(20, 100.0)]))
    assert not worse["converged"] and worse["rise"] < 0  # fell 75 %: a collapse, not a plateau
    dip = ppo_train.plateau(_curve(np.r_[np.full(80, 400.0), np.full(20, 390.0)]))
    assert dip["converged"] and dip["rise"] < 0  # within 5 % either way


TINY = ppo_train.Hyper(n_envs=2, n_steps=64, batch_size=64, n_epochs=2)


def test_training_resumes_from_its_checkpoint(tmp_path):
    run = ppo_train.Run("rigid", "R2", 0, episode_steps=50)
    ck = tmp_path / "ck.pt"
    tr = ppo_train.Trainer(run, P, TINY, checkpoint=ck)
    tr.learn(256, checkpoint_every=1)
    assert ck.exists() and tr.timesteps == 256 and len(tr.curve) == 2
    saved = {k: v.clone() for k, v in tr.model.policy.state_dict().items()}
    tr.close()
    again = ppo_train.Trainer(run, P, TINY, checkpoint=ck)
    assert again.timesteps == 256 and again.curve == tr.curve
    for k, v in again.model.policy.state_dict().items():
        assert np.array_equal(v.numpy(), saved[k].numpy()), k
    assert np.array_equal(again.venv.obs_rms.mean, tr.venv.obs_rms.mean)
    assert again.model.policy.optimizer.state_dict()["state"].keys() == (
        tr.model.policy.optimizer.state_dict()["state"].keys()
    )
    for bad in (0, -1, 1.5):
        with pytest.raises(ValueError, match="checkpoint_every"):
            again.learn(512, checkpoint_every=bad)
    again.learn(384, checkpoint_every=1)
    assert again.timesteps == 384 and [r["iteration"] for r in again.curve] == [1, 2, 3]
    assert {"mean_speed_term", "mean_energy_term", "mean_target_error_m_s"} <= set(again.curve[0])
    assert again.rollout_steps_per_s(64) > 0 and again.steps_per_s() > 0
    again.close()


def test_record_on_disk_is_read_back_and_marked_stale(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_ROOT", str(tmp_path))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    # the committed record lives in the checkout whatever --root says: write a private one
    monkeypatch.setattr(ppo_record, "record_dir", lambda: tmp_path / "paper" / "snake_ppo")
    run = ppo_train.Run("rigid", "R2", 0, episode_steps=50)
    folder = ppo_record.train_on_record(run, 128, hyper=TINY, test_steps=20)
    (rec,) = ppo_record.load()
    assert rec.current and rec.meta["status"] == "finished" and rec.meta["timesteps"] == 128
    assert rec.meta["twin_version"] and rec.meta["env_version"] == ppo_record.env_version()
    assert len(rec.curve) == 1 and rec.meta["test"]["speed_m_s"] >= 0
    assert rec.policy()(np.zeros(15, np.float32)).shape == (5,)
    # resuming to a larger budget continues from the checkpoint
    ppo_record.train_on_record(run, 256, hyper=TINY, test_steps=20)
    (rec,) = ppo_record.load()
    assert rec.meta["timesteps"] == 256 and list(rec.curve.iteration) == [1, 2]
    table = ppo_record.table([rec])
    base = pd.DataFrame(rl.baselines("rigid", P, 20))
    rows = cp.ppo_record(pd.concat([table, base]), _grid(), _contours(), 0.024, "x")
    assert all(r.holds in ("true", "false", "n/a") for r in rows)
    meta = json.loads((folder / "record.json").read_text())
    meta["twin_version"] = "0" * 12  # another twin's record, signed as it would be
    (folder / "record.json").write_text(sidecar.text(meta))
    (stale,) = ppo_record.load()
    assert not stale.current and "STALE" in stale.describe()
    rows = cp.ppo_record(
        pd.concat([ppo_record.table([stale]), base]), _grid(), _contours(), 0.024, "x"
    )
    assert {r.holds for r in rows if r.kind == "measured"} == {"n/a"}
    # a partial run's plateau is not convergence after the paper's 500 iterations
    part = ppo_record.table([rec]).assign(status="partial", converged=True)
    (conv,) = [
        r
        for r in cp.ppo_record(pd.concat([part, base]), _grid(), _contours(), 0.024, "x")
        if r.claim.startswith("PPO runs converge")
    ]
    assert conv.ours == "0/1" and conv.holds == "false"
    (folder / "curve.parquet").write_bytes(b"damaged")
    with pytest.raises(ValueError, match="curve.parquet"):
        ppo_record.load(retries=0)
    assert cp.ppo_record(None, _grid(), _contours(), 0.024, "")[0].ours == "not recorded"


def test_a_partial_record_keeps_its_checkpoint_and_a_fresh_clone_resumes_it(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setenv("OCTOLIB_ROOT", str(tmp_path))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.setattr(ppo_record, "record_dir", lambda: tmp_path / "paper" / "snake_ppo")
    run = ppo_train.Run("rigid", "R1", 0, episode_steps=50)
    ck = ppo_record.checkpoint_path(run, P, TINY)
    tr = ppo_train.Trainer(run, P, TINY, checkpoint=ck)
    tr.learn(128, checkpoint_every=1)  # one iteration of a 256-step run: interrupted
    folder = ppo_record.write_record(tr, 256, 20, float("nan"), ppo_record.code_state())
    tr.close()
    (rec,) = ppo_record.load()  # the kept checkpoint is signed with the record
    assert rec.meta["status"] == "partial" and "checkpoint.pt" in rec.meta["sha256"]
    assert (folder / "checkpoint.pt").read_bytes() == ck.read_bytes()
    ck.unlink()  # a fresh clone has the committed record and no local checkpoints
    capsys.readouterr()
    ppo_record.train_on_record(run, 256, hyper=TINY, test_steps=20)
    assert "resuming from the checkpoint kept with its record" in capsys.readouterr().err
    (rec,) = ppo_record.load()
    assert rec.meta["status"] == "finished" and rec.meta["timesteps"] == 256
    assert list(rec.curve.iteration) == [1, 2] and not (folder / "checkpoint.pt").exists()
    assert set(rec.meta["sha256"]) == {"curve.parquet", "policy.pt"}
    # a checkpoint kept for another key (another twin, env or run) is not used
    meta = json.loads((folder / "record.json").read_text())
    assert ppo_record._seed_checkpoint(ck, folder, "0" * 12) is False
    assert meta["checkpoint_key"] == ppo_record.checkpoint_key(run, P, TINY)


@pytest.mark.slow  # over 20 s on 2 cores
def test_ppo_runs_are_the_same_in_process_and_on_two_workers(tmp_path, monkeypatch):
    """PPO seeds as a sweep: a tiny training per (robot, reward) gives the same curves, test
    metrics and policy files whichever executor ran it; the policies are cache entries with a
    sidecar and load back into a fresh policy that acts like the trained one."""
    sizes = SimpleNamespace(ppo_seeds=1, ppo_timesteps=128, ppo_episode_steps=32, control_steps=32)
    tables, models = [], []
    for name, ex in (("inline", sweep.LocalExecutor(1)), ("two", sweep.LocalExecutor(2))):
        monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / name))
        tables.append(ppo_sweep.ppo_results(sizes, P, seed=3, executor=ex, progress=False))
        ex.close()
        models.append(sorted(p.name for p in (tmp_path / name).glob("snake_ppo_model-*.pt")))
        assert all((tmp_path / name / m).with_suffix(".json").exists() for m in models[-1])
        assert not list((tmp_path / name).glob("*.incoming"))
    for t in tables:  # wall-clock columns differ
        assert (t.loc[t.what == "test", "env_steps_per_s"] > 0).all()
        t.drop(columns=["env_steps_per_s", "wall_s"], inplace=True)
    pd.testing.assert_frame_equal(*tables)
    assert len(models[0]) == 4 and models[0] == models[1]
    t = tables[0]
    assert set(t["seed"].dropna()) == {3}
    assert len(t[t.what == "test"]) == 4 and len(t[t.what == "untrained"]) == 4
    assert set(t[t.what.isin(["zero torque", "random"])].robot) == {"soft", "rigid"}
    policy = ppo_sweep.saved_policy(("rigid", "R1", 3), sizes, P)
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
        ppo_train.load_policy(bad, "rigid", P)
    assert not _Exploit.marker.exists()
    import torch

    torch.save({"obs_mean": _Exploit()}, tmp_path / "zip.pt")  # torch's own zip format
    with pytest.raises(pickle.UnpicklingError):
        ppo_train.load_policy(tmp_path / "zip.pt", "rigid", P)
    assert not _Exploit.marker.exists()


# ---- claims: each measured PPO row holds on one input and fails on another -------------------
def _contours():
    v = np.array([0.005, 0.05])
    return {k: (v, np.array([1e-6, 1e-4])) for k in ("soft", "rigid")}


def _grid():
    return pd.DataFrame(
        [
            {"robot": k, "omega": 1.6, "amplitude": 0.3, "phi_deg": 72.0, "speed_m_s": 0.024,
             "power_w": 4e-5, "unstable": False}
            for k in ("soft", "rigid")
        ]
    )  # fmt: skip


def _results(vel, power, converged=True, ret=10.0, seeds=(0,)):
    rows = []
    for k in ("soft", "rigid"):
        for rk in ("R1", "R2"):
            for s in seeds:
                v, p = vel[(k, rk)], power[(k, rk)]
                rows.append({"what": "test", "robot": k, "reward": rk, "seed": s,
                             "vel_x_m_s": v, "speed_m_s": v, "power_w": p, "unstable": False,
                             "converged": converged, "rel_rise": 0.01, "return_R1": ret,
                             "return_R2": ret})  # fmt: skip
        for what, r in (("zero torque", 0.0), ("random", -500.0)):
            rows.append({"what": what, "robot": k, "speed_m_s": 0.0, "vel_x_m_s": 0.0,
                         "power_w": 0.0, "return_R1": r, "return_R2": r})  # fmt: skip
    return pd.DataFrame(rows)


def _held(rows):
    return {r.claim.split(" (")[0]: r.holds for r in rows}


def test_ppo_claims_can_hold_and_fail():
    c = _contours()
    p_at = lambda v: float(np.interp(v, c["soft"][0], c["soft"][1]))  # noqa: E731
    good_v = {(k, "R1"): 0.020 for k in ("soft", "rigid")} | {
        (k, "R2"): 0.0245 for k in ("soft", "rigid")
    }
    good_p = {key: 1.2 * p_at(v) for key, v in good_v.items()}
    good_p = {key: p * (0.9 if key[1] == "R1" else 1.0) for key, p in good_p.items()}
    good = _held(cp.ppo(_results(good_v, good_p), _grid(), c, 0.024, "b"))
    assert set(good.values()) == {"true"}, good
    bad_v = {key: (-0.02 if key[1] == "R2" else 0.03) for key in good_v}  # R2 backwards
    bad_p = {key: 10 * p_at(abs(v)) for key, v in bad_v.items()}
    bad = _held(cp.ppo(_results(bad_v, bad_p, ret=-1000.0), _grid(), c, 0.024, "b"))
    assert bad["soft PPO R2 swims forward at the target 0.024 m/s within 10 %"] == "false"
    assert (
        bad["soft PPO R2 power / the grid's lower contour at its speed"] == "n/a"
    )  # not at target
    assert bad["Trained PPO beats zero torque and a random policy on its own reward"] == "false"
    assert bad["R2 finds faster gaits than R1"] == "false"
    assert bad["R1 finds cheaper gaits than R2"] == "false"
    cheap = _held(cp.ppo(_results(good_v, {k: 0.5 * p_at(good_v[k]) for k in good_v}), _grid(),
                         c, 0.024, "b"))  # fmt: skip
    assert cheap["rigid PPO R2 power / the grid's lower contour at its speed"] == "false"
    unconverged = cp.ppo(_results(good_v, good_p, converged=False), _grid(), c, 0.024, "b")
    held = _held(unconverged)
    assert held["PPO runs converge"] == "false"
    assert held["R2 finds faster gaits than R1"] == "n/a"  # not judged
    assert "not judged" in [r for r in unconverged if r.claim.startswith("R1 finds")][0].note
    seeds = cp.ppo(_results(good_v, good_p, seeds=(0, 1, 2)), _grid(), c, 0.024, "b")
    assert "n=3" in [r for r in seeds if "swims forward" in r.claim][0].ours


@pytest.mark.parametrize("robot", ["soft", "rigid"])
def test_env_energy_is_the_grids_eq6_per_control_step(robot):
    """v2's E is the grid's headline power (budget.simulate_gait's power_w) on the same open-loop
    gait from rest; v1's is the grid's physics-step average (power_step_w)."""
    n, amp, omega, phi = 60, 0.6, 1.6, 54.0
    ref = budget.simulate_gait(robot, amp, omega, phi, n, P)
    envs = {e: rl.SnakeSwimEnv(robot, "R2", params=P, episode_steps=n, reset_noise_scale=0.0,
                               energy=e) for e in rl.ENERGY_SAMPLINGS}  # fmt: skip
    limit = envs["control"].limit
    actions = twin.gait_torques(amp, omega, np.radians(phi), n, limit, 1.0) / limit
    got = {}
    for e, env in envs.items():
        env.reset(seed=0)
        infos = [env.step(a.astype(np.float32))[4] for a in actions]
        got[e] = infos
    ctrl = [i["power_w"] for i in got["control"]]
    step = [i["power_step_w"] for i in got["control"]]
    assert np.mean(ctrl) == pytest.approx(float(ref["power_w"][0]), rel=1e-6)
    assert np.mean(step) == pytest.approx(float(ref["power_step_w"][0]), rel=1e-6)
    assert [i["energy_j"] for i in got["control"]] == pytest.approx(np.array(ctrl) * 0.02)
    assert [i["energy_j"] for i in got["step"]] == pytest.approx(np.array(step) * 0.02)
    if robot == "soft":  # the two samplings differ on the soft robot (the control staircase)
        assert abs(np.mean(ctrl) / np.mean(step) - 1) > 0.01
    with pytest.raises(ValueError, match="energy"):
        rl.SnakeSwimEnv(robot, energy="mean")
