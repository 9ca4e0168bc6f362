"""Speed-frequency trials: seeded perturbations, summaries with the 3-sigma rules, fits."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.biped import speed_trials as st


def test_trial_draws_are_seeded_and_distinct():
    a = st.trial_config("flat", 0.5, 0, seed=0, cycles=1)
    b = st.trial_config("flat", 0.5, 0, seed=0, cycles=1)
    c = st.trial_config("flat", 0.5, 1, seed=0, cycles=1)
    assert a == b and a != c
    assert 0.9 <= a.friction_scale <= 1.1 and len(a.pull_offset_mm) == 6
    assert a.period_s == 0.5 and a.floor == "flat"
    # servo timing jitter: each trial its own draw, on the paper's gait
    assert a.timing_jitter_sd_s == pytest.approx(0.010) and a.jitter_seed != c.jitter_seed
    assert a.gait == "straight"


def test_timing_jitter_moves_the_action_starts_and_only_when_asked():
    from dataclasses import replace

    from octolib.biped import walking

    cfg = st.trial_config("flat", 0.5, 0, seed=0, cycles=2)
    s = walking.action_starts_s(cfg, 8)
    plain = walking.action_starts_s(replace(cfg, timing_jitter_sd_s=0.0), 8)
    assert plain.tolist() == pytest.approx([0.5 * k for k in range(9)])
    assert s[0] == 0 and np.all(np.abs(s - plain) <= 0.5 / 3 + 1e-12)
    assert 0.002 < np.abs(s - plain)[1:].mean() < 0.03 and np.all(np.diff(s) > 0)
    with pytest.raises(ValueError, match="timing_jitter_sd_s"):
        replace(cfg, timing_jitter_sd_s=0.2)


def _trials(speeds: dict, stable=None) -> pd.DataFrame:
    rows = []
    for T, vs in speeds.items():
        for k, v in enumerate(vs):
            rows.append(
                {
                    "floor": "flat",
                    "period_s": T,
                    "trial": k,
                    "mean_speed_cm_s": v,
                    "stable": True if stable is None else stable[T][k],
                }
            )
    return pd.DataFrame(rows)


def test_classic_rule_cannot_remove_one_of_ten_but_loo_can():
    vs = [5.0, 5.1, 4.9, 5.0, 5.05, 4.95, 5.02, 4.98, 5.01, 50.0]  # one wild trial
    classic = st.summarize(_trials({0.5: vs}), "classic").iloc[0]
    loo = st.summarize(_trials({0.5: vs}), "loo").iloc[0]
    assert classic.removed == 0 and loo.removed == 1
    assert loo.mean_speed_cm_s == pytest.approx(np.mean(vs[:-1]))


def test_too_few_trials_raise_and_unstable_periods_are_flagged():
    with pytest.raises(ValueError, match="T=0.5 s has 2 trials"):
        st.summarize(_trials({0.5: [1.0, 2.0]}))
    df = _trials(
        {0.5: [1, 2, 3], 0.6: [1, 2, 3]}, stable={0.5: [False] * 3, 0.6: [True, True, False]}
    )
    s = st.summarize(df).set_index("period_s")
    assert s.loc[0.5, "flag"] == "all trials unstable" and np.isnan(s.loc[0.5, "mean_speed_cm_s"])
    assert s.loc[0.6, "flag"] == "only 2 stable trials" and np.isnan(s.loc[0.6, "mean_speed_cm_s"])


def test_fits_recover_a_known_line():
    f = np.array([1.0, 1.5, 2.0, 3.0])
    through = st.fit_line(f, 2.0 * f, through_origin=True)
    assert through.slope == pytest.approx(2.0) and through.r2 == pytest.approx(1.0)
    off = st.fit_line(f, 2.0 * f + 1.0, through_origin=False)
    assert (off.slope, off.intercept) == pytest.approx((2.0, 1.0))
    assert st.fit_line(f, 2.0 * f + 1.0, through_origin=True).r2 < 1.0


def test_run_trials_refuses_bad_periods(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    with pytest.raises(ValueError, match="T=0.2"):
        st.run_trials(["flat"], [0.2], trials=3, seed=0, cycles=1)
    with pytest.raises(ValueError, match="'mud'"):
        st.run_trials(["mud"], [0.5], trials=3, seed=0, cycles=1)


def test_speed_trend_sees_a_rising_and_a_falling_speed_and_refuses_too_few_periods():
    rows = [
        {
            "floor": "flat",
            "period_s": T,
            "trial": k,
            "stable": True,
            "mean_speed_cm_s": 1.0 / T + 0.01 * k,
        }
        for T in (0.3, 0.5, 0.7, 1.0)
        for k in range(3)
    ]
    df = pd.DataFrame(rows)
    up = st.speed_trend(df, "flat")
    assert up.rho > 0.9 and up.p < 0.01 and up.n == 12 and up.periods == 4
    df["mean_speed_cm_s"] = -df["mean_speed_cm_s"]
    assert st.speed_trend(df, "flat").rho < -0.9
    with pytest.raises(ValueError, match="3 periods"):
        st.speed_trend(df[df.period_s < 0.6], "flat")


def test_periods_per_floor_follow_the_paper_at_standard(tmp_path, monkeypatch):
    """The paper's speed-frequency study is on the flat floor; sand at 0.3 s only."""
    from octolib.core import profiles

    periods = profiles.get("standard").speed.floor_periods()
    assert periods["sand"] == [0.3] and len(periods["flat"]) == 8
    assert profiles.get("quick").speed.floor_periods()["sand"] == [0.3]
    assert profiles.get("paper").speed.floor_periods()["sand"] == [
        0.3,
        0.4,
        0.5,
        0.6,
        0.7,
        0.8,
        0.9,
        1.0,
    ]
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    with pytest.raises(ValueError, match=r"no periods for floor\(s\) \['sand'\]"):
        st.run_trials(["flat", "sand"], {"flat": [0.5]}, trials=3, seed=0, cycles=1)
    with pytest.raises(ValueError, match="floor 'sand': no motion period"):
        st.run_trials(["flat", "sand"], {"flat": [0.5], "sand": []}, trials=3, seed=0, cycles=1)
