"""Soft and rigid snake models, gait controller, metrics, grid engine and analysis."""

from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd
import pytest

from octolib.core import sweep
from octolib.snake import analysis as snake_analysis
from octolib.snake import budget, metrics, twin
from octolib.snake import grid as snake_grid

P = twin.SnakeParams()


@pytest.fixture(scope="module")
def models():
    return {k: twin.build_model(k) for k in ("soft", "rigid")}


@pytest.fixture
def tmp_data(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    return tmp_path / "data"


@pytest.mark.parametrize("kind", ["soft", "rigid"])
def test_mass_and_size(models, kind):
    m = models[kind]
    assert m.body_mass.sum() == pytest.approx(7.93e-3, rel=1e-9)
    sizes = m.geom_size[m.geom_bodyid > 0]  # the robot's boxes (world holds a visual floor)
    assert 2 * sizes[:, 0].sum() == pytest.approx(0.270, rel=1e-9)  # boxes end to end
    assert np.allclose(2 * sizes[:, 1], 0.005) and np.allclose(2 * sizes[:, 2], 0.015)
    assert np.allclose(m.opt.gravity, 0) and m.opt.density == 1000
    assert m.opt.viscosity == pytest.approx(
        twin.fluid_viscosity_pa_s(m.nbody - 1)
    )  # see test_snake_fluid


def test_joint_counts_ranges_and_torque_ratio(models):
    soft, rigid = models["soft"], models["rigid"]

    def hinge(m):
        return [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE][1:]

    s_act = [j for j in hinge(soft) if soft.jnt_limited[j]]
    s_pas = [j for j in hinge(soft) if not soft.jnt_limited[j]]
    assert len(s_act) == 60 and len(s_pas) == 55 and soft.nu == 60
    # the paper's segment: the elastomer (k = E I / l) on the passive hinges only, the driven
    # ones carry the motor; the rigid joints have none
    k = P.hinge_stiffness_nm_per_rad()
    assert soft.jnt_stiffness[s_pas] == pytest.approx(k) and np.all(soft.jnt_stiffness[s_act] == 0)
    assert np.all(rigid.jnt_stiffness == 0)
    ours = twin.build_model("soft", P.with_(active_elastic=True))  # our variant: all elastic
    assert ours.jnt_stiffness[s_act] == pytest.approx(k) and ours.jnt_stiffness[
        s_pas
    ] == pytest.approx(k)
    assert np.degrees(soft.jnt_range[s_act]) == pytest.approx(np.tile([-3, 3], (60, 1)))
    r_act = hinge(rigid)
    assert np.all(rigid.jnt_stiffness[r_act] == 0)
    assert len(r_act) == 5 and rigid.nu == 5 and rigid.nbody == 7
    assert np.degrees(rigid.jnt_range[r_act]) == pytest.approx(np.tile([-36, 36], (5, 1)))
    assert twin.torque_limit_nm(rigid) == pytest.approx(12 * twin.torque_limit_nm(soft))
    # one control channel per segment, 12 actuators each
    assert np.bincount(twin.channel_map(soft)).tolist() == [12] * 5
    assert twin.channel_map(rigid).tolist() == [0, 1, 2, 3, 4]


def test_gait_torques_formula_and_clipping():
    tau = twin.gait_torques(0.5, 4.1, np.radians(36), 10, 12.0, 1.0)
    t = np.arange(10) * 0.02
    assert tau[:, 2] == pytest.approx(0.5 * np.sin(4.1 * t + 2 * np.radians(36)))
    clipped = twin.gait_torques(2.0, 8.6, np.radians(90), 200, 1.0, P.torque_scale_nm)
    assert np.abs(clipped).max() == pytest.approx(P.torque_scale_nm)  # soft saturates
    free = twin.gait_torques(2.0, 8.6, np.radians(90), 200, 12.0, P.torque_scale_nm)
    assert np.abs(free).max() == pytest.approx(2.0 * P.torque_scale_nm, rel=1e-2)


def test_zero_amplitude_gives_zero_speed_and_power():
    g = pd.DataFrame({"omega": [4.1], "amplitude": [0.0], "phi_deg": [72.0]})
    for kind in ("soft", "rigid"):
        with snake_grid.Engine(kind, P, nthread=1) as e:
            r = e.run(g, 20)
        assert r["speed_m_s"][0] < 1e-9 and r["power_w"][0] < 1e-15
        assert not r["unstable"][0]


def test_rollout_engine_matches_plain_mj_step_loop():
    g = pd.DataFrame({"omega": [4.6], "amplitude": [1.0], "phi_deg": [72.0]})
    with snake_grid.Engine("rigid", P, nthread=2, block_control_steps=30) as e:
        r = e.run(g, 100)
    ref = budget.simulate_gait("rigid", 1.0, 4.6, 72.0, 100, P)
    assert r["speed_m_s"][0] == pytest.approx(ref["speed_m_s"][0], rel=1e-3)
    assert r["power_w"][0] == pytest.approx(ref["power_w"][0], rel=1e-3)
    assert r["speed_m_s"][0] > 1e-3  # the reference gait swims


def test_unstable_gaits_are_flagged_not_dropped(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the working directory
    # the paper's literal 1 N m on a 7.93 g body diverges
    g = pd.DataFrame({"omega": [8.6, 4.1], "amplitude": [2.0, 0.0], "phi_deg": [90.0, 90.0]})
    with snake_grid.Engine("rigid", P.with_(torque_scale_nm=1.0), nthread=1) as e:
        r = e.run(g, 50)
    assert len(r) == 2
    assert r["unstable"].tolist() == [True, False]


def test_summarize_flags_nan_and_reset():
    series = {
        "com_vel": np.zeros((3, 4, 2)),
        **{c: np.zeros((3, 4)) for c in metrics.POWER_COLUMNS},  # per control step
        **{c: np.zeros((3, 8)) for c in ("power_step_w", "power_step_seg_w", "net_step_w")},
        "time_s": np.tile(np.arange(1, 9) * 0.005, (3, 1)),
        "head_xy": np.zeros((3, 4, 2)),
    }
    series["com_vel"][1, 2, 0] = np.nan
    series["time_s"][2, 5] = 0.0  # MuJoCo reset the data
    assert metrics.summarize(series)["unstable"].tolist() == [False, True, True]


def test_resumed_grid_equals_uninterrupted(tmp_data, tmp_path, monkeypatch):
    gaits = snake_grid.table1_gaits(6, 7, 4).head(10)
    inline = sweep.LocalExecutor(workers=1)
    with pytest.raises(sweep.SweepInterrupted):
        snake_grid.grid(
            "snake_test", "rigid", P, gaits, 40, chunk_gaits=3, executor=inline, stop_after=2
        )
    sw = snake_grid.grid_sweep("snake_test", "rigid", P, gaits, 40, chunk_gaits=3)
    assert sw.done() == {0, 1}
    resumed = snake_grid.grid("snake_test", "rigid", P, gaits, 40, chunk_gaits=3, executor=inline)
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "fresh"))
    whole = snake_grid.grid("snake_test", "rigid", P, gaits, 40, chunk_gaits=3, executor=inline)
    pd.testing.assert_frame_equal(resumed, whole)
    assert len(whole) == 10 and whole["gait_id"].tolist() == list(range(10))
    # the merged result is cached: a second call computes nothing
    monkeypatch.setattr(snake_grid, "Engine", None)
    again = snake_grid.grid("snake_test", "rigid", P, gaits, 40, chunk_gaits=3, executor=inline)
    pd.testing.assert_frame_equal(again, whole)


def test_table1_grid_full_and_subsampled():
    full = snake_grid.table1_gaits()
    assert len(full) == 3600
    assert full["omega"].min() == 0.1 and full["omega"].max() == 8.6
    assert sorted(full["phi_deg"].unique()) == list(np.arange(18, 181, 18))
    sub = snake_grid.table1_gaits(3, 4, 5)
    assert {0.1, 8.6} <= set(sub["omega"]) and {0.1, 2.0} <= set(sub["amplitude"])


def test_lower_contour_is_pareto_front():
    v = np.array([0.01, 0.02, 0.02, 0.03, 0.015, np.nan])
    p = np.array([1.0, 3.0, 2.0, 5.0, 4.0, 0.1])
    cv, cp = snake_analysis.lower_contour(v, p)
    assert cv.tolist() == [0.01, 0.02, 0.03] and cp.tolist() == [1.0, 2.0, 5.0]
    assert snake_analysis.contour_power((cv, cp), 0.025)[0] == pytest.approx(3.5)
    assert np.isnan(snake_analysis.contour_power((cv, cp), 0.05)[0])


def test_r2_sigma_matches_fig3_margin_point():
    from octolib.snake import rl as snake_rl

    r = snake_rl.RewardConfig("R2", alpha=1.0, mu_m_s=0.024)
    assert r.speed_term(0.027) == pytest.approx(0.1, rel=1e-6)
    assert r.speed_term(0.024) > r.speed_term(0.027)


def test_ablation_parameters_reach_the_rigid_model():
    m = twin.build_model("rigid", P.with_(rigid_range_deg=12.0, rigid_torque_limit=3.0))
    hinge = [j for j in range(m.njnt) if m.jnt_limited[j]]
    assert np.degrees(m.jnt_range[hinge, 1]) == pytest.approx([12.0] * 5)
    assert twin.torque_limit_nm(m) == pytest.approx(3.0 * P.torque_scale_nm)
    soft = twin.build_model("soft", P.with_(passive_stiffness_nm_per_rad=5e-4))
    assert set(soft.jnt_stiffness[soft.jnt_stiffness > 0]) == {5e-4}


def test_profiles_size_the_snake_notebook():
    from octolib.core import profiles

    paper = profiles.get("paper").snake
    assert len(snake_grid.gaits_for(paper)) == 3600 and paper.control_steps == 1000
    assert paper.ppo_seeds == 3
    quick = profiles.get("quick").snake
    assert len(snake_grid.gaits_for(quick)) < len(
        snake_grid.gaits_for(profiles.get("standard").snake)
    )


def test_contour_helpers_of_notebook_06():
    a = (np.array([0.01, 0.02, 0.03]), np.array([1.0, 2.0, 3.0]))
    b = (np.array([0.015, 0.04]), np.array([2.0, 4.0]))
    v, p = snake_analysis.powers_at({"a": a, "b": b}, 0.024)
    assert v == 0.024 and p["a"] == pytest.approx(2.4)
    v, _ = snake_analysis.powers_at({"a": a, "b": b}, 0.05)  # beyond a's range
    assert v == pytest.approx(0.5 * (0.015 + 0.03))
    vel = np.column_stack([np.r_[np.zeros(10), np.full(10, 0.02)], np.zeros(20)])
    assert snake_analysis.steady_speed_cv(vel) == pytest.approx(0.0, abs=1e-12)  # start-up ignored


def _drive(model, n_steps: int, fluid: bool = True) -> mujoco.MjData:
    """The robot from rest under a fixed travelling torque pattern (for the root tests)."""
    if not fluid:
        model.opt.density, model.opt.viscosity = 0.0, 0.0
    data = mujoco.MjData(model)
    ch = twin.channel_map(model)
    for i in range(n_steps):
        data.ctrl[:] = np.sin(ch * 0.7 + i * 0.01) * twin.torque_limit_nm(model)
        mujoco.mj_step(model, data)
    return data


@pytest.mark.parametrize("kind", ["soft", "rigid"])
def test_the_mid_body_root_is_the_same_mechanism_as_the_head_rooted_chain(kind):
    """Rooting the tree at the middle slice changes the coordinates, not the robot: with no
    fluid the body's shape (every hinge angle, in body order) follows the head-rooted chain's
    to the constraint solver's tolerance, and the centre of mass, which internal torques cannot move, drifts less
    (the drift is the Euler step's first-order momentum error)."""
    head = twin.build_model(kind, root_slice=0)
    mid = twin.build_model(kind)
    assert mid.body("b0").rootid[0] == mid.body(f"b{(mid.nbody - 1) // 2}").id
    dh, dm = _drive(head, 50, fluid=False), _drive(mid, 50, fluid=False)
    qh = dh.qpos[head.jnt_qposadr[twin.hinge_joint_ids(head)]]
    qm = dm.qpos[mid.jnt_qposadr[twin.hinge_joint_ids(mid)]]
    assert np.abs(qh).max() > 0.01  # the shape did change
    # to the PGS solver's tolerance on the soft robot's ~50 stop constraints
    assert qm == pytest.approx(qh, abs=1e-6)
    drift_head = np.linalg.norm(dh.sensordata[:2])
    drift_mid = np.linalg.norm(dm.sensordata[:2])
    assert drift_mid < drift_head / 2


def test_mid_body_root_gives_the_head_rooted_speed_and_power_in_water():
    """In water the two trees differ only by the step's truncation error: V and eq. 6 of the
    headline gait within 1 % of each other (the crossed convergence study's band)."""
    gaits = pd.DataFrame({"omega": [1.6], "amplitude": [0.283], "phi_deg": [54.0]})
    out = {}
    for root in (None, 0):
        model = twin.build_model("soft", root_slice=root)
        ctrl = snake_grid.gait_controls("soft", P, gaits, 250, model)
        data = mujoco.MjData(model)
        state, sens = mujoco.rollout.rollout(model, data, twin.initial_state(model)[None], ctrl)
        out[root] = metrics.summarize(metrics.block_series(state, sens, model, P.substeps))
    for col in ("speed_m_s", "power_w", "net_speed_m_s"):
        assert out[None][col][0] == pytest.approx(out[0][col][0], rel=0.01), col


@pytest.mark.parametrize("root", [None, 0])
def test_head_xy_is_the_head_slices_centre(root):
    model = twin.build_model("soft", root_slice=root)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    data.qpos[:] = rng.uniform(-0.05, 0.05, model.nq)
    data.qpos[:3] = [0.03, -0.02, 0.7]
    mujoco.mj_forward(model, data)
    assert twin.head_xy(model, data.qpos) == pytest.approx(data.xpos[model.body("b0").id][:2])
    assert twin.head_xy(model, np.stack([data.qpos] * 3)).shape == (3, 2)
    with pytest.raises(ValueError, match="root_slice"):
        twin.build_model("rigid", root_slice=6)
