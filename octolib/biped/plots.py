"""Figures of notebooks 04 (biped gait design) and 05 (speed against frequency), one
function per figure.

``runs`` map a run's name to a :class:`octolib.biped.walking.WalkRun`, ``M`` is the table of
:func:`octolib.biped.walk_metrics.metrics` with one row per run; lengths are plotted in cm.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from octolib.biped import build, filming, walk_metrics
from octolib.biped import params as biped_params
from octolib.core.plots import COLORS, use_style

use_style()  # the workbook's figure style, for the figures made here

CABLE_CODES = {"O": 0, "f": 1, "F": 2, "b": 3, "B": 4}
# the paper's mean speeds: "7.78 cm/s" on the tank's bottom and "5.3 cm/s" on sand (T = 0.3 s)
PAPER_MEAN_CM_S = {"flat": 7.78, "sand": 5.3}
SAND_DODGE_HZ = 0.06  # sand's markers are drawn this far right of flat's at the same period


# display names of the identification's outputs (tests/test_figure_labels.py: no field names)
OUTPUT_NAMES = {
    "mean_speed_cm_s": "mean speed (cm/s)",
    "distance_per_cycle_cm": "distance per cycle (cm)",
    "com_fluctuation_cm": "CoM fluctuation (cm)",
}
# display names of the identification's unknowns (octolib.biped.identify.UNKNOWNS), without units
UNKNOWN_NAMES = {
    "servo_speed_deg_s": "servo speed",
    "floor_friction": "floor friction",
    "bend_reading": "bend reading",
    "young_modulus_pa": "silicone modulus",
    "added_mass_scale": "added-mass scale",
    "wet_weight_n": "wet weight",
    "floor_contact_time_s": "floor contact time",
    "foot_radius_mm": "foot radius",
    "sand_scale": "sand scale",
}
DISPLAY_NAMES = {**OUTPUT_NAMES, **UNKNOWN_NAMES}


def unknown_name(name: str) -> str:
    """The reader's name of an identification unknown (:data:`UNKNOWN_NAMES`)."""
    return UNKNOWN_NAMES.get(name, name.replace("_", " "))


def gait_tables(tables: dict[str, pd.DataFrame]) -> plt.Figure:
    """The cable states (F, B, O; f, b at half pull) of each action of each gait."""
    fig, axes = plt.subplots(1, len(tables), figsize=(3.2 * len(tables) + 1, 2.6))
    axes = np.atleast_1d(axes)
    half = [plt.matplotlib.colors.to_rgba(COLORS[c], 0.45) for c in ("cable1", "cable2")]
    cmap = plt.matplotlib.colors.ListedColormap(
        ["#dddddd", half[0], COLORS["cable1"], half[1], COLORS["cable2"]]
    )
    for ax, (name, df) in zip(axes, tables.items(), strict=False):
        codes = df.apply(lambda col: col.map(CABLE_CODES)).to_numpy(dtype=float)
        ax.imshow(codes, cmap=cmap, vmin=0, vmax=len(CABLE_CODES) - 1, aspect="auto")
        for i in range(df.shape[0]):
            for j in range(df.shape[1]):
                ax.text(j, i, df.iat[i, j], ha="center", va="center", fontsize=10)
        ax.set_xticks(range(6), [c.split()[1] for c in df.columns])
        ax.set_yticks(range(4), [a.split()[1] for a in df.index])
        ax.set_xlabel("cable (1-3 right leg, 4-6 left leg)")
        ax.set_ylabel("action")
        ax.set_title(name.replace("_", "-") + (" (the paper's)" if name == "straight" else ""))
        ax.grid(False)
    fig.suptitle("Cable states per action: F forward, B back, O original; f, b half pull")
    fig.tight_layout()
    return fig


def com_trajectory(
    runs: dict,
    periods_s: dict[str, float],
    M: pd.DataFrame,
    keys: tuple[str, ...] = ("flat", "sand"),
) -> plt.Figure:
    """CoM height change against forward displacement, one panel per run, over the measured
    cycles only (from ``M``'s ``periodic_from_cycle`` when it has one, else after the first
    cycle): the stand and the start-up from standing are left out."""
    fig, axes = plt.subplots(len(keys), 1, figsize=(7, 5), sharex=False)
    for ax, key in zip(axes, keys, strict=False):
        f = runs[key].frame
        first = int(M.loc[key, "periodic_from_cycle"]) if "periodic_from_cycle" in M else 0
        skip = (
            max(first - 1, 1)
            if walk_metrics.whole_cycles(f.t_s.to_numpy(), runs[key].cycle_s) > 1
            else 0
        )
        f = f[f.t_s >= f.t_s.iloc[0] + skip * runs[key].cycle_s - 1e-9]
        ax.plot(
            (f.x_m - f.x_m.iloc[0]) * 100,
            (f.z_m - f.z_m.iloc[0]) * 100,
            color=COLORS["soft"],
            lw=1.2,
        )
        ax.set_xlabel(f"forward CoM displacement x from cycle {skip + 1} on (cm)")
        ax.set_ylabel("CoM height change z (cm)")
        ax.set_title(
            f"{key}, T = {periods_s[key]} s: {M.loc[key, 'distance_per_cycle_cm']:.2f} cm "
            f"per cycle, {M.loc[key, 'com_fluctuation_cm']:.2f} cm peak-to-peak"
        )
    fig.tight_layout()
    return fig


def velocity(
    runs: dict, cycles: dict[str, int], M: pd.DataFrame, keys: tuple[str, ...] = ("flat", "sand")
) -> plt.Figure:
    """Smoothed horizontal and vertical CoM velocity over time, cycles marked, and the paper's
    mean speed on that floor (:data:`PAPER_MEAN_CM_S`) as a dashed line."""
    fig, axes = plt.subplots(len(keys), 1, figsize=(7, 5), sharex=False)
    for ax, key in zip(axes, keys, strict=False):
        f = runs[key].frame
        v = walk_metrics.smoothed_velocity_m_s(
            f.t_s.to_numpy(), f[["x_m", "y_m", "z_m"]].to_numpy()
        )
        ax.plot(f.t_s, v[:, 0] * 100, color=COLORS["cable1"], label="horizontal (x)")
        ax.plot(f.t_s, v[:, 2] * 100, color=COLORS["cable2"], label="vertical (z)")
        for k in range(int(cycles[key]) + 1):
            ax.axvline(k * runs[key].cycle_s, color="0.7", lw=0.6)
        paper = PAPER_MEAN_CM_S.get(runs[key].config.floor)
        if paper is not None:
            ax.axhline(paper, color="k", ls="--", lw=1, label="paper's mean speed")
            ax.annotate(
                f"paper {paper:g} cm/s",
                (1.0, paper),
                xycoords=("axes fraction", "data"),
                ha="right",
                va="bottom",
                fontsize=7,
            )
        ax.set_xlabel("time since the gait started (s); grey lines: cycles")
        ax.set_ylabel("CoM velocity (cm/s)")
        ax.set_title(
            f"{key}: mean {M.loc[key, 'mean_speed_cm_s']:.2f} cm/s, smoothed max "
            f"{M.loc[key, 'max_speed_cm_s']:.2f} cm/s"
        )
    # one legend below the panels, clear of the curves
    handles, labels = axes[0].get_legend_handles_labels()
    for a in axes[1:]:
        for hd, lb in zip(*a.get_legend_handles_labels(), strict=True):
            if lb not in labels:
                handles, labels = [*handles, hd], [*labels, lb]
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False)
    return fig


def turns_top(runs: dict, M: pd.DataFrame) -> plt.Figure:
    """CoM paths of the straight and turning gaits in the tank, headings as arrows."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    L, W = biped_params.TANK_M[:2]
    ax.add_patch(
        plt.Rectangle((-L / 2 * 100, -W / 2 * 100), L * 100, W * 100, fill=False, color="0.4")
    )
    for key, color in (
        ("flat", COLORS["soft"]),
        ("left", COLORS["cable2"]),
        ("right", COLORS["rigid"]),
    ):
        f = runs[key].frame
        ax.plot(
            f.x_m * 100,
            f.y_m * 100,
            color=color,
            label=f"{key}: {M.loc[key, 'heading_deg_per_cycle']:+.1f} deg/cycle",
        )
        step = max(1, len(f) // 8)
        ax.quiver(
            f.x_m[::step] * 100,
            f.y_m[::step] * 100,
            np.cos(f.yaw_rad[::step]),
            np.sin(f.yaw_rad[::step]),
            color=color,
            scale=25,
            width=0.004,
        )
    ax.set_aspect("equal")
    # zoom on the paths (the tank's outline stays where it falls inside the view)
    xy = np.vstack([runs[k].frame[["x_m", "y_m"]].to_numpy() for k in ("flat", "left", "right")])
    lo, hi = xy.min(axis=0) * 100, xy.max(axis=0) * 100
    pad = max(3.0, 0.15 * float((hi - lo).max()))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.xaxis.set_major_locator(plt.MaxNLocator(6))
    ax.set_xlabel("x (cm), along the tank")
    ax.set_ylabel("y (cm), to the robot's left")
    ax.set_title("CoM paths from above, headings as arrows (zoomed on the paths)")
    # the legend beside the axes, clear of the paths
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    fig.tight_layout()
    return fig


def camera_px_per_m(height_px: int, camera: str = filming.ROBOT_SIDE) -> float:
    """Pixels per metre in a frame ``height_px`` high from ``camera``, in the plane through
    the point it looks at, facing it (pinhole: ``height_px / (2 d tan(fovy / 2))``): for
    :data:`octolib.biped.filming.ROBOT_SIDE` ``d`` is its distance to the robot's centre of
    mass, at any heading; for a camera of the biped's scene (``follow``, ``side``), which
    faces the robot along y, ``d`` is its ``|y|`` offset."""
    if camera == filming.ROBOT_SIDE:
        fovy = np.radians(filming.SIDE_FOVY_DEG)
        return height_px / (2 * filming.SIDE_DISTANCE_M * np.tan(fovy / 2))
    model = build.build_spec()[0].compile()
    cam = model.cam(camera)
    distance_m = abs(float(model.cam_pos[cam.id][1]))
    return height_px / (2 * distance_m * np.tan(np.radians(float(cam.fovy[0])) / 2))


def scale_bar(ax: plt.Axes, px_per_m: float, length_m: float = 0.05, color: str = "white") -> None:
    """A ``length_m`` bar in the lower left of an image axis, labelled in cm."""
    h, w = ax.get_images()[0].get_array().shape[:2]
    x0, y0, n = 0.05 * w, 0.92 * h, length_m * px_per_m
    ax.plot([x0, x0 + n], [y0, y0], color=color, lw=3, solid_capstyle="butt")
    ax.text(
        x0 + n / 2,
        y0 - 0.03 * h,
        f"{100 * length_m:g} cm",
        color=color,
        ha="center",
        va="bottom",
        fontsize=8,
    )


def action_label(table: pd.DataFrame, action: int) -> str:
    """``action`` (0-based) of a gait ``table`` as the reader's words: its number and each
    leg's cable states (cables 1-3, 4-6), e.g. "action 2: leg 1 FOO, leg 2 OBB"."""
    row = "".join(table.iloc[action % len(table)].astype(str))
    return f"action {action % len(table) + 1}: leg 1 {row[:3]}, leg 2 {row[3:]}"


def frame_strip(
    images: list[np.ndarray],
    times_s: list[float],
    t0_s: float,
    period_s: float,
    name: str,
    px_per_m: float | None = None,
    table: pd.DataFrame | None = None,
    cycle: str = "one gait cycle",
    headings_deg: list[float] | None = None,
) -> plt.Figure:
    """Rendered side-view frames of one gait cycle (one row up to four frames, else two),
    each titled with its time into the cycle and the action then commanded; with the gait's
    ``table`` (:func:`octolib.biped.gait.gait`) the action is named by its legs' F/B/O
    states (:func:`action_label`). With ``px_per_m`` (:func:`camera_px_per_m`) each frame
    gets a 5 cm scale bar, true in the robot's plane. ``cycle`` says in the title which
    cycle the frames show (e.g. "cycle 7 of 9, in the periodic regime"). ``headings_deg``
    (the platform's yaw at each frame, 0 along the walking line) goes under each frame's
    title; the :data:`octolib.biped.filming.ROBOT_SIDE` camera turns with it, so each frame
    is side-on at any heading."""
    n = len(images)
    ncol = n if n <= 4 else int(np.ceil(n / 2))
    nrow = int(np.ceil(n / ncol))
    h, w = images[0].shape[:2]
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(3.3 * ncol, 3.3 * h / w * nrow + 0.9), squeeze=False
    )
    for ax in axes.ravel():
        ax.axis("off")
    headings = list(headings_deg) if headings_deg is not None else [None] * n
    for ax, img, t, yaw in zip(axes.ravel(), images, times_s, headings, strict=False):
        ax.imshow(img)
        act = int((t - t0_s + 1e-9) // period_s)
        what = action_label(table, act) if table is not None else f"action {act + 1}"
        turned = "" if yaw is None else f", heading {(yaw + 180) % 360 - 180:+.0f}°"
        ax.set_title(f"{t - t0_s:.2f} s into the cycle{turned}\n{what}", fontsize=9)
        if px_per_m:
            scale_bar(ax, px_per_m)
    n_act = len(table) if table is not None else 4
    fig.suptitle(
        f"Straight walk on the {name} floor, side camera: {cycle} "
        f"({n_act} actions of T = {period_s} s)"
        + ("\nF bends a leg forward, B backward, O original pose" if table is not None else "")
        + (
            "; heading: the platform's yaw off the walking line (the camera turns with it)"
            if headings_deg is not None
            else ""
        )
    )
    fig.tight_layout()
    return fig


def identification(ident) -> plt.Figure:
    """Left: Morris mu* (bars, 95 % bootstrap half-width) of each unknown on each flat output,
    scaled by the output's largest mu*. Then one panel per fitted unknown: the calibration
    grid's flat speed, the paper's 7.78 cm/s, the value the fit finds (with its unit) and the
    value the headline twin walks at (``UNKNOWNS[name].default``): the two differ.
    ``ident``: :class:`octolib.biped.identify.Identification`."""
    from octolib.biped import identify

    n = 1 + len(ident.fitted)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8))
    ax = axes[0]
    idx = ident.indices
    outs = list(dict.fromkeys(idx["output"]))
    names = list(dict.fromkeys(idx["unknown"]))
    w = 0.8 / len(outs)
    for k, out in enumerate(outs):
        g = idx[idx.output == out].set_index("unknown").loc[names]
        scale = max(g["mu_star"].max(), 1e-12)
        ax.bar(
            np.arange(len(names)) + (k - (len(outs) - 1) / 2) * w,
            g["mu_star"] / scale,
            w,
            yerr=g["mu_star_conf"] / scale,
            capsize=2,
            label=OUTPUT_NAMES.get(out, out.replace("_", " ")),
        )
    ax.set_xticks(
        range(len(names)),
        [unknown_name(n_) for n_ in names],
        fontsize=7,
        rotation=30,
        ha="right",
        rotation_mode="anchor",
    )
    ax.set(ylabel="mu* / largest mu* of that output", title="Morris screening, flat walk")
    ax.legend(fontsize=7)
    for ax2, (name, value) in zip(axes[1:], ident.fitted.items(), strict=False):
        u = identify.UNKNOWNS[name]
        ax2.plot(
            ident.grids[name],
            ident.grid_runs[name]["mean_speed_cm_s"],
            "o-",
            color=COLORS["soft"],
            label="twin",
        )
        ax2.axhline(ident.target_cm_s, color="k", ls="--", lw=1, label="paper 7.78 cm/s")
        unit = {"x": "x the twin's value"}.get(u.unit, u.unit)
        short = {"x": "x"}.get(u.unit, u.unit)
        ax2.axvline(
            value,
            color=COLORS["rigid"],
            lw=1,
            label=f"fit to 7.78 cm/s: {value:.3g} {short}".rstrip(),
        )
        ax2.axvline(
            u.default,
            color="0.4",
            lw=1,
            ls=":",
            label=f"headline twin: {u.default:.3g} {short}".rstrip(),
        )
        if u.log:
            ax2.set_xscale("log")
        ax2.set(
            xlabel=unknown_name(name) + (f" ({unit})" if unit else ""),
            ylabel="flat mean speed (cm/s)",
            title=f"Calibration: {unknown_name(name)}",
        )
        ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def speed_frequency(
    summary: pd.DataFrame, trials: pd.DataFrame, fits: dict, trends: dict
) -> plt.Figure:
    """Notebook 05's counterpart of Fig. 14. Left: every trial's mean speed against the
    motion frequency f = 1/T, each period's mean and sample deviation after the outlier rule
    (``summary``, :func:`octolib.biped.speed_trials.summarize`), Spearman's rho (``trends``,
    floor -> :class:`octolib.biped.speed_trials.Trend`) and the two least-squares lines
    (``fits``, floor -> (through the origin, with intercept) :class:`LineFit`). Right: each
    trial's distance per cycle against the period, with the kept trials' mean. Where both
    floors share a period, sand's points are drawn :data:`SAND_DODGE_HZ` to the right (open
    markers) so flat's mean stays visible."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 5.0))
    for floor, color in (("flat", COLORS["soft"]), ("sand", COLORS["rigid"])):
        g, t = summary[summary.floor == floor], trials[trials.floor == floor]
        if g.empty:
            continue
        tr = trends.get(floor)  # none where the floor was walked at fewer than 3 periods
        dodge = SAND_DODGE_HZ if floor == "sand" else 0.0
        ax.scatter(1 / t.period_s + dodge, t.mean_speed_cm_s, s=8, color=color, alpha=0.35)
        ax.errorbar(
            g.frequency_hz + dodge,
            g.mean_speed_cm_s,
            yerr=g.std_speed_cm_s,
            fmt="o",
            color=color,
            mfc="none" if dodge else color,
            capsize=3,
            zorder=3 if dodge else 4,
            label=f"{floor}: mean ± sd"
            + (f"; Spearman ρ = {tr.rho:+.2f} (p = {tr.p:.2g})" if tr else ""),
        )
        ax2.scatter(t.period_s, t.distance_per_cycle_cm, s=8, color=color, alpha=0.35)
        ax2.plot(g.period_s, g.mean_distance_per_cycle_cm, "o-", color=color, label=floor)
        if floor not in fits:
            continue
        f0, f1 = fits[floor]
        ff = np.linspace(0, g.frequency_hz.max() * 1.05, 50)
        ax.plot(ff, f0.slope * ff, color=color, lw=1, label=f"{floor}: through 0, R² = {f0.r2:.2f}")
        ax.plot(
            ff,
            f1.slope * ff + f1.intercept,
            color=color,
            lw=1,
            ls="--",
            label=f"{floor}: with intercept, R² = {f1.r2:.2f}",
        )
    ax.set(
        xlabel=f"motion frequency f = 1/T (Hz); sand drawn {SAND_DODGE_HZ:g} Hz right",
        ylabel="mean walking speed (cm/s)",
        title="Speed against frequency",
    )
    ax2.set(
        xlabel="motion period T (s)",
        ylabel="distance per cycle (cm)",
        title="Distance per cycle (4 T) against period",
    )
    # legends below their panels, clear of the data whatever the speeds
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax2.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.tight_layout()
    return fig


def stance_stiffness(table: pd.DataFrame, paper_wet_weight_n: float) -> plt.Figure:
    """The stance against the wet weight (:func:`octolib.biped.stance.stiffness_table`): left,
    the pitch stiffness on two feet (bending legs, frozen legs, the rigid-body formula; above
    zero the stance pulls itself upright); right, the rigid robot's lean on one leg against
    the lean at which its lifted foot lands."""
    t = table.sort_values("wet_weight_n")
    w = t["wet_weight_n"]
    fig, (ax, ax1) = plt.subplots(1, 2, figsize=(10.5, 4.0))
    for a in (ax, ax1):
        a.axvline(paper_wet_weight_n, color=COLORS["paper"], ls=":", lw=1)
        a.annotate(
            f"paper's budget {paper_wet_weight_n:.2f} N",
            (paper_wet_weight_n, 0.98),
            xycoords=("data", "axes fraction"),
            ha="right",
            va="top",
            rotation=90,
            fontsize=8,
            color=COLORS["paper"],
        )
        a.set_xlabel("wet weight (N)")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.plot(w, t["rigid_estimate_n_m_rad"] * 1e3, "--", color="0.4", label="rigid-body formula")
    ax.plot(
        w,
        t["rigid_legs_n_m_rad"] * 1e3,
        "s",
        mfc="none",
        color=COLORS["rigid"],
        label="hold test, frozen legs",
    )
    ax.plot(
        w,
        t["stiffness_n_m_rad"] * 1e3,
        "o-",
        color=COLORS["soft"],
        label="hold test, bending legs (the twin)",
    )
    ax.set_ylabel("pitch stiffness on two feet (mN m/rad)")
    ax.set_title("Does the stance pull itself upright? (> 0: yes)")
    ax.legend(fontsize=8)
    lean = t["one_leg_lean_deg"].to_numpy(float)
    shown = np.isfinite(lean) & (lean < 90)
    ax1.plot(w[shown], lean[shown], "o-", color=COLORS["rigid"], label="rigid lean on one leg")
    ax1.plot(w, t["one_leg_touchdown_deg"], "--", color="0.4", label="lifted foot lands")
    if (~shown).any():
        ax1.plot(
            w[~shown],
            np.full((~shown).sum(), 90.0),
            "^",
            color=COLORS["rigid"],
            label="no upright equilibrium (> 90 deg)",
        )
    ax1.set_ylim(0, 95)
    ax1.set_ylabel("roll (deg)")
    ax1.set_title("Can the swing foot leave the floor? (lean below the line: yes)")
    ax1.legend(fontsize=8, loc="center left")
    fig.tight_layout()
    return fig


# Each figure's caption, written for it (the site shows it, savefig stores it in the PNG):
# what the figure shows and how to read it; the numbers stay in the figure and the claims.
CAPTIONS: dict[str, str] = {
    "04_stance_stiffness": "Does the standing twin pull itself upright? Its pitch stiffness "
    "against the wet weight (above zero it restores), and whether a swing foot can leave "
    "the floor.",
    "04_gait_table": "The gaits as the paper tabulates them: each action's cable states "
    "(F forward, B back, O original; f, b half pull).",
    "04_velocity": "The centre of mass's smoothed velocity over the walk on the flat floor "
    "and on sand, horizontal and vertical, with each walk's mean speed.",
    "04_com_trajectory": "The centre of mass's height change over the walk on the flat floor "
    "and on sand: its advance per cycle and its peak-to-peak swing.",
    "04_turns_top": "Turning gaits seen from above: the centre of mass's paths, headings "
    "as arrows.",
    "04_frames_flat": "Frames of the straight walk on the flat floor from the side camera, "
    "one per action of a cycle (F, B, O: each leg's bend).",
    "04_frames_sand": "Frames of the straight walk on sand from the side camera, one per "
    "action of a cycle (F, B, O: each leg's bend).",
    "04_identification": "Which unknowns matter: Morris screening of the flat walk's speed, "
    "and the calibrations of the wet weight and the servo speed.",
    "05_speed_frequency": "The speed trials: every trial's speed against the motion "
    "frequency with each period's mean and deviation after the 3-sigma rule, and the "
    "distance per cycle against the period.",
    "05_walk_explorer": "The explorer's static frame: one walk at a chosen period, its speed "
    "and its path from above.",
}
