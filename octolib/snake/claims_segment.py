"""Notebook 06's claims about the paper's segment, eq. 6's readings, the twin variants, the
crossed convergence and the identified region (Li et al. 2023), as rows of
:mod:`octolib.core.report`.

Each verdict is a small function of computed tables (``tests/test_snake_claims_segment.py``
shows each one holding and failing); the prose of each row sits beside it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core.report import Row, row

PAPER_RATIO_PCT = 19.60
RATIO_TOLERANCE_POINTS = 5.0
PAPER_SPEED_M_S = 0.024


def ratio_holds(ratio_pct: float) -> bool:
    """A ratio reproduces the paper's when within :data:`RATIO_TOLERANCE_POINTS` of 19.60 %."""
    return bool(
        np.isfinite(ratio_pct) and abs(ratio_pct - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS
    )


def _ratio_text(x: float) -> float | str:
    return float(x) if np.isfinite(x) else "a robot does not reach the speed"


def readings(table: pd.DataFrame, note: str) -> list[Row]:
    """The ratio at 0.024 m/s under eq. 6's other readings (:func:`octolib.snake.variants.
    reading_table`, its non-headline rows): each an alternative, judged like the headline."""
    out = []
    for r in table[~table.headline].itertuples():
        out.append(
            row(
                f"P_soft / P_rigid at V = {PAPER_SPEED_M_S} m/s, eq. 6 {r.reading}, iso-speed",
                PAPER_RATIO_PCT,
                _ratio_text(r.ratio_iso_pct),
                "%",
                kind="measured",
                holds=ratio_holds(r.ratio_iso_pct),
                note=f"contour {r.ratio_contour_pct:.1f} %; soft: {r.soft_gait}; rigid: "
                f"{r.rigid_gait}; holds within {RATIO_TOLERANCE_POINTS:g} points; an alternative "
                f"reading of eq. 6 (column {r.column}); {note}",
            )
        )
    return out


def variants(table: pd.DataFrame, note: str) -> list[Row]:
    """Per twin variant of :func:`octolib.snake.variants.variant_table` (not the headline):
    the ratio per hinge and per segment at 0.024 m/s, and whether both robots reach it."""
    out = []
    for r in table[table.twin != "paper's segment (headline)"].itertuples():
        out.append(
            row(
                f"P_soft / P_rigid at V = {PAPER_SPEED_M_S} m/s ({r.reading}, iso-speed), "
                f"twin variant: {r.twin}",
                PAPER_RATIO_PCT,
                _ratio_text(r.ratio_iso_pct),
                "%",
                kind="measured",
                holds=ratio_holds(r.ratio_iso_pct),
                note=f"contour {r.ratio_contour_pct:.1f} %; top speeds soft {r.soft_top_m_s:.4f}, "
                f"rigid {r.rigid_top_m_s:.4f} m/s; soft: {r.soft_gait}; rigid: {r.rigid_gait}; "
                f"a variant, not the paper's segment; {note}",
            )
        )
    return out


def literal_fluid(table: pd.DataFrame, note: str) -> list[Row]:
    """Both robots reach 0.024 m/s with MuJoCo's fluid model at water's viscosity on every
    body (the paper's 0.0009 Pa s read literally), and the tow-matched headline's speeds."""
    lit = table[table.twin.str.contains("literal")].iloc[0]
    head = table[table.twin == "paper's segment (headline)"].iloc[0]
    return [
        row(
            f"both robots reach {PAPER_SPEED_M_S} m/s with water's viscosity on every body",
            "both reach it (Table 1 and Fig. 4)",
            f"soft {lit.soft_top_m_s:.4f}, rigid {lit.rigid_top_m_s:.4f}",
            "m/s (top stable speed)",
            kind="measured",
            holds=bool(lit.both_reach),
            note=f"the fluid read literally: 0.0009 Pa s on each of the 116 soft slices and 6 rigid "
            f"links; the headline's tow-matched viscosity (ours: the chain's viscous drag equals "
            f"one continuous body's, 0.144 x water soft, 0.795 x rigid) reaches soft "
            f"{head.soft_top_m_s:.4f}, rigid {head.rigid_top_m_s:.4f} m/s; {note}",
        )
    ]


def reactive(table: pd.DataFrame, note: str) -> list[Row]:
    """The share of eq. 6's |tau omega| that is the motors' negative work, per robot at its
    iso-speed gait (:func:`octolib.snake.variants.reactive_shares`): the paper reports no
    such number, so these rows state it without a verdict."""
    out = []
    for r in table.itertuples():
        out.append(
            row(
                f"share of eq. 6's sum |tau omega| that is negative work, {r.robot} robot at "
                f"{PAPER_SPEED_M_S} m/s",
                "not reported",
                100 * r.reactive_share if np.isfinite(r.reactive_share) else "not reached",
                "%",
                kind="measured",
                holds=None,
                note=f"physics-step samples, interpolated along A at the iso-speed gait "
                f"({getattr(r, 'gait', 'n/a')}); net (signed) power / eq. 6 = "
                f"{r.net_over_p:.2f}; |.| counts power the motors take back as spent; {note}",
            )
        )
    return out


def crossed_convergence(limits: pd.DataFrame, chosen: str, note: str) -> list[Row]:
    """One check per robot and metric of :func:`octolib.snake.convergence.crossed_limits`:
    the chosen setting within 2 % of the crossed limit on every headline gait."""
    out = []
    for (robot, metric), g in limits.groupby(["robot", "metric"], sort=False):
        worst = g.loc[g.err_chosen_pct.abs().idxmax()]
        orders = "; ".join(
            f"{r.role}: step {r.order_step:.2f}, stop {r.order_timeconst:.2f}, "
            f"armature {r.order_armature:.2f}"
            for r in g.itertuples()
        )
        out.append(
            row(
                f"{robot} {metric} at the chosen {chosen} within 2 % of the crossed "
                "step x stop x armature limit (headline gaits)",
                "converged (the paper states a 100 Hz simulation only)",
                f"{float(worst.err_chosen_pct):+.2f} % (worst, {worst.role})",
                "",
                kind="check",
                holds=bool(g.within.all()),
                note=f"{int(g.within.sum())}/{len(g)} gaits within; observed orders (NaN: not "
                f"monotone, judged on the finest value): {orders}; spread over the design up to "
                f"{g.spread_pct.max():.1f} %; {note}",
            )
        )
    return out


def diagonal_convergence(limits: pd.DataFrame, chosen: str, note: str) -> list[Row]:
    """One check per robot and metric: the chosen setting within 2 % of the limit of the step
    and the stop going to 0 together (:func:`octolib.snake.convergence.diagonal_limits`) on
    every headline gait. Beside the crossed rows, not instead of them: the two designs
    estimate the same hard-stop, step -> 0 limit from different stops."""
    out = []
    for (robot, metric), g in limits.groupby(["robot", "metric"], sort=False):
        worst = g.loc[g.err_chosen_pct.abs().idxmax()]
        orders = "; ".join(f"{r.role}: order {r.order:.2f} ({r.values})" for r in g.itertuples())
        out.append(
            row(
                f"{robot} {metric} at the chosen {chosen} within 2 % of the step = stop / 2 "
                "limit (step and stop to 0 together; headline gaits)",
                "converged (the paper states a 100 Hz simulation only)",
                f"{float(worst.err_chosen_pct):+.2f} % (worst, {worst.role})",
                "",
                kind="check",
                holds=bool(g.within.all()),
                note=f"{int(g.within.sum())}/{len(g)} gaits within; steps {worst.steps_ms} ms "
                f"with stops of two steps; observed orders and values (NaN: not monotone, "
                f"judged on the finest value): {orders}; {note}",
            )
        )
    return out


def zero_armature(series: pd.DataFrame, note: str) -> list[Row]:
    """Without rotor inertia: does each metric converge as the stops harden
    (:func:`octolib.snake.convergence.series_convergence`)? One check per robot and metric."""
    out = []
    for r in series.itertuples():
        out.append(
            row(
                f"{r.robot} {r.metric} converges as the stops harden at armature 0",
                "converges",
                r.values,
                f"(stop time constants {r.timeconsts_ms} ms)",
                kind="check",
                holds=bool(r.converges),
                note=f"observed order {r.order:.2f}, last change {r.last_change_pct:.2f} % "
                f"(holds if the last change is under 2 % and no larger than the one before); "
                f"{note}",
            )
        )
    return out


def identified_region(
    sobol: pd.DataFrame, runs: pd.DataFrame, note: str, column: str = "ratio_per_hinge_pct"
) -> list[Row]:
    """The Sobol indices on the Morris study's top unknowns (not-comparable: the paper gives
    none) and whether any Sobol point reaches 0.024 m/s with both robots and comes within 5
    points of 19.6 % (measured), with the rigid robot's hinge rule there as the plausibility
    reading."""
    rows = []
    if len(sobol):
        rows.append(
            row(
                "share of the ratio's variance each top unknown explains (Sobol S1 / ST)",
                "not given",
                "; ".join(f"{r.display} {r.S1:.2f} / {r.ST:.2f}" for r in sobol.itertuples()),
                "",
                kind="not-comparable",
                note=f"the paper gives none of these unknowns; log2 of the ratio; {note}",
            )
        )
    at_v = runs[np.isclose(runs.v_used_m_s, PAPER_SPEED_M_S) & np.isfinite(runs[column])]
    if len(at_v):
        close = at_v.loc[(np.log(at_v[column] / PAPER_RATIO_PCT)).abs().idxmin()]
        values = ", ".join(f"{c} {close[c]:.3g}" for c in runs.columns if f"u_{c}" in runs.columns)
        rows.append(
            row(
                "a region of the unstated parameters reproduces 19.6 % at 0.024 m/s (Sobol points)",
                PAPER_RATIO_PCT,
                float(close[column]),
                "% (closest point)",
                kind="measured",
                holds=ratio_holds(float(close[column])),
                note=f"{len(at_v)} of {len(runs)} points have both robots at 0.024 m/s; "
                f"closest: {values}; ratio over them {at_v[column].min():.0f}-"
                f"{at_v[column].max():.0f} %; {note}",
            )
        )
    return rows


def segment_rows(
    readings_table: pd.DataFrame,
    variant_table: pd.DataFrame,
    reactive_table: pd.DataFrame,
    limits: pd.DataFrame,
    zero_series: pd.DataFrame,
    sobol: pd.DataFrame,
    sobol_runs: pd.DataFrame,
    params,
    note: str,
    conv_note: str,
    sobol_note: str,
    diagonal: pd.DataFrame | None = None,
) -> list[Row]:
    """Every row of this module for notebook 06, in the claims table's order (``diagonal``:
    :func:`octolib.snake.convergence.diagonal_limits`, rows after the crossed ones)."""
    chosen = (
        f"{1e3 * params.physics_dt_s:g} ms step, {1e3 * params.limit_timeconst_s:g} ms stop, "
        f"armature {params.armature_kgm2:g}"
    )
    return (
        readings(readings_table, note)
        + variants(variant_table, note)
        + literal_fluid(variant_table, note)
        + reactive(reactive_table, note)
        + crossed_convergence(limits, chosen, conv_note)
        + (
            diagonal_convergence(diagonal, chosen, conv_note)
            if diagonal is not None and len(diagonal)
            else []
        )
        + zero_armature(zero_series, conv_note)
        + identified_region(sobol, sobol_runs, sobol_note)
    )
