"""Notebook 06's grid rows (Li et al. 2023) as rows of :mod:`octolib.core.report`: the
headline P_soft / P_rigid at 0.024 m/s, the contours, Fig. 9's speed variation, Fig. 7's
ablations, the headline band, the full-grid record and the run's read-backs.

Each function takes computed results (tables, dicts) and returns ``list[Row]``; every
``measured`` verdict is decided here, and ``tests/test_snake_claims.py`` shows for each one
an input where it holds and one where it does not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from octolib.core.report import Row, row

PAPER_RATIO_PCT = 19.60
RATIO_TOLERANCE_POINTS = 5.0


def finite_or(x: float, missing: str = "not reached") -> str | float:
    """``x`` as a float, or ``missing`` where it is not finite."""
    return float(x) if np.isfinite(x) else missing


def run_note(n_gaits: int, control_steps: int, from_record: bool = False) -> str:
    """What every grid claim was computed on; says when runs are shorter than the paper's,
    and when the sub-grid's rows were read from the full grid on record."""
    short = "" if control_steps >= 1000 else " (shorter than the paper's 1,000: profile quick)"
    where = (
        " (rows read from this twin's full grid on record in data/paper/)" if from_record else ""
    )
    return f"{n_gaits} gaits x {control_steps} control steps per robot{short}{where}"


def headline(table: pd.DataFrame, v_m_s: float, note: str) -> list[Row]:
    """P_soft / P_rigid at ``v_m_s`` from :func:`octolib.snake.analysis.headline`, one row per
    (reading, method); holds if within 5 points of the paper's 19.60 %."""
    out = []
    for r in table.itertuples():
        ok = bool(
            np.isfinite(r.ratio_pct)
            and abs(r.ratio_pct - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS
        )
        amb = (
            "eq. 6 as printed sums |tau omega| over every actuated joint (60 soft hinges)"
            if r.reading == "per hinge"
            else "one actuator per segment, |tau_n sum omega_j| "
            "(the paper's action space has 5 actuators)"
        )
        out.append(
            row(
                f"P_soft / P_rigid at V = {v_m_s} m/s ({r.reading}, {r.method})",
                PAPER_RATIO_PCT,
                finite_or(r.ratio_pct, missing="a robot does not reach the speed"),
                "%",
                kind="measured",
                holds=ok,
                note=f"holds within {RATIO_TOLERANCE_POINTS:g} points; {amb}; {note}"
                + (f"; {r.note}" if r.note else ""),
            )
        )
    return out


def contour_comparison(
    speeds: np.ndarray, p_soft: np.ndarray, p_rigid: np.ndarray, note: str
) -> list[Row]:
    """Soft contour below rigid over the common speed range (holds at >= 95 % of speeds) and
    the gap P_rigid - P_soft growing with speed (upper vs lower quartile, positive)."""
    if len(speeds) == 0:
        return [
            row(
                "soft lower contour below rigid over the common speed range",
                "100",
                "no common speed range",
                "% of speeds",
                kind="measured",
                holds=False,
                note=note,
            ),
            row(
                "gap P_rigid - P_soft grows with speed",
                "grows",
                "no common speed range",
                "",
                kind="measured",
                holds=False,
                note=note,
            ),
        ]
    below = float(np.mean(p_soft < p_rigid))
    q1, q3 = len(speeds) // 4, 3 * len(speeds) // 4
    lo, hi = p_rigid[q1] - p_soft[q1], p_rigid[q3] - p_soft[q3]
    return [
        row(
            "soft lower contour below rigid over the common speed range",
            "100",
            100 * below,
            "% of speeds",
            kind="measured",
            holds=below >= 0.95,
            note=f"common range {speeds[0]:.4f}-{speeds[-1]:.4f} m/s; holds at >= 95 %; {note}",
        ),
        row(
            "gap P_rigid - P_soft grows with speed (upper vs lower quartile of common range)",
            "grows",
            f"{1e3 * lo:.4g} -> {1e3 * hi:.4g} mW",
            "",
            kind="measured",
            holds=bool(hi > lo > 0),
            note=f"at {speeds[q1]:.4f} and {speeds[q3]:.4f} m/s; "
            "holds if the gap is positive and larger at the faster speed",
        ),
    ]


def speed_variation(cv_speed: dict[str, float]) -> list[Row]:
    """Fig. 9: the rigid robot's CoM speed varies more than the soft one's."""
    return [
        row(
            "rigid CoM speed varies more than soft (selected gaits near 0.024 m/s)",
            "rigid > soft",
            f"CV rigid {cv_speed['rigid']:.3f}, soft {cv_speed['soft']:.3f}",
            "",
            kind="measured",
            holds=bool(cv_speed["rigid"] > cv_speed["soft"]),
            note="coefficient of variation (std/mean) of the CoM speed over the run's second half",
        )
    ]


def ablations(
    p_range: dict[float, float],
    v_range: float,
    p_torque: dict[float, float],
    v_torque: float,
    binding_pct: dict[float, float],
    note: str,
    p_low: dict[float, float] | None = None,
    v_low: float | None = None,
) -> list[Row]:
    """Fig. 7: 36 deg the most efficient range; the paper's torque limits 1-12 give similar
    contours at ``v_torque`` (spread below 10 %); limits that bind (below 1, ``p_low`` at
    ``v_low``, a speed they all reach) beside them."""
    best = min(p_range, key=p_range.get)
    paper_limits = {k: v for k, v in p_torque.items() if k in (1.0, 3.0, 6.0, 9.0, 12.0)}
    spread = (max(paper_limits.values()) / min(paper_limits.values()) - 1) * 100
    above2 = {k: v for k, v in p_torque.items() if k >= 2.0}
    spread_above2 = (max(above2.values()) / min(above2.values()) - 1) * 100
    low = {k: v for k, v in (p_low or {}).items()}
    rows = [
        row(
            "original rigid range 36 deg is the most efficient of 12/24/36/48",
            36,
            best,
            "deg",
            kind="measured",
            holds=bool(best == 36.0),
            note=f"least contour power at V = {v_range:.4f} m/s; {note}",
        ),
        row(
            "torque-limit contours 1/3/6/9/12 are similar",
            "similar",
            spread,
            "% spread",
            kind="check",
            holds=bool(spread < 10.0),
            note=f"at V = {v_torque:.4f} m/s; holds below 10 %; a check, not a finding: limits >= 2 "
            f"cannot bind (A <= 2) and the contour's cheap gaits have A below 1, so only limit 1 "
            f"could differ; it clips {binding_pct.get(1.0, float('nan')):.0f} % of the gaits "
            "(the binding limits 0.25 and 0.5 are the ablation that can bind, below)",
        ),
        row(
            "torque limits >= 2 cannot bind on Table 1 (A <= 2)",
            "0",
            spread_above2,
            "% spread",
            kind="check",
            holds=bool(spread_above2 < 1e-6),
            note="gait torque A sin(.) never exceeds 2, so these grids are identical",
        ),
    ]
    if low:
        rows.append(
            row(
                "contour power with torque limits that bind (0.25, 0.5; not in the paper)",
                "not tested",
                "; ".join(f"{k:g}: {1e3 * v:.4g} mW" for k, v in sorted(low.items())),
                "",
                kind="not-comparable",
                note=f"contour power at V = {v_low:.4f} m/s, which every limit reaches; "
                "limits that clip most gaits, "
                "added to show what a binding limit does; the paper's 1-12 cannot test it",
            )
        )
    return rows


def paper_record(
    table: pd.DataFrame | None, record_text: str, current: bool, v_m_s: float
) -> list[Row]:
    """The headline from the paper-size grid on record (``data/paper/``,
    :mod:`octolib.snake.paper_grid`): one row per (reading, method), judged like
    :func:`headline` when the record is this checkout's twin, not judged when stale or missing."""
    if table is None:
        return [
            row(
                "P_soft / P_rigid at 0.024 m/s on the full 3,600-gait grid",
                PAPER_RATIO_PCT,
                "not recorded",
                "%",
                kind="not-comparable",
                note="no data/paper/ record; python -m octolib.snake.paper_grid makes it "
                "(about 1.5 core-hours)",
            )
        ]
    note = f"full Table 1 grid on record: {record_text}"
    return [
        replace(
            r,
            claim=r.claim.replace(f"at V = {v_m_s} m/s", f"at V = {v_m_s} m/s, full grid"),
            holds=r.holds if current else "n/a",
            note=r.note if current else f"not judged: the record is not this twin's; {r.note}",
        )
        for r in headline(table, v_m_s, note)
    ]


def headline_band(
    summary: pd.DataFrame, speeds: tuple[float, float], n_boot: int, note: str
) -> list[Row]:
    """The headline as a band (:func:`octolib.snake.analysis.band_summary`): does 19.6 % lie
    within the 90 % interval over target speeds ``speeds`` and bootstrap resamples?"""
    out = []
    for r in summary.itertuples():
        ok = bool(np.isfinite(r.lo_pct) and r.lo_pct <= PAPER_RATIO_PCT <= r.hi_pct)
        out.append(
            row(
                f"19.6 % within our band ({r.reading}, {r.method}; V {speeds[0]}-{speeds[1]} m/s)",
                PAPER_RATIO_PCT,
                f"median {r.median_pct:.1f}, 90 % interval {r.lo_pct:.1f}-{r.hi_pct:.1f}",
                "%",
                kind="measured",
                holds=ok,
                note=f"{n_boot} bootstrap resamples of the grid x target speeds; grid as run "
                f"{r.point_min_pct:.1f}-{r.point_max_pct:.1f} %; both robots reach the speed in "
                f"{r.reached_pct:.0f} % of (resample, speed); {note}",
            )
        )
    return out


def context(
    n_gaits: int, profile: str, vmax: dict[str, float], unstable: dict[str, int]
) -> list[Row]:
    """Read-backs of the run's size and the fastest gait (no verdict on the paper)."""
    return [
        row(
            "grid size per robot",
            3600,
            n_gaits,
            "gaits",
            kind="by-construction",
            holds=(n_gaits == 3600) if profile == "paper" else None,
            note=f"profile {profile}; unstable soft {unstable.get('soft', 0)}, "
            f"rigid {unstable.get('rigid', 0)}",
        ),
        row(
            "fastest grid gait (paper plots V below 0.03 m/s)",
            "< 0.03 shown",
            f"soft {vmax['soft']:.4f}, rigid {vmax['rigid']:.4f}",
            "m/s",
            kind="not-comparable",
            note="our torque scale is a choice; the paper's plot is cut at 0.03 m/s",
        ),
    ]
