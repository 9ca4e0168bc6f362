"""The arm notebooks' "paper vs this run" rows of notebooks 01 (calibration) and 02 (data
model); notebook 03's are in :mod:`octolib.arm.posture_claims`.

Each function takes what its notebook computed and returns :class:`octolib.core.report.Row`
objects; the notebook writes them with ``Claims(...).extend(rows).write()``. Kinds
(:data:`octolib.core.report.KINDS`): the servo equations at their own end points are
``check``; inputs, defaults and fitted values read back (the 7 x 64 architecture, the 85/15
split, the 25 deg bend the cable compliance is fitted to, the success threshold) are
``by-construction``; results of this run that could have come out either way are
``measured``.

Each verdict is a small function of numbers (``pull_at_end``, ``mirrors``, ``saturates``...),
tested on its own in ``tests/test_arm_claims.py``; the rows beside them hold the prose.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core.report import Row, row

BEND_TOL_DEG = 5.0  # a bend direction within 5 deg of the paper's angle holds
MARKER_TARGET_MM = 1.0  # mean 3-D marker error target of the stereo chain
SATURATION_TOL = 1.10  # 7x64 within 10 % of the sweep's best test RMSE holds


# ---- verdicts: one small function per row that can hold or not, the prose in the rows -------
def pull_at_end(pull_mm: float, expected_mm: float) -> bool:
    """Eqs. 1-3 at an end point: the pull (mm) within 0.05 mm of ``expected_mm``."""
    return bool(abs(pull_mm - expected_mm) < 0.05)


def decreasing(values: np.ndarray) -> bool:
    """Every step of ``values`` strictly negative."""
    return bool(np.all(np.diff(values) < 0))


def spans_0_180(theta_deg: np.ndarray) -> bool:
    """The turntable angle covers 0-180 deg (its ends, to rounding)."""
    return bool(np.isclose(theta_deg.min(), 0) and np.isclose(theta_deg.max(), 180))


def directions_120_apart(gaps_deg: list[float]) -> bool:
    """Every pairwise gap between bend directions within :data:`BEND_TOL_DEG` of 120 deg."""
    return bool(all(abs(x - 120) < BEND_TOL_DEG for x in gaps_deg))


def mirror_angle_deg(azimuth_a_deg: float, azimuth_b_deg: float) -> float:
    """Angle between two bend azimuths (deg), 0-180."""
    d = abs((azimuth_a_deg - azimuth_b_deg) % 360.0)
    return min(d, 360.0 - d)


def mirrors(mirror_deg: float, bend_a_deg: float, bend_b_deg: float) -> bool:
    """Fig. 12: the two bends 180 deg apart (within :data:`BEND_TOL_DEG`) and of about the
    same size (within 15 % of the first)."""
    return bool(
        abs(mirror_deg - 180) < BEND_TOL_DEG and abs(bend_b_deg - bend_a_deg) < 0.15 * bend_a_deg
    )


def bends_about_25(bend_deg: float) -> bool:
    """The fitted bend within 3 deg of the paper's 25 deg."""
    return bool(abs(bend_deg - 25) < 3)


def dense_at_ends(tip_step_mm: np.ndarray) -> tuple[float, float, bool]:
    """Mean step (mm) of the two end steps and of the two middle steps of a primitive, and
    whether the ends are the denser (smaller steps)."""
    ends = (tip_step_mm[0] + tip_step_mm[-1]) / 2
    middle = tip_step_mm[len(tip_step_mm) // 2 - 1 : len(tip_step_mm) // 2 + 1].mean()
    return ends, middle, bool(ends < middle)


def is_paper_split(n_test: int, n: int) -> bool:
    """The test share within 1 point of the paper's 15 %."""
    return bool(abs(n_test / n - 0.15) < 0.01)


def saturates(ref_rmse_mm: float, best_rmse_mm: float) -> bool:
    """7x64 within :data:`SATURATION_TOL` of the sweep's best test RMSE."""
    return bool(ref_rmse_mm <= SATURATION_TOL * best_rmse_mm)


# ---- notebook 01 ----------------------------------------------------------------------------
def servo(
    x_ms: np.ndarray,
    pull_mm: np.ndarray,
    theta_deg: np.ndarray,
    pull_at_max_mm: float,
    pull_at_min_mm: float,
    max_dev_mm: float,
) -> list[Row]:
    """Eqs. 1-3 (Fig. 2): the end points and shape of the pulse -> pull curve (``check``)."""
    steps = np.diff(pull_mm)
    return [
        row(
            "cable pull at x = 2.5 ms",
            0,
            pull_at_max_mm,
            "mm",
            kind="check",
            holds=pull_at_end(pull_at_max_mm, 0.0),
            note="eqs. 1-3 at their own end point",
        ),
        row(
            "cable pull at x = 0.5 ms",
            32,
            pull_at_min_mm,
            "mm",
            kind="check",
            holds=pull_at_end(pull_at_min_mm, 32.0),
            note="eqs. 1-3 at their own end point",
        ),
        row(
            "pull decreases monotonically from 0.5 to 2.5 ms",
            "monotonic",
            f"largest step {steps.max():.3g} mm",
            "",
            kind="check",
            holds=decreasing(pull_mm),
            note=f"{len(x_ms)} samples of eqs. 1-3",
        ),
        row(
            "turntable angle range over 0.5-2.5 ms",
            "0-180",
            f"{theta_deg.min():.1f}-{theta_deg.max():.1f}",
            "deg",
            kind="check",
            holds=spans_0_180(theta_deg),
        ),
        row(
            "largest deviation of eqs. 1-3 from a linear pulse-pull map",
            "n/a (not stated)",
            max_dev_mm,
            "mm",
            kind="check",
            note="why the workbook uses eqs. 1-3, not a line",
        ),
    ]


def arm_bending(
    gaps_deg: dict[str, float],
    one_bend_deg: float,
    one_azimuth_deg: float,
    two_three_bend_deg: float,
    two_three_azimuth_deg: float,
    media: pd.DataFrame,
) -> list[Row]:
    """Bend directions, the Fig. 12 mirror, the fitted 25 deg bend and air vs water.

    ``media``: rows ``medium, x1_ms, rise_time_s, settle_time_s, tip_bend_deg``; the full pull
    is the smallest ``x1_ms``."""
    g = list(gaps_deg.values())
    mirror = mirror_angle_deg(one_azimuth_deg, two_three_azimuth_deg)
    full = media[media.x1_ms == media.x1_ms.min()].set_index("medium")
    more = media.pivot(index="x1_ms", columns="medium", values="tip_bend_deg")
    w, a = full.loc["water"], full.loc["air"]
    return [
        row(
            "single-cable bending directions are 120 deg apart (stereo-measured tip)",
            120,
            "/".join(f"{x:.1f}" for x in g),
            "deg",
            kind="measured",
            holds=directions_120_apart(g),
            note=f"pairwise gaps 1-2/2-3/3-1 at full pull; within {BEND_TOL_DEG:g} deg holds",
        ),
        row(
            "pulling cables 2 and 3 together bends like cable 1, 180 deg away (Fig. 12)",
            180,
            mirror,
            "deg",
            kind="measured",
            holds=mirrors(mirror, one_bend_deg, two_three_bend_deg),
            note=f"bend {one_bend_deg:.1f} deg (cable 1) vs {two_three_bend_deg:.1f} deg "
            "(cables 2+3)",
        ),
        row(
            "one cable pulled 32 mm bends the arm by about 25 deg",
            25,
            one_bend_deg,
            "deg",
            kind="by-construction",
            holds=bends_about_25(one_bend_deg),
            note="the cable compliance is fitted to this figure (the paper measured it on a leg)",
        ),
        row(
            "under water the arm takes longer to complete the bend (rise time, full pull)",
            "longer",
            f"{w.rise_time_s:.3f} vs {a.rise_time_s:.3f}",
            "s water vs air",
            kind="measured",
            holds=bool(w.rise_time_s > a.rise_time_s),
            note=f"settling times {w.settle_time_s:.3f} vs {a.settle_time_s:.3f} s "
            "(air rings, water damps)",
        ),
        row(
            "under water the static bend is larger at the same pulses",
            "larger",
            f"{w.tip_bend_deg:.2f} vs {a.tip_bend_deg:.2f}",
            "deg water vs air",
            kind="measured",
            holds=bool((more["water"] > more["air"]).all()),
            note=f"{len(more)} pull levels of cable 1; buoyancy offsets gravity",
        ),
    ]


def stereo_chain(
    rms_stereo_px: float,
    n_views: int,
    image_size: tuple[int, int],
    calib_err: dict,
    true_baseline_mm: float,
    marker_err_mm: np.ndarray,
    n_poses: int,
    drops: pd.DataFrame,
    primitive_tip_mm: np.ndarray,
) -> list[Row]:
    """Calibration errors against the rig's truth, the marker error and the dataset.

    ``marker_err_mm`` ``(n_kept, 5)``: |measured - true| per marker of the kept poses;
    ``primitive_tip_mm`` ``(k, 3)``: the tip marker along the cable 1 primitive, by pull."""
    mean, worst = float(marker_err_mm.mean()), float(marker_err_mm.max())
    step = np.linalg.norm(np.diff(primitive_tip_mm, axis=0), axis=1)
    ends, middle, dense = dense_at_ends(step)
    w, h = image_size
    return [
        row(
            "stereo RMS reprojection error",
            "not stated",
            rms_stereo_px,
            "px",
            kind="measured",
            note=f"{n_views} views, {w}x{h}, 2 grey levels noise",
        ),
        row(
            "recovered focal length error vs truth",
            "not stated",
            calib_err["focal_max_rel_err_pct"],
            "%",
            kind="measured",
            note=(
                f"{calib_err['focal_max_abs_err_px']:.2f} px of {calib_err['focal_true_px']:.1f} px"
            ),
        ),
        row(
            "recovered baseline error vs truth",
            "not stated",
            calib_err["baseline_err_mm"],
            "mm",
            kind="measured",
            note=f"{calib_err['baseline_mm']:.3f} mm measured, {true_baseline_mm:.0f} mm true",
        ),
        row(
            "mean 3-D marker error vs ground truth (kept poses)",
            "not stated (target < 1)",
            mean,
            "mm",
            kind="measured",
            holds=bool(mean < MARKER_TARGET_MM),
            note=f"max {worst:.2f} mm over {len(marker_err_mm)} poses x 5 markers",
        ),
        row(
            "dataset poses kept after screening",
            "not stated",
            f"{len(marker_err_mm)} of {n_poses}",
            "poses",
            kind="measured",
            note="; ".join(f"{r}: {n}" for r, n in zip(drops.reason, drops.poses, strict=False)),
        ),
        row(
            "equal pulse steps give data dense at both ends, sparse in the middle",
            "dense-sparse-dense",
            f"end step {ends:.2f}, middle step {middle:.2f}",
            "mm",
            kind="measured",
            holds=dense,
            note="tip-marker step along the cable 1 primitive (stereo-measured)",
        ),
    ]


# ---- notebook 02 ----------------------------------------------------------------------------
def data_model(
    config, default_config, n_train: int, n_test: int, table: pd.DataFrame, arch: pd.DataFrame
) -> list[Row]:
    """The network against the paper's (by construction), its errors and the PCC baseline
    (measured), the architecture sweep (measured). ``table``: rows of
    :func:`octolib.arm.models.compare`; ``arch``:
    :func:`~octolib.arm.forward_model.architecture_sweep`."""

    def pick(m, a):
        return table[(table.model == m) & (table.against == a)].iloc[0]

    mlp_m, mlp_t, pcc_m = (
        pick("MLP 7x64", "measured"),
        pick("MLP 7x64", "true"),
        pick("PCC", "measured"),
    )
    meas = table[table.model == "stereo measurement itself"].iloc[0]
    best = arch.sort_values("test_rmse_mm").iloc[0]
    ref = arch[(arch.depth == 7) & (arch.width == 64)]
    n = n_train + n_test
    rows = [
        row(
            "network architecture",
            "3 -> 7x64 tanh -> 15",
            f"3 -> {config.depth}x{config.width} tanh -> 15",
            kind="by-construction",
            holds=bool(config.depth == 7 and config.width == 64),
            note=f"the default of MLPConfig ({default_config.depth}x{default_config.width})",
        ),
        row(
            "train/test split",
            "85/15 random",
            f"{n_train}/{n_test} random",
            "poses",
            kind="by-construction",
            holds=is_paper_split(n_test, n),
            note=f"test_fraction = {config.test_fraction} of MLPConfig",
        ),
        row(
            "MLP models the arm accurately: test tip error (mean, vs measured)",
            "accurate (no number given)",
            mlp_m.tip_mean_mm,
            "mm",
            kind="measured",
            note=f"test RMSE {mlp_m.rmse_mm:.2f} mm, R^2 {mlp_m.r2:.4f}, p95 tip "
            f"{mlp_m.tip_p95_mm:.2f} mm",
        ),
        row(
            "MLP test accuracy (all markers within 2 mm)",
            "not defined in the paper",
            100 * mlp_m.accuracy,
            "%",
            kind="measured",
            note="our definition of accuracy",
        ),
        row(
            "MLP test RMSE against the twin's true markers",
            "n/a",
            mlp_t.rmse_mm,
            "mm",
            kind="measured",
            note=f"the stereo measurement itself is off by {meas.rmse_mm:.2f} mm RMSE",
        ),
        row(
            "MLP error lower than the analytic PCC model's (test RMSE)",
            "MLP better (qualitative)",
            f"MLP {mlp_m.rmse_mm:.2f} vs PCC {pcc_m.rmse_mm:.2f}",
            "mm",
            kind="measured",
            holds=bool(mlp_m.rmse_mm < pcc_m.rmse_mm),
        ),
    ]
    rows.append(_saturation_row(ref, best))
    return rows


def _saturation_row(ref: pd.DataFrame, best: pd.Series) -> Row:
    """Whether accuracy saturates at 7 x 64: ``ref`` the sweep's 7 x 64 row (empty when the
    profile's sweep lacks it), ``best`` its best row."""
    if len(ref):
        ref_rmse = float(ref["test_rmse_mm"].iloc[0])
        return row(
            "accuracy saturates at about 7 layers x 64 units",
            "7x64 at the bottleneck",
            f"best {int(best.depth)}x{int(best.width)} {best.test_rmse_mm:.2f} mm; "
            f"7x64 {ref_rmse:.2f} mm",
            "mm RMSE",
            kind="measured",
            holds=saturates(ref_rmse, best.test_rmse_mm),
            note="holds if 7x64 is within 10 % of the sweep's best test RMSE",
        )
    return row(
        "accuracy saturates at about 7 layers x 64 units",
        "7x64 at the bottleneck",
        "7x64 not in this profile's sweep",
        "",
        kind="measured",
        note="the sweep grid lacks depth 7 or width 64",
    )
