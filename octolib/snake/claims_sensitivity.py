"""Notebook 06's sensitivity rows (Li et al. 2023): soft against rigid over the unknowns'
one-at-a-time changes, the rigid joints' hinge rule and the Morris study with its inverse
question (does a region of the unknowns reproduce 19.6 %?).

Each function takes computed tables and returns ``list[Row]`` of :mod:`octolib.core.report`;
``tests/test_snake_claims.py`` and ``tests/test_snake_elastic.py`` flip each measured verdict.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core.report import Row, row
from octolib.snake.claims_grid import PAPER_RATIO_PCT, RATIO_TOLERANCE_POINTS, finite_or


def sensitivity(table: pd.DataFrame) -> list[Row]:
    """Soft cheaper than rigid at 0.024 m/s over every one-at-a-time change of the unknowns
    (per hinge, iso-speed); and which unknown moves the ratio most (no verdict)."""
    col = "ratio per hinge_%"
    finite = table[np.isfinite(table[col])]
    worst = float(finite[col].max()) if len(finite) else float("nan")
    ok = bool(len(finite) == len(table) and worst < 100.0)
    base = table.loc[table.parameter == "default", col]
    base = float(base.iloc[0]) if len(base) else float("nan")
    moves = (
        finite[finite.parameter != "default"]
        .assign(d=lambda d: (d[col] - base).abs())
        .groupby("parameter")["d"]
        .max()
    )
    top = moves.idxmax() if len(moves) and np.isfinite(base) else "n/a"
    return [
        row(
            "soft cheaper than rigid at 0.024 m/s over the unknowns' plausible ranges",
            "soft cheaper",
            finite_or(worst, missing="no run reaches the speed"),
            "% (largest P_soft / P_rigid)",
            kind="measured",
            holds=ok,
            note=f"{len(table)} one-at-a-time runs (iso-speed, per hinge); "
            f"{len(table) - len(finite)} do not reach 0.024 m/s",
        ),
        row(
            "unknown that moves P_soft / P_rigid most",
            "not given",
            top,
            "",
            kind="not-comparable",
            note="the paper does not give stiffness, damping, torque scale or rotor inertia"
            + (f"; it moves the ratio by up to {moves.max():.0f} points" if top != "n/a" else ""),
        ),
    ]


def hinge_rule(table: pd.DataFrame) -> list[Row]:
    """P_soft / P_rigid (per hinge, iso-speed) under the three rules for the rigid joints'
    damping and armature (``rigid_hinge_scale`` 1/12, 1, 12; the sensitivity runs); holds
    if soft is cheaper under every rule. The paper gives no rule."""
    col = "ratio per hinge_%"
    base = table[table.parameter == "default"]
    rules = pd.concat([base.assign(value=1.0), table[table.parameter == "rigid_hinge_scale"]])
    if rules.empty:
        return []
    vals = {float(v): float(r) for v, r in zip(rules.value, rules[col], strict=False)}
    text = "; ".join(
        f"x{v:.3g}: " + (f"{r:.1f}" if np.isfinite(r) else "not reached")
        for v, r in sorted(vals.items())
    )
    ok = bool(all(np.isfinite(r) and r < 100.0 for r in vals.values()))
    return [
        row(
            "soft cheaper than rigid under every rule for the rigid joints' damping and armature",
            "soft cheaper",
            text,
            "% P_soft / P_rigid",
            kind="measured",
            holds=ok,
            note="rigid joint damping and rotor inertia x1/12 (series), x1 (same hinge, default), "
            "x12 (the paper's capacity rule); sensitivity sub-grid, iso-speed, per hinge",
        )
    ]


def morris_rows(indices: pd.DataFrame, runs: pd.DataFrame, note: str) -> list[Row]:
    """Global sensitivity: soft cheaper at every Morris point; the unknown with the largest
    mu*; whether any point of the documented ranges comes within 5 points of 19.6 % at
    0.024 m/s (the inverse question), with its rigid hinge rule as the plausibility test."""
    col = "ratio_per_hinge_pct"
    at_v = runs[np.isclose(runs.v_used_m_s, 0.024)] if "v_used_m_s" in runs else runs
    fallback = len(runs) - len(at_v)
    r = runs[np.isfinite(runs[col])]
    cheaper = float(np.mean(r[col] < 100)) if len(r) else float("nan")
    top = indices.iloc[0] if len(indices) and np.isfinite(indices.mu_star.iloc[0]) else None
    r_v = at_v[np.isfinite(at_v[col])]
    close = r_v.loc[(np.log(r_v[col] / PAPER_RATIO_PCT)).abs().idxmin()] if len(r_v) else None
    reach = bool(close is not None and abs(close[col] - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS)
    rows = [
        row(
            "soft cheaper than rigid at 0.024 m/s over the unknowns' documented ranges (Morris points)",
            "soft cheaper",
            100 * cheaper,
            "% of points",
            kind="measured",
            holds=bool(len(r) == len(runs) and cheaper == 1.0),
            note=f"{len(runs)} Morris points ({fallback} compared at 90 % of the slower robot's top "
            f"speed: a robot does not reach 0.024 m/s there; {len(runs) - len(r)} with no ratio, "
            f"which the verdict counts against the claim); ratio {r[col].min():.0f}-"
            f"{r[col].max():.0f} % where there is one; {note}"
            if len(r)
            else note,
        ),
        row(
            "unknown that moves P_soft / P_rigid most (Morris mu* of log2 ratio)",
            "not given",
            top.display if top is not None else "n/a",
            "",
            kind="not-comparable",
            note="the paper gives none of these unknowns"
            + (
                "; mu*: "
                + ", ".join(f"{d.display} {d.mu_star:.2f}" for d in indices.itertuples())
                + f"; {int(indices.trajectories_used.iloc[0])} trajectories"
                if top is not None
                else ""
            ),
        ),
    ]
    if close is not None:
        rows.append(
            row(
                "a region of the unknowns' ranges reproduces 19.6 % (inverse question)",
                PAPER_RATIO_PCT,
                float(close[col]),
                "% (closest point)",
                kind="measured",
                holds=reach,
                note="closest point: "
                + ", ".join(
                    f"{n} {close[n]:.3g}"
                    for n in (
                        "elastomer_modulus_pa",
                        "elastomer_retardation_s",
                        "joint_damping_nms",
                        "armature_kgm2",
                        "free_stroke_deg",
                        "rigid_hinge_scale",
                    )
                    if n in close
                )
                + f"; holds within {RATIO_TOLERANCE_POINTS:g} points; plausibility: the rigid robot's "
                f"joints there are x{close.get('rigid_hinge_scale', float('nan')):.2g} as lossy as a soft hinge",
            )
        )
    return rows
