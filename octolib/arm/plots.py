"""Figures of notebooks 01-03: the servo pull, the arm in air and water, training curves, arm
trajectories in 3-D, error maps, architecture sweeps, DQN success and one controlled episode.
Each function returns a figure."""

from __future__ import annotations

import textwrap

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.core.plots import COLORS, use_style

use_style()  # the workbook's figure style, for the figures made here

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


# ---- notebook 01: servo, arm twin, stereo chain, dataset ------------------------------------


def arm_sections(params) -> plt.Figure:
    """Disc radius along the arm, and the joints' bending and axial stiffness
    (``params``: :class:`octolib.arm.twin.ArmParams`)."""
    s = params.joint_arc_mm()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    a1.plot(s, params.radius_mm(s), "o-", ms=3, color=COLORS["soft"])
    a1.set_xlabel("arc length from base (mm)")
    a1.set_ylabel("radius (mm)")
    a1.set_title(f"{params.n_discs} discs, taper {params.taper_deg:.2f}°")
    a2.semilogy(
        s,
        params.bending_stiffness_nm_rad(),
        "o-",
        ms=3,
        color=COLORS["cable1"],
        label="bending E I/Δs (N m/rad)",
    )
    a2.semilogy(
        s,
        params.axial_stiffness_n_m() * 1e-3,
        "s-",
        ms=3,
        color=COLORS["cable2"],
        label="axial E A/Δs (N/mm)",
    )
    a2.set_xlabel("arc length of the joint (mm)")
    a2.legend()
    a2.set_title("joint stiffness follows the section")
    return fig


def stereo_calibration(view_left: np.ndarray, corners, board, calib) -> plt.Figure:
    """The detected chessboard corners in one left view, and the per-view reprojection
    error of the calibration (``calib``: :class:`octolib.arm.stereo_calib.StereoCalibration`)."""
    import cv2

    view = view_left.copy()
    cv2.drawChessboardCorners(view, board.pattern, corners, True)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [1.2, 1]})
    a1.imshow(view)
    a1.set_axis_off()
    a1.set_title("detected corners, left camera, view 0")
    err = calib.per_view_error_px
    idx = np.arange(len(err))
    a2.bar(idx - 0.2, err[:, 0], 0.4, label="left", color=COLORS["cable2"])
    a2.bar(idx + 0.2, err[:, 1], 0.4, label="right", color=COLORS["cable3"])
    a2.set_xlabel("calibration view")
    a2.set_ylabel("RMS reprojection error (px)")
    a2.legend()
    a2.set_title(f"per-view error (stereo RMS {calib.rms_stereo_px:.3f} px)")
    return fig


def stereo_depth(
    left: np.ndarray, meas, depth_mm: np.ndarray, calib, rectified_left_px: np.ndarray
) -> plt.Figure:
    """The left image with the detected markers, and the SGBM depth map of the rectified left
    view with the triangulated markers (``meas``: a
    :class:`~octolib.arm.stereo_measure.PairMeasurement`, ``rectified_left_px``:
    :func:`octolib.arm.stereo_calib.rectified_points` of its markers)."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    near = (depth_mm > 250) & (depth_mm < 550)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    a1.imshow(left)
    a1.set_axis_off()
    a1.set_title("left image, x = (1.0, 2.0, 2.5) ms")
    a1.scatter(*meas.left_px.T, s=60, facecolors="none", edgecolors="w", lw=1.2)
    im = a2.imshow(np.where(near, depth_mm, np.nan), cmap="viridis")
    a2.scatter(*rectified_left_px.T, s=40, c="r", marker="x", label="triangulated markers")
    a2.set_axis_off()
    a2.set_title("SGBM depth, rectified left view")
    a2.legend(loc="lower left", fontsize=8)
    px_per_mm = calib.P1[0, 0] / np.nanmedian(depth_mm[near])  # at the arm's depth
    a2.add_artist(
        AnchoredSizeBar(a2.transData, 50 * px_per_mm, "50 mm", "lower right", frameon=False)
    )
    a1.add_artist(
        AnchoredSizeBar(
            a1.transData,
            50 * px_per_mm * calib.K1[0, 0] / calib.P1[0, 0],
            "50 mm",
            "lower right",
            frameon=False,
            color="w",
        )
    )
    fig.colorbar(im, ax=a2, shrink=0.8, pad=0.02, label="depth from the left camera (mm)")
    return fig


def dataset_errors(kept: pd.DataFrame, err_mm: np.ndarray) -> plt.Figure:
    """3-D marker error by feature point, and the tip marker (true and measured) over the
    servo grid, of the kept poses (``err_mm``: ``(poses, 5)``)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
    a1.boxplot([err_mm[:, m] for m in range(5)], showfliers=True)
    a1.set_xticks(range(1, 6), [f"p{m}" for m in range(1, 6)])
    a1.set_ylabel("|measured - true| (mm)")
    a1.set_title("3-D marker error by feature point (kept poses)")
    true_tip = kept[[f"true_p5_{a}_mm" for a in "xyz"]].to_numpy()
    meas_tip = kept[[f"p5_{a}_mm" for a in "xyz"]].to_numpy()
    a2.scatter(true_tip[:, 0], true_tip[:, 1], s=12, color=COLORS["paper"], label="true")
    a2.scatter(meas_tip[:, 0], meas_tip[:, 1], s=5, color=COLORS["cable1"], label="measured")
    a2.set_aspect("equal")
    a2.set_xlabel("x (mm)")
    a2.set_ylabel("y (mm)")
    a2.legend()
    a2.set_title(f"tip marker over the servo grid ({len(kept)} poses)")
    return fig


def primitive_markers(primitives: dict[int, np.ndarray]) -> plt.Figure:
    """The five measured markers along each single-cable primitive in 3-D, and the tip marker
    from above (``primitives``: cable -> ``(poses, 5, 3)`` mm, poses in pull order)."""
    fig = plt.figure(figsize=(10, 4.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax_top = fig.add_subplot(1, 2, 2)
    for c, pts in primitives.items():
        color = COLORS[f"cable{c}"]
        for m in range(5):
            ax.plot(
                pts[:, m, 0],
                pts[:, m, 1],
                pts[:, m, 2],
                ".-",
                ms=3,
                color=color,
                label=f"cable {c}" if m == 4 else None,
            )
        ax_top.plot(pts[:, 4, 0], pts[:, 4, 1], "o-", ms=3, color=color, label=f"cable {c}")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.legend(loc="upper left")
    ax.set_title("five markers, single-cable primitives (measured)")
    ax_top.set_aspect("equal")
    ax_top.set_xlabel("x (mm)")
    ax_top.set_ylabel("y (mm)")
    ax_top.set_title("tip marker seen from above")
    ax_top.legend()
    return fig


def fig12_bends(one, two_three, length_mm: float) -> plt.Figure:
    """The centre line with cable 1 pulled and with cables 2 and 3 pulled, in the x-z plane
    (Fig. 12 counterpart; ``one``, ``two_three``: settled twin results)."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for res, lab, col in (
        (one, "cable 1 pulled 32 mm", COLORS["cable1"]),
        (two_three, "cables 2 and 3 pulled 32 mm", COLORS["cable2"]),
    ):
        c = res.centerline_mm
        ax.plot(c[:, 0], c[:, 2], "-", color=col, lw=3, label=f"{lab}: {res.tip_bend_deg:.1f}°")
    ax.plot([0, 0], [0, -length_mm], "--", color=COLORS["paper"], label="no pull")
    ax.set_aspect("equal")
    ax.set_xlim(-110, 110)
    ax.set_ylim(-215, 10)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("z (mm)")
    ax.legend(fontsize=8, loc="upper center")
    ax.set_title("Fig. 12 counterpart (air, centre line, x-z plane)")
    return fig


# display names of the fields these figures plot (tests/test_figure_labels.py checks that
# figures show these, never the field names)
DISPLAY_NAMES = {
    "x_ms": "servo pulse width x (ms)",
    "pull_mm": "cable 1 pull (mm)",
    "theta_deg": "turntable angle θ (deg)",
    "tip_bend_deg": "static tip bend (deg)",
    "tip_trace_mm": "tip displacement (mm)",
}


def servo_pull(x_ms: np.ndarray, pull_mm: np.ndarray, theta_deg: np.ndarray) -> plt.Figure:
    """Notebook 01: eqs. 1-3, servo pulse to cable pull, with the turntable angle on a second
    axis; the legend sits below the axes, clear of the title and the curves."""
    fig, ax = plt.subplots(figsize=(5.5, 3.9))
    (pull,) = ax.plot(x_ms, pull_mm, color=COLORS["cable1"], lw=2, label="cable pull ΔL (eqs. 1-3)")
    ax.set_xlabel(DISPLAY_NAMES["x_ms"])
    ax.set_ylabel("cable pull ΔL (mm)")
    ax2 = ax.twinx()
    (angle,) = ax2.plot(
        x_ms, theta_deg, color=COLORS["paper"], ls="--", lw=1, label="turntable angle θ"
    )
    ax2.set_ylabel(DISPLAY_NAMES["theta_deg"])
    ax2.grid(False)
    ax.set_title("Servo pulse to cable pull (counterpart of Fig. 2)")
    ax.legend(
        handles=[pull, angle], loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=9
    )
    fig.tight_layout()
    return fig


def air_water(traces: dict[str, np.ndarray], media: pd.DataFrame, step_ms: float) -> plt.Figure:
    """Notebook 01: the tip's step response in air and in water (``traces``: medium -> the
    twin's ``tip_trace_mm``, columns t_s, x, y, z) and the static bend against the pull
    (``media``: rows of medium, pull_mm, tip_bend_deg). A trace ends where the twin's
    convergence test passed; a dotted line carries its final value to the common end of
    the time axis, so both media span the same window."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
    colors = {"air": COLORS["cable2"], "water": COLORS["soft"]}
    end_s = max(float(tr[-1, 0]) for tr in traces.values())
    for med, tr in traces.items():
        disp = np.linalg.norm(tr[:, 1:] - tr[0, 1:], axis=1)
        a1.plot(tr[:, 0], disp, color=colors.get(med), label=med)
        if tr[-1, 0] < end_s:
            a1.plot([tr[-1, 0], end_s], [disp[-1], disp[-1]], ":", color=colors.get(med))
            a1.plot(tr[-1, 0], disp[-1], "|", color=colors.get(med), ms=10)
        sub = media[media["medium"] == med]
        a2.plot(sub["pull_mm"], sub["tip_bend_deg"], "o-", color=colors.get(med), label=med)
    a1.set_xlim(0, end_s)
    a1.set_xlabel("time after the step (s)")
    a1.set_ylabel(DISPLAY_NAMES["tip_trace_mm"])
    a1.set_title(f"x1 = {step_ms:g} ms step (dotted: settled, final value)")
    a1.legend()
    a2.set_xlabel(DISPLAY_NAMES["pull_mm"])
    a2.set_ylabel(DISPLAY_NAMES["tip_bend_deg"])
    a2.set_title("static bend")
    a2.legend()
    fig.tight_layout()
    return fig


def ceiling_bars(tables: dict[str, pd.DataFrame]) -> plt.Figure:
    """Success (%) of every controller in every setting (one group of bars per setting, from
    :func:`octolib.arm.posture_episodes.summary` or ``twin_summary`` tables), the lattice-oracle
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


# Each figure's caption, written for it (the site shows it, savefig stores it in the PNG):
# what the figure shows and how to read it; the numbers stay in the figure and the claims.
CAPTIONS: dict[str, str] = {
    "01_servo_pull": "Servo pulse width to cable pull through the turntable (eqs. 1-3): the "
    "counterpart of the paper's Fig. 2, with its 0.5-2.5 ms range and 0-32 mm pull.",
    "01_arm_sections": "The twin's tapered arm: its discs from base to tip, and the joint "
    "stiffness that follows each section's size.",
    "01_stereo_calibration": "Stereo calibration on a simulated chessboard: the corners "
    "found in one left-camera view, and the reprojection error of every view.",
    "01_stereo_depth": "One pose seen by the stereo rig: the left image with the servo "
    "pulses, and the SGBM depth of the rectified left view.",
    "01_arm_dataset": "The stereo-measured data set: the 3-D marker error of each feature "
    "point over the kept poses, and the tip marker over the whole servo grid.",
    "01_arm_primitives": "Single-cable primitives as measured by the rig: the five markers "
    "per pull, and the tip seen from above (three directions 120 deg apart).",
    "01_arm_fig12": "The counterpart of the paper's Fig. 12: the arm's centre line in air "
    "for a single cable and for cables 2 and 3 together, in the x-z plane.",
    "01_arm_air_water": "A step of the first servo in air and in water: the tip's bend over "
    "time (dotted: the settled final value) and the static bend in both media.",
    "02_training_accuracy": "Training the forward model (the paper's Fig. 7 counterpart): "
    "accuracy and error over the epochs on the training and test poses.",
    "02_primitive_trajectories": "Single-cable primitives, model against measurement (the "
    "paper's Fig. 6 counterpart): the tip from above, dots measured, lines predicted.",
    "02_error_map": "Where the model errs: its tip error over the servo grid, one panel per "
    "value of the third servo's pulse.",
    "02_architecture_sweep": "The architecture sweep: test RMSE of every depth and width, "
    "the paper's 7 x 64 among them.",
    "02_arm_explorer": "The explorer's static frame: the arm shape the model predicts for "
    "one set of servo pulses beside the twin's.",
    "03_training_success": "DQN success rate during training (the paper's Fig. 9 "
    "counterpart), against the training steps.",
    "03_episode_3d": "One posture-control episode in 3-D (the paper's Fig. 8 counterpart): "
    "the tip's path from start to goal, step by step.",
    "03_success_threshold": "Success rate of every controller against the success "
    "threshold: where the DQN, the greedy search and the inverse model part.",
    "03_ceiling": "Every controller against the lattice-oracle ceiling, the best any "
    "27-move policy can do (the inverse model is not held to the 27 moves).",
}
