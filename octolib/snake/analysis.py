"""Analysis of snake grid results: lower contours (Fig. 4), power ratios, cost of transport,
and selected gaits (Fig. 8)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.snake import twin as snake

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


def grid_contour(df: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """The lower contour of the stable gaits of one grid table."""
    return lower_contour(*stable(df)[["speed_m_s", "power_w"]].to_numpy().T)


def steady_speed_cv(com_vel: np.ndarray) -> float:
    """Coefficient of variation (std / mean) of the CoM speed over the run's second half
    (steady swimming, start-up excluded); ``com_vel`` (nstep, 2 or 3) in m/s."""
    sp = np.linalg.norm(com_vel, axis=1)
    steady = sp[len(sp) // 2:]
    return float(steady.std() / steady.mean())


def ablation_contours(abl: pd.DataFrame) -> dict[tuple[str, float], tuple[np.ndarray, np.ndarray]]:
    """Lower contour of each ablated rigid grid, keyed by (ablation, value)."""
    return {(what, v): grid_contour(g)
            for what in ("range_deg", "torque_limit")
            for v, g in abl[abl.ablation == what].groupby("value")}


def powers_at(contours: dict[float, tuple[np.ndarray, np.ndarray]], v_m_s: float
              ) -> tuple[float, dict[float, float]]:
    """Contour power (W) of each contour at ``v_m_s`` if every contour reaches it, else at
    the middle of their common speed range; returns (speed used, {key: power})."""
    hi = min(c[0][-1] for c in contours.values())
    lo = max(c[0][0] for c in contours.values())
    v_ref = v_m_s if lo <= v_m_s <= hi else 0.5 * (lo + hi)
    return v_ref, {k: float(contour_power(c, v_ref)[0]) for k, c in contours.items()}


def stiffness_table(stiff: pd.DataFrame, v_m_s: float):
    """The stiffness sweep (:func:`octolib.snake.grid.stiffness_sweep`) reduced to contours:
    returns (rigid contour, {stiffness: soft contour}, table with, per stiffness, the soft
    robot's top speed, P_soft / P_rigid at ``v_m_s`` (%), the share of common speeds where
    soft is cheaper (%) and its unstable gaits)."""
    c_rig = grid_contour(stiff[stiff.robot == "rigid"])
    soft, rows = {}, []
    for k, g in stiff[stiff.robot == "soft"].groupby("passive_stiffness"):
        c = soft[k] = grid_contour(g)
        vs = common_speeds(c, c_rig, 40)
        rows.append({"passive_stiffness_Nm_per_rad": k, "soft_max_speed_m_s": float(g.speed_m_s.max()),
                     f"ratio_at_{v_m_s}_%": 100 * float(contour_power(c, v_m_s)[0]
                                                        / contour_power(c_rig, v_m_s)[0]),
                     "soft_below_rigid_%": 100 * float(np.mean(contour_power(c, vs)
                                                               < contour_power(c_rig, vs)))
                     if len(vs) else np.nan,
                     "unstable": int(g.unstable.sum())})
    return c_rig, soft, pd.DataFrame(rows)
