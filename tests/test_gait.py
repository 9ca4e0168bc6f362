"""Gait tables, the sequencer, the servos, and the walking measurements on crafted data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.biped import gait, walk_metrics, walking
from octolib.biped import params as biped_params


def test_straight_table_shape_and_states():
    df = gait.straight()
    assert df.shape == (4, 6)
    assert list(df.columns) == [f"cable {i}" for i in range(1, 7)]
    assert set(np.unique(df.to_numpy())) <= {"F", "B", "O"}
    # each leg: forward, hold, relax, push; the legs half a cycle apart
    assert "".join(df["cable 1"]) == "FFOO" and "".join(df["cable 2"]) == "OOOB"
    assert "".join(df["cable 4"]) == "OOFF" and "".join(df["cable 5"]) == "OBOO"
    assert (df["cable 2"] == df["cable 3"]).all() and (df["cable 5"] == df["cable 6"]).all()


@pytest.mark.parametrize("name", ["left", "right"])
def test_turn_tables_push_with_one_leg_only(name):
    # the walking leg pushes (its front cable lets go from F through the half pull f); the
    # other leg only lifts in place (B on its back cables only together with F in front)
    df = gait.gait(name)
    walker, stepper = {"left": ("cable 1", "cable 4"), "right": ("cable 4", "cable 1")}[name]
    back = {"cable 1": "cable 2", "cable 4": "cable 5"}[stepper]
    assert (df[walker] == "f").any() and not (df[stepper] == "f").any()
    assert ((df[back] != "B") | (df[stepper] == "F")).all() and (df[back] == "B").any()


@pytest.mark.parametrize("name, sign", [("left", 1), ("right", -1)])
def test_turns_turn_their_way(name, sign):
    # our turn gaits were designed on the earlier twin's 0.10 N of wet weight; at the paper's
    # 0.41 N they turn less (notebook 04's claims say how much)
    params = biped_params.BipedParams(wet_weight_n=0.10)
    run = walking.run_walk(
        walking.WalkConfig(gait=name, period_s=0.5, cycles=3, settle_s=0.5, params=params)
    )
    heading = walk_metrics.metrics(run.frame, run.cycle_s, run.stable).heading_deg_per_cycle
    assert run.stable and sign * heading > 5, heading


def test_bad_tables_and_names_are_refused():
    df = gait.straight().copy()
    df.loc["action 1", "cable 1"] = "B"
    with pytest.raises(ValueError, match="cable 1"):
        gait.check_table(df)
    with pytest.raises(ValueError, match="'sideways'"):
        gait.gait("sideways")
    with pytest.raises(ValueError, match="'up'"):
        gait.turn("up")


def test_pulls_from_letters():
    p = gait.pulls_mm(gait.straight(), 32.0, bias_mm=4.0, back_pull_mm=20.0)
    assert p.shape == (4, 6)
    assert p[0].tolist() == [32, 0, 0, 4, 0, 0]
    assert p[1].tolist() == [32, 0, 0, 4, 20, 20]


@pytest.mark.parametrize("T", [0.29, 1.01, -1, float("nan")])
def test_period_outside_range_is_named(T):
    with pytest.raises(ValueError, match="T="):
        gait.Sequencer(gait.pulls_mm(gait.straight()), T)
    with pytest.raises(ValueError, match="outside 0.3-1.0 s"):
        walking.WalkConfig(period_s=T)


def test_sequencer_timing():
    pulls = gait.pulls_mm(gait.straight())
    seq = gait.Sequencer(pulls, 0.4)
    assert seq.cycle_s == pytest.approx(1.6)
    assert [seq.action_at(t) for t in (0, 0.39, 0.4, 0.81, 1.2, 1.6, 2.05)] == [0, 0, 1, 2, 3, 0, 1]
    np.testing.assert_array_equal(seq.target_mm(0.45), pulls[1])


# -- measurements on crafted trajectories ----------------------------------------------
def _line(speed_m_s=0.05, T=0.5, cycles=3, hz=100, bob_m=0.0):
    t = np.arange(0, cycles * 4 * T + 1e-9, 1 / hz)
    com = np.column_stack(
        [speed_m_s * t, 0 * t, 0.15 + bob_m / 2 * np.sin(2 * np.pi * t / (2 * T))]
    )
    return t, com, 4 * T


def test_straight_line_gives_its_speed_and_distance():
    t, com, cyc = _line(0.05)
    assert walk_metrics.mean_speed_cm_s(t, com, cyc) == pytest.approx(5.0)
    assert walk_metrics.max_speed_cm_s(t, com) == pytest.approx(5.0, rel=1e-6)
    assert walk_metrics.distance_per_cycle_cm(t, com, cyc) == pytest.approx(10.0)
    n, crossed = walk_metrics.cycles_to_cross(t, com, cyc)
    assert not crossed and n == pytest.approx(8.0)


def test_crossing_measured_when_reached():
    t, com, cyc = _line(0.2, cycles=3)  # 40 cm per cycle: 0.8 m after 2 cycles
    n, crossed = walk_metrics.cycles_to_cross(t, com, cyc)
    assert crossed and n == pytest.approx(2.0, abs=0.01)


def test_vertical_fluctuation_and_smoothed_peak():
    t, com, cyc = _line(0.05, bob_m=0.01)
    assert walk_metrics.com_fluctuation_cm(t, com, cyc) == pytest.approx(1.0, abs=0.01)
    # surge: forward speed 5 cm/s + 5 cm/s sine at 1 Hz: the smoothed peak is a bit below 10
    x = 0.05 * t + 0.05 / (2 * np.pi) * (1 - np.cos(2 * np.pi * t))
    v = walk_metrics.max_speed_cm_s(t, np.column_stack([x, 0 * t, 0 * t + 0.15]), window_s=0.1)
    assert 9.5 < v <= 10.0


def test_heading_change_of_a_known_arc():
    T = 0.5
    t = np.arange(0, 3 * 4 * T + 1e-9, 0.01)
    yaw = np.radians(15.0) * t / (4 * T)  # 15 deg per cycle, counter-clockwise
    yaw_wrapped = np.angle(np.exp(1j * (yaw + 3.0)))  # crosses +-pi: must unwrap
    assert walk_metrics.heading_change_deg_per_cycle(t, yaw_wrapped, 4 * T) == pytest.approx(15.0)


def test_measurements_refuse_bad_shapes():
    with pytest.raises(ValueError, match="com_m"):
        walk_metrics.mean_speed_cm_s(np.arange(5.0), np.zeros((4, 3)), 1.0)
    with pytest.raises(ValueError, match="shorter than one cycle"):
        walk_metrics.mean_speed_cm_s(np.arange(5.0), np.zeros((5, 3)), 10.0)


def test_short_walk_runs_and_is_measured():
    cfg = walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.3)
    run = walking.run_walk(cfg)
    assert run.stable and run.cycle_s == pytest.approx(1.2)
    m = walk_metrics.metrics(run.frame, run.cycle_s, run.stable)
    assert np.isfinite(m.mean_speed_cm_s) and m.max_tilt_deg < 20
    assert set(run.frame["action"]) == {1, 2, 3, 4}


def test_foot_lift_of_a_crafted_step():
    t = np.arange(0, 4.0 + 1e-9, 0.01)
    lift = np.where((t % 2.0) < 0.5, 0.004, 0.0)  # each foot 4 mm up a quarter of the time
    frame = pd.DataFrame({"t_s": t, "foot1_z_m": lift, "foot2_z_m": lift})
    assert walk_metrics.foot_lift_mm(frame, 2.0) == pytest.approx(4.0)
