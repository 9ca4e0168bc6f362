"""octolib.biped.claims, claims_checks, claims_trials and claims_identify: every measured
verdict holds on one crafted input and fails on another; read-backs are never measured."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.biped import claims as bc
from octolib.biped import claims_checks as cc
from octolib.biped import claims_identify as ci
from octolib.biped import claims_trials as ct
from octolib.biped import speed_trials as st
from octolib.biped.buoyancy import BuoyancyBudget
from octolib.biped.legs import LegStroke


def _metrics(**over):
    base = dict(
        mean_speed_cm_s=7.5,
        max_speed_cm_s=12.0,
        distance_per_cycle_cm=14.0,
        com_fluctuation_cm=0.65,
        cycles_over_0p8m=5.6,
        crossed_0p8m=False,
        heading_deg_per_cycle=0.1,
        lateral_drift_cm=0.0,
        max_tilt_deg=5.0,
        stable=True,
    )
    base.update(over)
    return base


def _M(good: bool):
    if good:
        rows = {
            "flat": _metrics(),
            "flat_T0.3": _metrics(mean_speed_cm_s=6.0),
            "sand": _metrics(
                mean_speed_cm_s=5.2,
                distance_per_cycle_cm=10.0,
                com_fluctuation_cm=0.95,
                cycles_over_0p8m=8.0,
            ),
            "left": _metrics(heading_deg_per_cycle=5.0),
            "right": _metrics(heading_deg_per_cycle=-5.0),
        }
    else:
        rows = {
            "flat": _metrics(
                mean_speed_cm_s=1.0,
                max_speed_cm_s=3.0,
                distance_per_cycle_cm=2.0,
                com_fluctuation_cm=0.2,
                cycles_over_0p8m=40.0,
                heading_deg_per_cycle=9.0,
            ),
            "flat_T0.3": _metrics(mean_speed_cm_s=1.0),
            "sand": _metrics(
                mean_speed_cm_s=2.0,
                distance_per_cycle_cm=3.0,
                com_fluctuation_cm=0.2,
                cycles_over_0p8m=30.0,
            ),
            "left": _metrics(heading_deg_per_cycle=-5.0),
            "right": _metrics(heading_deg_per_cycle=5.0),
        }
    return pd.DataFrame(rows).T


def _measured(rows):
    return {r.claim: r.holds for r in rows if r.kind == "measured"}


def test_walking_verdicts_flip():
    good, bad = (
        _measured(bc.walking(_M(True), 0.5, 0.3)),
        _measured(bc.walking(_M(False), 0.5, 0.3)),
    )
    assert set(good) == set(bad) and len(good) == 14
    assert all(v == "true" for v in good.values()), good
    assert all(v == "false" for v in bad.values()), bad


def test_within_is_relative_and_rejects_nan():
    assert bc.within(8.0, 7.78) and not bc.within(10.0, 7.78) and not bc.within(np.nan, 7.78)


def _stroke(bound_cm):
    return LegStroke(
        "chord",
        455.0,
        80.0,
        25.0,
        (8, 0, -149),
        (56, 0, -120),
        (-52, 0, -120),
        bound_cm * 5,
        bound_cm * 3,
        30.0,
        30.0,
        bound_cm,
        bound_cm * 0.6,
    )


def test_design_rows_are_read_backs_or_checks():
    budget = BuoyancyBudget(0.4, 3.92, 0.5, 0.3, 3.0, 3.52, 0.1, 33.0, -0.4)
    rows = bc.design(
        0.4,
        0.2,
        budget,
        25.0,
        "chord",
        180.0,
        23.3,
        {"chord": _stroke(21.6), "tangent": _stroke(7.8)},
    )
    assert {r.kind for r in rows} <= {"by-construction", "check"}
    bound = {r.claim: r.holds for r in rows if "no-slip bound" in r.claim}
    assert list(bound.values()) == ["true", "false"]


def _servo_runs(v05, v10, clear=True):
    rows = []
    for T, vs in ((0.5, v05), (1.0, v10)):
        for s, v in zip((187.5, 375.0, 750.0, np.inf), vs, strict=False):
            rows.append(
                {
                    "period_s": T,
                    "servo_speed_deg_s": s,
                    "mean_speed_cm_s": v,
                    "late_on_floor_share": 0.0 if clear else 0.6,
                    "on_floor_share": 0.1 if clear else 0.7,
                    "min_clearance_mm": 5.0 if clear else -1.0,
                }
            )
    return pd.DataFrame(rows)


def test_servo_robustness_verdicts_flip():
    good = _measured(cc.servo_robustness(_servo_runs([-1, 3, 3.5, 4], [1, 2, 2.5, 2]), 375.0))
    # backwards at ideal servos (0.5 s), less than half the speed kept (1.0 s), feet dragging
    bad = _measured(
        cc.servo_robustness(_servo_runs([1, 3, 2, -0.5], [1, 4, 1.5, 1.0], False), 375.0)
    )
    assert set(good) == set(bad) and len(good) == 4
    assert all(v == "true" for v in good.values()), good
    assert all(v == "false" for v in bad.values()), bad


def test_servo_robustness_judges_each_speed_on_the_mean_of_its_trials():
    # two trials a speed: at ideal servos one goes back, but the mean goes forward
    runs = pd.concat(
        [
            _servo_runs([-1, 3, 3.5, 4], [1, 2, 2.5, 2]),
            _servo_runs([-1, 3, 3.3, -0.4], [1, 2, 2.5, 2]),
        ]
    )
    rows = cc.servo_robustness(runs, 375.0)
    fwd = [r for r in rows if r.claim.startswith("straight walk")]
    assert [r.holds for r in fwd] == ["true", "true"]
    assert fwd[0].ours == "1.80 to 3.40" and "ideal: 1.80 +- 3.11" in fwd[0].note
    assert "over 2 runs each" in fwd[0].note
    # a single dragging trial at the datasheet speed fails the clearance (lowest, not mean)
    drag = _servo_runs([-1, 3, 3.5, 4], [1, 2, 2.5, 2], False)
    clear = cc.servo_robustness(
        pd.concat([_servo_runs([-1, 3, 3.5, 4], [1, 2, 2.5, 2]), drag]), 375.0
    )
    lifts = [r for r in clear if r.claim.startswith("swing foot")]
    assert all(r.holds == "false" for r in lifts) and "min -1.0 mm" in lifts[0].ours


def _trials(slope, sand_offset, unstable=0):
    rng = np.random.default_rng(0)
    rows = []
    for floor in ("flat", "sand"):
        for T in (0.3, 0.5, 0.7, 1.0):
            for k in range(5):
                v = slope / T + (sand_offset if floor == "sand" else 0) + rng.normal(0, 0.05)
                rows.append(
                    {
                        "floor": floor,
                        "period_s": T,
                        "trial": k,
                        "stable": True,
                        "mean_speed_cm_s": v,
                        "distance_per_cycle_cm": v * 4 * T,
                    }
                )
    df = pd.DataFrame(rows)
    df.loc[: unstable - 1, "stable"] = False
    return df


def _speed_rows(trials):
    summ = st.summarize(trials, "loo")
    trends = {f: st.speed_trend(trials, f) for f in ("flat", "sand")}
    fits = {
        f: (
            st.fit_line(g.frequency_hz, g.mean_speed_cm_s, True),
            st.fit_line(g.frequency_hz, g.mean_speed_cm_s, False),
        )
        for f, g in summ.groupby("floor")
    }
    return ct.speed_frequency(
        summ,
        trends,
        fits,
        {"classic": 0, "loo": 0},
        int(trials.stable.sum()),
        int((~trials.stable).sum()),
        5,
        2.85,
        5,
    )


def test_speed_frequency_verdicts_flip():
    # proportional to frequency, sand 5.3 at 0.3 s and slower than flat, all stable
    good = _measured(_speed_rows(_trials(1.59, -0.5)))
    # falling with frequency, sand faster than flat and far from 5.3, one trial unstable
    bad = _measured(_speed_rows(_trials(-1.0, 1.0, unstable=1)))
    judged = {k: v for k, v in good.items() if v != "n/a"}
    assert len(judged) == 7
    assert all(v == "true" for v in judged.values()), good
    assert all(bad[k] == "false" for k in judged), bad


def test_flat_speed_without_a_period_is_not_comparable():
    rows = _speed_rows(_trials(1.59, -0.5))
    r = [r for r in rows if r.claim.startswith("flat: mean speed")][0]
    assert r.kind == "not-comparable" and r.holds == "n/a"


def test_sand_slower_is_one_definition():
    assert bc.sand_slower(4.0, 5.0, 0.3).holds == "true"
    assert bc.sand_slower(5.0, 4.0, 0.3).holds == "false"
    assert bc.sand_slower(np.nan, 4.0, 0.3).holds == "false"


def _am_check(err):
    rows = [
        {
            "body": b,
            "kind": k,
            "axis": a,
            "formula": 1.0,
            "measured": 1.0,
            "dry": 1.0,
            "rel_error": err if (b, k, a) == ("balloon", "translation", "z") else 0.0,
        }
        for b in ("platform", "balloon")
        for k in ("translation", "rotation")
        for a in ("x", "y", "z")
    ]
    return pd.DataFrame(rows)


def test_added_mass_check_flips():
    good, bad = bc.added_mass(_am_check(0.001)), bc.added_mass(_am_check(0.2))
    assert good.holds == "true" and good.kind == "check"
    assert bad.holds == "false" and "balloon" in bad.ours


def test_convergence_rows_order_richardson_and_misses():
    steps = (1e-3, 5e-4, 2.5e-4)
    # v = 2 + dt (first order): 3, 2.5, 2.25 -> order 1, Richardson 2, chosen 50 % off
    (r,) = cc.convergence({"tangent": (3.0, 2.5, 2.25)}, steps)
    assert "order 1.00" in r.note and "Richardson 2.000" in r.note and r.holds == "false"
    (r,) = cc.convergence({"sand floor": (2.001, 2.0005, 2.00025)}, steps)
    assert r.holds == "true" and r.kind == "check"
    # oscillatory: judged by the spread, 10 % fails, 0.5 % holds
    (r,) = cc.convergence({"chord": (1.0, 1.1, 1.05)}, steps)
    assert r.holds == "false" and "oscillatory" in r.note
    (r,) = cc.convergence({"chord": (3.557, 3.593, 3.584)}, steps)
    assert r.holds == "true" and "oscillatory" in r.note
    # moving away as the step shrinks: no convergence
    (r,) = cc.convergence({"chord": (1.0, 1.1, 1.3)}, steps)
    assert r.holds == "false" and "not converging" in r.note


def test_periodic_and_anchored_rows():
    from octolib.biped.walk_metrics import SteadyState

    ok = SteadyState(3, 8, 0.2, 1.0, (1.0, 3.0, 4.0, 4.1, 3.9, 4.0, 4.0, 4.1, 4.0, 3.9, 4.0))
    no = SteadyState(0, 0, 3.0, 1.0, (1.0, -2.0, 4.0, 0.0))
    rows = bc.periodic({"flat": ok, "sand": no}, 8)
    assert [r.holds for r in rows] == ["true", "true", "false", "false"]
    bends = pd.DataFrame(
        {
            "reading": ["tangent", "chord"],
            "young_modulus_pa": [1e6, 2e6],
            "cable_stiffness_n_m": [95.0, 900.0],
            "bend_deg": [25.3, 24.6],
        }
    )
    assert bc.anchored_legs(bends).holds == "true"
    bends.loc[1, "bend_deg"] = 23.5
    assert bc.anchored_legs(bends).holds == "false"


def _ident(good: bool):
    from octolib.biped import identify

    def r(v, d, dz):
        return {"mean_speed_cm_s": v, "distance_per_cycle_cm": d, "com_fluctuation_cm": dz}

    if good:
        preds = {
            "flat T=0.3": r(9.0, 10.8, 0.60),
            "flat T=0.5": r(7.8, 15.6, 0.66),
            "flat T=1": r(4.0, 16.0, 0.7),
            "sand": r(5.2, 10.2, 0.95),
            "sand lo": r(5.5, 6.6, 0.9),
            "sand hi": r(4.9, 5.9, 1.0),
        }
    else:
        preds = {
            "flat T=0.3": r(1.0, 1.2, 0.60),
            "flat T=0.5": r(4.0, 8.0, 0.2),
            "flat T=1": r(2.0, 8.0, 0.7),
            "sand": r(1.5, 1.8, 0.3),
            "sand lo": r(1.2, 1.4, 0.3),
            "sand hi": r(1.6, 1.9, 0.3),
        }
    P = pd.DataFrame(preds).T
    idx = pd.DataFrame(
        [
            {
                "output": "mean_speed_cm_s",
                "unknown": n,
                "mu_star": 3.0 - i,
                "mu": 0.0,
                "sigma": 0.1,
                "mu_star_conf": 0.1,
                "rank": i + 1,
            }
            for i, n in enumerate(identify.FLAT_UNKNOWNS)
        ]
    )
    grid = np.array([200.0, 450.0, 1000.0])
    gr = pd.DataFrame({"mean_speed_cm_s": [3.0, 8.0, 1.0]})
    return identify.Identification(
        pd.DataFrame(),
        pd.DataFrame(),
        idx,
        {"servo_speed_deg_s": 430.0},
        {"servo_speed_deg_s": grid},
        {"servo_speed_deg_s": gr},
        good,
        P,
        (0.3, 0.5, 1.0),
    )


def test_identification_verdicts_flip_and_fits_are_not_measured():
    good, bad = ci.identification(_ident(True)), ci.identification(_ident(False))
    mg, mb = _measured(good), _measured(bad)
    assert set(mg) == set(mb) and len(mg) == 7
    assert all(v == "true" for v in mg.values()), mg
    assert all(v == "false" for v in mb.values()), mb
    kinds = {r.claim: r.kind for r in good}
    assert kinds["calibrated servo_speed_deg_s (fit on the flat 7.78 cm/s)"] == "by-construction"
    assert kinds["flat mean speed at the calibrated value (T = 0.5 s)"] == "by-construction"
    assert [r for r in good if r.kind == "not-comparable"][0].holds in (None, "", "n/a")


def test_a_trend_with_one_swap_in_four_periods_holds_and_two_swaps_do_not():
    from dataclasses import replace

    def trend(speeds):
        ident = _ident(True)
        P = ident.predictions.copy()
        for T, v in zip((0.3, 0.5, 0.7, 1.0), speeds, strict=False):
            P.loc[f"flat T={T:g}", "mean_speed_cm_s"] = v
        rows = ci.identification(replace(ident, predictions=P, periods_s=(0.3, 0.5, 0.7, 1.0)))
        return [r for r in rows if "rises with frequency" in r.claim][0]

    one = trend([1.82, 2.06, 1.70, 1.01])  # rho = 0.8 exactly in ranks
    assert one.holds in (True, "true") and abs(float(one.ours) - 0.8) < 1e-9
    two = trend([1.70, 2.06, 1.82, 1.01])  # rho = 0.4
    assert two.holds in (False, "false")


def test_morris_forward_flips_and_names_the_heavy_runs():
    ok = pd.DataFrame(
        {
            "mean_speed_cm_s": [0.5, 1.2, 2.0],
            "wet_weight_n": [0.1, 0.5, 0.2],
            "bend_reading": ["tangent", "chord", "tangent"],
        }
    )
    bad = ok.assign(mean_speed_cm_s=[0.5, -0.2, 2.0])
    (good,), (fail,) = ci.morris_forward(ok), ci.morris_forward(bad)
    assert good.kind == "measured" and good.holds in (True, "true")
    assert fail.holds in (False, "false") and "wet weight 0.50-0.50 N" in fail.note
    assert "the 2 runs lighter than 0.50 N all walk forward" in fail.note
    assert ci.morris_forward(pd.DataFrame()) == []


def test_speed_frequency_rows_with_sand_at_one_period_judge_sand_at_that_period_only():
    trials = _trials(1.59, -0.5)
    one = trials[(trials.floor == "flat") | np.isclose(trials.period_s, trials.period_s.min())]
    summ = st.summarize(one, "loo")
    g = summ[summ.floor == "flat"]
    fits = {
        "flat": (
            st.fit_line(g.frequency_hz, g.mean_speed_cm_s, True),
            st.fit_line(g.frequency_hz, g.mean_speed_cm_s, False),
        )
    }
    rows = ct.speed_frequency(
        summ,
        {"flat": st.speed_trend(one, "flat")},
        fits,
        {"classic": 0, "loo": 0},
        int(one.stable.sum()),
        0,
        5,
        2.85,
        5,
    )
    claims = [r.claim for r in rows]
    assert not any(c.startswith("sand: speed") for c in claims)
    assert any(c.startswith("sand: mean speed at T = 0.3") for c in claims)


def test_repeatability_rows_judge_the_spread_at_the_chosen_step():
    speeds = {
        # chaotic at 1 ms (sign flips), repeatable at 0.25 ms
        "tangent": {
            1e-3: [-0.40, 0.60, 0.48],
            5e-4: [0.77, 0.67, 0.68],
            2.5e-4: [0.92, 0.93, 0.94],
        },
        "sand floor": {1e-3: [0.200, 0.201, 0.2005], 5e-4: [0.21, 0.21, 0.21]},
    }
    chaotic, steady = cc.repeatability(speeds, 1e-3, 1e-3)
    assert chaotic.holds == "false" and chaotic.kind == "check" and float(chaotic.ours) > 100
    assert "0.25 ms: 0.920 to 0.940 cm/s" in chaotic.note and "3 runs per step" in chaotic.note
    assert steady.holds == "true" and float(steady.ours) == pytest.approx(0.5, abs=0.01)
    assert "1 um of cable" in steady.claim
    (missing,) = cc.repeatability({"chord": {5e-4: [1.0, 1.0]}}, 1e-3, 1e-3)
    assert missing.holds == "false" and missing.ours == "no run at the chosen step"


def test_step_bias_compares_the_mean_change_with_the_run_spread():
    speeds = {
        # the step moves the mean (0.62 -> 0.72) by more than one run's sd (about 0.02)
        "tangent": {1e-3: [0.60, 0.64, 0.63], 5e-4: [0.78, 0.67, 0.70]},
        # the mean moves 0.01, the runs spread by about 0.05: the step is below the noise
        "sand floor": {2.5e-4: [0.90, 0.95, 1.00], 1.25e-4: [0.96, 0.91, 1.01]},
    }
    moved = cc.step_bias({"tangent": speeds["tangent"]}, 1e-3)[0]
    assert moved.holds == "false" and moved.kind == "check"
    assert "3 runs per step" in moved.note and "0.623" in moved.note
    (noise,) = cc.step_bias({"sand floor": speeds["sand floor"]}, 2.5e-4)
    assert noise.holds == "true" and noise.ours == "0.010 vs 0.050 (one run's sd)"
    # a repeatable walk is judged by the 2 % tolerance: 0.1 % holds, 3 % does not
    (tight,) = cc.step_bias({"tangent": {2.5e-4: [3.585, 3.584], 1.25e-4: [3.582, 3.581]}}, 2.5e-4)
    assert tight.holds == "true" and tight.ours.startswith("0.003 vs 0.072 (2 % of the mean")
    (off,) = cc.step_bias({"tangent": {2.5e-4: [3.585, 3.584], 1.25e-4: [3.48, 3.48]}}, 2.5e-4)
    assert off.holds == "false"
    # one run per step has no spread, and a chosen step without its half is not measured
    (one,) = cc.step_bias({"chord": {1e-3: [1.0], 5e-4: [1.1]}}, 1e-3)
    assert one.holds == "false"
    (none,) = cc.step_bias({"chord": {5e-4: [1.0, 1.1]}}, 5e-4)
    assert none.holds == "false" and "not measured" in none.ours


def test_physics_rows_name_the_steps_they_compare():
    rows = cc.physics(10.0, True, {"tangent": (1.00, 1.02)}, 5, (2.5e-4, 1.25e-4))
    assert rows[0].holds == "true"
    assert rows[1].holds == "true" and "0.25 and 0.125 ms" in rows[1].note
    (bad,) = cc.physics(10.0, True, {"chord": (1.00, 1.10)}, 5, (2.5e-4, 1.25e-4))[1:]
    assert bad.holds == "false"


def test_step_checks_are_the_four_timestep_rows_of_one_table():
    steps = (2.5e-4, 1.25e-4, 6.25e-5)
    speeds = {"tangent": {2.5e-4: [0.60, 0.61], 1.25e-4: [0.62, 0.62], 6.25e-5: [0.625, 0.63]}}
    rows = cc.step_checks(speeds, steps, 1e-3)
    assert [r.claim.split(" (")[0] for r in rows] == [
        "timestep converged",
        "walk repeatable at the chosen 0.25 ms",
        "timestep converged",
        "step error within 2 % or the run-to-run spread",
    ]
    assert "0.600, 0.620, 0.625" in rows[0].note  # the configured runs
    assert "mean of 2 runs" in rows[2].claim and "0.605, 0.620, 0.627" in rows[2].note


def test_a_missing_number_says_why_it_is_missing():
    # a walk that does not advance never covers 0.8 m (inf), which is not a stopped run (nan)
    assert bc._num(2.5) == 2.5
    assert bc._num(float("inf")) == "never (the walk does not advance)"
    assert bc._num(float("nan")) == "not measured (run stopped before a whole cycle)"
    assert bc._num(float("nan"), "no run") == "no run"


def test_extension_rows_are_ours_and_flip():
    good = bc.extension(_M(True), "lifted", 0.5)
    bad = bc.extension(_M(False), "lifted", 0.5)
    assert [r.claim for r in good] == [r.claim for r in bad] and len(good) == 3
    assert all(r.claim.startswith("ours (lifted, not the paper's gait)") for r in good)
    assert [r.holds for r in good] == ["true"] * 3 and [r.holds for r in bad] == ["false"] * 3


def test_turn_and_heading_rows_are_one_function_each():
    assert bc.turns_left(3.0).holds == "true" and bc.turns_left(-3.0).holds == "false"
    assert bc.turns_right(-3.0).holds == "true" and bc.turns_right(3.0).holds == "false"
    assert bc.keeps_heading(0.5, 3.0, -3.0, "x").holds == "true"
    assert bc.keeps_heading(4.0, 3.0, -3.0, "x").holds == "false"


def test_group_functions_only_list_their_rows():
    """``walking`` is its row functions in the table's order (the prose lives with them)."""
    M = _M(True)
    rows = bc.walking(M, 0.5, 0.3)
    left, right = M.loc["left", "heading_deg_per_cycle"], M.loc["right", "heading_deg_per_cycle"]
    assert rows[-3:] == [
        bc.turns_left(left),
        bc.turns_right(right),
        bc.keeps_heading(
            M.loc["flat", "heading_deg_per_cycle"], left, right, "gait straight, servo 375 deg/s"
        ),
    ]
