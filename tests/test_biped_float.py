"""The float's resolutions (octolib.biped.float): the budget arithmetic, each resolution's
construction, and the headline chosen by the paper's statements, never by a walk."""

import numpy as np
import pandas as pd
import pytest

from octolib.biped import float as floats
from octolib.biped import params as biped_params
from octolib.biped import stance
from octolib.biped import twin as biped_twin


def test_paper_mass_with_full_balloons_floats_whatever_the_platform():
    a = floats.float_arithmetic()
    assert a["paper_budget_n"] == pytest.approx(0.4074, abs=1e-3)
    # the legs' stated size alone lifts more than the paper's budget leaves
    assert a["legs_lift_n"] > a["paper_budget_n"]
    assert a["wet_weight_no_platform_n"] < 0 and a["wet_weight_n"] < a["wet_weight_no_platform_n"]


def test_mass_raised_twin_has_3_5_cm_balloons_resting_and_the_paper_s_wet_weight():
    p = floats.resolution_params("3.5 cm balloons, mass raised")
    assert p.twin_balloon_radius_mm() == pytest.approx(35.0, abs=1e-6)
    assert p.balloon_lift_mm == 35.0  # centres one radius above the platform: resting on it
    budget = biped_twin.BipedTwin(p).buoyancy_budget()
    assert budget.wet_weight_n == pytest.approx(0.4074, abs=1e-3)
    assert budget.effective_balloon_radius_mm == pytest.approx(35.0, abs=0.01)
    assert budget.total_mass_kg == pytest.approx(0.6946, abs=1e-3)


def test_headline_params_move_the_mass_not_the_balloons():
    light = floats.headline_params(0.10)
    assert light.twin_balloon_radius_mm() == pytest.approx(35.0, abs=1e-6)
    assert light.dry_mass_kg < floats.headline_params().dry_mass_kg
    assert biped_twin.BipedTwin(light).buoyancy_budget().wet_weight_n == pytest.approx(
        0.10, abs=1e-3
    )
    with pytest.raises(ValueError, match="wet_weight_n=-1"):
        floats.headline_params(-1.0)


def test_each_resolution_is_built_and_an_unknown_one_is_named():
    shrunk = floats.resolution_params("balloons shrunk")
    assert shrunk.total_mass_kg == 0.4 and shrunk.twin_balloon_radius_mm() < 30
    resting = floats.resolution_params("balloons shrunk, resting")
    assert resting.balloon_lift_mm == pytest.approx(shrunk.twin_balloon_radius_mm())
    assert (
        floats.resolution_params("balloons shrunk, platform 1,500 kg/m^3").platform_density_kg_m3
        == 1500
    )
    high = floats.resolution_params("3.5 cm balloons, mass raised, balloons 30 mm higher")
    assert high.balloon_lift_mm == 65.0
    with pytest.raises(ValueError, match="'balloons huge'"):
        floats.resolution_params("balloons huge")


def test_full_balloons_raise_the_centre_of_buoyancy_far_above_the_centre_of_mass():
    shrunk = floats.heights_mm(floats.resolution_params("balloons shrunk"))
    raised = floats.heights_mm(floats.resolution_params("3.5 cm balloons, mass raised"))
    assert shrunk["cob_mm"] - shrunk["com_mm"] == pytest.approx(17.6, abs=0.2)
    assert raised["cob_mm"] - raised["com_mm"] > 25.0
    assert raised["wet_weight_n"] == pytest.approx(shrunk["wet_weight_n"], abs=1e-6)
    k_shrunk = stance.rigid_pitch_stiffness_n_m_rad(floats.resolution_params("balloons shrunk"))
    k_raised = stance.rigid_pitch_stiffness_n_m_rad(floats.headline_params())
    assert k_raised > 20 * k_shrunk > 0


def _table(**over):
    base = {
        "resolution": ["a", "b", "c"],
        "mass_kg": [0.4, 0.69, 0.69],
        "wet_weight_n": [0.41, 0.41, 0.41],
        "balloon_radius_mm": [26.9, 35.0, 35.0],
        "balloon_lift_mm": [35.0, 35.0, 65.0],
        "stiffness_n_m_rad": [-0.01, 0.09, 0.2],
        "mean_speed_cm_s": [9.0, -1.0, 20.0],
    }
    base.update(over)
    return pd.DataFrame(base)


def test_headline_keeps_the_paper_s_statements_and_reads_no_walk():
    assert floats.headline_resolution(_table()) == "b"
    # the walking speed does not enter the choice
    assert floats.headline_resolution(_table(mean_speed_cm_s=[50.0, -9.0, 90.0])) == "b"
    # a resolution that also kept 0.4 kg would be preferred
    assert (
        floats.headline_resolution(_table(mass_kg=[0.4, 0.69, 0.4], balloon_lift_mm=[35.0] * 3))
        == "c"
    )
    with pytest.raises(ValueError, match="no float resolution"):
        floats.headline_resolution(_table(stiffness_n_m_rad=[-0.01, -0.02, 0.2]))


@pytest.mark.slow
def test_the_measured_table_picks_the_headline_resolution():
    """Hold tests with bending legs on the shrunk and the raised floats (short settle)."""
    names = ("balloons shrunk", floats.HEADLINE)
    rows = []
    for n in names:
        p = floats.resolution_params(n)
        k = stance.pitch_stiffness(p, angles_deg=floats.HOLD_ANGLES_DEG, settle_s=3.0)
        rows.append(
            {
                "resolution": n,
                **floats.heights_mm(p),
                "balloon_lift_mm": p.balloon_lift_mm,
                "stiffness_n_m_rad": k.stiffness_n_m_rad,
            }
        )
    t = pd.DataFrame(rows)
    assert t["stiffness_n_m_rad"].iloc[1] > 0.05
    assert floats.headline_resolution(t) == floats.HEADLINE
    assert np.isfinite(t["stiffness_n_m_rad"]).all()


def test_the_twin_s_float_resolution_parameter():
    old = biped_params.BipedParams(float_resolution="balloons shrunk")
    assert old.dry_mass_kg == old.total_mass_kg
    raised = biped_params.BipedParams()
    assert raised.float_resolution == floats.HEADLINE == "3.5 cm balloons, mass raised"
    assert raised.total_mass_kg == 0.4  # the paper's number stays; the twin's mass gives
    assert raised.dry_mass_kg == pytest.approx(0.6946, abs=1e-3)
    assert raised.twin_balloon_radius_mm() == pytest.approx(35.0, abs=1e-6)
    with pytest.raises(ValueError, match="float_resolution 'both'"):
        _ = biped_params.BipedParams(float_resolution="both").dry_mass_kg
