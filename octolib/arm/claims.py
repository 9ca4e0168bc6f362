"""The arm notebooks' "paper vs this run" rows (01 calibration, 02 data model, 03 posture).

Each function takes what its notebook computed and returns :class:`octolib.core.report.Row`
objects; the notebook writes them with ``Claims(...).extend(rows).write()``. Kinds
(:data:`octolib.core.report.KINDS`): the servo equations at their own end points are
``check``; inputs, defaults and fitted values read back (the 7 x 64 architecture, the 85/15
split, the 25 deg bend the cable compliance is fitted to, the success threshold) are
``by-construction``; results of this run that could have come out either way are
``measured``; the DQN success rate against the paper's 71 % is ``not-comparable``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.core.report import Row, row

PAPER_DQN_SUCCESS = 0.71
BEND_TOL_DEG = 5.0  # a bend direction within 5 deg of the paper's angle holds
MARKER_TARGET_MM = 1.0  # mean 3-D marker error target of the stereo chain
SATURATION_TOL = 1.10  # 7x64 within 10 % of the sweep's best test RMSE holds
GREEDY_SOLVES = 0.90  # "one-step search solves the task": >= 90 % success
REACHABLE_TOL_MM = 1e-3  # the inverse's median error above this: targets not hit exactly
CEILING_TOL = 0.01  # greedy within 1 point of the lattice oracle: it sits on the ceiling
HEADROOM_MIN = 0.05  # a variant has headroom when the oracle beats greedy by 5 points or more
NOT_COMPARABLE_71 = (
    "the paper's 71 % is a success rate during training, at a threshold, "
    "action step, state and reward given only in its Supplementary Tables "
    "S2-S3, which the text does not include; our task (measured targets, "
    "our threshold and actions) is a different one"
)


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
            holds=bool(abs(pull_at_max_mm) < 0.05),
            note="eqs. 1-3 at their own end point",
        ),
        row(
            "cable pull at x = 0.5 ms",
            32,
            pull_at_min_mm,
            "mm",
            kind="check",
            holds=bool(abs(pull_at_min_mm - 32) < 0.05),
            note="eqs. 1-3 at their own end point",
        ),
        row(
            "pull decreases monotonically from 0.5 to 2.5 ms",
            "monotonic",
            f"largest step {steps.max():.3g} mm",
            "",
            kind="check",
            holds=bool(np.all(steps < 0)),
            note=f"{len(x_ms)} samples of eqs. 1-3",
        ),
        row(
            "turntable angle range over 0.5-2.5 ms",
            "0-180",
            f"{theta_deg.min():.1f}-{theta_deg.max():.1f}",
            "deg",
            kind="check",
            holds=bool(np.isclose(theta_deg.min(), 0) and np.isclose(theta_deg.max(), 180)),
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
    mirror = abs((one_azimuth_deg - two_three_azimuth_deg) % 360.0)
    mirror = min(mirror, 360.0 - mirror)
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
            holds=bool(all(abs(x - 120) < BEND_TOL_DEG for x in g)),
            note=f"pairwise gaps 1-2/2-3/3-1 at full pull; within {BEND_TOL_DEG:g} deg holds",
        ),
        row(
            "pulling cables 2 and 3 together bends like cable 1, 180 deg away (Fig. 12)",
            180,
            mirror,
            "deg",
            kind="measured",
            holds=bool(
                abs(mirror - 180) < BEND_TOL_DEG
                and abs(two_three_bend_deg - one_bend_deg) < 0.15 * one_bend_deg
            ),
            note=f"bend {one_bend_deg:.1f} deg (cable 1) vs {two_three_bend_deg:.1f} deg "
            "(cables 2+3)",
        ),
        row(
            "one cable pulled 32 mm bends the arm by about 25 deg",
            25,
            one_bend_deg,
            "deg",
            kind="by-construction",
            holds=bool(abs(one_bend_deg - 25) < 3),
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
    ends, middle = (step[0] + step[-1]) / 2, step[len(step) // 2 - 1 : len(step) // 2 + 1].mean()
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
            holds=bool(ends < middle),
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
            holds=bool(abs(n_test / n - 0.15) < 0.01),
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
    if len(ref):
        ref_rmse = float(ref["test_rmse_mm"].iloc[0])
        rows.append(
            row(
                "accuracy saturates at about 7 layers x 64 units",
                "7x64 at the bottleneck",
                f"best {int(best.depth)}x{int(best.width)} {best.test_rmse_mm:.2f} mm; "
                f"7x64 {ref_rmse:.2f} mm",
                "mm RMSE",
                kind="measured",
                holds=bool(ref_rmse <= SATURATION_TOL * best.test_rmse_mm),
                note="holds if 7x64 is within 10 % of the sweep's best test RMSE",
            )
        )
    else:
        rows.append(
            row(
                "accuracy saturates at about 7 layers x 64 units",
                "7x64 at the bottleneck",
                "7x64 not in this profile's sweep",
                "",
                kind="measured",
                note="the sweep grid lacks depth 7 or width 64",
            )
        )
    return rows


# ---- notebook 03 ----------------------------------------------------------------------------
def posture(
    model_summary: pd.DataFrame,
    twin_summary: pd.DataFrame,
    twin_model_summary: pd.DataFrame,
    variants: dict[str, pd.DataFrame],
    headroom: "Headroom | None",
    training_rate: float,
    success_mm: float,
    k_rms: float,
    stereo_rms_mm: float,
    max_steps: int,
) -> list[Row]:
    """Rows of notebook 03. Summaries are :func:`octolib.arm.posture_episodes.summary` tables
    (index: controller, with the ``oracle`` ceiling beside the controllers).
    ``model_summary``: all episodes on the model; ``twin_summary``: the closed loop on the twin
    (:func:`octolib.arm.posture_episodes.twin_summary`, with Wilson intervals);
    ``twin_model_summary``: the same episodes on the model; ``variants``: name -> summary of
    a harder variant on the model (the DQN trained on the main task); ``headroom``: the
    variant with headroom above greedy and its own DQN seeds (:class:`Headroom`)."""
    s = model_summary
    n = int(s["episodes"].iloc[0])
    baselines = s.drop(index=["DQN", "oracle"], errors="ignore")
    best = baselines["success_rate"].idxmax()
    rows = [
        row(
            "success threshold",
            "not given (Tables S2-S3)",
            f"{k_rms:g} x {stereo_rms_mm:.3f} = {success_mm:.3f}",
            "mm",
            kind="by-construction",
            note="k times the stereo chain's RMS 3-D marker error (mean marker distance)",
        ),
        row(
            "greedy one-step search on the model solves the task (>= 90 % of targets)",
            "no baseline in the paper",
            100 * float(s.loc["greedy", "success_rate"]),
            "%",
            kind="measured",
            holds=bool(s.loc["greedy", "success_rate"] >= GREEDY_SOLVES),
            note=f"{n} stereo-measured targets, at most {max_steps} steps of 1 mm; "
            f"median final error {s.loc['greedy', 'median_final_error_mm']:.2f} mm",
        ),
        row(
            "least-squares inverse leaves a non-zero error (targets not hit by construction)",
            "n/a",
            s.loc["inverse", "median_final_error_mm"],
            "mm median",
            kind="measured",
            holds=bool(s.loc["inverse", "median_final_error_mm"] > REACHABLE_TOL_MM),
            note=f"success {100 * s.loc['inverse', 'success_rate']:.0f} %, one shot, "
            f"{s.loc['inverse', 'median_ms_per_target']:.1f} ms per target",
        ),
    ]
    if "oracle" in s.index:
        rows.append(_at_ceiling("the task", s, n))
        rows += [_at_ceiling(name, v, int(v["episodes"].iloc[0])) for name, v in variants.items()]
    if "DQN" in s.index:
        dqn = float(s.loc["DQN", "success_rate"])
        rows += [
            row(
                "DQN succeeds at least as often as the best baseline (model)",
                "n/a (no baseline in the paper)",
                f"DQN {100 * dqn:.0f} vs {best} {100 * baselines.loc[best, 'success_rate']:.0f}",
                "%",
                kind="measured",
                holds=bool(dqn >= baselines.loc[best, "success_rate"]),
                note=f"median final error DQN {s.loc['DQN', 'median_final_error_mm']:.2f} mm, "
                f"{best} {baselines.loc[best, 'median_final_error_mm']:.2f} mm",
            ),
            row(
                "DQN success rate in simulation",
                100 * PAPER_DQN_SUCCESS,
                100 * dqn,
                "%",
                kind="not-comparable",
                note=NOT_COMPARABLE_71,
            ),
            row(
                "rolling training success at the end of training",
                100 * PAPER_DQN_SUCCESS,
                100 * training_rate,
                "%",
                kind="not-comparable",
                note="a training-time rate like the paper's, but at our threshold, actions "
                "and reward; the paper's are in Supplementary Tables S2-S3, not in its "
                "text, and its training targets are its own",
            ),
        ]
        for name, v in variants.items():
            rows.append(
                row(
                    f"DQN beats greedy search: {name}",
                    "n/a",
                    f"DQN {100 * v.loc['DQN', 'success_rate']:.0f} vs greedy "
                    f"{100 * v.loc['greedy', 'success_rate']:.0f}",
                    "%",
                    kind="measured",
                    holds=bool(v.loc["DQN", "success_rate"] > v.loc["greedy", "success_rate"]),
                    note=f"inverse {100 * v.loc['inverse', 'success_rate']:.0f} %"
                    + _oracle_note(v)
                    + f"; {int(v['episodes'].iloc[0])} episodes",
                )
            )
    if headroom is not None:
        rows += _headroom_rows(headroom)
    rows += _twin_rows(twin_summary, twin_model_summary)
    return rows


@dataclass(frozen=True)
class Headroom:
    """The variant with headroom above greedy: its ``name``, its summary (controllers, the
    ``oracle`` and one ``DQN seed <s>`` row per seed trained on it), why it has headroom
    (``why``) and the share of greedy episodes that stopped at a local minimum (``stuck``)."""

    name: str
    summary: pd.DataFrame
    why: str
    stuck: float

    def seeds(self) -> pd.Series:
        """Success rate of each DQN seed."""
        rates = self.summary["success_rate"]
        return rates[[c for c in rates.index if str(c).startswith("DQN seed")]]


def _span(rates: pd.Series) -> str:
    """``lo-hi`` of a few rates in %, one number when they agree."""
    lo, hi = f"{100 * rates.min():.0f}", f"{100 * rates.max():.0f}"
    return lo if lo == hi else f"{lo}-{hi}"


def _oracle_note(v: pd.DataFrame) -> str:
    return (
        f"; lattice-oracle ceiling {100 * v.loc['oracle', 'success_rate']:.0f} %"
        if ("oracle" in v.index)
        else ""
    )


def _at_ceiling(name: str, v: pd.DataFrame, n: int) -> Row:
    g, o = float(v.loc["greedy", "success_rate"]), float(v.loc["oracle", "success_rate"])
    return row(
        f"greedy one-step search reaches the lattice-oracle ceiling: {name}",
        "n/a",
        f"greedy {100 * g:.0f} vs oracle {100 * o:.0f}",
        "%",
        kind="measured",
        holds=bool(g >= o - CEILING_TOL),
        note=f"holds within {100 * CEILING_TOL:.0f} point: then no controller with these 27 "
        f"moves can beat greedy here; {n} episodes",
    )


def _headroom_rows(h: Headroom) -> list[Row]:
    v = h.summary
    g, o = float(v.loc["greedy", "success_rate"]), float(v.loc["oracle", "success_rate"])
    seeds = h.seeds()
    n = int(v["episodes"].iloc[0])
    rows = [
        row(
            f"the {h.name} variant leaves headroom above greedy "
            f"(oracle >= greedy + {100 * HEADROOM_MIN:.0f} points)",
            "n/a",
            f"oracle {100 * o:.0f} vs greedy {100 * g:.0f}",
            "%",
            kind="measured",
            holds=bool(o >= g + HEADROOM_MIN),
            note=f"{h.why}; {100 * h.stuck:.0f} % of greedy's episodes stop early at a local "
            f"minimum; {n} episodes",
        )
    ]
    if len(seeds):
        rows.append(
            row(
                f"DQN trained on the {h.name} variant beats greedy search there (every seed)",
                "n/a",
                f"DQN {_span(seeds)} (mean {100 * seeds.mean():.0f}, {len(seeds)} seeds) "
                f"vs greedy {100 * g:.0f}",
                "%",
                kind="measured",
                holds=bool(seeds.min() > g),
                note=f"oracle ceiling {100 * o:.0f} %, inverse "
                f"{100 * v.loc['inverse', 'success_rate']:.0f} %; {n} episodes per seed",
            )
        )
    return rows


def _twin_rows(twin: pd.DataFrame, model: pd.DataFrame) -> list[Row]:
    n = int(twin["episodes"].iloc[0])
    ctrl = [c for c in twin.index if c in model.index]
    inside = {
        c: bool(twin.loc[c, "ci_low"] <= model.loc[c, "success_rate"] <= twin.loc[c, "ci_high"])
        for c in ctrl
    }
    truth = {
        c: bool(twin.loc[c, "ci_low"] <= twin.loc[c, "true_success_rate"] <= twin.loc[c, "ci_high"])
        for c in twin.index
    }

    def rate(c, col="success_rate", lo="ci_low", hi="ci_high"):
        t = twin.loc[c]
        return f"{c} {100 * t[col]:.0f} [{100 * t[lo]:.0f}-{100 * t[hi]:.0f}]"

    return [
        row(
            "model-only success carries over to the twin in closed loop "
            "(the model's rate inside the twin's 95 % interval, every controller)",
            "not tested in the paper",
            ", ".join(rate(c) for c in twin.index),
            "% on the twin (measured)",
            kind="measured",
            holds=bool(all(inside.values())),
            note=f"{n} episodes per controller through the stereo chain; model on the same "
            "episodes "
            + ", ".join(f"{c} {100 * model.loc[c, 'success_rate']:.0f}" for c in ctrl)
            + (
                f"; oracle ceiling {100 * model.loc['oracle', 'success_rate']:.0f}"
                if "oracle" in model.index
                else ""
            ),
        ),
        row(
            "closed-loop success on the twin's truth agrees with success on the measurement "
            "(inside its 95 % interval, every controller)",
            "not tested in the paper",
            ", ".join(
                rate(c, "true_success_rate", "true_ci_low", "true_ci_high") for c in twin.index
            ),
            "% on the twin (truth)",
            kind="measured",
            holds=bool(all(truth.values())),
            note="truth: the twin's true markers against the target pose's true markers; "
            "Wilson 95 % intervals",
        ),
    ]


TIGHT_WHY = (
    "at so tight a threshold the 1-mm lattice has local minima of the posture error: one-step "
    "search stops where no single move improves, though a setting the moves can reach within "
    "the budget lies under the threshold"
)


def _pct(v: pd.DataFrame, c: str, col: str = "success_rate") -> str:
    return f"{100 * float(v.loc[c, col]):.0f} %"


def posture_findings(
    model_summary: pd.DataFrame,
    twin_summary: pd.DataFrame,
    twin_model_summary: pd.DataFrame,
    variants: dict[str, pd.DataFrame],
    headroom: Headroom | None,
    profile: str,
) -> str:
    """Notebook 03's findings as Markdown, every number from this run's tables (the same ones
    that fill its claims table), so the text cannot disagree with the CSV."""
    s = model_summary
    n = int(s["episodes"].iloc[0])
    lines = [
        f"*Generated from this run's tables (profile `{profile}`, {n} episodes on the model, "
        f"{int(twin_summary['episodes'].iloc[0])} per controller on the twin).*",
        "",
    ]
    lines.append(
        f"- **The least-squares inverse of the model** succeeds on {_pct(s, 'inverse')} of "
        f"the measured targets in one move (median final error "
        f"{s.loc['inverse', 'median_final_error_mm']:.2f} mm, the network's own error on a "
        f"measured posture; {s.loc['inverse', 'median_ms_per_target']:.0f} ms per target)."
    )
    if "oracle" in s.index:
        lines.append(
            f"- **Greedy one-step search** succeeds on {_pct(s, 'greedy')} in "
            f"{s.loc['greedy', 'mean_steps']:.1f} steps on average; the lattice-oracle ceiling "
            f"(the best any controller with the 27 moves can reach within the budget) is "
            f"{_pct(s, 'oracle')}, so on this task "
            + (
                "no controller with these moves can beat greedy search."
                if s.loc["greedy", "success_rate"] >= s.loc["oracle", "success_rate"] - CEILING_TOL
                else "there is room above greedy search."
            )
        )
    if "DQN" in s.index:
        lines.append(
            f"- **The DQN** (trained on the task) succeeds on {_pct(s, 'DQN')} against greedy's "
            f"{_pct(s, 'greedy')} (median final error {s.loc['DQN', 'median_final_error_mm']:.2f} "
            f"vs {s.loc['greedy', 'median_final_error_mm']:.2f} mm)."
        )
    for name, v in variants.items():
        parts = [f"{c} {_pct(v, c)}" for c in v.index]
        lines.append(f"- **Variant, {name}:** " + ", ".join(parts) + ".")
    if headroom is not None:
        v, seeds = headroom.summary, headroom.seeds()
        g = float(v.loc["greedy", "success_rate"])
        text = (
            f"- **Headroom, {headroom.name}:** the ceiling is {_pct(v, 'oracle')} against "
            f"greedy's {_pct(v, 'greedy')}: {headroom.why} ({100 * headroom.stuck:.0f} % of "
            f"greedy's episodes stop early at a local minimum). The inverse reaches "
            f"{_pct(v, 'inverse')}."
        )
        if len(seeds):
            verdict = (
                "beats greedy search with every seed"
                if seeds.min() > g
                else "does not beat greedy search with every seed"
                if seeds.max() > g
                else "does not beat greedy search with any seed"
            )
            text += (
                f" A DQN trained on this variant reaches {_span(seeds)} % over {len(seeds)} "
                f"seeds (mean "
                f"{100 * seeds.mean():.0f} %): it {verdict}."
            )
        lines.append(text)
    t, m = twin_summary, twin_model_summary
    lines.append(
        "- **Closed loop on the twin** (stereo chain in the loop), success on the measurement "
        "[95 % interval] / on the twin's truth: "
        + "; ".join(
            f"{c} {100 * t.loc[c, 'success_rate']:.0f} [{100 * t.loc[c, 'ci_low']:.0f}-"
            f"{100 * t.loc[c, 'ci_high']:.0f}] / {100 * t.loc[c, 'true_success_rate']:.0f} %"
            for c in t.index
        )
        + "; the model on the same episodes: "
        + ", ".join(f"{c} {_pct(m, c)}" for c in m.index)
        + "."
    )
    lines.append(
        "- **The paper's 71 %** is a success rate during training at a threshold, actions and "
        "reward given only in its Supplementary Tables S2-S3: `not-comparable`."
    )
    return "\n".join(lines)
