"""Figures of notebooks 02-03: training curves, arm trajectories in 3-D, error maps,
architecture sweeps, DQN success and one controlled episode. Each function returns a figure."""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.core.plots import COLORS

CABLE_COLORS = [COLORS["cable1"], COLORS["cable2"], COLORS["cable3"]]


def training_curves(history: pd.DataFrame, tol_mm: float) -> plt.Figure:
    """Accuracy (share of poses with every marker within ``tol_mm``) and RMSE per epoch."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4))
    for split, ls in (("train", "-"), ("test", "--")):
        a.plot(history["epoch"], 100 * history[f"{split}_accuracy"], ls, label=split)
        b.semilogy(history["epoch"], history[f"{split}_rmse_mm"], ls, label=split)
    a.set(
        xlabel="epoch",
        ylabel=f"accuracy (% poses, all markers < {tol_mm:g} mm)",
        title="Accuracy over training (Fig. 7 counterpart)",
        ylim=(0, 101),
    )
    b.set(xlabel="epoch", ylabel="RMSE of coordinates (mm)", title="Error over training")
    a.legend(), b.legend()
    fig.tight_layout()
    return fig


def primitive_trajectories(curves: dict[int, dict[str, np.ndarray]]) -> plt.Figure:
    """Single-cable trajectories of the five markers: measured (dots) and model (lines)."""
    fig = plt.figure(figsize=(10, 4.4))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    top = fig.add_subplot(1, 2, 2)
    for c, cur in curves.items():
        col = CABLE_COLORS[c - 1]
        meas, model = cur["measured"], cur["model"]
        for k in range(5):
            ax.plot(model[:, k, 0], model[:, k, 1], model[:, k, 2], color=col, lw=1)
            if len(meas):
                ax.scatter(meas[:, k, 0], meas[:, k, 1], meas[:, k, 2], color=col, s=6, alpha=0.6)
        top.plot(model[:, -1, 0], model[:, -1, 1], color=col, lw=1.5, label=f"cable {c} (model)")
        if len(meas):
            top.scatter(meas[:, -1, 0], meas[:, -1, 1], color=col, s=10, alpha=0.6)
    ax.set(
        xlabel="x (mm)",
        ylabel="y (mm)",
        zlabel="z (mm)",
        title="Single-cable primitives (Fig. 6 counterpart)",
    )
    top.set(
        xlabel="x (mm)", ylabel="y (mm)", title="Tip seen from above: dots measured, lines model"
    )
    top.set_aspect("equal")
    top.legend(fontsize=8)
    fig.tight_layout()
    return fig


def error_map(df: pd.DataFrame) -> plt.Figure:
    """Tip error over the servo space: x1 against x2, one panel per x3 level (median)."""
    levels = np.sort(df["x3_ms"].unique())
    pick = levels[np.linspace(0, len(levels) - 1, min(4, len(levels))).round().astype(int)]
    fig, axes = plt.subplots(
        1, len(pick), figsize=(3.0 * len(pick), 3.0), sharey=True, squeeze=False
    )
    vmax = float(np.percentile(df["tip_error_mm"], 98))
    for ax, x3 in zip(axes[0], pick, strict=False):
        sub = df[np.isclose(df["x3_ms"], x3)]
        sc = ax.scatter(
            sub["x1_ms"],
            sub["x2_ms"],
            c=sub["tip_error_mm"],
            cmap="viridis",
            vmin=0,
            vmax=vmax,
            s=40,
            marker="s",
        )
        ax.set(title=f"x3 = {x3:.2f} ms", xlabel="x1 (ms)")
    axes[0][0].set_ylabel("x2 (ms)")
    fig.colorbar(sc, ax=axes[0].tolist(), label="MLP tip error (mm)")
    return fig


def sweep_heatmap(sweep: pd.DataFrame, value: str = "test_rmse_mm") -> plt.Figure:
    """Depth x width grid of a test metric, the paper's 7 x 64 outlined."""
    grid = sweep.pivot(index="depth", columns="width", values=value)
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    im = ax.imshow(grid.to_numpy(), cmap="viridis_r", aspect="auto", origin="lower")
    ax.set_xticks(range(len(grid.columns)), grid.columns)
    ax.set_yticks(range(len(grid.index)), grid.index)
    for i, d in enumerate(grid.index):
        for j, w in enumerate(grid.columns):
            v = grid.loc[d, w]
            ax.text(
                j,
                i,
                f"{v:.2f}",
                ha="center",
                va="center",
                fontsize=8,
                color="white" if v > np.nanmedian(grid.to_numpy()) else "black",
            )
            if d == 7 and w == 64:
                ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec="red", lw=2))
    ax.set(
        xlabel="units per layer",
        ylabel="hidden layers",
        title=f"Architecture sweep: {value.replace('_', ' ')}",
    )
    ax.grid(False)
    fig.colorbar(im, ax=ax)
    return fig


def success_curve(log: pd.DataFrame, paper_rate: float) -> plt.Figure:
    """Rolling success rate over DQN training (Fig. 9 counterpart)."""
    fig, ax = plt.subplots(figsize=(6, 3.4))
    ax.plot(log["timestep"], 100 * log["success_rate"], label="rolling success (100 episodes)")
    ax.axhline(100 * paper_rate, color=COLORS["paper"], ls="--", label=f"paper {paper_rate:.0%}")
    ax.set(
        xlabel="training step",
        ylabel="success rate (%)",
        ylim=(0, 101),
        title="DQN success rate during training (Fig. 9 counterpart)",
    )
    ax.legend()
    return fig


def episode_3d(trace: np.ndarray, target: np.ndarray, every: int = 1) -> plt.Figure:
    """One episode: target posture (orange) and the current posture over steps (blue, fading)."""
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="3d")
    tgt = np.vstack([[0, 0, 0], target.reshape(5, 3)])
    steps = trace.reshape(len(trace), 5, 3)[::every]
    for i, pose in enumerate(steps):
        p = np.vstack([[0, 0, 0], pose])
        ax.plot(
            p[:, 0],
            p[:, 1],
            p[:, 2],
            "o-",
            color="tab:blue",
            ms=3,
            alpha=0.15 + 0.85 * (i + 1) / len(steps),
        )
    ax.plot(tgt[:, 0], tgt[:, 1], tgt[:, 2], "o-", color="tab:orange", lw=2.5, ms=5, label="target")
    ax.set(
        xlabel="x (mm)",
        ylabel="y (mm)",
        zlabel="z (mm)",
        title=f"One episode, {len(trace) - 1} steps (Fig. 8 counterpart)",
    )
    ax.legend()
    return fig


def threshold_curve(
    thresholds: np.ndarray,
    rates: dict[str, np.ndarray],
    chosen: float,
    per_unit_mm: float | None = None,
) -> plt.Figure:
    """Success (%) against the threshold (mm) per controller; with ``per_unit_mm`` a top axis
    in units of it (the stereo chain's RMS marker error)."""
    fig, ax = plt.subplots(figsize=(7.2, 3.8))
    for name, r in rates.items():
        ax.plot(thresholds, 100 * r, label=name)
    ax.axvline(chosen, color=COLORS["paper"], ls=":", label=f"threshold used ({chosen:.2f} mm)")
    ax.set(
        xlabel="success threshold: mean marker error (mm)",
        ylabel="success (%)",
        ylim=(0, 101),
        xlim=(0, float(np.max(thresholds))),
    )
    if per_unit_mm:
        top = ax.secondary_xaxis(
            "top", functions=(lambda x: x / per_unit_mm, lambda k: k * per_unit_mm)
        )
        top.set_xlabel("threshold / stereo RMS marker error (k)")
    ax.set_title("Success rate against the threshold", fontsize=10, pad=8)
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8)  # outside: covers no data
    fig.tight_layout()
    return fig


def ceiling_bars(tables: dict[str, pd.DataFrame]) -> plt.Figure:
    """Success (%) of every controller in every setting (one group of bars per setting, from
    :func:`octolib.arm.posture_control.summary` or ``twin_summary`` tables), the lattice-oracle
    ceiling drawn over each group as a black line; error bars where a table has Wilson
    intervals (``ci_low``/``ci_high``)."""
    names: list[str] = []
    for t in tables.values():
        names += [c for c in t.index if c != "oracle" and c not in names]
    fig, ax = plt.subplots(figsize=(8.4, 3.8))
    width = 0.8 / max(1, len(names))
    cmap = plt.get_cmap("tab10")
    drawn: set[str] = set()
    for g, t in enumerate(tables.values()):
        for k, name in enumerate(names):
            if name not in t.index:
                continue
            label = None if name in drawn else name  # each controller once in the legend
            drawn.add(name)
            x = g - 0.4 + width * (k + 0.5)
            rate = 100 * t.loc[name, "success_rate"]
            err = None
            if "ci_low" in t.columns:
                err = [[rate - 100 * t.loc[name, "ci_low"]], [100 * t.loc[name, "ci_high"] - rate]]
            ax.bar(x, rate, width, yerr=err, color=cmap(k), capsize=2, label=label)
        if "oracle" in t.index:
            ax.hlines(
                100 * t.loc["oracle", "success_rate"],
                g - 0.42,
                g + 0.42,
                color="black",
                lw=2,
                label="lattice-oracle ceiling" if g == 0 else None,
            )
    ax.set_xticks(range(len(tables)), [textwrap.fill(k, 16) for k in tables], fontsize=8)
    ax.set(ylabel="success (%)", ylim=(0, 105))
    ax.set_title(
        "Every controller against the lattice-oracle ceiling\n(the inverse is not held to the "
        "27 moves)",
        fontsize=10,
        pad=8,
    )
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8)
    fig.tight_layout()
    return fig
