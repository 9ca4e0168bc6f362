"""Pictures of a walking run: side-camera frames, frame strips and an mp4.

Frames are rendered off-screen (``MUJOCO_GL`` chosen by :mod:`octolib.core.gl`) from the cameras
that :func:`octolib.biped.twin.build_spec` puts in the scene: ``side`` (fixed, looking along +y
at the walking line, the paper's Figs. 13 and 17 view), ``follow`` (side view tracking the
robot) and ``top`` (from above). Images are uint8 RGB arrays, shape (n, height, width, 3).
"""

from __future__ import annotations

import mujoco
import numpy as np

from octolib.biped import walking
from octolib.core import cache, gl

# bump when camera placement in octolib.biped.twin changes (cameras do not change the physics)
FILM_VERSION = 2


def film_walk(
    cfg: walking.WalkConfig,
    times_s: list[float],
    camera: str = "follow",
    width: int = 320,
    height: int = 240,
) -> tuple[walking.WalkRun, np.ndarray]:
    """Run ``cfg`` and render ``camera`` at the gait times ``times_s`` (s after the gait
    starts); returns the run and the frames, shape (len(times_s), height, width, 3)."""
    gl.require_backend()
    frames: list[np.ndarray] = []
    state: dict = {}

    def grab(twin, t):
        if "r" not in state:
            state["r"] = mujoco.Renderer(twin.model, height, width)
        r = state["r"]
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
