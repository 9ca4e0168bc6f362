"""Notebook 04's rows of the standing twin (:mod:`octolib.biped.stance`): the hold test's
pitch stiffness against the wet weight, where it changes sign, and the rigid-body bound on
one leg.

One row, one function (as in :mod:`octolib.biped.claims`); :func:`stance` lists them in the
claims table's order.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from octolib.biped.params import BipedParams
from octolib.core.report import Row, row


def nearest(t: pd.DataFrame, wet_weight_n: float) -> pd.Series:
    """The row of the stiffness table ``t`` at the wet weight nearest ``wet_weight_n`` (N)."""
    return t.iloc[int(np.argmin(np.abs(t["wet_weight_n"].to_numpy() - wet_weight_n)))]


def hold_test_matches(t: pd.DataFrame, tol: float) -> Row:
    """Check of the test, not of the robot: on frozen legs the hold test's pitch stiffness
    matches the rigid-body formula sum (L - W) z within ``tol`` (relative) at every wet
    weight of ``t``."""
    rel = (t["rigid_legs_n_m_rad"] - t["rigid_estimate_n_m_rad"]).abs() / t[
        "rigid_estimate_n_m_rad"
    ].abs()
    worst = t.loc[rel.idxmax()]
    return row(
        "pitch hold test on frozen legs matches the rigid-body formula sum (L - W) z",
        "formula",
        f"worst {rel.max() * 100:.1f} % (at {worst['wet_weight_n']:g} N)",
        "%",
        kind="check",
        holds=bool(rel.max() <= tol),
        note=f"frozen legs {worst['rigid_legs_n_m_rad']:+.4f} vs formula "
        f"{worst['rigid_estimate_n_m_rad']:+.4f} N m/rad; a check of the test, not of the robot",
    )


def stands_upright(t: pd.DataFrame, at: pd.Series) -> Row:
    """Measured: at the wet weight nearest the paper's budget (``at``) the stance with bending
    legs resists pitch (stiffness > 0), as a robot that stands and walks upright must; the
    note gives the stiffness at every wet weight."""
    per_w = ", ".join(
        f"{w:g} N: {v:+.4f}" for w, v in zip(t["wet_weight_n"], t["stiffness_n_m_rad"], strict=True)
    )
    k = float(at["stiffness_n_m_rad"])
    return row(
        f"standing twin resists pitch at the paper's wet weight ({at['wet_weight_n']:.2f} N)",
        "stands upright",
        k,
        "N m/rad",
        kind="measured",
        holds=bool(k > 0),
        note=f"pitch stiffness of the stance in the original pose, bending legs (> 0 restores); "
        f"by wet weight: {per_w}; settle drift at most {t['drift_n_m'].max():.1e} N m",
    )


def loses_stiffness(t: pd.DataFrame, params: BipedParams) -> Row:
    """Measured, no verdict (the paper states none): the wet weight where the stiffness
    changes sign, against the rigid-body formula's, and the balloon radius that moves the
    paper's budget as far."""
    from octolib.biped.stance import zero_crossing_n

    paper_wet_weight_n = params.target_wet_weight_n()
    # d(lift)/d(radius) of the paper's two balloons, N per mm: 3 L / r
    lift_per_mm = 3 * params.paper_balloon_lift_n() / params.balloon_radius_mm
    w0 = zero_crossing_n(t)
    w0_rigid = zero_crossing_n(t, "rigid_estimate_n_m_rad")
    return row(
        "wet weight above which the standing twin loses its pitch stiffness",
        "not stated",
        "none in the range" if w0 is None else round(w0, 3),
        "N",
        kind="measured",
        holds=None,
        note="rigid-body formula: "
        + ("no sign change in the range" if w0_rigid is None else f"{w0_rigid:.3f} N")
        + "; the legs' bending under the load takes the difference away"
        + (
            ""
            if w0 is None
            else f"; the paper's budget ({paper_wet_weight_n:.3f} N) is "
            f"{paper_wet_weight_n - w0:+.3f} N from it, as far as "
            f"{abs(paper_wet_weight_n - w0) / lift_per_mm:.2f} mm of balloon radius moves it "
            f"(the two {params.balloon_radius_mm / 10:g} cm balloons lift {lift_per_mm:.2f} N "
            "more per mm)"
        ),
    )


def one_leg_lifts(t: pd.DataFrame, at: pd.Series) -> Row:
    """By construction (the rigid-body bound of :func:`octolib.biped.stance.single_support`):
    at the paper's budget (``at``) the small-angle lean on one foot stays below the lifted
    foot's touchdown angle, so the swing foot can leave the floor."""
    lean, touch = float(at["one_leg_lean_deg"]), float(at["one_leg_touchdown_deg"])
    per_lean = ", ".join(
        f"{w:g} N: {v:.1f}" for w, v in zip(t["wet_weight_n"], t["one_leg_lean_deg"], strict=True)
    )
    return row(
        f"on one leg the swing foot can leave the floor at the paper's wet weight "
        f"({at['wet_weight_n']:.2f} N; rigid-body bound: lean < touchdown)",
        "lifts",
        "no upright equilibrium" if not np.isfinite(lean) else lean,
        "deg",
        kind="by-construction",
        holds=bool(lean < touch),
        note=f"net weight {at['one_leg_offset_mm']:.0f} mm beside the stance foot over the "
        f"rigid roll stiffness about it (small-angle lean, deg, by wet weight: {per_lean}); "
        f"the lifted foot lands at {touch:.1f} deg (its F bend under water over the leg "
        "spacing); bending legs only lean further, so a failed bound means the swing foot "
        "cannot stay up",
    )


def heaviest_one_leg(t: pd.DataFrame) -> Row:
    """By construction, no verdict: the heaviest wet weight at which the rigid robot can
    stand on one leg, the zero of k theta_touchdown - W_net d. That margin is linear in the
    wet weight (the lift changes at fixed heights), so the interpolated zero is where the
    lean meets the touchdown angle."""
    from octolib.biped.stance import zero_crossing_n

    t = t.assign(
        one_leg_margin_n_m=t["rigid_estimate_n_m_rad"] * np.radians(t["one_leg_touchdown_deg"])
        - t["wet_weight_n"] * t["one_leg_offset_mm"] * 1e-3
    )
    w1 = zero_crossing_n(t, "one_leg_margin_n_m")
    return row(
        "heaviest wet weight at which the rigid robot can stand on one leg",
        "not stated",
        "none in the range" if w1 is None else round(w1, 3),
        "N",
        kind="by-construction",
        holds=None,
        note="where the rigid lean on one foot reaches the lifted foot's touchdown angle: "
        "the zero of k theta - W_net d (the formula's stiffness times the touchdown angle, "
        "less the net weight's moment), which is linear in the wet weight, interpolated",
    )


def stance(
    table: pd.DataFrame,
    params: BipedParams,
    alternatives: Mapping[str, object] | None = None,
    tol: float = 0.1,
) -> list[Row]:
    """The standing twin's pitch stiffness (:func:`octolib.biped.stance.stiffness_table`):
    the hold test checked on frozen legs against the rigid-body formula
    (:func:`hold_test_matches`), the stance at the wet weight nearest the paper's budget
    (``params``; :func:`stands_upright`), the wet weight where the stiffness changes sign
    (:func:`loses_stiffness`); then the rigid-body bound on one leg
    (:func:`one_leg_lifts`, :func:`heaviest_one_leg`); with ``alternatives`` (label ->
    one-leg bound), last the row of :func:`one_leg_alternatives`."""
    t = table.sort_values("wet_weight_n")
    at = nearest(t, params.target_wet_weight_n())
    rows = [
        hold_test_matches(t, tol),
        stands_upright(t, at),
        loses_stiffness(t, params),
        one_leg_lifts(t, at),
        heaviest_one_leg(t),
    ]
    if alternatives is not None:
        rows.append(one_leg_alternatives(alternatives))
    return rows


def one_leg_alternatives(bounds: Mapping[str, object]) -> Row:
    """Does any documented alternative of the twin at the paper's budget let the swing foot
    leave the floor, by the rigid-body bound on one leg
    (:class:`octolib.biped.stance.SingleSupport`, by-construction)? ``bounds`` maps each
    alternative's label to its bound; the note gives each lean against its touchdown."""
    if not bounds:
        raise ValueError("one_leg_alternatives needs at least one alternative")
    ok = [k for k, b in bounds.items() if b.possible]
    note = "; ".join(
        f"{k}: lean {b.lean_deg:.1f} vs touchdown {b.touchdown_deg:.1f} deg"
        for k, b in bounds.items()
    )
    return row(
        "a documented alternative of the twin stands on one leg at the paper's wet weight "
        "(rigid-body bound)",
        "lifts",
        ", ".join(ok) if ok else "none",
        kind="by-construction",
        holds=bool(ok),
        note=note + "; the bound does not depend on the foot's size, only on the heights and "
        "the spacing",
    )
