"""PPO figures of notebook 06 (Li et al. 2023, Figs 5-6): learning curves with their
baselines, the test runs on the gait grid, and what exploration noise costs on the twin
(:mod:`octolib.snake.ppo_diagnosis`). Re-exported by :mod:`octolib.snake.plots`.

Inputs are the tables of :mod:`octolib.snake.ppo_sweep` and :mod:`octolib.snake.ppo_record`
and the contours of :mod:`octolib.snake.analysis`; speeds in m/s, powers in W (plotted in mW).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.core.plots import COLORS, use_style
from octolib.snake import analysis as sa

use_style()

Contour = tuple[np.ndarray, np.ndarray]


def _ppo_baselines(ax, baselines: pd.DataFrame | None, kind: str) -> None:
    if baselines is None or not len(baselines):
        return
    b = baselines[baselines.robot == kind]
    for what, g in b.groupby("what"):
        for rk, ls in (("R1", "-"), ("R2", "--")):
            col = f"return_{rk}"
            if col in g and g[col].notna().any():
                ax.axhline(
                    float(g[col].mean()),
                    color="k" if what == "zero torque" else "0.55",
                    ls=ls,
                    lw=0.9,
                    label=f"{what} policy, {rk} (test episode)",
                )


def ppo_noise_cost(
    costs: pd.DataFrame, stats: pd.DataFrame | None, title: str, speed_term: float = 1.0
) -> plt.Figure:
    """The energy term per control step that Gaussian action noise costs against its std, per
    robot (:func:`octolib.snake.ppo_diagnosis.noise_cost`), beside the speed term a gait at
    the target earns (``speed_term``); the runs' initial and final action stds (``stats``,
    :func:`octolib.snake.ppo_diagnosis.run_stats`) drawn as vertical lines."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for kind in ("soft", "rigid"):
        c = costs[costs.robot == kind].sort_values("std")
        ax.loglog(c["std"], c.energy_term, "o-", color=COLORS[kind], label=f"{kind}: noise only")
        if stats is not None and len(stats):
            for i, x in enumerate(stats[stats.robot == kind].itertuples()):
                ax.axvline(
                    x.std_final,
                    color=COLORS[kind],
                    ls=":",
                    lw=0.9,
                    label=f"{kind}: final std of its runs" if i == 0 else None,
                )
    if stats is not None and len(stats):
        ax.axvline(float(stats.std_initial.iloc[0]), color="k", lw=0.9, label="initial std")
    ax.axhline(speed_term, color="k", ls="--", lw=0.9, label="speed term at the target")
    ax.set_xlabel("action noise std (fraction of the actuator range)")
    ax.set_ylabel("energy term per control step")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def ppo_training(
    curves: pd.DataFrame, v_target: float, title: str, baselines: pd.DataFrame | None = None
) -> plt.Figure:
    """Per iteration (Fig. 5): mean episode return and the mean forward velocity
    during training against R2's target, per robot, reward and seed; the two windows of the
    plateau test (:func:`octolib.snake.ppo_train.plateau`) shaded on the return panels.
    ``baselines`` (rows ``what`` "zero torque" / "random" with ``robot``, ``return_R1`` and
    ``return_R2``, :func:`octolib.snake.rl.baselines`) are drawn as horizontal lines, so that
    a falling loss is not read as learning: a policy has learned only once it beats them on
    its own reward."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 5.6), sharex="col")
    for j, kind in enumerate(("soft", "rigid")):
        top, bottom = axes[0, j], axes[1, j]
        c = curves[curves.robot == kind] if len(curves) else curves
        for rk, ls in (("R1", "-"), ("R2", "--")):
            cr = c[c.reward == rk]
            if len(cr) and "variant" not in cr:
                cr = cr.assign(variant="")
            for (seed, var), g in cr.groupby(["seed", "variant"]) if len(cr) else []:
                g = g.sort_values("timestep")
                lab = f"{rk}, seed {int(seed)}" + (f", {var.lstrip('_')} (ours)" if var else "")
                style = ls if not var else (":" if rk == "R1" else "-.")
                r = g.dropna(subset=["mean_return"])  # iterations in which episodes ended
                top.plot(
                    r.timestep,
                    r.mean_return,
                    style,
                    marker=".",
                    color=COLORS[kind],
                    alpha=0.8,
                    label=lab,
                )
                bottom.plot(
                    g.timestep, g.mean_vel_x_m_s, style, color=COLORS[kind], alpha=0.8, label=lab
                )
        _ppo_baselines(top, baselines, kind)
        if len(c):
            t_end = c.timestep.max()
            top.axvspan(0.7 * t_end, 0.8 * t_end, color="0.85", lw=0)
            top.axvspan(0.9 * t_end, t_end, color="0.7", lw=0, label="plateau windows")
        top.set_ylabel("mean episode return")
        top.set_title(f"{kind} robot" + ("" if len(c) else " (no runs)"), fontsize=10)
        if len(c):
            top.legend(fontsize=7)
        bottom.axhline(v_target, color="k", lw=0.8, ls=":", label=f"R2 target {v_target} m/s")
        bottom.set_ylabel("mean forward velocity (m/s)")
        bottom.set_xlabel("environment steps")
        bottom.legend(fontsize=7)
    fig.suptitle(title, y=0.995)
    fig.tight_layout()
    return fig


def ppo_vs_grid(
    grid: pd.DataFrame,
    contours: dict[str, Contour],
    tests: pd.DataFrame,
    baselines: pd.DataFrame,
    best_gaits: dict[str, pd.Series],
    v_target: float,
    title: str,
) -> plt.Figure:
    """PPO test runs on the grid's (V, P) scatter (Fig. 6), beside the baselines: a random
    policy and the grid's cheapest open-loop gait near the target speed (zero torque sits at
    V = P = 0, off the log axis)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.9), sharey=True)
    for ax, kind in zip(axes, ("rigid", "soft"), strict=False):
        g = sa.stable(grid[grid.robot == kind])
        ax.scatter(
            g.speed_m_s, 1e3 * g.power_w, s=6, alpha=0.25, color=COLORS[kind], label="grid gaits"
        )
        ax.plot(
            contours[kind][0],
            1e3 * contours[kind][1],
            color=COLORS[kind],
            lw=1.5,
            label="grid lower contour",
        )
        for rk, mk in (("R1", "o"), ("R2", "^")):
            t = tests[(tests.robot == kind) & (tests.reward == rk)]
            ax.scatter(
                t.speed_m_s,
                1e3 * t.power_w.clip(lower=1e-12),
                marker=mk,
                s=60,
                edgecolor="k",
                color="w",
                label=f"PPO {rk}",
            )
        r = baselines[(baselines.robot == kind) & (baselines.what == "random")]
        ax.scatter(r.speed_m_s, 1e3 * r.power_w, marker="x", s=50, color="k", label="random policy")
        b = best_gaits[kind]
        ax.scatter(
            [b.speed_m_s],
            [1e3 * b.power_w],
            marker="*",
            s=120,
            color="gold",
            edgecolor="k",
            label="grid's best gait near target",
        )
        ax.axvline(v_target, color="k", lw=0.8, ls=":")
        ax.set_yscale("log")
        ax.set_xlabel("V (m/s)")
        ax.set_title(f"{kind} robot", fontsize=10)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("P (mW)")
    fig.suptitle(title, y=0.995)
    fig.tight_layout()
    return fig
