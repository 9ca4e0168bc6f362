"""The robot-relative side camera of the biped's films, read back from rendered frames."""

import mujoco
import numpy as np
import pandas as pd
import pytest

from octolib.biped import filming, gait, plots, walk_metrics, walking


def _segmented_walk(cfg: walking.WalkConfig, times_s: list[float], width=160, height=120):
    """Per frame: (robot pixel mask, platform pixel mask) from the robot-side camera and
    from the scene's world-oriented ``follow`` camera (segmentation renders)."""
    out = {filming.ROBOT_SIDE: [], "follow": []}
    state = {}

    def grab(twin, t):
        m = twin.model
        if "r" not in state:
            m.vis.global_.fovy = filming.SIDE_FOVY_DEG
            state["r"] = mujoco.Renderer(m, height, width)
            state["r"].enable_segmentation_rendering()
            root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, twin.handle.root_body)
            state["robot"] = np.flatnonzero(m.body_rootid[m.geom_bodyid] == m.body_rootid[root])
            state["platform"] = np.flatnonzero(m.geom_bodyid == root)
        r = state["r"]
        for cam in out:
            r.update_scene(
                twin.data, filming.side_camera(twin) if cam == filming.ROBOT_SIDE else cam
            )
            seg = r.render()
            geom = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
            out[cam].append((np.isin(geom, state["robot"]), np.isin(geom, state["platform"])))

    try:
        walking.run_walk(cfg, frames_at_s=times_s, render=grab)
    finally:
        if "r" in state:
            state["r"].close()
    return out


def test_side_camera_films_a_turned_walking_robot_side_on_and_centred():
    # the robot starts turned 60 deg off the walking line and walks one cycle: the robot-side
    # camera keeps it near the image centre and sees the platform side-on (its 70 mm length
    # along the heading, the scale bar's px per m, times the near face's perspective
    # 0.42 / 0.37); the world-oriented camera sees the 70 x 100 mm box obliquely (about
    # 70 cos 60 + 100 sin 60 = 122 mm), so the check can fail
    cfg = walking.WalkConfig(gait=gait.PAPER_GAIT, period_s=0.3, cycles=1, start_yaw_deg=60.0)
    times = [0.0, 0.3, 0.6, 0.9, 1.15]
    seen = _segmented_walk(cfg, times)
    width, height = 160, 120
    side_px = 70.0 * 1e-3 * plots.camera_px_per_m(height)
    for robot, platform in seen[filming.ROBOT_SIDE]:
        cols = np.flatnonzero(robot.any(axis=0))
        assert robot.sum() > 200  # the robot is in the frame ...
        centre = np.nonzero(robot)[1].mean()
        assert abs(centre - width / 2) < 0.08 * width  # ... near its centre
        pcols = np.flatnonzero(platform.any(axis=0))
        assert 1.05 * side_px < np.ptp(pcols) + 1 < 1.25 * side_px, (np.ptp(pcols) + 1, side_px)
        assert cols.min() > 0 and cols.max() < width - 1  # not cut at the sides
    for _, platform in seen["follow"]:
        pcols = np.flatnonzero(platform.any(axis=0))
        assert np.ptp(pcols) + 1 > 1.45 * side_px


def _crafted_run(cfg: walking.WalkConfig) -> walking.WalkRun:
    """A recorded run of ``cfg`` whose heading turns 0.1 rad a second."""
    cycle_s = walking.make_sequencer(cfg).cycle_s
    t = np.arange(0.0, cfg.cycles * cycle_s + 1e-9, 0.01)
    frame = pd.DataFrame({"t_s": t, "yaw_rad": 0.1 * t})
    return walking.WalkRun(cfg, frame, cycle_s, True, float("nan"), cfg.cycles * cycle_s)


def test_frames_at_reads_the_filmed_frames_at_rounded_times():
    filmed = {0.1: np.zeros((2, 2, 3)), 0.3: np.ones((2, 2, 3))}
    got = filming.frames_at(filmed, [0.3 + 1e-9, 0.1])
    assert got[0] is filmed[0.3] and got[1] is filmed[0.1]


def test_phase_strip_takes_the_filmed_cycle_when_it_is_the_one_shown():
    cfg = walking.WalkConfig(gait=gait.PAPER_GAIT, period_s=0.3, cycles=3)
    run = _crafted_run(cfg)
    times, t0 = filming.phase_times(cfg)  # the second cycle, 1.2 s
    filmed = {round(t, 6): np.full((4, 5, 3), i, np.uint8) for i, t in enumerate(times)}
    for first_cycle, which in ((2, "cycle 2 of 3, the first periodic one"), (0, "not periodic")):
        steady = walk_metrics.SteadyState(first_cycle, 2, 0.1, 1.0, (1.0, 1.0, 1.0))
        strip = filming.phase_strip("t_strip", run, steady, filmed, 5, 4)
        assert strip.times_s == times and strip.t0_s == t0 == 1.2 and strip.shown_cycle == 2
        assert [int(im[0, 0, 0]) for im in strip.images] == [0, 1, 2, 3]
        assert strip.which.endswith(which)
        assert np.allclose(strip.yaw_deg, np.degrees(0.1 * np.array(times)))


def test_phase_strip_renders_a_later_periodic_cycle(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    cfg = walking.WalkConfig(gait=gait.PAPER_GAIT, period_s=0.3, cycles=3, settle_s=0.2)
    run = _crafted_run(cfg)
    steady = walk_metrics.SteadyState(3, 1, 0.1, 1.0, (1.0, 1.0, 1.0))
    strip = filming.phase_strip("t_strip", run, steady, {}, 32, 24)  # nothing filmed there
    times, t0 = filming.phase_times(cfg)
    assert strip.t0_s == pytest.approx(t0 + run.cycle_s) and strip.shown_cycle == 3
    assert np.allclose(strip.times_s, [t + run.cycle_s for t in times])
    assert len(strip.images) == 4 and strip.images[0].shape == (24, 32, 3)
    assert all(im.std() > 0 for im in strip.images)  # rendered scenes, not blanks
    assert strip.which == "cycle 3 of 3, the first periodic one"
