"""The PPO diagnosis (octolib.snake.ppo_diagnosis): the noise cost grows with the noise, its
break-even std is read off correctly, and each measured row holds on one crafted record and
fails on another; a PPO-settings variant is recorded beside the default runs, not over them,
and gets rows of its own."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from octolib.snake import claims_ppo as cp
from octolib.snake import ppo_diagnosis as dg
from octolib.snake import ppo_record, ppo_train, rl, twin

P = twin.SnakeParams()
TINY = ppo_train.Hyper(n_envs=2, n_steps=64, batch_size=64, n_epochs=2)


def test_noise_costs_more_energy_the_larger_it_is_and_more_on_the_rigid_robot():
    rows = [dg.noise_cost_rollout(k, s, 60) for k in ("soft", "rigid") for s in (0.01, 0.08)]
    c = pd.DataFrame(rows)
    for k in ("soft", "rigid"):
        e = c[c.robot == k].sort_values("std").energy_term.to_numpy()
        assert 0 < e[0] < e[1], (k, e)
    at = c[c["std"] == 0.08].set_index("robot").energy_term
    assert at["rigid"] > at["soft"]  # 12x the torque range
    with pytest.raises(ValueError, match="noise stds"):
        dg.noise_cost((0.0, 0.1))


def test_break_even_std_is_interpolated_in_log_log_and_nan_outside():
    c = pd.DataFrame({"robot": "rigid", "std": [0.01, 0.1], "energy_term": [0.1, 10.0]})
    assert dg.break_even_std(c, "rigid", 1.0) == pytest.approx(np.sqrt(0.01 * 0.1))
    assert np.isnan(dg.break_even_std(c, "rigid", 100.0))
    assert np.isnan(dg.break_even_std(c, "soft", 1.0))


def _stats(first=10.0, std_final=0.006, v_r2=0.001, z=20.0, current=True):
    return pd.DataFrame(
        [
            {"robot": k, "reward": rk, "seed": 0, "status": "finished",
             "first_energy_term": first, "first_speed_term": 0.0, "std_initial": 0.082,
             "std_final": std_final, "max_vel_x_m_s": v_r2, "max_speed_term": 0.0,
             "z_target_min": z, "current": current}
            for k in ("soft", "rigid") for rk in ("R1", "R2")
        ]
    )  # fmt: skip


def _costs():
    return pd.DataFrame(
        {"robot": ["soft", "soft", "rigid", "rigid"], "std": [0.01, 0.1] * 2,
         "energy_term": [0.02, 2.0, 0.2, 20.0], "power_w": 0.0, "vel_x_m_s": 0.0, "steps": 10}
    )  # fmt: skip


def _verdicts(rows):
    return [r.holds for r in rows if r.kind == "measured"]


def test_each_diagnosis_row_holds_on_a_learning_record_and_fails_on_a_stuck_one():
    stuck = dg.rows(_stats(), _costs())
    assert len(stuck) == 5 and set(_verdicts(stuck)) == {"false"}
    assert "at std 0.0707" in stuck[0].note  # soft: 0.02 at 0.01, 2 at 0.1, so 1 at 0.0707
    fine = dg.rows(_stats(first=0.5, std_final=0.08, v_r2=0.023, z=5.0), _costs())
    assert set(_verdicts(fine)) == {"true"}
    stale = dg.rows(_stats(current=False), _costs())
    assert set(_verdicts(stale)) == {"n/a"}
    assert dg.rows(pd.DataFrame(), _costs()) == []


def test_the_diagnosis_reads_a_record_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_ROOT", str(tmp_path))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.setattr(ppo_record, "record_dir", lambda: tmp_path / "paper" / "snake_ppo")
    run = ppo_train.Run("rigid", "R2", 0, episode_steps=50)
    ppo_record.train_on_record(run, 128, hyper=TINY, test_steps=20)
    assert dg.run_stats(ppo_record.load()).empty  # TINY's settings are a variant: left out
    (s,) = dg.run_stats(ppo_record.load(), variants=True).itertuples()
    assert s.std_initial == pytest.approx(np.exp(TINY.log_std_init))
    assert s.first_energy_term > 0 and s.z_target_min > 0 and s.current


def test_a_settings_variant_is_recorded_beside_the_default_run_with_its_own_rows(
    tmp_path, monkeypatch
):
    monkeypatch.setenv("OCTOLIB_ROOT", str(tmp_path))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.setattr(ppo_record, "record_dir", lambda: tmp_path / "paper" / "snake_ppo")
    assert ppo_record.variant(ppo_train.Hyper()) == ""
    low = ppo_train.Hyper(log_std_init=-4.0)
    assert ppo_record.variant(low) == "_log_std_init-4"
    run = ppo_train.Run("rigid", "R1", 0, episode_steps=50)
    a = ppo_record.train_on_record(run, 64, hyper=TINY, test_steps=20)
    b = ppo_record.train_on_record(run, 64, hyper=replace(TINY, log_std_init=-4.0), test_steps=20)
    assert a != b and a.name == "rigid_R1_s0_n_envs2_n_steps64_batch_size64_n_epochs2"
    assert b.name.endswith("_log_std_init-4")
    recs = ppo_record.load()
    assert sorted(r.variant for r in recs) == sorted([a.name[len("rigid_R1_s0") :],
                                                      b.name[len("rigid_R1_s0") :]])  # fmt: skip
    table = ppo_record.table(recs)
    base = pd.DataFrame(rl.baselines("rigid", P, 20))
    grid = pd.DataFrame([{"robot": "rigid", "omega": 1.6, "amplitude": 0.3, "phi_deg": 72.0,
                          "speed_m_s": 0.024, "power_w": 4e-5, "unstable": False}])  # fmt: skip
    contours = {"rigid": (np.array([0.005, 0.05]), np.array([1e-6, 1e-4]))}
    rows = cp.ppo_record(pd.concat([table, base]), grid, contours, 0.024, "x")
    conv = [r for r in rows if r.claim.startswith("PPO runs converge")]
    assert len(conv) == 2 and sum("initial log action std -4 (ours)" in r.claim for r in conv) == 1
    assert cp.setting_words(ppo_record.variant(low)) == "initial log action std -4"
    assert cp.setting_words("_n_envs2_log_std_init-4") == "n envs 2, initial log action std -4"
