"""Claims rows of the float's resolutions, the flight phase and the envelope (notebook 04).

Kept apart from :mod:`octolib.biped.claims` (already the notebook's long list): each function
takes a table its module computed (:mod:`octolib.biped.float`, :mod:`octolib.biped.flight`,
:mod:`octolib.biped.envelope`) and returns :class:`octolib.core.report.Row` objects.
One row, one function, as in :mod:`octolib.biped.claims`; ``float_rows``, ``flight_rows``
and ``envelope_rows`` list them in the claims table's order.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from octolib.biped import float as floats
from octolib.biped.claims import PAPER_DISTANCE_PER_CYCLE_CM, within
from octolib.biped.params import BipedParams
from octolib.core.report import Row, row

PAPER_MEAN_CM_S = 7.78
FLIGHT_SHARE_MIN = 0.01  # a flight counts when both feet are off for 1 % of the cycle or more
PEAK_AT_TOP = 0.75  # the speed peaks "at the highest point": in the top quarter of the range


def float_arithmetic_row(arithmetic: Mapping[str, float]) -> Row:
    """Check: 0.4 kg with two full 3.5 cm balloons and every part's displaced water counted
    leaves a positive wet weight (``arithmetic``: :func:`octolib.biped.float.float_arithmetic`)."""
    return row(
        "0.4 kg with two full 3.5 cm balloons leaves a wet weight (both legs on the bottom)",
        "balanced, both legs on the bottom",
        arithmetic["wet_weight_n"],
        "N",
        kind="check",
        holds=bool(arithmetic["wet_weight_n"] > 0),
        note=f"the paper's budget 0.4 kg g - two balloons = {arithmetic['paper_budget_n']:.3f} "
        f"N counts no other part; the legs' stated size lifts {arithmetic['legs_lift_n']:.2f} N "
        f"and the twin's platform {arithmetic['platform_lift_n']:.2f} N; with a platform of "
        f"no volume at all it is still {arithmetic['wet_weight_no_platform_n']:+.2f} N "
        "(negative: the robot floats)",
    )


def resolution_stands(r: pd.Series) -> Row:
    """Measured: the standing twin of resolution ``r`` (a row of
    :func:`octolib.biped.float.resolution_table`) holds its pitch in the hold test with
    bending legs; the note gives its heights, one-leg bound and walk (not read by the choice)."""
    lean = r["one_leg_lean_deg"]
    lean_txt = f"{lean:.1f}" if np.isfinite(lean) else "no upright equilibrium"
    return row(
        f"float '{r['resolution']}': the standing twin holds its pitch (hold test)",
        "stands at rest, both legs on the bottom",
        float(r["stiffness_n_m_rad"]),
        "N m/rad",
        kind="measured",
        holds=bool(r["stiffness_n_m_rad"] > 0),
        note=f"{r['mass_kg']:.3f} kg, wet weight {r['wet_weight_n']:.3f} N, balloons "
        f"{r['balloon_radius_mm']:.1f} mm at {r['balloon_lift_mm']:.1f} mm above the "
        f"platform; CoM {r['com_mm']:.1f} / CoB {r['cob_mm']:.1f} mm above the feet; "
        f"rigid formula {r['rigid_estimate_n_m_rad']:+.4f}; one-leg lean {lean_txt} vs "
        f"touchdown {r['one_leg_touchdown_deg']:.1f} deg; the paper's gait "
        f"{r['mean_speed_cm_s']:.2f} cm/s, {r['distance_per_cycle_cm']:.2f} cm per "
        f"cycle, tilt up to {r['max_tilt_deg']:.0f} deg (a walk, not read by the choice)",
    )


def statements_hold(t: pd.DataFrame, chosen: str | None) -> Row:
    """Measured: one admissible resolution (``t``) keeps every float statement of the paper
    (:data:`octolib.biped.float.KEPT`) and the 0.4 kg; else which statement the chosen one
    gives up."""
    all_kept = bool(t[[*floats.KEPT, "mass_0_4_kg"]].all(axis=1).any())
    c = t[t["resolution"] == chosen].iloc[0] if chosen is not None else None
    return row(
        "the paper's float statements hold together (0.4 kg; two 3.5 cm balloons on the "
        "platform; both legs on the bottom at rest; balanced)",
        "all",
        "yes"
        if all_kept
        else (
            "no resolution keeps the balloons, the rest pose and the balance"
            if c is None
            else f"no: the mass gives ({chosen}, {c['mass_kg']:.3f} kg)"
        ),
        kind="measured",
        holds=all_kept,
        note="chosen by the statements kept (octolib.biped.float.KEPT) and the hold test "
        "at rest, never by a walk; shrinking the balloons keeps 0.4 kg but not 3.5 cm, and "
        "its stance has no pitch stiffness with bending legs, so it does not stand as the "
        "paper's robot does at rest",
    )


def default_on_chosen(default: BipedParams, chosen: str | None) -> Row:
    """Check: the twin the notebook's other walks use (``default``) is on the chosen float
    (the same resolution, balloon radius and height and dry mass as
    :func:`octolib.biped.float.resolution_params` gives it)."""
    picked = floats.resolution_params(chosen, default) if chosen is not None else None
    on_default = (
        picked is not None
        and default.float_resolution == picked.float_resolution
        and abs(default.twin_balloon_radius_mm() - picked.twin_balloon_radius_mm()) < 0.1
        and abs(default.balloon_lift_mm - picked.balloon_lift_mm) < 0.1
        and abs(default.dry_mass_kg - picked.dry_mass_kg) < 1e-6
    )
    return row(
        "the notebook's other walks use the float chosen by the paper's text",
        chosen or "none",
        "yes" if on_default else f"no: {default.float_resolution}",
        kind="check",
        holds=bool(on_default),
        note=f"the default twin (octolib.biped.params.BipedParams): {default.float_resolution}, "
        f"{default.dry_mass_kg:.3f} kg, balloons {default.twin_balloon_radius_mm():.1f} mm at "
        f"{default.balloon_lift_mm:.1f} mm above the platform",
    )


def float_rows(
    table: pd.DataFrame, arithmetic: Mapping[str, float], default: BipedParams
) -> list[Row]:
    """The float's rows: the budget arithmetic (check), each resolution's stance (measured:
    the hold test with bending legs) with its heights, one-leg bound and walk in the note,
    which statement gives (measured), and whether the workbook's default twin is on the
    chosen resolution (check). ``table``: :func:`octolib.biped.float.resolution_table`;
    ``arithmetic``: :func:`octolib.biped.float.float_arithmetic`; ``default``: the twin the
    notebook's other walks use."""
    t = floats.admissible(table)
    rows = [float_arithmetic_row(arithmetic)]
    rows += [resolution_stands(r) for _, r in t.iterrows()]
    try:
        chosen = floats.headline_resolution(table)
    except ValueError:
        chosen = None
    return rows + [statements_hold(t, chosen), default_on_chosen(default, chosen)]


def flight_rows(table: pd.DataFrame) -> list[Row]:
    """Does the headline twin fly (measured)? The flight share at the datasheet servo and the
    paper's budget (the first servo row at factor 1), where its speed peaks, and whether any
    swept lever gives a flight; ``table``: :func:`octolib.biped.flight.flight_table`."""
    servo = table[table["lever"] == "servo speed factor"]
    base = servo[servo["value"] == 1.0]
    if base.empty:
        raise ValueError("the flight table needs the datasheet servo (servo speed factor 1.0)")
    b = base.iloc[0]
    levers = "; ".join(
        f"{r['lever']} {r['value']:g}: flight {r['flight_share'] * 100:.1f} %, glide "
        f"{r['glide_cm_per_cycle']:.2f} cm/cycle, {r['mean_speed_cm_s']:.2f} cm/s"
        for _, r in table.iterrows()
    )
    flying = table[table["flight_share"] >= FLIGHT_SHARE_MIN]
    return [
        row(
            "a push-off lifts both feet off the floor (flight) on the chosen float",
            "implied: 14.5 cm per cycle over 5.5 CoM bumps",
            float(b["flight_share"] * 100),
            "% of the cycle",
            kind="measured",
            holds=bool(b["flight_share"] >= FLIGHT_SHARE_MIN),
            note=f"both feet out of contact and over 0.5 mm up; glide "
            f"{b['glide_cm_per_cycle']:.2f} cm per cycle, longest flight "
            f"{b['longest_flight_s']:.3f} s; advance {b['distance_per_cycle_cm']:.2f} cm per "
            f"cycle; counted from {FLIGHT_SHARE_MIN * 100:g} %",
        ),
        row(
            "the forward speed peaks at the highest point of the CoM",
            "at the highest point",
            float(b["peak_height_fraction"]),
            "of the cycle's height range",
            kind="measured",
            holds=bool(b["peak_height_fraction"] >= PEAK_AT_TOP),
            note=f"0 lowest, 1 highest, averaged over cycles; in a flight in "
            f"{b['peak_airborne_share'] * 100:.0f} % of them; top quarter counts",
        ),
        row(
            "a swept lever (servo speed, wet weight) gives a flight",
            "not stated",
            ", ".join(f"{r['lever']} {r['value']:g}" for _, r in flying.iterrows()) or "none",
            kind="measured",
            holds=bool(len(flying)),
            note=levers,
        ),
    ]


def rows(
    float_table: pd.DataFrame,
    arithmetic: Mapping[str, float],
    default: BipedParams,
    flight_table: pd.DataFrame,
    envelope_table: pd.DataFrame,
    bound_cm: Mapping[str, float],
) -> list[Row]:
    """:func:`float_rows`, :func:`flight_rows` and :func:`envelope_rows` in that order."""
    return [
        *float_rows(float_table, arithmetic, default),
        *flight_rows(flight_table),
        *envelope_rows(envelope_table, bound_cm),
    ]


def envelope_reaches(
    table: pd.DataFrame, common: pd.DataFrame, bound_cm: Mapping[str, float]
) -> Row:
    """Measured: the best advance per cycle within its reading's no-slip bound (``common``:
    the walks at the step every period was walked at) reaches the paper's 14.5 cm. An advance
    beyond its reading's bound is not the leg's stepping (slip, or the robot carried by its
    landings), so those walks are left out and named."""
    bound_of = common["reading"].map(lambda r: float(bound_cm[r]))
    legit = common[common["distance_per_cycle_cm"] <= 1.05 * bound_of]
    beyond = common[common["distance_per_cycle_cm"] > 1.05 * bound_of]
    if legit.empty:
        raise ValueError("no envelope walk stays within its reading's no-slip bound")
    best = legit.loc[legit["distance_per_cycle_cm"].idxmax()]
    per = "; ".join(
        f"{r['reading']} T={r['period_s']:g} s dt={r['timestep_s'] * 1e3:g} ms: "
        f"{r['distance_per_cycle_cm']:.2f} cm"
        for _, r in table.iterrows()
    )
    return row(
        "the envelope reaches the paper's 14.5 cm per cycle without a flight phase",
        PAPER_DISTANCE_PER_CYCLE_CM,
        float(best["distance_per_cycle_cm"]),
        "cm",
        kind="measured",
        holds=within(float(best["distance_per_cycle_cm"]), PAPER_DISTANCE_PER_CYCLE_CM),
        note=f"best within the no-slip bound: {best['reading']} reading, T = "
        f"{best['period_s']:g} s"
        + (
            "; left out beyond the bound: "
            + ", ".join(f"{r['reading']} T = {r['period_s']:g} s" for _, r in beyond.iterrows())
            if len(beyond)
            else ""
        )
        + "; "
        + per,
    )


def within_bound(reading: str, g: pd.DataFrame, bound: float) -> Row:
    """Measured: the best advance of reading ``reading``'s walks (``g``) stays within 5 % of
    its leg's no-slip bound ``bound`` (cm per cycle)."""
    top = g.loc[g["distance_per_cycle_cm"].idxmax()]
    return row(
        f"envelope ({reading} reading) stays within the leg's no-slip bound",
        f"{bound:.2f} cm per cycle (bound)",
        float(top["distance_per_cycle_cm"] / bound * 100),
        "% of the bound",
        kind="measured",
        holds=bool(top["distance_per_cycle_cm"] <= bound * 1.05),
        note=f"best {top['distance_per_cycle_cm']:.2f} cm at T = {top['period_s']:g} s; "
        "above the bound the feet slip forward or the robot is carried",
    )


def envelope_converged(table: pd.DataFrame, multi: pd.Series) -> Row:
    """Check: where a walk ran at several steps (``multi``: (reading, period) -> number of
    steps), its advance per cycle changes by at most 10 % between the two finest (relative,
    floor 0.5 cm)."""
    spreads = []
    for (reading, period), _ in multi.items():
        g = table[(table["reading"] == reading) & (table["period_s"] == period)]
        g = g.sort_values("timestep_s")
        a, b = g["distance_per_cycle_cm"].iloc[0], g["distance_per_cycle_cm"].iloc[1]
        spreads.append(abs(a - b) / max(abs(b), 0.5))
    steps = sorted(table["timestep_s"].unique())
    return row(
        "the envelope's advance per cycle is converged in the step",
        "within 10 % between the two finest steps",
        float(max(spreads) * 100),
        "%",
        kind="check",
        holds=bool(max(spreads) <= 0.1),
        note="relative change (floor 0.5 cm) over "
        + ", ".join(f"{s * 1e3:g} ms" for s in steps)
        + " at "
        + ", ".join(f"{r} T = {T:g} s" for r, T in multi.index),
    )


def landing_depth(table: pd.DataFrame) -> Row:
    """Check: the landing floors press the feet no deeper than the tank's floor does."""
    land, tank = float(table["landing_gap_mm"].max()), float(table["floor_gap_mm"].max())
    return row(
        "the landing floors press the feet no deeper than the tank's floor does",
        f"{tank:.2f} mm (tank floor)",
        land,
        "mm",
        kind="check",
        holds=bool(land <= tank),
        note=f"{int(table['reentries'].sum())} landings below the floor's level, the "
        f"deepest {table['max_landing_depth_mm'].max():.1f} mm; each lands touching its "
        "floor, which then rises back over one action",
    )


def envelope_rows(table: pd.DataFrame, bound_cm: Mapping[str, float]) -> list[Row]:
    """The envelope (orientation locked, ideal swing clearance): the best advance per cycle
    over the periods, at the step every period was walked at, against the paper's 14.5 cm and
    against the no-slip bound of each reading (``bound_cm``: reading -> cm per cycle); whether
    it converged in the step where it was walked at several (check); and how deep the landing
    floors pressed into the feet against the tank's floor (check). ``table``:
    :func:`octolib.biped.envelope.envelope_table`."""
    n_periods = table.groupby("timestep_s")["period_s"].nunique()
    common = table[table["timestep_s"] == n_periods.idxmax()]
    rows = [envelope_reaches(table, common, bound_cm)]
    rows += [
        within_bound(reading, g, float(bound_cm[reading]))
        for reading, g in common.groupby("reading")
    ]
    multi = table.groupby(["reading", "period_s"])["timestep_s"].nunique()
    multi = multi[multi >= 2]
    if len(multi):
        rows.append(envelope_converged(table, multi))
    if "landing_gap_mm" in table:
        rows.append(landing_depth(table))
    return rows
