"""The soft-arm twin: taper, section stiffness, pull-only cables, settling, directions, media."""

from __future__ import annotations

import mujoco  # noqa: E402
import numpy as np
import pytest

from octolib.arm import (
    twin as arm_twin,
)  # first: octolib picks the headless GL backend before mujoco loads


@pytest.fixture(scope="module")
def air() -> arm_twin.ArmTwin:
    return arm_twin.ArmTwin(medium="air")


@pytest.fixture(scope="module")
def water() -> arm_twin.ArmTwin:
    return arm_twin.ArmTwin(medium="water")


def _azimuth_gap(a: float, b: float) -> float:
    d = abs(a - b) % 360
    return min(d, 360 - d)


def test_taper_and_section_stiffness_per_disc(air):
    p, m = air.params, air.model
    assert p.n_discs >= 20
    assert p.taper_deg == pytest.approx(5.71, abs=0.02)
    gid = [
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{n}_geom") for n in air.handle.disc_bodies
    ]
    radii = m.geom_size[gid, 0] * 1e3
    assert np.all(np.diff(radii) < 0), "discs must get thinner towards the tip"
    assert radii[0] == pytest.approx(15 - 10 / p.n_discs / 2, abs=1e-6)
    assert radii[-1] == pytest.approx(5 + 10 / p.n_discs / 2, abs=1e-6)
    jid = [
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{n}_bx") for n in air.handle.disc_bodies
    ]
    k = m.jnt_stiffness[jid]
    r = p.radius_mm(p.joint_arc_mm()) * 1e-3
    expected = p.young_modulus_pa * np.pi * r**4 / 4 / (p.disc_length_mm * 1e-3)
    np.testing.assert_allclose(k, expected, rtol=1e-9)
    assert k[0] / k[-1] == pytest.approx((15 / r[-1] / 1e3) ** 4, rel=1e-9)  # k ~ r^4
    # silicone density: total mass of a truncated cone of 200 mm, 15 -> 5 mm
    vol = np.pi * 0.2 * (0.015**2 + 0.015 * 0.005 + 0.005**2) / 3
    assert m.body_mass.sum() == pytest.approx(p.density_kg_m3 * vol, rel=0.01)


def test_zero_pulls_settle_straight(air):
    res = air.settle([2.5, 2.5, 2.5])
    assert res.settled
    np.testing.assert_allclose(res.centerline_mm[:, :2], 0, atol=1e-3)
    assert res.centerline_mm[-1, 2] == pytest.approx(-200, abs=0.5)
    np.testing.assert_allclose(res.features_mm[:, 2], -np.arange(1, 6) * 40, atol=0.5)
    assert np.all(res.cable_force_n < 0.2)


def test_single_cables_bend_towards_their_side_120_deg_apart(air):
    azimuths = []
    for c in range(3):
        x = [2.5, 2.5, 2.5]
        x[c] = 0.5
        res = air.settle(x)
        assert res.settled and res.tip_bend_deg > 10
        cable_dir = np.degrees(air.params.cable_angles_rad()[c])
        assert _azimuth_gap(res.bend_azimuth_deg, cable_dir) < 3
        # only the pulled cable is taut; the others never push
        assert res.cable_force_n[c] > 0.5
        assert np.all(res.cable_force_n >= -1e-9)
        azimuths.append(res.bend_azimuth_deg)
    for a, b in [(0, 1), (1, 2), (0, 2)]:
        assert _azimuth_gap(azimuths[a], azimuths[b]) == pytest.approx(120, abs=3)


def test_cables_2_and_3_mirror_cable_1(air):
    one = air.settle([0.5, 2.5, 2.5])
    two_three = air.settle([2.5, 0.5, 0.5])
    assert _azimuth_gap(one.bend_azimuth_deg, two_three.bend_azimuth_deg) == pytest.approx(
        180, abs=3
    )
    assert two_three.tip_bend_deg == pytest.approx(one.tip_bend_deg, rel=0.15)


def test_cables_only_pull(air):
    acts = [
        mujoco.mj_name2id(air.model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in air.handle.actuators
    ]
    assert np.all(air.model.actuator_forcerange[acts, 1] == 0)
    with pytest.raises(ValueError, match="cables only pull"):
        air.set_pull_mm([-1, 0, 0])


def test_not_settled_is_flagged(air):
    res = air.settle([0.5, 2.5, 2.5], arm_twin.SettleOptions(max_time_s=0.03))
    assert not res.settled
    assert np.isnan(res.settle_time_s)


def test_pulse_out_of_range_names_the_servo(air):
    with pytest.raises(
        ValueError, match=r"servo 2 pulse 2\.7 ms is outside the servo range 0\.5-2\.5"
    ):
        air.settle([1.0, 2.7, 1.0])
    with pytest.raises(ValueError, match="expected 3 pulses"):
        air.settle([1.0, 2.0])


def test_water_slower_and_bends_more_than_air(air, water):
    a, w = air.settle([0.5, 2.5, 2.5]), water.settle([0.5, 2.5, 2.5])
    assert a.settled and w.settled
    assert w.rise_time_s > a.rise_time_s
    assert w.tip_bend_deg > a.tip_bend_deg
    assert water.model.opt.density == pytest.approx(998)
    assert water.model.body_gravcomp[1:].max() == pytest.approx(998 / 1070)


def test_bad_arm_parameters_are_named():
    with pytest.raises(ValueError, match="n_discs=1"):
        arm_twin.ArmParams(n_discs=1)
    with pytest.raises(ValueError, match="unknown medium 'oil'"):
        arm_twin.ArmTwin(medium="oil")


def test_builder_adds_arms_to_an_existing_body():
    spec = mujoco.MjSpec()
    platform = spec.worldbody.add_body(name="platform", pos=[0, 0, 0.3])
    platform.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.05, 0.01])
    leg = arm_twin.ArmParams(length_mm=150, base_radius_mm=15, tip_radius_mm=5)
    hs = [
        arm_twin.add_arm(platform, leg, prefix=p, pos_m=[x, 0, 0], spec=spec)
        for p, x in (("leg1", -0.03), ("leg2", 0.03))
    ]
    model = spec.compile()
    assert model.ntendon == 6 and model.nu == 6
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tip = data.site_xpos[
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, hs[1].centerline_sites[-1])
    ]
    np.testing.assert_allclose(tip, [0.03, 0, 0.3 - 0.15], atol=1e-9)
    assert leg.taper_deg == pytest.approx(7.63, abs=0.01)
    rest = arm_twin.cable_rest_lengths_m(model, hs[0])
    np.testing.assert_allclose(rest, rest[0])  # three equal cables along a straight leg
    arm_twin.set_cable_pulls(model, data, hs[0], [10, 0, 0], rest)
    assert data.ctrl[0] == pytest.approx(rest[0] - 0.010) and np.all(data.ctrl[3:] == 0)
