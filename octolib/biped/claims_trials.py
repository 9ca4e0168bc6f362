"""Notebook 05's rows: the speed trials at every motion period (Wu et al. 2022, Fig. 17) and
the paper's 3-sigma rule.

One row, one function (as in :mod:`octolib.biped.claims`, whose tolerance and helpers these
share); :func:`speed_frequency` lists them in the claims table's order.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from octolib.biped.claims import _num, sand_slower, within
from octolib.core.report import Row, row


def rises(floor: str, tr) -> Row:
    """Measured: on ``floor`` the speed rises with frequency over all periods (``tr``:
    :class:`octolib.biped.speed_trials.Trend`; Spearman's rho > 0 at p < 0.05)."""
    return row(
        f"{floor}: speed rises with frequency (Spearman, all periods)",
        "rises",
        f"rho {tr.rho:+.2f}, p {tr.p:.2g}",
        "",
        kind="measured",
        holds=bool(tr.rho > 0 and tr.p < 0.05),
        note=f"{tr.n} stable trials over {tr.periods} periods; holds if rho > 0 at p < 0.05",
    )


def proportional(floor: str, f0, f1) -> Row:
    """Measured: on ``floor`` the speed is roughly proportional to frequency: the line
    through 0 (``f0``) has a positive slope and R² >= 0.9; the note gives the line with an
    intercept (``f1``)."""
    return row(
        f"{floor}: speed approximately proportional to frequency (slope > 0, R² through 0 >= 0.9)",
        "approximately positively proportional",
        _num(f0.r2),
        "R²",
        kind="measured",
        holds=bool(f0.slope > 0 and f0.r2 >= 0.9),
        note=f"slope {f0.slope:.2f} cm/s per Hz; with intercept R² {f1.r2:.2f}, "
        f"intercept {f1.intercept:.2f} cm/s",
    )


def sand_speed(v_sand: float, period_s: float) -> Row:
    """Measured: the mean sand speed at the fastest period is the paper's 5.3 cm/s."""
    return row(
        f"sand: mean speed at T = {period_s:g} s",
        5.3,
        _num(v_sand),
        "cm/s",
        kind="measured",
        holds=within(v_sand, 5.3),
    )


def flat_speed(v_flat: float, period_s: float) -> Row:
    """Not comparable: the paper gives no period for its flat 7.78 cm/s."""
    return row(
        f"flat: mean speed at T = {period_s:g} s",
        7.78,
        _num(v_flat),
        "cm/s",
        kind="not-comparable",
        note=(
            "the paper gives no period for its flat 7.78 cm/s (notebook 04 compares at T = 0.5 s)"
        ),
    )


def classic_removed(removed: int, stable_trials: int, trials_per_period: int) -> Row:
    """Check: the classic 3-sigma rule removes no trial; with ``trials_per_period`` <= 10 no
    trial can lie past (n - 1) / sqrt(n) < 3 sample deviations (Samuelson), so a removal would
    be a bug. No verdict from 11 trials a period on."""
    bound = (trials_per_period - 1) / np.sqrt(trials_per_period)
    return row(
        "trials removed by the classic 3-sigma rule",
        "not stated",
        removed,
        "trials",
        kind="check",
        holds=bool(removed == 0) if bound < 3 else None,
        note=f"of {stable_trials} stable; {trials_per_period} trials per period: at n = "
        f"{trials_per_period} no trial can lie past {bound:.2f} sample deviations "
        "(Samuelson), so the rule removes none whatever the trials",
    )


def trials_per_period_row(trials_per_period: int) -> Row:
    """Read-back: the profile walks the paper's ten trials at each period."""
    return row(
        "trials per motion period",
        10,
        trials_per_period,
        "trials",
        kind="by-construction",
        holds=bool(trials_per_period == 10),
        note="profile setting (the paper's ten)",
    )


def loo_removed(removed: int, stable_trials: int) -> Row:
    """Measured, no verdict: how many trials the leave-one-out 3-sigma rule removes."""
    return row(
        "trials removed by the leave-one-out 3-sigma rule",
        "not stated",
        removed,
        "trials",
        kind="measured",
        note=f"of {stable_trials} stable",
    )


def samuelson(samuelson_z10: float) -> Row:
    """Check: Samuelson's bound for ten trials is below 3, so the classic rule cannot remove
    a single outlier from ten (as the paper applies it)."""
    return row(
        "classic rule cannot remove a single outlier from ten trials",
        "(paper applies it to ten)",
        f"bound {samuelson_z10:.2f} < 3",
        "sigma",
        kind="check",
        holds=bool(samuelson_z10 < 3),
        note="Samuelson's inequality",
    )


def unstable(unstable_trials: int) -> Row:
    """Measured: no trial tipped over or blew up."""
    return row(
        "unstable trials",
        0,
        unstable_trials,
        "trials",
        kind="measured",
        holds=bool(unstable_trials == 0),
    )


def cycles_per_trial(
    measured_cycles: int, stable_trials: int, periodic_trials: int | None = None
) -> Row:
    """Check of the run length: every trial is measured over at least 8 whole cycles of its
    periodic regime (``measured_cycles``: the fewest)."""
    return row(
        "whole cycles measured per trial, in its periodic regime (fewest)",
        ">= 8",
        measured_cycles,
        "cycles",
        kind="check",
        holds=bool(measured_cycles >= 8),
        note="after the steady-state test on the per-cycle advance; "
        + (
            f"{periodic_trials} of {stable_trials} stable trials periodic"
            if periodic_trials is not None
            else ""
        ),
    )


def speed_frequency(
    summ: pd.DataFrame,
    trends: Mapping,
    fits: Mapping,
    removed: Mapping[str, int],
    stable_trials: int,
    unstable_trials: int,
    trials_per_period: int,
    samuelson_z10: float,
    measured_cycles: int,
    periodic_trials: int | None = None,
) -> list[Row]:
    """Rows of notebook 05. ``summ``: :func:`octolib.biped.speed_trials.summarize` (the rule
    the notebook judges by); ``trends[floor]``: :class:`~octolib.biped.speed_trials.Trend`;
    ``fits[floor]``: (line through 0, line with intercept); ``removed[rule]``: trials each
    3-sigma rule removed; ``measured_cycles``: whole cycles each trial is measured over."""
    rows = []
    fast = float(summ["period_s"].min())
    for floor in sorted(trends):
        rows += [rises(floor, trends[floor]), proportional(floor, *fits[floor])]

    def at(floor, col):
        return float(summ[(summ.floor == floor) & np.isclose(summ.period_s, fast)][col].iloc[0])

    v_flat, v_sand = at("flat", "mean_speed_cm_s"), at("sand", "mean_speed_cm_s")
    return rows + [
        sand_speed(v_sand, fast),
        flat_speed(v_flat, fast),
        sand_slower(v_sand, v_flat, fast),
        classic_removed(removed["classic"], stable_trials, trials_per_period),
        trials_per_period_row(trials_per_period),
        loo_removed(removed["loo"], stable_trials),
        samuelson(samuelson_z10),
        unstable(unstable_trials),
        cycles_per_trial(measured_cycles, stable_trials, periodic_trials),
    ]
