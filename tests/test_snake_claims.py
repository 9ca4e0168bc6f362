"""Notebook 06's claims: every measured verdict holds on one crafted input and fails on another."""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.snake import claims_grid as cg
from octolib.snake import claims_sensitivity as cse
from octolib.snake import claims_twin as ct

NOTE = cg.run_note(10, 1000)


def _verdict(rows, start):
    (r,) = [r for r in rows if r.claim.startswith(start)]
    return r.held


def _head(ratio_pct):
    return pd.DataFrame(
        {
            "reading": ["per hinge"],
            "method": ["contour"],
            "P_soft_w": [1.0],
            "P_rigid_w": [1.0],
            "ratio_pct": [ratio_pct],
            "note": [""],
        }
    )


def test_headline_within_five_points():
    assert cg.headline(_head(21.0), 0.024, NOTE)[0].held is True
    assert cg.headline(_head(61.0), 0.024, NOTE)[0].held is False
    missing = cg.headline(_head(np.nan), 0.024, NOTE)[0]
    assert missing.held is False and "does not reach" in missing.ours
    assert all(r.kind == "measured" for r in cg.headline(_head(21.0), 0.024, NOTE))


def test_run_note_says_when_runs_are_short():
    assert "shorter" in cg.run_note(5, 250) and "shorter" not in cg.run_note(5, 1000)


def test_contour_comparison_below_and_gap():
    v = np.linspace(0.01, 0.04, 8)
    rigid = 10 * v
    good = cg.contour_comparison(v, 5 * v, rigid, NOTE)  # gap 5 v grows
    assert _verdict(good, "soft lower contour below") is True and _verdict(good, "gap") is True
    bad = cg.contour_comparison(v, 12 * v, rigid, NOTE)
    assert _verdict(bad, "soft lower contour below") is False and _verdict(bad, "gap") is False
    shrinking = cg.contour_comparison(
        v, rigid - 0.5 + 10 * v, rigid, NOTE
    )  # gap 0.5 - 10 v shrinks
    assert _verdict(shrinking, "gap") is False
    none = cg.contour_comparison(np.array([]), np.array([]), np.array([]), NOTE)
    assert [r.held for r in none] == [False, False]


def test_speed_variation():
    assert cg.speed_variation({"rigid": 0.3, "soft": 0.1})[0].held is True
    assert cg.speed_variation({"rigid": 0.1, "soft": 0.3})[0].held is False


def test_ablations():
    limits = {1.0: 1.05, 2.0: 1.0, 3.0: 1.0, 6.0: 1.0, 9.0: 1.0, 12.0: 1.0}
    binding = {k: 50.0 for k in limits}
    ok = cg.ablations(
        {12.0: 3.0, 24.0: 2.0, 36.0: 1.0, 48.0: 1.5},
        0.024,
        limits,
        0.024,
        binding,
        NOTE,
        {0.25: 3.0, 0.5: 2.0, 12.0: 1.0},
        0.01,
    )
    assert _verdict(ok, "original rigid range 36") is True
    assert _verdict(ok, "torque-limit contours") is True
    assert _verdict(ok, "torque limits >= 2") is True
    assert [r.kind for r in ok if r.claim.startswith("contour power with torque limits")] == [
        "not-comparable"
    ]
    bad = cg.ablations(
        {12.0: 3.0, 24.0: 0.5, 36.0: 1.0, 48.0: 1.5},
        0.024,
        {**limits, 1.0: 2.0, 12.0: 1.1},
        0.024,
        binding,
        NOTE,
    )
    assert _verdict(bad, "original rigid range 36") is False
    assert _verdict(bad, "torque-limit contours") is False
    assert _verdict(bad, "torque limits >= 2") is False


def _sens(ratios):
    return pd.DataFrame(
        {
            "parameter": ["default", "joint_damping_nms", "armature_kgm2"],
            "value": [np.nan, 0.0, 1e-7],
            "ratio per hinge_%": ratios,
            "ratio per segment_%": ratios,
            "unstable": [0, 0, 0],
        }
    )


def test_sensitivity_soft_cheaper_over_ranges():
    rows = cse.sensitivity(_sens([60.0, 84.0, 55.0]))
    assert rows[0].held is True and rows[1].ours == "joint_damping_nms"
    assert cse.sensitivity(_sens([60.0, 120.0, 55.0]))[0].held is False
    assert cse.sensitivity(_sens([60.0, np.nan, 55.0]))[0].held is False  # a run misses the speed


# the PPO rows are tested in tests/test_snake_rl.py (test_ppo_claims_can_hold_and_fail)


def test_checks():
    tow = pd.DataFrame(
        {
            "along_viscous_vs_box": [1.0, 1.01],
            "across_quadratic_vs_box": [1.0, 0.99],
            "yaw_viscous_vs_box": [1.0, 2.0],
        },
        index=["box", "soft"],
    )
    budgets = {"soft": {"closure": 0.01}, "rigid": {"closure": 0.002}}
    rows = ct.checks(tow, 1.0, budgets)
    assert all(r.kind == "check" for r in rows) and [r.held for r in rows] == [True, True, True]
    tow.loc["soft", "along_viscous_vs_box"] = 3.4
    budgets["rigid"]["closure"] = 0.1
    assert [r.held for r in ct.checks(tow, 6.0, budgets)] == [False, False, False]


def test_context_rows_are_not_measured():
    rows = cg.context(3600, "paper", {"soft": 0.05, "rigid": 0.04}, {"soft": 0})
    assert [r.kind for r in rows] == ["by-construction", "not-comparable"]


def _rule_table(soft_cheaper_everywhere: bool) -> pd.DataFrame:
    capacity = 40.0 if soft_cheaper_everywhere else 130.0
    return pd.DataFrame(
        {
            "parameter": ["default", "rigid_hinge_scale", "rigid_hinge_scale"],
            "value": [np.nan, 1 / 12, 12.0],
            "ratio per hinge_%": [70.0, 34.0, capacity],
            "ratio per segment_%": [60.0, 30.0, 50.0],
            "unstable": [0, 0, 0],
        }
    )


def test_hinge_rule_flips():
    assert cse.hinge_rule(_rule_table(True))[0].held is True
    bad = cse.hinge_rule(_rule_table(False))[0]
    assert bad.held is False and "x12: 130.0" in bad.ours


def _head(ratio: float) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "reading": ["per hinge"],
            "method": ["contour"],
            "P_soft_w": [1e-5],
            "P_rigid_w": [1e-5 * 100 / ratio],
            "ratio_pct": [ratio],
            "note": [""],
        }
    )


def test_paper_record_flips_and_stale_is_not_judged():
    assert cg.paper_record(_head(21.0), "rec", True, 0.024)[0].held is True
    assert cg.paper_record(_head(80.0), "rec", True, 0.024)[0].held is False
    stale = cg.paper_record(_head(21.0), "rec", False, 0.024)[0]
    assert stale.held is None and "full grid" in stale.claim and stale.kind == "measured"
    missing = cg.paper_record(None, "", False, 0.024)[0]
    assert missing.kind == "not-comparable" and missing.held is None
