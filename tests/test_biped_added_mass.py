"""Water's added mass on the biped: a balloon pushed in still water feels half its displaced
water; MuJoCo's own fluid models add none; the added mass changes inertia, not weight."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from octolib.biped import twin as biped

RHO = 998.0


def _displaced_kg(r_mm=35.0):
    return RHO * 4 / 3 * np.pi * (r_mm * 1e-3) ** 3


def test_balloon_feels_half_its_displaced_water():
    added = biped.balloon_effective_mass_kg(biped.BipedParams())
    assert added == pytest.approx(0.5 * _displaced_kg(), rel=0.03)


def test_without_the_correction_mujocos_fluid_model_adds_nothing():
    added = biped.balloon_effective_mass_kg(biped.BipedParams(added_mass_scale=0.0))
    assert abs(added) < 0.02 * _displaced_kg()
    # nor does MuJoCo's ellipsoid fluid model (drag and lift terms only)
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
    twin = biped.BipedTwin(biped.BipedParams(added_mass_scale=scale))
    b = twin.buoyancy_budget()
    assert twin.total_mass_kg() == pytest.approx(0.4, abs=1e-9)
    assert b.wet_weight_n == pytest.approx(0.10, abs=1e-6)
    compiled = float(twin.model.body_subtreemass[twin._root])
    assert compiled - 0.4 == pytest.approx(twin.added_mass_total_kg(), abs=1e-9)
    if scale:
        # balloons alone add about 0.18 kg in all (half the water of two 3.5 cm balloons)
        assert 2 * biped.balloon_added_mass_kg(twin.params) == pytest.approx(0.179, abs=0.002)
    else:
        assert twin.added_mass_total_kg() == 0


def test_negative_scale_is_refused():
    with pytest.raises(ValueError, match="added_mass_scale"):
        biped.BipedTwin(biped.BipedParams(added_mass_scale=-1.0))
