"""Pictures of a walking run: side-camera frames, frame strips and an mp4.

Frames are rendered off-screen (``MUJOCO_GL`` chosen by :mod:`octolib.core.gl`) from
:data:`ROBOT_SIDE`, a camera beside the robot that turns with it (:func:`side_camera`: a true
side view at every heading, the paper's Figs. 13 and 17 view), or from the cameras that
:func:`octolib.biped.build.build_spec` puts in the scene: ``side`` (fixed, looking along +y at
the walking line), ``follow`` (tracks the robot's position, keeps the world orientation, so a
turned robot is seen obliquely) and ``top`` (from above). Images are uint8 RGB arrays, shape
(n, height, width, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from octolib.biped import walk_metrics, walking
from octolib.core import cache, gl

# bump when camera placement here or in octolib.biped.build changes (cameras do not change
# the physics)
FILM_VERSION = 3

ROBOT_SIDE = "robot_side"  # the camera name of :func:`side_camera` for :func:`film_walk`
SIDE_DISTANCE_M = 0.42  # from the point looked at
SIDE_ELEVATION_DEG = -3.0  # looking slightly down
SIDE_DROP_M = 0.05  # the point looked at: this far below the robot's centre of mass
SIDE_FOVY_DEG = 40.0  # vertical field of view


def side_camera(twin, cam: mujoco.MjvCamera | None = None) -> mujoco.MjvCamera:
    """A camera beside ``twin`` (a :class:`octolib.biped.twin.BipedTwin`) for its current
    state: it looks at the centre of mass of the platform's subtree (the whole robot),
    ``SIDE_DROP_M`` lower so that feet and balloons both fit, from ``SIDE_DISTANCE_M`` away at
    azimuth = heading + 90 deg (along the platform's own +y axis, from its right side) and
    elevation ``SIDE_ELEVATION_DEG``: side-on whatever the robot's heading and position.
    The field of view is the model's free-camera ``vis.global_.fovy`` (:func:`film_walk`
    sets it to ``SIDE_FOVY_DEG``). Updates ``cam`` when given."""
    cam = mujoco.MjvCamera() if cam is None else cam
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    root = mujoco.mj_name2id(twin.model, mujoco.mjtObj.mjOBJ_BODY, twin.handle.root_body)
    cam.lookat[:] = twin.data.subtree_com[root] - np.array([0.0, 0.0, SIDE_DROP_M])
    cam.distance = SIDE_DISTANCE_M
    cam.elevation = SIDE_ELEVATION_DEG
    cam.azimuth = float(np.degrees(twin.yaw_rad())) + 90.0
    return cam


def film_walk(
    cfg: walking.WalkConfig,
    times_s: list[float],
    camera: str = ROBOT_SIDE,
    width: int = 320,
    height: int = 240,
) -> tuple[walking.WalkRun, np.ndarray]:
    """Run ``cfg`` and render ``camera`` (:data:`ROBOT_SIDE` or a camera of the scene) at
    the gait times ``times_s`` (s after the gait starts); returns the run and the frames,
    shape (len(times_s), height, width, 3)."""
    gl.require_backend()
    frames: list[np.ndarray] = []
    state: dict = {}

    def grab(twin, t):
        if "r" not in state:
            twin.model.vis.global_.fovy = SIDE_FOVY_DEG  # the free camera's (no physics)
            state["r"] = mujoco.Renderer(twin.model, height, width)
            state["cam"] = mujoco.MjvCamera()
        r = state["r"]
        if camera == ROBOT_SIDE:
            r.update_scene(twin.data, camera=side_camera(twin, state["cam"]))
        else:
            r.update_scene(twin.data, camera=camera)
        frames.append(r.render().copy())

    try:
        run = walking.run_walk(cfg, frames_at_s=list(times_s), render=grab)
    finally:
        if "r" in state:
            state["r"].close()
    out = np.array(frames, dtype=np.uint8) if frames else np.zeros((0, height, width, 3), np.uint8)
    return run, out


def cached_frames(
    name: str, cfg: walking.WalkConfig, times_s: list[float], camera: str, width: int, height: int
) -> np.ndarray:
    """:func:`film_walk`'s frames through :func:`octolib.core.cache.arrays` (``data/``)."""
    config = {
        **walking.cache_config(cfg),
        "times_s": [float(t) for t in times_s],
        "camera": camera,
        "size": [width, height],
        "cameras": FILM_VERSION,
    }
    return cache.arrays(
        name, config, lambda: {"frames": film_walk(cfg, times_s, camera, width, height)[1]}
    )["frames"]


def cached_filmed_run(
    name: str, cfg: walking.WalkConfig, times_s: list[float], camera: str, width: int, height: int
) -> tuple[walking.WalkRun, np.ndarray]:
    """One simulation for both the trajectory and the frames, each cached in ``data/``
    (``<name>-<hash>.parquet`` and ``<name>_frames-<hash>.npz``)."""
    stash: dict = {}

    def film():
        if "frames" not in stash:
            stash["run"], stash["frames"] = film_walk(cfg, times_s, camera, width, height)
        return stash

    config = {
        **walking.cache_config(cfg),
        "times_s": [float(t) for t in times_s],
        "camera": camera,
        "size": [width, height],
        "cameras": FILM_VERSION,
    }
    traj = cache.frame(name, config, lambda: film()["run"].frame)
    frames = cache.arrays(f"{name}_frames", config, lambda: {"frames": film()["frames"]})["frames"]
    if "run" in stash:
        return stash["run"], frames
    cycle_s = walking.make_sequencer(cfg).cycle_s
    full = len(traj) and traj["t_s"].iloc[-1] >= cfg.cycles * cycle_s - 1.5 / cfg.sample_hz
    stable = bool(full and traj["tilt_deg"].max() <= cfg.tilt_limit_deg)
    return walking.WalkRun(
        cfg, traj, cycle_s, stable, float("nan"), cfg.settle_s + cfg.cycles * cycle_s
    ), frames


def strip_times(cfg: walking.WalkConfig, n_frames: int) -> tuple[list[float], float]:
    """Gait times (s) of ``n_frames`` evenly spaced frames over one cycle, the second cycle
    when the run has one (the first starts from standing), and that cycle's start (s)."""
    if n_frames < 1:
        raise ValueError(f"n_frames={n_frames}: a strip needs at least one frame")
    cyc = walking.make_sequencer(cfg).cycle_s
    k = min(1, cfg.cycles - 1)
    return list(k * cyc + np.arange(n_frames) * cyc / n_frames), k * cyc


def phase_times(cfg: walking.WalkConfig, fraction: float = 0.9) -> tuple[list[float], float]:
    """Gait times (s) of one frame per action of one cycle (the second when the run has one),
    each ``fraction`` of the way through its action, where the action's pose is reached as
    far as the servos get it within the action, and that cycle's start (s)."""
    if not 0.0 <= fraction < 1.0:
        raise ValueError(f"fraction={fraction}: expected a share of an action in [0, 1)")
    seq = walking.make_sequencer(cfg)
    k = min(1, cfg.cycles - 1)
    t0 = k * seq.cycle_s
    return [t0 + (i + fraction) * cfg.period_s for i in range(seq.n_actions)], t0


def video_times(cfg: walking.WalkConfig, cycles: int, fps: float) -> list[float]:
    """Gait times (s) of a video's frames: ``fps`` frames a second over the first ``cycles``
    cycles (at most the run's)."""
    cyc = walking.make_sequencer(cfg).cycle_s
    return list(np.arange(0, min(cycles, cfg.cycles) * cyc, 1 / fps))


def frames_at(filmed: dict[float, np.ndarray], times_s: list[float]) -> list[np.ndarray]:
    """The frames of ``filmed`` (gait time in s, rounded to 1e-6 -> image, as
    :func:`octolib.biped.headline_walks.walk` keeps them) at the gait times ``times_s``."""
    return [filmed[round(t, 6)] for t in times_s]


@dataclass
class PhaseStrip:
    """One frame per action of the cycle a strip shows: ``images`` (uint8 RGB, each
    (height, width, 3)) at the gait times ``times_s`` (s), that cycle's start ``t0_s`` (s), its
    number ``shown_cycle`` (1-based), the strip's caption ``which`` and the robot's heading
    ``yaw_deg`` at each frame (deg)."""

    images: list[np.ndarray]
    times_s: list[float]
    t0_s: float
    shown_cycle: int
    which: str
    yaw_deg: np.ndarray


def phase_strip(
    name: str,
    run: walking.WalkRun,
    steady: walk_metrics.SteadyState,
    filmed: dict[float, np.ndarray],
    width: int,
    height: int,
) -> PhaseStrip:
    """The frames of :func:`phase_times` moved to the first cycle of ``run``'s periodic regime
    (``steady``; when not periodic, the cycle :func:`phase_times` picks): the frames already
    ``filmed`` at those times (:func:`frames_at`) when the cycle is the one filmed, else
    rendered from :data:`ROBOT_SIDE` through :func:`cached_frames` as ``name``, ``width`` x
    ``height`` pixels."""
    cfg, cycle_s = run.config, run.cycle_s
    times, t0 = phase_times(cfg)  # one frame per action, in the second cycle
    shown = steady.first_cycle if steady.periodic else round(t0 / cycle_s) + 1
    shift_s = (shown - 1) * cycle_s - t0  # to the cycle shown
    times, t0 = [t + shift_s for t in times], t0 + shift_s
    if shift_s:
        images = list(cached_frames(name, cfg, times, ROBOT_SIDE, width, height))
    else:
        images = frames_at(filmed, times)
    which = f"cycle {shown} of {cfg.cycles}, " + (
        "the first periodic one" if steady.periodic else "not periodic"
    )
    yaw_deg = np.degrees(np.interp(times, run.frame.t_s, run.frame.yaw_rad))
    return PhaseStrip(images, times, t0, shown, which, yaw_deg)
