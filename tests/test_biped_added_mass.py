"""Water's added mass on the biped, by shape and per axis: each kind of body, pushed in still
water in the twin's own construction, feels its shape's potential-flow added mass; MuJoCo's
own fluid models add none; the added mass changes inertia, not weight."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from octolib.biped import buoyancy
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin
from octolib.core import fluid

RHO = 998.0


@pytest.fixture(scope="module")
def check():
    return buoyancy.added_mass_check(biped_params.BipedParams())


def test_every_body_feels_its_shapes_added_mass_per_axis(check):
    assert set(check["body"]) == {"platform", "balloon", "disc (base)", "disc (tip)"}
    assert len(check) == 4 * 2 * 3
    assert check["rel_error"].max() < 0.01
    t = check[check.kind == "translation"].set_index(["body", "axis"])["measured"]
    # a sphere: the same on every axis, none on rotation
    r = biped_params.BipedParams().twin_balloon_radius_mm() * 1e-3
    assert t["balloon", "x"] == pytest.approx(0.5 * RHO * 4 / 3 * np.pi * r**3, rel=0.01)
    rot = check[check.kind == "rotation"].set_index(["body", "axis"])["measured"]
    assert abs(rot["balloon", "x"]) < 1e-3 * 2 / 5 * 0.003 * r**2 * 100
    # a slender strip: rho pi r^2 ds across its axis, about nothing along it
    assert t["disc (base)", "z"] < 0.01 * t["disc (base)", "x"]
    # the platform box: more broadside (z) than edgewise, as its ellipsoid's formula says; the
    # default float's raised mass makes the box thicker (about 6x), the 0.4 kg one's over 10x
    am = buoyancy.platform_added_mass(biped_params.BipedParams()).translation_kg
    assert t["platform", "z"] / t["platform", "x"] == pytest.approx(am[2] / am[0], rel=0.02)
    assert t["platform", "z"] > 5 * t["platform", "x"]
    thin = buoyancy.platform_added_mass(
        biped_params.BipedParams(float_resolution="balloons shrunk")
    )
    assert thin.translation_kg[2] > 10 * thin.translation_kg[0]


def test_the_check_fails_on_a_wrong_construction(monkeypatch):
    # a disc whose added mass rides rigidly (no axial slide) would carry it along its axis
    def rigid(spec, parent, name, pos_m, am):
        buoyancy.add_point_added_mass(spec, parent, name, pos_m, am.translation_kg[0])

    monkeypatch.setattr(buoyancy, "add_axial_free_added_mass", rigid)
    bad = buoyancy.added_mass_check(biped_params.BipedParams())
    assert bad[(bad.body == "disc (base)") & (bad.axis == "z")]["rel_error"].max() > 0.5


def test_mujocos_fluid_models_add_no_added_mass():
    # MuJoCo's ellipsoid fluid model (drag and lift terms only) leaves a sphere's bare mass
    xml = f"""<mujoco><option density="{RHO}" viscosity="0.001" gravity="0 0 0" timestep="1e-4"/>
      <worldbody><body><freejoint/><geom type="sphere" size="0.035" mass="0.05"
      fluidshape="ellipsoid"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.xfrc_applied[1, 0] = 0.1
    for _ in range(20):
        mujoco.mj_step(m, d)
    assert 0.1 / (d.qvel[0] / d.time) == pytest.approx(0.05, rel=0.01)


@pytest.mark.parametrize("scale", [0.0, 1.0])
def test_added_mass_keeps_dry_mass_and_wet_weight(scale):
    p = biped_params.BipedParams(added_mass_scale=scale)
    twin = biped_twin.BipedTwin(p)
    b = twin.buoyancy_budget()
    assert twin.total_mass_kg() == pytest.approx(p.dry_mass_kg, abs=1e-9)
    assert b.wet_weight_n == pytest.approx(p.target_wet_weight_n(), abs=1e-6)
    compiled = float(twin.model.body_subtreemass[twin._root])
    assert compiled - p.dry_mass_kg == pytest.approx(twin.added_mass_total_kg(), abs=1e-9)
    # the CoM read-out is the dry robot's, whatever rides on the point bodies
    mujoco.mj_forward(twin.model, twin.data)
    assert twin.com_m()[0] == pytest.approx(twin.handle.start_pos_m[0], abs=2e-3)
    if scale:
        bal = buoyancy.balloon_added_mass(p).translation_kg[0]
        legs = sum(a.translation_kg[0] for a in buoyancy.disc_added_mass(p)) * 2
        assert twin.added_mass_total_kg() == pytest.approx(2 * bal + legs, rel=1e-9)
        plat = buoyancy.platform_added_mass(p)
        arm = twin.model.dof_armature[:6]
        assert arm[:3] == pytest.approx(plat.translation_kg)
        assert plat == fluid.added_mass_box(
            tuple(v * 1e-3 for v in p.platform_half_mm), fluid.WATER
        )
    else:
        assert twin.added_mass_total_kg() == 0


def test_negative_scale_is_refused():
    with pytest.raises(ValueError, match="added_mass_scale"):
        biped_twin.BipedTwin(biped_params.BipedParams(added_mass_scale=-1.0))
