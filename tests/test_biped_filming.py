"""The robot-relative side camera of the biped's films, read back from rendered frames."""

import mujoco
import numpy as np

from octolib.biped import filming, gait, plots, walking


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
