"""The elastic soft twin (issue 24): elastomer stiffness, bending modes, convergence maths,
the headline band and the resonance test, each with an input where it holds and one where
it does not."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.core import profiles
from octolib.snake import analysis as sa
from octolib.snake import claims_grid as cg
from octolib.snake import claims_sensitivity as cse
from octolib.snake import claims_twin as ct
from octolib.snake import convergence as conv
from octolib.snake import modes, resonance, twin

P = twin.SnakeParams()


def test_hinge_stiffness_is_e_i_over_l():
    k = P.hinge_stiffness_nm_per_rad()
    i = twin.WIDTH_M * P.elastomer_layer_m**3 / 12
    assert k == pytest.approx(P.elastomer_modulus_pa * i / (twin.LENGTH_M / 116))
    assert P.hinge_damping_nms() == pytest.approx(k * P.elastomer_retardation_s)
    # the DEA's free stroke at full torque is the paper's +-3 deg range (within 10 %)
    assert np.degrees(P.torque_scale_nm / k) == pytest.approx(3.0, rel=0.1)
    assert P.with_(passive_stiffness_nm_per_rad=1e-3).hinge_stiffness_nm_per_rad() == 1e-3
    with pytest.raises(ValueError, match="integrator"):
        twin.SnakeParams(integrator="rk9")


def test_stop_time_constant_must_be_two_steps():
    # MuJoCo would silently raise a time constant below 2 steps: refused, naming the value
    assert P.limit_timeconst_s >= 2 * P.physics_dt_s
    with pytest.raises(ValueError, match="limit_timeconst_s 0.0025 must be >= 2 physics steps"):
        P.with_(physics_dt_s=0.005)
    P.with_(physics_dt_s=0.005, limit_timeconst_s=0.01)  # 2 steps: allowed


def test_the_papers_segment_bends_freely_at_its_driven_hinges():
    # torque-driven pins without a spring are mechanisms: 60 zero-frequency modes; with the
    # elastomer on them too (our variant) there are none
    assert modes.mechanism_modes(P) == twin.N_SEGMENTS * twin.ACTIVE_PER_SEGMENT
    assert modes.mechanism_modes(P.with_(active_elastic=True)) == 0


@pytest.mark.parametrize("active_elastic", [False, True])
def test_beam_formula_matches_the_models_eigenproblem_and_scales_with_sqrt_e(active_elastic):
    # the paper's segment with its driven hinges held (EI = 2 k l) and our elastic variant
    P_ = P.with_(active_elastic=active_elastic)
    a = modes.analytic_modes(P_)
    d = modes.discrete_modes(P_, 2)
    assert d[0] == pytest.approx(a["body_dry"], rel=0.01)
    assert d[1] > 2 * d[0]  # the second mode is well above the first
    stiff = modes.discrete_modes(P_.with_(elastomer_modulus_pa=4 * P.elastomer_modulus_pa), 1)
    assert stiff[0] == pytest.approx(2 * d[0], rel=0.01)
    assert a["body_water"] < a["body_dry"] and a["segment_free_free"] > 10 * a["body_dry"]


def test_free_decay_finds_the_mode_and_the_fluid_damps_it():
    # on the elastic variant, whose body has a bending mode with every hinge free
    P_ = P.with_(active_elastic=True)
    dry = modes.free_decay(P_, fluid=False)
    wet = modes.free_decay(P_, fluid=True)
    wn = modes.discrete_modes(P_, 1)[0]
    assert dry["omega_n"] == pytest.approx(wn, rel=0.05)
    assert dry["zeta"] == pytest.approx(0.5 * wn * P.elastomer_retardation_s, rel=0.3)
    assert wet["zeta"] > 10 * dry["zeta"]


def test_richardson_order_and_estimate():
    f = [1.0 + 0.3 * h**2 for h in (4.0, 2.0, 1.0)]
    p, est = conv.richardson(*f)
    assert p == pytest.approx(2.0) and est == pytest.approx(1.0)
    p, est = conv.richardson(1.0, 1.1, 1.0)  # not converging monotonically
    assert np.isnan(p) and est == 1.0


def _study(errs_pct, dts=(0.005, 0.0025, 0.00125), knob="physics_dt_s"):
    rows = []
    for dt, e in zip(dts, errs_pct, strict=True):
        rows.append(
            {
                "robot": "soft",
                "knob": knob,
                "value": dt,
                "omega": 1.6,
                "amplitude": 1.0,
                "phi_deg": 72.0,
                "speed_m_s": 0.02 * (1 + e / 100),
                "power_w": 5e-5 * (1 + e / 100),
                "power_seg_w": 5e-5 * (1 + e / 100),
                "unstable": False,
            }
        )
    return pd.DataFrame(rows)


def test_convergence_rows_flip():
    empty = pd.DataFrame(columns=["knob"])
    good = conv.step_table(_study([1.0, 0.5, 0.25]), 0.005)
    bad = conv.step_table(_study([8.0, 4.0, 2.0]), 0.005)
    assert good.order.iloc[0] == pytest.approx(1.0)
    assert ct.convergence(good, 0.005, empty, {}, "")[0].held is True
    assert ct.convergence(bad, 0.005, empty, {}, "")[0].held is False
    assert ct.convergence(good, 0.005, empty, {}, "")[0].kind == "check"


def test_armature_row_judges_the_chosen_setting_against_each_armatures_own_limit():
    # the chosen armature at the chosen 5 ms step sits at the step -> 0 limit (errors 0);
    # another armature converges (order 1) to a limit 1 % or 3 % below it
    chosen = _study([0.0, 0.0, 0.0]).assign(armature=3e-8)
    fine = (0.00125, 0.000625, 0.0003125)
    for off_pct, held in ((1.0, True), (3.0, False)):
        other = _study([-off_pct + 1.0, -off_pct + 0.5, -off_pct + 0.25], fine).assign(
            armature=modes.slice_inertia_kgm2()
        )
        study = pd.concat([chosen, other]).assign(value=lambda d: d.value.astype(str))
        tab = conv.armature_table(study, P.with_(physics_dt_s=0.005, limit_timeconst_s=0.01))
        assert tab.order.to_numpy() == pytest.approx(1.0)
        err = 100 * (1 / (1 - off_pct / 100) - 1)
        assert tab.err_chosen_pct.to_numpy() == pytest.approx(err, rel=1e-6)
        good = conv.step_table(_study([1.0, 0.5, 0.25]), 0.005)
        row = ct.convergence(good, 0.005, tab, {"armature_kgm2": 3e-8}, "")[1]
        assert row.kind == "check" and row.held is held
        assert "slice's own inertia" in row.claim and "1.25, 0.625, 0.3125 ms" in row.note


def test_integrator_row_judges_the_other_integrator_against_the_chosen_ones_limit():
    empty = pd.DataFrame(columns=["knob"])
    good = conv.step_table(_study([1.0, 0.5, 0.25]), 0.005)  # limit: 0.02 m/s, 5e-5 W
    # implicitfast: 3 % off at the chosen step, 0.5 % at the finest: it converges to the
    # same limit (holds); 3 % at the finest too: it does not (fails)
    other = _study([3.0, 0.5], (0.005, 0.00125), "integrator").assign(
        value="implicitfast", base_step_s=[0.005, 0.00125]
    )
    tab = conv.integrator_table(other, good)
    assert tab[tab.finest].err_pct.abs().max() == pytest.approx(0.5, rel=1e-6)
    rows = ct.convergence(good, 0.005, empty, {}, "", integrators=tab)
    assert rows[1].kind == "check" and rows[1].held is True
    assert "implicitfast at 5 ms: 3 %" in rows[1].note
    bad = conv.integrator_table(other.assign(speed_m_s=0.02 * 1.03), good)
    assert ct.convergence(good, 0.005, empty, {}, "", integrators=bad)[1].held is False


def test_stop_softness_row_is_a_richardson_check_towards_the_hard_stop():
    empty = pd.DataFrame(columns=["knob"])
    good = conv.step_table(_study([1.0, 0.5, 0.25]), 0.005)
    tcs = (0.005, 0.0025, 0.00125)
    soft_stop = _study([1.0, 0.5, 0.25], tcs, "limit_timeconst_s").assign(
        knob="limit_timeconst_s", value=lambda d: d.value.astype(str)
    )
    table = conv.stop_table(soft_stop, P.with_(physics_dt_s=0.0025, limit_timeconst_s=0.005))
    assert table.order.iloc[0] == pytest.approx(1.0)
    assert table.err_chosen_pct.iloc[0] == pytest.approx(1.0, rel=0.02)  # 1 % above the limit
    rows = ct.convergence(good, 0.0025, empty, {}, "", table, 0.005, 0.0003125)
    assert rows[1].kind == "check" and rows[1].held is True
    assert "hard-stop limit" in rows[1].claim and "0.3125 ms step" in rows[1].note
    far = conv.stop_table(
        _study([8.0, 4.0, 2.0], tcs, "limit_timeconst_s").assign(
            value=lambda d: d.value.astype(str)
        ),
        P,
    )
    assert ct.convergence(good, 0.0025, empty, {}, "", far, 0.005)[1].held is False


def test_crossed_convergence_sizes_respect_the_stop_time_constant():
    # every step keeps every stop time constant >= 2 steps; each axis has three values in
    # ratio 2 and ends at the chosen one (the twin's default)
    for prof in ("quick", "standard", "paper"):
        cs = profiles.get(prof).snake_convergence
        assert cs.steps_s[0] == P.physics_dt_s and len(cs.steps_s) >= 3
        assert all(min(cs.limit_timeconsts_s) >= 2 * d for d in cs.steps_s)
        assert cs.limit_timeconsts_s[-1] == P.limit_timeconst_s
        assert cs.armatures_kgm2[-1] == P.armature_kgm2
        for axis in (cs.steps_s, cs.limit_timeconsts_s, cs.armatures_kgm2):
            assert np.allclose(np.array(axis[:-1]) / np.array(axis[1:]), 2.0)
        assert min(cs.zero_armature_timeconsts_s) >= 2 * cs.zero_armature_step_s


def _grid(ratio):
    """Both robots: V = A * omega / 100 on lines (omega, phi); P_rigid = V, P_soft = ratio V."""
    rows = []
    for kind, scale in (("soft", ratio), ("rigid", 1.0)):
        for w in (1.0, 2.0):
            for ph in (36.0, 72.0):
                for a in np.linspace(0.1, 2.0, 8):
                    v = a * w / 100 * (1 + ph / 360)
                    rows.append(
                        {
                            "robot": kind,
                            "omega": w,
                            "amplitude": a,
                            "phi_deg": ph,
                            "speed_m_s": v,
                            "power_w": scale * v * (3 - w),
                            "power_seg_w": scale * v * (3 - w),
                            "unstable": False,
                        }
                    )
    return pd.DataFrame(rows)


def test_headline_band_and_its_row_flip():
    speeds = np.array([0.020, 0.024, 0.028])
    for ratio, holds in ((0.196, True), (0.6, False)):
        band = sa.headline_band(_grid(ratio), speeds, 30, 0)
        assert np.nanmedian(band["iso_boot"]) == pytest.approx(100 * ratio)
        assert band["iso_point"] == pytest.approx([100 * ratio] * 3)
        summary = sa.band_summary(band, "per hinge")
        rows = cg.headline_band(summary, (0.02, 0.028), 30, "")
        assert all(r.held is holds for r in rows) and all(r.kind == "measured" for r in rows)


def _res(best_ratio_at):
    """A resonance sweep whose cheapest omega / omega_n is ``best_ratio_at``."""
    rows = []
    for f, wn in ((1.0, 2.0), (16.0, 8.0)):
        for w in (0.5, 1.0, 2.0, 4.0, 8.0):
            rows.append(
                {
                    "E_factor": f,
                    "omega_n": wn,
                    "omega": w,
                    "omega_ratio": w / wn,
                    "ratio_pct": 30 + 40 * abs(np.log(w / wn / best_ratio_at)),
                }
            )
    return pd.DataFrame(rows)


def test_resonance_verdict_and_row_flip():
    for at, holds in ((1.0, True), (4.0, False)):
        t = _res(at)
        v = resonance.near_resonance_verdict(t)
        best = resonance.best_per_stiffness(t)
        rows = ct.resonance_test(v, best, 0.024, "")
        assert rows[0].held is holds  # cheapest gait near omega_n at every stiffness
        assert rows[1].held is holds  # 30 % near resonance, beats every far gait
        assert rows[2].held is False and all(r.kind == "measured" for r in rows)
    t = _res(1.0).assign(ratio_pct=lambda d: d.ratio_pct + 100)  # near resonance, but dearer
    rows = ct.resonance_test(
        resonance.near_resonance_verdict(t), resonance.best_per_stiffness(t), 0.024, ""
    )
    assert rows[0].held is True and rows[1].held is False


def test_bending_shares_of_a_crafted_pose():
    m = twin.build_model("soft", P)
    q = np.zeros((10, m.nq))
    hinges = np.arange(3, m.njnt)
    active = [j for j in hinges if m.jnt_limited[j]]
    q[:, m.jnt_qposadr[active]] = np.radians(3.0)  # every active hinge at its stop
    s = sa.bending_shares(q, m)
    assert s["time_at_stops"] == 1.0 and s["active_share"] == 1.0 and s["passive_share"] == 0.0
    assert s["segment_rms_deg"] == pytest.approx(36.0)


def test_morris_ranks_the_unknown_that_matters_and_the_inverse_row_flips():
    from octolib.snake import sensitivity as ss

    d = ss.morris_design(4, 0)
    # a crafted response: only the rigid hinge rule moves the ratio (log2 ratio = 3 u)
    d["ratio_per_hinge_pct"] = 100 * 2 ** (-3 * d["u_rigid_hinge_scale"])
    d["v_used_m_s"] = 0.024
    idx = ss.morris_indices(d, 0)
    assert idx.unknown.iloc[0] == "rigid_hinge_scale" and idx.mu_star.iloc[1] < 1e-9
    (inv,) = [r for r in cse.morris_rows(idx, d, "") if "inverse" in r.claim]
    assert inv.held is False  # the lowest ratio is 12.5 %, 7 points from 19.6 %
    d["ratio_per_hinge_pct"] = 100 * 2 ** (-2.35 * d["u_rigid_hinge_scale"])
    (inv,) = [r for r in cse.morris_rows(ss.morris_indices(d, 0), d, "") if "inverse" in r.claim]
    assert inv.held is True


def test_point_ratio_falls_back_to_a_speed_both_reach():
    from octolib.snake import sensitivity as ss

    g = _grid(0.5)
    slow = g.assign(speed_m_s=g.speed_m_s / 10)
    r = ss.point_ratio({"soft": slow[slow.robot == "soft"], "rigid": g[g.robot == "rigid"]}, 0.024)
    assert r["v_used_m_s"] < 0.024 and np.isfinite(r["ratio_per_hinge_pct"])
    r = ss.point_ratio({"soft": g[g.robot == "soft"], "rigid": g[g.robot == "rigid"]}, 0.024)
    assert r["v_used_m_s"] == 0.024 and r["ratio_per_hinge_pct"] == pytest.approx(50.0)
