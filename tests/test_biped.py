"""The biped twin: mass, buoyancy, geometry, leg calibration, floors, bad input."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from octolib.biped import buoyancy, legs
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin

SHRUNK = biped_params.BipedParams(float_resolution="balloons shrunk")


@pytest.fixture(scope="module")
def flat():
    return biped_twin.BipedTwin(biped_params.BipedParams(), floor="flat")


@pytest.fixture(scope="module")
def shrunk():
    return biped_twin.BipedTwin(SHRUNK, floor="flat")


def test_total_mass_0p4_kg_on_the_shrunk_float_raised_on_the_default(flat, shrunk):
    assert shrunk.total_mass_kg() == pytest.approx(0.4, abs=1e-9)
    # the default float keeps two full 3.5 cm balloons, so the dry mass gives
    assert biped_params.BipedParams().float_resolution == "3.5 cm balloons, mass raised"
    assert flat.total_mass_kg() == pytest.approx(0.6946, abs=1e-3)
    assert biped_params.BipedParams().twin_balloon_radius_mm() == pytest.approx(35.0, abs=1e-6)
    b = flat.buoyancy_budget()
    assert b.wet_weight_n == pytest.approx(0.4 * 9.81 - b.paper_balloon_lift_n, abs=1e-6)


def test_buoyancy_budget_balances_to_the_wet_weight(shrunk):
    b = shrunk.buoyancy_budget()
    assert b.weight_n == pytest.approx(0.4 * biped_params.G)
    # two 3.5 cm balloons in water lift rho * 2 * 4/3 pi r^3 * g = 3.52 N
    assert b.paper_balloon_lift_n == pytest.approx(
        998 * 2 * 4 / 3 * np.pi * 0.035**3 * 9.81, rel=1e-9
    )
    assert b.paper_balloon_lift_n == pytest.approx(3.52, abs=0.01)
    # the default is the paper's budget: 0.4 kg g - two 3.5 cm balloons = 0.41 N
    assert b.wet_weight_n == pytest.approx(0.4 * 9.81 - b.paper_balloon_lift_n, abs=1e-6)
    assert b.legs_lift_n + b.platform_lift_n + b.balloon_lift_n + b.wet_weight_n == pytest.approx(
        b.weight_n
    )
    # with full 3.5 cm balloons the 0.4 kg robot would float (the paper's budget ignores
    # the water the legs and the platform displace)
    assert b.paper_wet_weight_n < 0


def test_paper_budget_is_the_default_and_one_balloon_radius_gives_it():
    p = SHRUNK
    assert p.wet_weight_n is None
    assert p.target_wet_weight_n() == pytest.approx(0.4 * 9.81 - p.paper_balloon_lift_n())
    assert p.target_wet_weight_n() == pytest.approx(0.40, abs=0.01)
    twin = biped_twin.BipedTwin(p)
    r = p.twin_balloon_radius_mm()
    # the balloons' lift, collision, drawing and added mass all use that one radius
    assert twin.buoyancy_budget().effective_balloon_radius_mm == pytest.approx(r, rel=1e-9)
    g = twin.model.geom("balloon_left_geom")
    assert g.size[0] * 1e3 == pytest.approx(r, rel=1e-9)
    am = buoyancy.balloon_added_mass(p).translation_kg[0]
    assert am == pytest.approx(0.5 * 998 * 4 / 3 * np.pi * (r * 1e-3) ** 3, rel=1e-9)
    # a lighter wet weight needs bigger balloons, and the sign of the budget is refused
    lighter = biped_params.BipedParams(wet_weight_n=0.10, float_resolution="balloons shrunk")
    assert lighter.twin_balloon_radius_mm() > r
    with pytest.raises(ValueError, match="negative balloon"):
        biped_params.BipedParams(
            wet_weight_n=3.5, float_resolution="balloons shrunk"
        ).twin_balloon_radius_mm()


def test_legs_are_150_mm_with_7p63_deg_taper():
    leg = legs.leg_params()
    assert leg.length_mm == 150 and leg.base_radius_mm == 15 and leg.tip_radius_mm == 5
    assert leg.taper_deg == pytest.approx(7.63, abs=0.01)


def test_height_is_about_0p2_m_on_the_shrunk_float_and_taller_raised(flat, shrunk):
    assert 0.17 < shrunk.height_m() < 0.25
    # the raised mass sits in the platform at its density (a taller box) under 3.5 cm balloons
    assert flat.height_m() > shrunk.height_m()


@pytest.mark.parametrize("reading,mirror_tol_deg", [("tangent", 1.5), ("chord", 2.0)])
def test_one_cable_32_mm_bends_the_leg_about_25_deg_and_2_plus_3_mirror_it(reading, mirror_tol_deg):
    # the stiffer chord-fitted cables compress the leg more when two pull at once, so the
    # 2+3 bend falls about 1.7 deg short of the cable-1 bend (shown in notebook 04)
    leg = legs.leg_params(reading)
    bend1, az1 = legs.leg_bend_deg([32, 0, 0], leg, reading=reading)
    bend23, az23 = legs.leg_bend_deg([0, 32, 32], leg, reading=reading)
    assert bend1 == pytest.approx(25, abs=1.5)
    assert bend23 == pytest.approx(bend1, abs=mirror_tol_deg)
    assert abs(((az23 - az1) % 360) - 180) < 2
    assert abs(az1) < 2  # cable 1 bends towards +x, the robot's front


@pytest.mark.parametrize("floor", biped_params.FLOORS)
def test_floor_variants_build_and_stand(floor):

    twin = biped_twin.BipedTwin(floor=floor)
    twin.set_pull_mm([4, 0, 0, 4, 0, 0])
    for _ in range(
        round(1.0 / twin.model.opt.timestep)
    ):  # it starts 1 mm up; heavy broadside added mass slows its landing
        twin.step()
    assert np.all(np.isfinite(twin.data.qpos))
    assert twin.tilt_deg() < 10
    assert twin.legs_on_floor().all()  # the feet touch the floor (or stand in the sand)
    assert twin.model.opt.density == pytest.approx(998)


def test_sand_is_a_granular_layer_on_the_same_rigid_bottom():
    f, s = biped_params.floor_params("flat"), biped_params.floor_params("sand")
    assert s.granular and not f.granular and 0.01 <= s.layer_m <= 0.02
    # nothing about the sand is set through the contact: it acts through RFT forces only
    assert (s.friction, s.solref_s, s.solimp_width_m) == (f.friction, f.solref_s, f.solimp_width_m)


def test_unknown_floor_is_named():
    with pytest.raises(ValueError, match="'gravel'"):
        biped_twin.BipedTwin(floor="gravel")


def test_negative_pull_is_refused(flat):
    with pytest.raises(ValueError, match="cables only pull"):
        flat.set_pull_mm([-1, 0, 0, 0, 0, 0])


def test_at_the_papers_wet_weight_the_shrunk_float_tips_back_and_the_default_stands():
    # a finding, not a wish: on point feet side by side nothing but the balloons' lift holds
    # the pitch; with the shrunk balloons at the paper's 0.41 N it does not, at 0.10 N it
    # does; the default float (full 3.5 cm balloons, mass raised) stands at 0.41 N
    tilts = {}
    for name, p in (
        ("shrunk", SHRUNK),
        ("shrunk 0.10 N", replace(SHRUNK, wet_weight_n=0.10)),
        ("default", biped_params.BipedParams()),
    ):
        twin = biped_twin.BipedTwin(p)
        twin.set_pull_mm([4, 0, 0, 4, 0, 0])
        for _ in range(round(4.0 / twin.model.opt.timestep)):
            twin.step()
        tilts[name] = twin.tilt_deg()
    assert tilts["shrunk"] > 10 and tilts["shrunk 0.10 N"] < 3 and tilts["default"] < 3, tilts


def test_integrator_and_control_period_are_checked_and_commands_are_held():
    from dataclasses import replace

    from octolib.biped import walking

    with pytest.raises(ValueError, match="integrator 'rk9'"):
        biped_twin.BipedTwin(integrator="rk9")
    with pytest.raises(ValueError, match="control_dt_s=0.0003"):
        walking.WalkConfig(timestep_s=2.5e-4, control_dt_s=3e-4)
    assert biped_twin.BipedTwin().model.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    # a control period of one step is the same walk as commands at every step
    cfg = walking.WalkConfig(cycles=1, settle_s=0.1, timestep_s=1e-3, control_dt_s=1e-3)
    every = walking.run_walk(replace(cfg, control_dt_s=None)).frame
    held = walking.run_walk(cfg).frame
    assert np.array_equal(every.to_numpy(), held.to_numpy())
    # held over four 0.25 ms steps, the walk moves, but not far from commands at every step
    fine = walking.WalkConfig(cycles=1, settle_s=0.1, timestep_s=2.5e-4)
    a, b = walking.run_walk(fine).frame, walking.run_walk(replace(fine, control_dt_s=None)).frame
    gap = np.abs(a[["x_m", "z_m"]].to_numpy() - b[["x_m", "z_m"]].to_numpy()).max()
    assert 0 < gap < 1e-3
