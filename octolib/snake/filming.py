"""Top-view frames of a snake twin at recorded joint positions (the paper's Fig. 10)."""

from __future__ import annotations

import mujoco
import numpy as np

from octolib.snake import twin

CAMERA_DISTANCE_M = 0.35


def metres_per_pixel(kind: twin.Kind, params: twin.SnakeParams, height: int = 200) -> float:
    """Scale of :func:`render_frames` at the robot's plane (m per pixel): the top camera
    at ``CAMERA_DISTANCE_M`` sees 2 d tan(fovy / 2) over ``height`` pixels."""
    model = twin.build_model(kind, params)
    fovy = np.radians(model.vis.global_.fovy)
    return float(2 * CAMERA_DISTANCE_M * np.tan(fovy / 2) / height)


def render_frames(
    kind: twin.Kind,
    qpos: np.ndarray,
    params: twin.SnakeParams,
    width: int = 480,
    height: int = 200,
) -> list[np.ndarray]:
    """Top views of the robot at the given joint positions ``qpos`` (k, nq); camera centred
    on each frame's mean body position. Returns k RGB images (height, width, 3)."""
    model = twin.build_model(kind, params)
    data = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.elevation, cam.azimuth, cam.distance = -90.0, 90.0, CAMERA_DISTANCE_M
    frames = []
    with mujoco.Renderer(model, height, width) as r:
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            cam.lookat[:] = data.xpos[1:].mean(axis=0)
            r.update_scene(data, camera=cam)
            frames.append(r.render().copy())
    return frames
