"""Figures of notebook 06 (soft vs rigid snake), one function per figure.

Inputs are the tables of :mod:`octolib.snake.grid` and :mod:`octolib.snake.ppo_sweep` and the
contours of :mod:`octolib.snake.analysis`; speeds in m/s, powers in W (plotted in mW).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.core.plots import COLORS, use_style
from octolib.snake import analysis as sa
from octolib.snake.plots_ppo import ppo_noise_cost, ppo_training, ppo_vs_grid  # noqa: F401

use_style()  # the workbook's figure style, for the figures made here

Contour = tuple[np.ndarray, np.ndarray]


def grid_scatter(grid: pd.DataFrame, contours: dict[str, Contour], v_mark_m_s: float) -> plt.Figure:
    """Every gait's (V, P) with the lower contours, unstable gaits as crosses (Fig. 4)."""
    n_gaits = int((grid.robot == "soft").sum())
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for kind in ("rigid", "soft"):
        g = grid[grid.robot == kind]
        ok = ~g.unstable.astype(bool)
        ax.scatter(
            g.speed_m_s[ok],
            1e3 * g.power_w[ok],
            s=8,
            alpha=0.35,
            color=COLORS[kind],
            label=f"{kind} gaits",
        )
        if (~ok).any():
            ax.scatter(
                g.speed_m_s[~ok].clip(upper=0.1),
                1e3 * g.power_w[~ok],
                marker="x",
                color=COLORS[kind],
                label=f"{kind} unstable ({int((~ok).sum())})",
            )
    for kind in ("rigid", "soft"):  # both contours above both scatters, each with a halo
        cv, cp = contours[kind]
        ax.plot(cv, 1e3 * cp, color="white", lw=4.5, zorder=4)
        ax.plot(cv, 1e3 * cp, color=COLORS[kind], lw=2, zorder=5, label=f"{kind} lower contour")
    ax.axvline(v_mark_m_s, color=COLORS["paper"], ls=":", lw=1, label=f"V = {v_mark_m_s} m/s")
    ax.set_xlabel("mean CoM speed V (m/s, eq. 5)")
    ax.set_ylabel("mean actuator power P (mW, eq. 6 without its extra Δt)")
    ax.set_yscale("log")
    ax.set_title(f"Grid search, {n_gaits} gaits per robot (counterpart of Fig. 4)")
    ax.legend(fontsize=8)
    return fig


def record_scatter(record, v_mark_m_s: float) -> plt.Figure:
    """:func:`grid_scatter` of a full-grid record (:class:`octolib.snake.paper_grid.Record`),
    its title saying so when the record is a former twin's."""
    fig = grid_scatter(record.table, record.contours(), v_mark_m_s)
    if not record.current:
        title = "full Table 1 grid of the FORMER twin (stale record, not this twin)"
        fig.axes[0].set_title(title, fontsize=9)
    return fig


def power_ratio(
    speeds_m_s: np.ndarray,
    p_soft_w: np.ndarray,
    p_rigid_w: np.ndarray,
    contours: dict[str, Contour],
    v_paper_m_s: float,
    paper_pct: float,
    per_segment: dict[str, Contour] | None = None,
    band: dict | None = None,
    title: str | None = None,
) -> plt.Figure:
    """P_soft / P_rigid along the common contour speeds, and the cost of transport. The ratio
    axis is set by the ratios above 0.005 m/s (near V = 0 both powers vanish and their
    ratio spikes); points outside it are clipped to the frame and said so. ``band``
    (:func:`octolib.snake.analysis.headline_band`, per hinge) adds the bootstrap 90 %
    interval of the iso-speed ratio over its target speeds; ``title`` names the grid."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    if title:
        fig.suptitle(title, fontsize=9)
    if band is not None:
        with np.errstate(all="ignore"):
            lo, hi = np.nanpercentile(band["iso_boot"], [5, 95], axis=0)
        a1.fill_between(
            band["speeds"],
            lo,
            hi,
            color=COLORS["soft"],
            alpha=0.2,
            label="per hinge, iso-speed: 90 % bootstrap band",
        )
        a1.plot(
            band["speeds"],
            band["iso_point"],
            ":",
            color=COLORS["soft"],
            lw=1.5,
            label="per hinge, iso-speed, as run",
        )
    ratio = 100 * p_soft_w / p_rigid_w
    a1.plot(speeds_m_s, ratio, color=COLORS["soft"], lw=2, label="this run, eq. 6 per hinge")
    if per_segment is not None:
        vs = sa.common_speeds(per_segment["soft"], per_segment["rigid"], len(speeds_m_s))
        if len(vs):
            with np.errstate(invalid="ignore", divide="ignore"):
                rs = (
                    100
                    * sa.contour_power(per_segment["soft"], vs)
                    / sa.contour_power(per_segment["rigid"], vs)
                )
            a1.plot(
                vs,
                rs,
                color=COLORS["soft"],
                lw=1.5,
                ls="--",
                label="this run, per segment actuator",
            )
    a1.axhline(100, color="k", lw=0.8)
    core = ratio[(speeds_m_s > 0.005) & np.isfinite(ratio)]
    if len(core):
        top = max(110.0, 1.15 * float(core.max()), 1.2 * paper_pct)
        a1.set_ylim(0, top)
        if np.nanmax(ratio) > top:  # the spike near V = 0
            a1.text(
                0.02,
                0.96,
                f"clipped: up to {np.nanmax(ratio):.0f} % below 0.005 m/s",
                transform=a1.transAxes,
                fontsize=7,
                va="top",
            )
    a1.plot(
        [v_paper_m_s],
        [paper_pct],
        "o",
        color=COLORS["paper"],
        label=f"paper: {paper_pct:.2f} % at {v_paper_m_s} m/s",
    )
    a1.set_xlabel("V (m/s)")
    a1.set_ylabel("P_soft / P_rigid on the contours (%)")
    a1.legend(fontsize=7, loc="upper right", framealpha=0.9)  # the clip note sits upper left
    for kind in ("soft", "rigid"):
        cv, cp = contours[kind]
        a2.plot(cv, sa.cost_of_transport(cp, cv), "o-", ms=3, color=COLORS[kind], label=kind)
    a2.set_yscale("log")
    a2.set_xlabel("V (m/s)")
    a2.set_ylabel("cost of transport P / (m g V)")
    a2.set_title("along the lower contours")
    a2.legend(fontsize=8)
    return fig


def com_speed(
    runs: dict[str, dict], selected: pd.DataFrame, t_s: np.ndarray, cv_speed: dict[str, float]
) -> plt.Figure:
    """CoM speed over time of the selected gait of each robot (Fig. 9)."""
    fig, ax = plt.subplots(figsize=(7, 3.4))
    for k, r in runs.items():
        ax.plot(
            t_s,
            np.linalg.norm(r["com_vel"], axis=1),
            color=COLORS[k],
            lw=1,
            label=f"{k}: A={selected.loc[k, 'amplitude']:.2f}, ω={selected.loc[k, 'omega']:.1f}, "
            f"φ={selected.loc[k, 'phi_deg']:.0f}°; mean V {float(selected.loc[k, 'speed_m_s']):.4f} m/s, "
            f"steady CV {cv_speed[k]:.2f}",
        )
    ax.set_xlabel("time (s)")
    ax.set_ylabel("CoM speed (m/s)")
    ax.set_title("CoM speed of gaits at the same mean speed (counterpart of Fig. 9)")
    ax.legend(fontsize=8)
    return fig


def ablation(abl_contours: dict[tuple[str, float], Contour]) -> plt.Figure:
    """Rigid-robot lower contours for each joint range and torque limit (Fig. 7)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, what, label in (
        (axes[0], "range_deg", "joint range ± {:.0f}°"),
        (axes[1], "torque_limit", "torque limit ± {:g}"),
    ):
        values = sorted(v for w, v in abl_contours if w == what)
        for i, v in enumerate(values):
            c = abl_contours[(what, v)]
            ax.plot(
                c[0],
                1e3 * c[1],
                "o-",
                ms=2,
                lw=1.5 if v < 2 or what == "range_deg" else 3 - 0.25 * i,
                color=plt.cm.viridis(i / max(1, len(values) - 1)),
                label=label.format(v),
            )
        ax.set_yscale("log")
        ax.set_xlabel("V (m/s)")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("P on the lower contour (mW)")
    axes[0].set_title("rigid robot: joint range")
    axes[1].set_title("rigid robot: torque limit (>= 2 cannot bind: curves overlay)", fontsize=9)
    return fig


def energy_budget(table: pd.DataFrame) -> plt.Figure:
    """Where each robot's actuator work goes (:func:`octolib.snake.analysis.budget_table`):
    stacked shares of the net actuator work (%)."""
    parts = [
        ("fluid_%", "fluid (the swimming)", "#4c72b0"),
        ("damping_active_%", "joint damping (actuated hinges)", "#dd8452"),
        ("damping_passive_%", "elastomer damping (passive hinges)", "#55a868"),
        ("limits_%", "joint-limit constraints", "#c44e52"),
        ("elastic_%", "elastic energy at the end", "#8172b3"),
        ("kinetic_%", "kinetic energy at the end", "#937860"),
        ("residual_%", "residual (budget error)", "#bbbbbb"),
    ]
    fig, ax = plt.subplots(figsize=(7.5, 2.8))
    robots = list(table.index)
    left = np.zeros(len(robots))
    for col, label, color in parts:
        w = table[col].to_numpy(float)
        ax.barh(robots, w, left=left, color=color, label=label)
        for i, (x, wi) in enumerate(zip(left, w, strict=False)):
            if wi > 6:
                ax.text(x + wi / 2, i, f"{wi:.0f}", ha="center", va="center", fontsize=8, color="w")
        left = left + np.clip(w, 0, None)
    ax.set_xlabel("share of the net actuator work over the run (%)")
    ax.set_xlim(0, max(100.0, float(left.max())) * 1.02)
    ax.set_title("Energy budget of the selected gaits near 0.024 m/s")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig


def sensitivity(table: pd.DataFrame, paper_pct: float) -> plt.Figure:
    """P_soft / P_rigid at 0.024 m/s (iso-speed, both readings) for each one-at-a-time
    change of an unknown (:func:`octolib.snake.analysis.sensitivity_table`)."""
    labels = [
        ("default" if p == "default" else f"{p} = {v:g}")
        for p, v in zip(table.parameter, table.value, strict=False)
    ]
    y = np.arange(len(table))
    fig, ax = plt.subplots(figsize=(7, 0.32 * len(table) + 1.2))
    ax.barh(
        y - 0.2, table["ratio per hinge_%"], height=0.4, color=COLORS["soft"], label="per hinge"
    )
    ax.barh(y + 0.2, table["ratio per segment_%"], height=0.4, color="#7fbfa6", label="per segment")
    ax.axvline(100, color="k", lw=0.8)
    ax.axvline(paper_pct, color=COLORS["paper"], ls=":", label=f"paper {paper_pct:.1f} %")
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("P_soft / P_rigid at 0.024 m/s (%, iso-speed; missing bar: speed not reached)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def frames(runs: dict[str, dict], t_s: np.ndarray, params, n_frames: int = 4) -> plt.Figure:
    """Top views of each selected gait over its second half, with a 5 cm scale bar (Fig. 10)."""
    from octolib.snake import filming

    fig, axes = plt.subplots(2, n_frames, figsize=(12, 3.2))
    for row, k in enumerate(("rigid", "soft")):
        q = runs[k]["qpos"]
        picks = np.linspace(len(q) // 2, len(q) - 1, n_frames).astype(int)
        imgs = filming.render_frames(k, q[picks], params)
        px = 0.05 / filming.metres_per_pixel(k, params, imgs[0].shape[0])
        for ax, img, i in zip(axes[row], imgs, picks, strict=False):
            ax.imshow(img)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.grid(False)
            h, w = img.shape[:2]
            ax.plot([w - 12 - px, w - 12], [h - 12, h - 12], color="k", lw=2.5)
            ax.text(w - 12 - px / 2, h - 18, "5 cm", ha="center", va="bottom", fontsize=7)
            ax.set_title(f"{k}, t = {t_s[i]:.2f} s", fontsize=8)
    fig.suptitle("Selected gaits, top view (counterpart of Fig. 10)")
    return fig


GAIT_BAND_RAD_S = (0.1, 8.6)  # Table 1's omega range


def bending_modes(table: pd.DataFrame, dry: dict, wet: dict) -> plt.Figure:
    """Left: free decay of the first bending mode at the default elastomer, in air (no
    fluid) and in the twin's water. Right: the first mode against the elastomer's stiffness
    (beam formula, the model's eigenproblem, free decay), with Table 1's gait band shaded."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.5, 3.6))
    for r, label, color in ((dry, "no fluid", COLORS["rigid"]), (wet, "water", COLORS["soft"])):
        a1.plot(
            r["t_s"],
            np.degrees(r["signal_rad"]),
            color=color,
            lw=1.2,
            label=f"{label}: ω = {r['omega_d']:.2f} rad/s, ζ = {r['zeta']:.2f}",
        )
    a1.set_xlabel("time after release (s)")
    a1.set_ylabel("mid-body bend (deg)")
    a1.set_title("free decay of the first bending mode (default elastomer)")
    a1.legend(fontsize=8)
    f = table.E_factor.to_numpy(float)
    fine = np.geomspace(f.min(), f.max(), 50)
    scale = np.sqrt(fine / 1.0)
    base = table.loc[np.isclose(table.E_factor, 1.0)].iloc[0]
    a2.axhspan(*GAIT_BAND_RAD_S, color="0.9", label="Table 1 gait band")
    a2.plot(fine, base.body_dry * scale, "k-", lw=1, label="beam formula, dry")
    a2.plot(fine, base.body_water * scale, "k--", lw=1, label="beam formula, with added mass")
    a2.plot(f, table.discrete, "s", mfc="none", color="k", label="model eigenproblem")
    a2.plot(f, table.decay_dry, "o", color=COLORS["rigid"], label="free decay, no fluid")
    a2.plot(f, table.decay_water, "^", color=COLORS["soft"], label="free decay, water (twin)")
    a2.set_xscale("log")
    a2.set_yscale("log")
    a2.set_xlabel("elastomer Young's modulus / default (1 MPa)")
    a2.set_ylabel("first bending mode ω_n (rad/s)")
    a2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def resonance(table: pd.DataFrame, paper_pct: float, v_m_s: float) -> plt.Figure:
    """The resonance test: P_soft / P_rigid at ``v_m_s`` (iso-speed along A) and the soft
    robot's cost of transport against omega / omega_n, one line per elastomer stiffness."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.5, 3.8))
    factors = sorted(table.E_factor.unique())
    for i, f in enumerate(factors):
        g = table[table.E_factor == f].sort_values("omega_ratio")
        color = plt.cm.viridis(i / max(1, len(factors) - 1))
        label = f"E x {f:g} (ω_n {g.omega_n.iloc[0]:.2g} rad/s)"
        a1.plot(g.omega_ratio, g.ratio_pct, "o-", ms=3, color=color, label=label)
        a2.plot(g.omega_ratio, g.cot, "o-", ms=3, color=color, label=label)
    for ax in (a1, a2):
        ax.axvspan(0.5, 2.0, color="0.92", zorder=0)
        ax.axvline(1.0, color="k", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel("gait frequency / body's first bending mode, ω / ω_n")
    a1.axhline(100, color="k", lw=0.8)
    a1.axhline(paper_pct, color=COLORS["paper"], ls=":", label=f"paper {paper_pct:.1f} %")
    a1.set_yscale("log")
    a1.set_ylabel(f"P_soft / P_rigid at {v_m_s} m/s (%)")
    a1.set_title("is the soft robot cheaper near resonance?", fontsize=9)
    a1.legend(fontsize=6)
    a2.set_yscale("log")
    a2.set_ylabel(f"soft cost of transport at {v_m_s} m/s")
    a2.set_title("shaded: 0.5 < ω / ω_n < 2", fontsize=9)
    fig.tight_layout()
    return fig


def headline_band(band: dict, seg_band: dict | None, paper_pct: float, v_m_s: float) -> plt.Figure:
    """The headline as a band over target speeds: the grid as run (lines) and the bootstrap
    median and 90 % interval (shaded), iso-speed and contour, per hinge (and per segment)."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    styles = (("iso", "-", "iso-speed"), ("contour", "--", "lower contour"))
    colors = {  # four curves that must be told apart: two hues, two shades
        ("per hinge", "iso"): COLORS["soft"],
        ("per hinge", "contour"): "#0b5a44",
        ("per segment", "iso"): "#7570b3",
        ("per segment", "contour"): "#3f3a8a",
    }
    for b, reading in ((band, "per hinge"), (seg_band, "per segment")):
        if b is None:
            continue
        s = b["speeds"]
        for m, ls, name in styles:
            color = colors[reading, m]
            with np.errstate(all="ignore"):
                lo, hi = np.nanpercentile(b[f"{m}_boot"], [5, 95], axis=0)
            ax.fill_between(
                s, lo, hi, color=color, alpha=0.15, lw=0, label=f"{reading}, {name}: 90 %"
            )
            ax.plot(s, b[f"{m}_point"], ls, color=color, lw=1.5, label=f"{reading}, {name}: as run")
    ax.axhline(100, color="k", lw=0.8)
    ax.plot([v_m_s], [paper_pct], "o", color=COLORS["paper"], label=f"paper {paper_pct:.2f} %")
    ax.set_xlabel("target speed V (m/s)")
    ax.set_ylabel("P_soft / P_rigid (%)")
    ax.set_title("headline band: lines as run, shaded 90 % bootstrap interval", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return fig


def morris(indices: pd.DataFrame, title: str) -> plt.Figure:
    """Morris mu* (mean absolute elementary effect on log2 of the ratio) per unknown, with
    its 95 % bootstrap half-width, labelled by display names."""
    d = indices.iloc[::-1]
    fig, ax = plt.subplots(figsize=(7, 0.4 * len(d) + 1.2))
    ax.barh(d.display, d.mu_star, xerr=d.get("mu_star_conf"), color=COLORS["soft"])
    ax.set_xlabel("Morris μ* of log2(P_soft / P_rigid) over the whole range")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def _crossed_legend(ax, tcs, arms, styles, markers) -> None:
    for i, tc in enumerate(tcs):
        ax.plot([], [], color=f"C{i}", label=f"stop time constant {1e3 * tc:g} ms")
    for arm in arms:
        ax.plot([], [], color="0.4", ls=styles[arm], label=f"armature {arm:.2g} kg m²")
    for role, mk in markers.items():
        ax.plot([], [], color="0.4", marker=mk, ls="none", label=f"gait: {role}")
    ax.legend(fontsize=6, ncol=2)


def crossed_convergence(study: pd.DataFrame, params) -> plt.Figure:
    """The crossed convergence study (:func:`octolib.snake.convergence.crossed_study`) on the
    headline gaits: eq. 6 per control step (per hinge, top row) and the CoM speed (bottom row)
    against the physics step, one column per robot, as the change (%) from the chosen setting
    of each gait; a colour per stop time constant, a line style per armature, a marker per
    gait. The grey band is the 2 % criterion; the chosen setting is the ringed point at 0."""
    robots = [r for r in ("soft", "rigid") if r in set(study.robot)]
    fig, axes = plt.subplots(2, len(robots), figsize=(5.2 * len(robots), 6.4), squeeze=False)
    tcs = sorted(study.timeconst_s.unique(), reverse=True)
    arms = sorted(study.armature_kgm2.unique(), reverse=True)
    styles = dict(zip(arms, ("-", "--", ":", "-."), strict=False))
    markers = dict(zip(sorted(study.role.unique()), ("o", "s", "^", "v", "D"), strict=False))
    for col, robot in enumerate(robots):
        g = study[study.robot == robot]
        for row_i, (metric, label) in enumerate(
            (("power_w", "eq. 6 per control step, per hinge"), ("speed_m_s", "CoM speed V"))
        ):
            ax = axes[row_i][col]
            ax.axhspan(-2, 2, color="0.92", zorder=0, label="±2 % criterion")
            for role, gr in g.groupby("role"):
                ref = gr[
                    np.isclose(gr.step_s, params.physics_dt_s)
                    & np.isclose(gr.timeconst_s, params.limit_timeconst_s)
                    & np.isclose(gr.armature_kgm2, params.armature_kgm2)
                ]
                if ref.empty:
                    continue
                v0 = float(ref[metric].iloc[0])
                for i, tc in enumerate(tcs):
                    for arm in arms:
                        gg = gr[np.isclose(gr.timeconst_s, tc) & np.isclose(gr.armature_kgm2, arm)]
                        gg = gg.sort_values("step_s")
                        ax.plot(
                            1e3 * gg.step_s,
                            100 * (gg[metric] / v0 - 1),
                            marker=markers[role],
                            ls=styles[arm],
                            ms=3,
                            lw=1,
                            color=f"C{i}",
                        )
                ax.plot(1e3 * params.physics_dt_s, 0, "o", mfc="none", mec="k", ms=9)
            if row_i == 0:
                _crossed_legend(ax, tcs, arms, styles, markers)
            ax.set_xscale("log")
            ax.set_xlabel("physics step (ms)")
            ax.set_ylabel(f"{label}: change from chosen (%)", fontsize=8)
            ax.set_title(f"{robot} robot", fontsize=9)
    fig.tight_layout()
    return fig
