"""Analysis of snake grid results: lower contours (Fig. 4), power ratios, cost of transport,
selected gaits (Fig. 8), and rendered frames (Fig. 10)."""
from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd

from octolib import snake

G = 9.81  # m/s^2, only for the dimensionless cost of transport


def lower_contour(speed_m_s: np.ndarray, power_w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower contour of a P-V scatter: the Pareto-optimal gaits, those for which no other
    gait is at least as fast for less power. Returns (speed, power), each (k,), sorted by
    speed; both increase along the contour. NaNs are ignored."""
    v = np.asarray(speed_m_s, float)
    p = np.asarray(power_w, float)
    ok = np.isfinite(v) & np.isfinite(p)
    v, p = v[ok], p[ok]
    order = np.lexsort((p, -v))  # fastest first, cheaper first on ties
    keep_v, keep_p, best = [], [], np.inf
    for i in order:
        if p[i] < best:
            keep_v.append(v[i])
            keep_p.append(p[i])
            best = p[i]
    return np.array(keep_v[::-1]), np.array(keep_p[::-1])


def contour_power(contour: tuple[np.ndarray, np.ndarray], speed_m_s: np.ndarray | float
                  ) -> np.ndarray:
    """Power (W) of a lower contour at the given speeds, linear between its points; NaN
    outside the contour's speed range."""
    cv, cp = contour
    s = np.atleast_1d(np.asarray(speed_m_s, float))
    out = np.interp(s, cv, cp)
    out[(s < cv[0]) | (s > cv[-1])] = np.nan
    return out


def common_speeds(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray],
                  n: int = 50) -> np.ndarray:
    """``n`` speeds spanning the overlap of two contours' speed ranges (m/s)."""
    lo = max(a[0][0], b[0][0])
    hi = min(a[0][-1], b[0][-1])
    if hi <= lo:
        return np.array([])
    return np.linspace(lo, hi, n)


def stable(df: pd.DataFrame) -> pd.DataFrame:
    """Gaits not flagged unstable."""
    return df[~df["unstable"].astype(bool)]


def cost_of_transport(power_w: np.ndarray, speed_m_s: np.ndarray) -> np.ndarray:
    """Dimensionless cost of transport P / (m g V) with the robots' 7.93 g mass."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(power_w) / (snake.MASS_KG * G * np.asarray(speed_m_s))


def cheapest_near(df: pd.DataFrame, speed_m_s: float, tol_m_s: float) -> pd.Series:
    """The stable gait of least power whose speed is within ``tol_m_s`` of ``speed_m_s``
    (the widest band is doubled until one is found)."""
    s = stable(df)
    while True:
        near = s[(s["speed_m_s"] - speed_m_s).abs() <= tol_m_s]
        if len(near) or tol_m_s > 1:
            break
        tol_m_s *= 2
    return near.loc[near["power_w"].idxmin()]


def render_frames(kind: snake.Kind, qpos: np.ndarray, params: snake.SnakeParams,
                  width: int = 480, height: int = 200) -> list[np.ndarray]:
    """Top views of the robot at the given joint positions ``qpos`` (k, nq); camera centred
    on each frame's mean body position. Returns k RGB images (height, width, 3)."""
    model = snake.build_model(kind, params)
    data = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.elevation, cam.azimuth, cam.distance = -90.0, 90.0, 0.35
    frames = []
    with mujoco.Renderer(model, height, width) as r:
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            cam.lookat[:] = data.xpos[1:].mean(axis=0)
            r.update_scene(data, camera=cam)
            frames.append(r.render().copy())
    return frames
