"""Notebook 04's rows of the identification (:class:`octolib.biped.identify.Identification`):
the Morris screening of the unknowns, the calibration on the paper's flat 7.78 cm/s, and the
out-of-sample predictions at the calibrated value.

One row, one function (as in :mod:`octolib.biped.claims`, whose tolerance and helpers these
share); :func:`identification` lists them in the claims table's order.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.biped.claims import PAPER_DISTANCE_PER_CYCLE_CM, _num, sand_slower, within
from octolib.core.report import Row, row


def most_influential(ident) -> Row:
    """Not comparable (the paper runs no sensitivity analysis): the unknown with the largest
    Morris mu* on the flat speed; the note ranks them all."""
    top = ident.indices[ident.indices["output"] == "mean_speed_cm_s"].sort_values("rank")
    ranking = ", ".join(f"{r.unknown} {r.mu_star:.2f}" for r in top.itertuples())
    return row(
        "most influential unknown on the flat speed (Morris mu*)",
        "not stated",
        ident.name,
        "",
        kind="not-comparable",
        note=f"the paper runs no sensitivity analysis; mu* in cm/s over each range: {ranking}",
    )


def morris_forward(runs: pd.DataFrame) -> list[Row]:
    """Does the flat walk go forward in every Morris run, that is across the unknowns' whole
    ranges (measured)? The note says the wet weights and readings of the backward runs.
    No row for an empty table."""
    if not len(runs):
        return []
    v = runs["mean_speed_cm_s"].to_numpy(float)
    back = runs[~(v > 0)]
    note = f"{len(back)} of {len(runs)} runs at or below 0 cm/s"
    if len(back) and "wet_weight_n" in runs:
        w = runs["wet_weight_n"].to_numpy(float)
        lightest = float(back["wet_weight_n"].min())
        note += (
            f"; backward runs' wet weight {lightest:.2f}-{back['wet_weight_n'].max():.2f} N"
            f" (readings {', '.join(sorted(set(back['bend_reading'])))}); the "
            f"{int((w < lightest).sum())} runs lighter than {lightest:.2f} N all walk forward"
        )
    return [
        row(
            "flat walk forward across the unknowns' ranges (every Morris run)",
            "not stated",
            f"{np.nanmin(v):.2f} to {np.nanmax(v):.2f}",
            "cm/s",
            kind="measured",
            holds=bool(np.all(v > 0)),
            note=note + "; holds if every run goes forward",
        )
    ]


def reach(ident) -> list[Row]:
    """Can any corner of the unknowns reach the paper's flat 7.78 cm/s (measured): the fastest
    Morris run, with its bend reading and unknowns, and the fastest per reading."""
    runs = ident.morris_runs
    if not len(runs) or "bend_reading" not in runs:
        return []
    v = runs["mean_speed_cm_s"].to_numpy(float)
    best = runs.iloc[int(np.nanargmax(v))]
    per = runs.groupby("bend_reading")["mean_speed_cm_s"].max()
    from octolib.biped import identify

    def where(i: int) -> str:
        d = ident.design.iloc[i]
        return (
            ", ".join(
                f"{n} {d[n]:.3g}" for n in identify.FLAT_UNKNOWNS if n not in identify.DISCRETE
            )
            + f", O read as {'the last state' if d.get('o_reading', 0.0) >= 0.5 else 'literal'}"
        )

    at = where(int(np.nanargmax(v)))
    dist = runs["distance_per_cycle_cm"].to_numpy(float)
    i_far = int(np.nanargmax(dist))
    both = [
        i
        for i in range(len(runs))
        if within(v[i], ident.target_cm_s) and within(dist[i], PAPER_DISTANCE_PER_CYCLE_CM)
    ]
    return [
        row(
            "fastest flat walk anywhere in the unknowns' ranges (Morris runs) reaches 7.78 cm/s",
            ident.target_cm_s,
            float(np.nanmax(v)),
            "cm/s",
            kind="measured",
            holds=within(float(np.nanmax(v)), ident.target_cm_s),
            note=f"{best['bend_reading']} reading, {at}; fastest per reading: "
            + ", ".join(f"{r} {x:.2f}" for r, x in per.items())
            + f" cm/s; calibration under the {ident.reading} reading "
            + ("brackets" if ident.reached else "does not reach")
            + " 7.78 cm/s",
        ),
        row(
            "largest advance per cycle anywhere in the unknowns' ranges (Morris runs) reaches "
            "14.5 cm",
            PAPER_DISTANCE_PER_CYCLE_CM,
            float(dist[i_far]),
            "cm",
            kind="measured",
            holds=within(float(dist[i_far]), PAPER_DISTANCE_PER_CYCLE_CM),
            note=f"{runs['bend_reading'].iloc[i_far]} reading, {where(i_far)}",
        ),
        row(
            "Morris runs within 20 % of both 7.78 cm/s and 14.5 cm per cycle (the region that "
            "reproduces the paper)",
            "some",
            f"{len(both)}/{len(runs)}",
            "runs",
            kind="measured",
            holds=bool(both),
            note="; ".join(where(i) for i in both[:3])
            or f"none; the unknowns moved together over their ranges ({len(identify.FLAT_UNKNOWNS)}"
            " of them, SALib Morris design)",
        ),
    ]


def calibrated(ident, name: str, value: float, hit: bool) -> Row:
    """Read-back: the unknown ``name``'s value fitted on the flat 7.78 cm/s; ``hit``: its
    grid brackets the target (else the closest grid value); the note gives the grid's speeds."""
    g = ident.grid_runs[name]["mean_speed_cm_s"].to_numpy(float)
    return row(
        f"calibrated {name} (fit on the flat 7.78 cm/s)",
        "not stated",
        float(value),
        "",
        kind="by-construction",
        note=(
            "the range brackets 7.78 cm/s"
            if hit
            else "7.78 cm/s not reached in the range: closest grid value"
        )
        + f"; grid speeds {np.nanmin(g):.2f} to {np.nanmax(g):.2f} cm/s",
    )


def calibrated_speed(ident) -> Row:
    """Read-back: the flat mean speed at the calibrated value is the target (within 20 %);
    the note gives the fastest Morris run."""
    v_cal = float(ident.calibrated["mean_speed_cm_s"])
    return row(
        f"flat mean speed at the calibrated value (T = {ident.base_period_s:g} s)",
        ident.target_cm_s,
        _num(v_cal),
        "cm/s",
        kind="by-construction",
        holds=within(v_cal, ident.target_cm_s),
        note="the calibration target"
        + (
            f"; fastest of the {len(ident.morris_runs)} Morris runs (all unknowns moved) "
            f"{ident.morris_runs['mean_speed_cm_s'].max():.2f} cm/s"
            if len(ident.morris_runs)
            else ""
        ),
    )


def calibrated_distance(ident) -> Row:
    """Read-back: the flat distance per cycle at the calibrated value, the fitted speed times
    the cycle, against the paper's 14.5 cm."""
    d = ident.calibrated["distance_per_cycle_cm"]
    return row(
        "flat distance per cycle at the calibrated value",
        PAPER_DISTANCE_PER_CYCLE_CM,
        _num(d),
        "cm",
        kind="by-construction",
        holds=within(d, PAPER_DISTANCE_PER_CYCLE_CM),
        note=f"follows from the fitted speed x the 4 x {ident.base_period_s:g} s cycle",
    )


def predicted(label: str, paper: float, value: float, unit: str, note: str) -> Row:
    """Measured: a prediction at the calibrated value within 20 % of the paper's number."""
    return row(
        label,
        paper,
        _num(value),
        unit,
        kind="measured",
        holds=within(value, paper),
        note="at the calibrated value; " + note,
    )


def predictions(ident) -> list[Row]:
    """The sand speed, distance and fluctuation and the flat fluctuation predicted at the
    calibrated value (:func:`predicted`); the sand speed's note gives the sand scale's ends."""
    P, cal, Ts = ident.predictions, ident.calibrated, ident.sand_period_s
    sand = P.loc["sand"]
    lo, hi = P.loc["sand lo", "mean_speed_cm_s"], P.loc["sand hi", "mean_speed_cm_s"]
    return [
        predicted(
            f"predicted sand mean speed (T = {Ts:g} s)",
            5.3,
            sand["mean_speed_cm_s"],
            "cm/s",
            f"sand scale at the ends of its range: {lo:.2f} to {hi:.2f} cm/s",
        ),
        predicted("predicted sand distance per cycle", 10, sand["distance_per_cycle_cm"], "cm", ""),
        predicted(
            "predicted sand CoM peak-to-peak fluctuation",
            0.95,
            sand["com_fluctuation_cm"],
            "cm",
            "",
        ),
        predicted(
            f"predicted flat CoM peak-to-peak fluctuation (T = {ident.base_period_s:g} s)",
            0.65,
            cal["com_fluctuation_cm"],
            "cm",
            "",
        ),
    ]


def predicted_fluctuates_more(sand: pd.Series, flat: pd.Series, period_s: float) -> Row:
    """Measured: at the calibrated value the CoM fluctuates at least 10 % more on sand than on
    the flat floor at the same period."""
    return row(
        f"predicted: sand fluctuates more than flat (same T = {period_s:g} s)",
        "0.95 > 0.65",
        f"{sand['com_fluctuation_cm']:.2f} vs {flat['com_fluctuation_cm']:.2f}",
        "cm",
        kind="measured",
        holds=bool(sand["com_fluctuation_cm"] > 1.1 * flat["com_fluctuation_cm"]),
        note="at the calibrated value; holds if at least 10 % larger",
    )


def predicted_rises(ident) -> Row:
    """Measured: at the calibrated value the flat speed rises with frequency over the
    periods walked, one run each (Spearman's rho >= 0.8: at most one swap in four)."""
    from scipy.stats import spearmanr

    P = ident.predictions
    per = sorted(ident.periods_s)
    v = np.array([P.loc[f"flat T={T:g}", "mean_speed_cm_s"] for T in per], float)
    rho = float(spearmanr(1 / np.array(per), v).statistic) if np.all(np.isfinite(v)) else np.nan
    return row(
        "predicted: flat speed rises with frequency (Spearman over periods)",
        "rises",
        _num(rho, "a run gave no speed"),
        "rho",
        kind="measured",
        # rank correlations are exact fractions (one swap in four: 0.8) that
        # floating point can leave a hair below; compare at 1e-9
        holds=bool(np.isfinite(rho) and rho >= 0.8 - 1e-9),
        note="at the calibrated value; T (s): cm/s = "
        + ", ".join(f"{T:g}: {x:.2f}" for T, x in zip(per, v, strict=False))
        + "; holds if rho >= 0.8 (one run per period)",
    )


def identification(ident) -> list[Row]:
    """Rows of the identification (:class:`octolib.biped.identify.Identification`): the Morris
    ranking (not-comparable: the paper runs no sensitivity analysis), the calibrated value and
    speed (by-construction: fitted on the paper's 7.78 cm/s), the flat distance per cycle
    (by-construction: the fitted speed times the cycle), and the out-of-sample predictions at
    the calibrated value (measured)."""
    P, Ts = ident.predictions, ident.sand_period_s
    rows = [most_influential(ident), *morris_forward(ident.morris_runs), *reach(ident)]
    last = list(ident.fitted)[-1]
    rows += [
        calibrated(ident, name, value, ident.reached and name == last)
        for name, value in ident.fitted.items()
    ]
    sand, flat_s = P.loc["sand"], P.loc[f"flat T={Ts:g}"]
    return rows + [
        calibrated_speed(ident),
        calibrated_distance(ident),
        *predictions(ident),
        sand_slower(sand["mean_speed_cm_s"], flat_s["mean_speed_cm_s"], Ts, "predicted: "),
        predicted_fluctuates_more(sand, flat_s, Ts),
        predicted_rises(ident),
    ]
