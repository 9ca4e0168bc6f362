"""Swing-foot clearance measured on crafted frames, and the swing mask of the gait tables."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.biped import gait, walk_metrics, walking


def _frame(on1, clear1, n=400, cycle_s=1.0):
    t = np.linspace(0, 2 * cycle_s, n, endpoint=False)
    phase = (t % cycle_s) / cycle_s
    sw1 = phase < 0.5
    sw2 = ~sw1
    df = pd.DataFrame(
        {
            "t_s": t,
            "leg1_swing": sw1,
            "leg2_swing": sw2,
            "leg1_on_floor": np.where(sw1, on1(phase), True),
            "leg2_on_floor": np.where(sw2, False, True),
            "foot1_clear_m": np.where(sw1, clear1(phase), 0.0),
            "foot2_clear_m": np.where(sw2, 0.02, 0.0),
        }
    )
    return df


def test_clear_swing_gives_no_floor_time_and_positive_clearance():
    df = _frame(lambda p: np.zeros_like(p, bool), lambda p: 0.01 + 0 * p)
    c = walk_metrics.swing_clearance(df, 1.0)
    assert c.on_floor_share == 0 and c.late_on_floor_share == 0
    assert c.min_clearance_mm == pytest.approx(10)


def test_dragging_swing_is_seen():
    # leg 1 drags for its whole swing at zero clearance
    df = _frame(lambda p: np.ones_like(p, bool), lambda p: 0 * p)
    c = walk_metrics.swing_clearance(df, 1.0)
    assert c.on_floor_share == pytest.approx(0.5, abs=0.02)
    assert c.late_on_floor_share == pytest.approx(0.5, abs=0.02)
    assert c.min_clearance_mm == pytest.approx(0)


def test_no_swing_is_refused():
    df = _frame(lambda p: np.zeros_like(p, bool), lambda p: 0 * p)
    df["leg1_swing"] = False
    df["leg2_swing"] = False
    with pytest.raises(ValueError, match="no leg swings"):
        walk_metrics.swing_clearance(df, 1.0)


def test_swing_mask_follows_the_front_cables():
    m = gait.swing_mask(gait.straight())
    assert m.tolist() == [[True, False], [True, False], [False, True], [False, True]]
    assert gait.swing_mask(gait.straight_keep()).tolist() == m.tolist()


def test_strip_and_video_times_cover_one_and_the_first_cycles():
    from octolib.biped import filming

    cfg = walking.WalkConfig(period_s=0.5, cycles=3)
    times, t0 = filming.strip_times(cfg, 4)
    assert t0 == pytest.approx(2.0) and times == pytest.approx([2.0, 2.5, 3.0, 3.5])
    one = walking.WalkConfig(period_s=0.5, cycles=1)
    assert filming.strip_times(one, 2) == (pytest.approx([0.0, 1.0]), 0.0)
    assert len(filming.video_times(cfg, 2, 10)) == 40
    with pytest.raises(ValueError, match="n_frames=0"):
        filming.strip_times(cfg, 0)


def test_phase_times_give_one_frame_late_in_each_action_of_the_second_cycle():
    from octolib.biped import filming

    cfg = walking.WalkConfig(period_s=0.5, cycles=3)
    times, t0 = filming.phase_times(cfg)
    assert t0 == pytest.approx(2.0) and times == pytest.approx([2.45, 2.95, 3.45, 3.95])
    seq = walking.make_sequencer(cfg)
    assert [seq.action_at(t) for t in times] == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="fraction=1"):
        filming.phase_times(cfg, 1.0)


def test_sweep_runs_gives_one_row_per_config_in_order(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    from octolib.core import sweep

    cfgs = {
        "b": walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.2),
        "a": walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.2, servo_speed_deg_s=np.inf),
    }
    out = walking.sweep_runs("t_runs", cfgs, executor=sweep.make("local", 1), progress=False)
    assert list(out["label"]) == ["b", "a"]
    assert np.isinf(out["servo_speed_deg_s"].iloc[1])
    assert {"mean_speed_cm_s", "late_on_floor_share", "min_clearance_mm"} <= set(out.columns)
    with pytest.raises(ValueError, match="at least one config"):
        walking.sweep_runs("t_runs", {})


def test_sweep_walks_on_two_workers_are_the_runs_walked_one_after_another(tmp_path, monkeypatch):
    """The step check's walks, side by side on two workers, are bit for bit the walks of
    :func:`walking.run_walk` in this process, in the configs' order; a second call reads them
    back from the cache."""
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    from octolib.core import sweep

    base = walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.2)
    grid = walking.step_check_configs({"flat": base}, (0.001, 0.0005), np.full((1, 6), 1e-3))
    assert list(grid) == [
        ("flat", 0.001, 0),
        ("flat", 0.001, 1),
        ("flat", 0.0005, 0),
        ("flat", 0.0005, 1),
    ]
    assert grid["flat", 0.0005, 0].pull_offset_mm == (0.0,) * 6
    assert grid["flat", 0.0005, 1].pull_offset_mm == (1e-3,) * 6
    cfgs = [grid["flat", 0.001, 1], grid["flat", 0.0005, 0]]
    runs = walking.sweep_walks("t_walks", cfgs, executor=sweep.make("local", 2), progress=False)
    for cfg, run in zip(cfgs, runs, strict=True):
        alone = walking.run_walk(cfg)
        assert run.config == cfg and run.stable == alone.stable and run.cycle_s == alone.cycle_s
        pd.testing.assert_frame_equal(run.frame, alone.frame, check_exact=True, check_dtype=False)
    again = walking.sweep_walks("t_walks", cfgs, progress=False)
    pd.testing.assert_frame_equal(again[1].frame, runs[1].frame)
    with pytest.raises(ValueError, match="at least one config"):
        walking.sweep_walks("t_walks", [])
    with pytest.raises(ValueError, match=r"shape \(1, 5\), expected \(draws, 6\)"):
        walking.step_check_configs({"flat": base}, (0.001,), np.zeros((1, 5)))
    with pytest.raises(ValueError, match=r"shape \(0, 5\)"):  # no draws, but the wrong width
        walking.step_check_configs({"flat": base}, (0.001,), np.zeros((0, 5)))
    assert list(walking.step_check_configs({"flat": base}, (0.001,), [])) == [("flat", 0.001, 0)]


def test_a_swing_cut_by_the_end_of_the_record_does_not_count():
    # leg 1 swings cleanly in its whole swings; the record ends one sample into a new swing,
    # where the foot is still on the floor (the lift has just been commanded)
    df = _frame(lambda p: np.zeros_like(p, bool), lambda p: 0.01 + 0 * p)
    last = pd.DataFrame({**{c: [df[c].iloc[0]] for c in df.columns}, "t_s": [2.0]})
    last["leg1_on_floor"], last["foot1_clear_m"] = True, -0.0004
    c = walk_metrics.swing_clearance(pd.concat([df, last], ignore_index=True), 1.0)
    assert c.late_on_floor_share == 0 and c.min_clearance_mm == pytest.approx(10)


def test_the_default_gait_is_the_papers_table():
    assert gait.DEFAULT_GAIT == gait.PAPER_GAIT == "straight"
    assert gait.gait(gait.DEFAULT_GAIT).equals(gait.straight())
    assert gait.EXTENSION_GAIT == "straight_lift"


def test_the_extension_gait_lifts_before_it_swings_and_pushes_without_a_back_bend():
    t = gait.gait(gait.EXTENSION_GAIT)
    assert gait.swing_mask(t).tolist() == [
        [True, False],
        [True, False],
        [False, True],
        [False, True],
    ]
    assert "B" not in set(t[["cable 2", "cable 3"]].iloc[[1, 2, 3]].to_numpy().ravel())
    assert list(t.iloc[0]) == list("FBBfOO")
    p = gait.pulls_mm(t, 32.0, 4.0)
    assert p[0].tolist() == [32, 32, 32, 16, 0, 0] and p[3].tolist() == [4, 0, 0, 32, 0, 0]


def test_half_pull_letters_belong_to_their_own_cables():
    bad = gait.straight().copy()
    bad.iloc[0, 0] = "b"
    with pytest.raises(ValueError, match=r"cable 1 has state\(s\) \['b'\]"):
        gait.check_table(bad)
