"""The crossed convergence study on the headline gaits (octolib.snake.convergence), its
claims (octolib.snake.claims_segment) and the eq. 6 readings (octolib.snake.variants),
on crafted tables whose limits are known, and once on the twin."""

from __future__ import annotations

import itertools

import matplotlib
import numpy as np
import pandas as pd
import pytest

from octolib.core import profiles
from octolib.snake import budget, twin, variants
from octolib.snake import claims_segment as cs
from octolib.snake import convergence as conv

matplotlib.use("Agg")
P = twin.SnakeParams()
STEPS, TCS, ARMS = (0.0025, 0.00125, 0.000625), (0.02, 0.01, 0.005), (1.2e-7, 6e-8, 3e-8)
DIAG = (0.00125, 0.000625, 0.0003125)


def _crossed(c_step: float, c_tc: float, c_arm: float, steps=STEPS, tcs=TCS) -> pd.DataFrame:
    """f = 1 + c_step h/h0 + c_tc tc/tc0 + c_arm J/J0 (first order in each knob): the limit
    of all three -> 0 is 1, and the chosen setting's error is c_step + c_tc + c_arm."""
    rows = []
    for robot in ("soft", "rigid"):
        for dt, tc, arm in itertools.product(steps, tcs, ARMS):
            f = 1 + c_step * dt / steps[-1] + c_tc * tc / tcs[-1] + c_arm * arm / ARMS[-1]
            row = {
                "robot": robot,
                "role": "headline",
                "omega": 1.1,
                "amplitude": 0.4,
                "phi_deg": 36.0,
                "step_s": dt,
                "timeconst_s": tc,
                "armature_kgm2": arm,
                "unstable": False,
            }
            row.update({m: f for m in conv.CROSSED_METRICS})
            rows.append(row)
    return pd.DataFrame(rows)


def test_crossed_limits_find_the_limit_of_all_three_knobs_and_the_order():
    params = P.with_(physics_dt_s=0.000625, limit_timeconst_s=0.005)  # the finest corner
    good = conv.crossed_limits(_crossed(0.004, 0.005, 0.006), params)
    assert good.limit.to_numpy() == pytest.approx(1.0, abs=1e-12)
    assert good.order_step.to_numpy() == pytest.approx(1.0)
    assert good.err_chosen_pct.to_numpy() == pytest.approx(1.5)
    assert good.within.all()
    bad = conv.crossed_limits(_crossed(0.004, 0.005, 0.03), params)
    assert bad.err_chosen_pct.to_numpy() == pytest.approx(3.9) and not bad.within.any()
    rows = cs.crossed_convergence(good, "setting", "note")
    assert len(rows) == 2 * len(conv.CROSSED_METRICS) and all(r.held for r in rows)
    assert not any(r.held for r in cs.crossed_convergence(bad, "setting", "note"))


def test_series_convergence_tells_a_converging_series_from_a_growing_one():
    base = {
        "robot": "soft",
        "role": "headline",
        "omega": 1.1,
        "amplitude": 0.4,
        "phi_deg": 36.0,
        "step_s": 3.125e-4,
        "armature_kgm2": 0.0,
        "unstable": False,
    }
    tcs = (0.005, 0.0025, 0.00125)
    conv_rows = [
        base | {"timeconst_s": t} | {m: 1 + 0.01 * t / 0.00125 for m in conv.CROSSED_METRICS}
        for t in tcs
    ]
    grow = [
        base | {"timeconst_s": t} | {m: 39.2 + 12 * i for m in conv.CROSSED_METRICS}
        for i, t in enumerate(tcs)
    ]
    flat = [base | {"timeconst_s": t} | {m: 0.0243 for m in conv.CROSSED_METRICS} for t in tcs]
    assert conv.series_convergence(pd.DataFrame(flat)).converges.all()  # no order, still flat
    ok = conv.series_convergence(pd.DataFrame(conv_rows))
    no = conv.series_convergence(pd.DataFrame(grow))
    assert ok.converges.all() and not no.converges.any()
    assert [r.held for r in cs.zero_armature(no, "")] == [False] * len(conv.CROSSED_METRICS)


def test_headline_gaits_pick_the_iso_speed_gait_and_its_table1_neighbours():
    rows = []
    for robot, w_best in (("soft", 1.1), ("rigid", 1.6)):
        for w in (0.6, 1.1, 1.6, 2.1):
            for a in (0.2, 0.4, 0.6):
                p = (1 + abs(w - w_best)) * a
                rows.append(
                    {
                        "robot": robot,
                        "omega": w,
                        "amplitude": a,
                        "phi_deg": 36.0,
                        "speed_m_s": 0.06 * a,
                        "power_w": p,
                        "unstable": False,
                    }
                )
    g = conv.headline_gaits(pd.DataFrame(rows), 0.024, 1)
    soft = g[g.robot == "soft"].set_index("role")
    assert soft.loc["headline", "omega"] == 1.1 and soft.loc["headline", "amplitude"] == 0.4
    assert set(soft.index) == {"headline", "omega -1", "omega +1"}
    assert soft.loc["omega +1", "omega"] == 1.6
    with pytest.raises(ValueError, match="rigid robot reaches no 0.5 m/s"):
        conv.headline_gaits(
            pd.DataFrame(rows).assign(
                speed_m_s=lambda d: np.where(d.robot == "rigid", 0.0, 1.25 * d.amplitude)
            ),
            0.5,
            1,
        )


def test_readings_and_variant_claims_flip_with_the_ratio():
    t = pd.DataFrame(
        [
            {
                "reading": "per hinge, physics-step average (ours)",
                "column": "x",
                "headline": False,
                "ratio_iso_pct": 20.0,
                "ratio_contour_pct": 21.0,
                "soft_gait": "a",
                "rigid_gait": "b",
            }
        ]
    )
    assert cs.readings(t, "")[0].held is True
    assert cs.readings(t.assign(ratio_iso_pct=60.0), "")[0].held is False
    v = pd.DataFrame(
        [
            {
                "twin": "paper's segment (headline)",
                "reading": "per hinge",
                "soft_top_m_s": 0.04,
                "rigid_top_m_s": 0.05,
                "both_reach": True,
                "ratio_iso_pct": 70.0,
                "ratio_contour_pct": 71.0,
                "soft_gait": "",
                "rigid_gait": "",
            },
            {
                "twin": "water viscosity on every body (literal fluid)",
                "reading": "per hinge",
                "soft_top_m_s": 0.001,
                "rigid_top_m_s": 0.03,
                "both_reach": False,
                "ratio_iso_pct": np.nan,
                "ratio_contour_pct": np.nan,
                "soft_gait": "",
                "rigid_gait": "",
            },
        ]
    )
    assert cs.variants(v, "")[0].held is False
    assert cs.literal_fluid(v, "")[0].held is False
    assert cs.literal_fluid(v.assign(both_reach=True), "")[0].held is True


def test_eq6_per_control_step_is_sampled_once_per_interval_on_the_twin():
    """On the twin: eq. 6 per control step against a hand-made reading of the same run
    (torque held over each interval times the joint velocity at its end), and the net power
    the same however omega is sampled."""
    import mujoco

    model = twin.build_model("rigid", P)
    data = mujoco.MjData(model)
    tau = twin.gait_torques(0.3, 1.6, np.radians(54), 50, 12, P.torque_scale_nm)
    ctrl = twin.expand_controls(tau, model, P.substeps)
    dofs = model.jnt_dofadr[model.actuator_trnid[:, 0]]
    p_end, v_int = [], []
    for k in range(50):
        q0 = data.qpos[model.jnt_qposadr[model.actuator_trnid[:, 0]]].copy()
        for i in range(P.substeps):
            data.ctrl[:] = ctrl[k * P.substeps + i]
            mujoco.mj_step(model, data)
        q1 = data.qpos[model.jnt_qposadr[model.actuator_trnid[:, 0]]]
        p_end.append(np.abs(tau[k][twin.channel_map(model)] * data.qvel[dofs]).sum())
        v_int.append((tau[k][twin.channel_map(model)] * (q1 - q0) / twin.CONTROL_DT_S).sum())
    run = budget.simulate_gait("rigid", 0.3, 1.6, 54, 50, P)
    assert run["power_w"][0] == pytest.approx(np.mean(p_end), rel=1e-9)
    assert run["net_power_w"][0] == pytest.approx(np.mean(v_int), rel=1e-6)
    assert run["net_power_w"][0] == pytest.approx(run["net_step_power_w"], rel=0.05)
    assert 0 <= run["reactive_share"][0] < 0.5


def test_reading_table_marks_the_headline_and_the_variants_change_the_twin():
    assert list(variants.READINGS)[:2] == list(variants.HEADLINE_READINGS)
    assert variants.variant_params(P, "driven hinges elastic (ours)").active_elastic
    lit = variants.variant_params(P, "water viscosity on every body (literal fluid)")
    assert twin.build_model("soft", lit).opt.viscosity == pytest.approx(twin.FLUID_VISCOSITY)
    assert twin.build_model("soft", P).opt.viscosity == pytest.approx(
        twin.fluid_viscosity_pa_s(twin.soft_bodies())
    )
    with pytest.raises(ValueError, match="unknown variant 'x'"):
        variants.variant_params(P, "x")
    with pytest.raises(ValueError, match="viscosity_literal_share"):
        P.with_(viscosity_literal_share=1.5)
    assert profiles.get("quick").snake_morris.sobol_n >= 2


def _diagonal(c: float = 0.01, order: float = 1.0) -> pd.DataFrame:
    """f = 1 + c (h / h0)^order along the diagonal (stop = 2 steps): its limit is 1 and the
    chosen (coarsest) step's error is c."""
    rows = []
    for robot in ("soft", "rigid"):
        for dt in DIAG:
            f = 1 + c * (dt / DIAG[0]) ** order
            row = {"robot": robot, "role": "headline", "omega": 1.1, "amplitude": 0.4,
                   "phi_deg": 36.0, "step_s": dt, "timeconst_s": 2 * dt,
                   "armature_kgm2": 3e-8, "unstable": False}  # fmt: skip
            row.update({m: f for m in conv.CROSSED_METRICS})
            rows.append(row)
    return pd.DataFrame(rows)


def test_diagonal_limits_judge_the_chosen_setting_against_step_and_stop_together():
    params = P.with_(physics_dt_s=DIAG[0], limit_timeconst_s=2 * DIAG[0])
    good = conv.diagonal_limits(_diagonal(0.01), params)
    assert good.order.to_numpy() == pytest.approx(1.0)
    assert good.err_chosen_pct.to_numpy() == pytest.approx(1.0) and good.within.all()
    bad = conv.diagonal_limits(_diagonal(0.03), params)
    assert bad.err_chosen_pct.to_numpy() == pytest.approx(3.0) and not bad.within.any()
    rows = cs.diagonal_convergence(bad, "1.25 ms step", "6 gaits")
    assert len(rows) == 2 * len(conv.CROSSED_METRICS)
    assert all(r.kind == "check" and r.held is False for r in rows)
    assert "step = stop / 2" in rows[0].claim and "+3.00 %" in str(rows[0].ours)
    held = cs.diagonal_convergence(good, "1.25 ms step", "6 gaits")
    assert all(r.held for r in held)
    with pytest.raises(ValueError, match="not on the diagonal"):
        conv.diagonal_limits(_diagonal(), params.with_(limit_timeconst_s=0.01))
    with pytest.raises(ValueError, match="no run at the chosen"):
        conv.diagonal_limits(_diagonal(), P.with_(physics_dt_s=0.005, limit_timeconst_s=0.01))


def test_crossed_figure_draws_every_knob_combination():
    from octolib.snake import plots

    study = _crossed(0.004, 0.005, 0.006)
    fig = plots.crossed_convergence(study, P.with_(physics_dt_s=0.000625, limit_timeconst_s=0.005))
    lines = [ln for ln in fig.axes[0].get_lines() if len(ln.get_xdata()) == 3]
    assert len(lines) == len(TCS) * len(ARMS)


def test_headline_convergence_runs_each_study_once_and_reads_it_back(monkeypatch):
    """The notebook's section: its two studies cached on the gaits and sizes (a second call
    computes nothing), the limits, the armature-0 verdicts and the halving change from them."""
    params = P.with_(physics_dt_s=0.0025, limit_timeconst_s=0.02, armature_kgm2=1.2e-7)
    gaits = pd.DataFrame({"robot": ["soft"], "role": ["headline"], "omega": [1.1],
                          "amplitude": [0.4], "phi_deg": [36.0]})  # fmt: skip
    calls = []
    crossed = _crossed(0.004, 0.005, 0.006)
    zero = crossed[(crossed.step_s == STEPS[-1]) & (crossed.armature_kgm2 == ARMS[-1])]
    monkeypatch.setattr(conv, "headline_gaits", lambda grid, v, n: gaits)
    monkeypatch.setattr(conv, "crossed_study", lambda *a: calls.append("c") or crossed)
    monkeypatch.setattr(conv, "zero_armature_study", lambda *a: calls.append("z") or zero)
    monkeypatch.setattr(conv, "diagonal_study", lambda *a: calls.append("d") or _diagonal())
    sizes = profiles.get("quick").snake_convergence
    first = conv.headline_convergence(pd.DataFrame(), 0.024, sizes, params)
    again = conv.headline_convergence(pd.DataFrame(), 0.024, sizes, params)
    assert calls == ["c", "z"]  # a 20 ms stop at a 2.5 ms step is off the diagonal: not run
    assert first.diagonal.empty and first.diagonal_limits.empty
    on = params.with_(physics_dt_s=0.00125, limit_timeconst_s=0.0025, armature_kgm2=3e-8)
    fine = _crossed(0.004, 0.005, 0.006, DIAG, (0.01, 0.005, 0.0025))
    monkeypatch.setattr(conv, "crossed_study", lambda *a: fine)
    diag = conv.headline_convergence(pd.DataFrame(), 0.024, sizes, on)
    assert calls[-1] == "d" and diag.diagonal_limits.within.all()
    pd.testing.assert_frame_equal(first.limits, conv.crossed_limits(crossed, params))
    pd.testing.assert_frame_equal(again.study, first.study)
    assert first.zero_series.converges.all() and len(first.gaits) == 1
    # at the chosen (coarsest) corner f = 1 + 0.016 + 0.02 + 0.024; the halved step takes 0.008
    assert first.max_change_pct == pytest.approx(100 * 0.008 / 1.06, rel=1e-9)
