"""Figures of notebook 06 (soft vs rigid snake), one function per figure.

Inputs are the tables of :mod:`octolib.snake.grid` and :mod:`octolib.snake.rl` and the
contours of :mod:`octolib.snake.analysis`; speeds in m/s, powers in W (plotted in mW).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.snake import analysis as sa
from octolib.core.plots import COLORS

Contour = tuple[np.ndarray, np.ndarray]


def grid_scatter(grid: pd.DataFrame, contours: dict[str, Contour], v_mark_m_s: float
                 ) -> plt.Figure:
    """Every gait's (V, P) with the lower contours, unstable gaits as crosses (Fig. 4)."""
    n_gaits = int((grid.robot == "soft").sum())
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for kind in ("rigid", "soft"):
        g = grid[grid.robot == kind]
        ok = ~g.unstable.astype(bool)
        ax.scatter(g.speed_m_s[ok], 1e3 * g.power_w[ok], s=8, alpha=0.35, color=COLORS[kind],
                   label=f"{kind} gaits")
        if (~ok).any():
            ax.scatter(g.speed_m_s[~ok].clip(upper=0.1), 1e3 * g.power_w[~ok], marker="x",
                       color=COLORS[kind], label=f"{kind} unstable ({int((~ok).sum())})")
        cv, cp = contours[kind]
        ax.plot(cv, 1e3 * cp, color=COLORS[kind], lw=2, label=f"{kind} lower contour")
    ax.axvline(v_mark_m_s, color=COLORS["paper"], ls=":", lw=1, label=f"V = {v_mark_m_s} m/s")
    ax.set_xlabel("mean CoM speed V (m/s, eq. 5)")
    ax.set_ylabel("mean actuator power P (mW, eq. 6 without its extra Δt)")
    ax.set_yscale("log")
    ax.set_title(f"Grid search, {n_gaits} gaits per robot (counterpart of Fig. 4)")
    ax.legend(fontsize=8)
    return fig


def power_ratio(speeds_m_s: np.ndarray, p_soft_w: np.ndarray, p_rigid_w: np.ndarray,
                contours: dict[str, Contour], v_paper_m_s: float, paper_pct: float) -> plt.Figure:
    """P_soft / P_rigid along the common contour speeds, and the cost of transport."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    a1.plot(speeds_m_s, 100 * p_soft_w / p_rigid_w, color=COLORS["soft"], lw=2, label="this run")
    a1.axhline(100, color="k", lw=0.8)
    a1.plot([v_paper_m_s], [paper_pct], "o", color=COLORS["paper"],
            label=f"paper: {paper_pct:.2f} % at {v_paper_m_s} m/s")
    a1.set_xlabel("V (m/s)"); a1.set_ylabel("P_soft / P_rigid on the contours (%)")
    a1.legend(fontsize=8)
    for kind in ("soft", "rigid"):
        cv, cp = contours[kind]
        a2.plot(cv, sa.cost_of_transport(cp, cv), "o-", ms=3, color=COLORS[kind], label=kind)
    a2.set_yscale("log"); a2.set_xlabel("V (m/s)"); a2.set_ylabel("cost of transport P / (m g V)")
    a2.set_title("along the lower contours"); a2.legend(fontsize=8)
    return fig


def com_speed(runs: dict[str, dict], selected: pd.DataFrame, t_s: np.ndarray,
              cv_speed: dict[str, float]) -> plt.Figure:
    """CoM speed over time of the selected gait of each robot (Fig. 9)."""
    fig, ax = plt.subplots(figsize=(7, 3.4))
    for k, r in runs.items():
        ax.plot(t_s, np.linalg.norm(r["com_vel"], axis=1), color=COLORS[k], lw=1,
                label=f"{k}: A={selected.loc[k, 'amplitude']:.1f}, ω={selected.loc[k, 'omega']:.1f}, "
                      f"φ={selected.loc[k, 'phi_deg']:.0f}°; CV {cv_speed[k]:.2f}")
    ax.set_xlabel("time (s)"); ax.set_ylabel("CoM speed (m/s)")
    ax.set_title("CoM speed of the selected gaits (counterpart of Fig. 9)"); ax.legend(fontsize=8)
    return fig


def ppo_training(curves: pd.DataFrame, timesteps: int) -> plt.Figure:
    """Episode reward over training, per robot, reward and seed (Fig. 5)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, kind in zip(axes, ("soft", "rigid")):
        for rk, ls in (("R1", "-"), ("R2", "--")):
            c = curves[(curves.robot == kind) & (curves.reward == rk)]
            for _, g in c.groupby("seed"):
                g = g.sort_values("timestep")
                ax.plot(g.timestep, g.episode_reward, ls, color=COLORS[kind], alpha=0.8,
                        label=f"{rk}, seed {int(g.seed.iloc[0])}")
        ax.set_xlabel("environment steps"); ax.set_ylabel("episode reward")
        ax.set_title(f"{kind} robot")
        ax.legend(fontsize=7)
    fig.suptitle(f"PPO training, {timesteps} steps per run (counterpart of Fig. 5)")
    return fig


def ppo_vs_grid(grid: pd.DataFrame, contours: dict[str, Contour], tests: pd.DataFrame
                ) -> plt.Figure:
    """PPO test runs on top of the grid's (V, P) scatter (Fig. 6)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, kind in zip(axes, ("rigid", "soft")):
        g = sa.stable(grid[grid.robot == kind])
        ax.scatter(g.speed_m_s, 1e3 * g.power_w, s=6, alpha=0.25, color=COLORS[kind],
                   label="grid gaits")
        ax.plot(contours[kind][0], 1e3 * contours[kind][1], color=COLORS[kind], lw=1.5,
                label="grid lower contour")
        for rk, mk in (("R1", "o"), ("R2", "^")):
            t = tests[(tests.robot == kind) & (tests.reward == rk)]
            ax.scatter(t.speed_m_s, 1e3 * t.power_w, marker=mk, s=60, edgecolor="k", color="w",
                       label=f"PPO {rk}")
        ax.set_yscale("log"); ax.set_xlabel("V (m/s)"); ax.set_title(f"{kind} robot")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("P (mW)")
    fig.suptitle("PPO test runs on the grid scatter (counterpart of Fig. 6)")
    return fig


def ablation(abl_contours: dict[tuple[str, float], Contour]) -> plt.Figure:
    """Rigid-robot lower contours for each joint range and torque limit (Fig. 7)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, what, label in ((axes[0], "range_deg", "joint range ± {:.0f}°"),
                            (axes[1], "torque_limit", "torque limit ± {:.0f}")):
        values = sorted(v for w, v in abl_contours if w == what)
        for i, v in enumerate(values):
            c = abl_contours[(what, v)]
            ax.plot(c[0], 1e3 * c[1], "o-", ms=2, lw=1.5, color=plt.cm.viridis(i / 4),
                    label=label.format(v))
        ax.set_yscale("log"); ax.set_xlabel("V (m/s)"); ax.legend(fontsize=8)
    axes[0].set_ylabel("P on the lower contour (mW)")
    axes[0].set_title("rigid robot: joint range"); axes[1].set_title("rigid robot: torque limit")
    return fig


def stiffness(rigid_contour: Contour, soft_contours: dict[float, Contour], n_gaits: int,
              control_steps: int) -> plt.Figure:
    """The rigid contour against the soft one for each passive stiffness (N m/rad)."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(rigid_contour[0], 1e3 * rigid_contour[1], color=COLORS["rigid"], lw=2.5, label="rigid")
    n = len(soft_contours)
    for i, (k, c) in enumerate(sorted(soft_contours.items())):
        ax.plot(c[0], 1e3 * c[1], "o-", ms=2, color=plt.cm.Greens(0.4 + 0.6 * i / max(1, n - 1)),
                label=f"soft, k = {k:g} N m/rad")
    ax.set_yscale("log"); ax.set_xlabel("V (m/s)"); ax.set_ylabel("P on the lower contour (mW)")
    ax.set_title(f"Soft robot vs passive stiffness ({n_gaits} gaits x {control_steps} steps)")
    ax.legend(fontsize=8)
    return fig
