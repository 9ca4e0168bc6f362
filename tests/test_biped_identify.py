"""octolib.biped.identify: unknowns, Morris screening (SALib) and the one-number calibration."""

import numpy as np
import pandas as pd
import pytest

from octolib.biped import identify, legs, walking
from octolib.biped import params as biped_params


def test_unknowns_map_onto_the_walk_config():
    base = walking.WalkConfig()
    cfg = identify.with_unknowns(
        base,
        {
            "servo_speed_deg_s": 500,
            "floor_friction": 1.0,
            "bend_reading": 0.9,
            "young_modulus_pa": 2.0e6,
            "added_mass_scale": 0.5,
            "wet_weight_n": 0.2,
            "floor_contact_time_s": 0.01,
            "foot_radius_mm": 8.0,
            "sand_scale": 1.5,
        },
    )
    assert cfg.servo_speed_deg_s == 500 and cfg.sand_scale == 1.5
    assert cfg.friction_scale * biped_params.floor_params("flat").friction == pytest.approx(1.0)
    assert cfg.params.added_mass_scale == 0.5 and cfg.params.wet_weight_n == 0.2
    assert cfg.params.floor_contact_time_s == 0.01 and cfg.params.foot_radius_mm == 8.0
    # the leg is re-anchored: chord reading, stiffer silicone, cable re-fitted to 25 deg
    assert cfg.params.reading == "chord" and cfg.params.leg.young_modulus_pa == 2.0e6
    assert cfg.params.leg.cable_stiffness_n_m > legs.LEG_CABLE_STIFFNESS_N_M["chord"]
    bend = legs.leg_calibration_deg(cfg.params.leg, "chord")
    assert bend == pytest.approx(25, abs=legs.CALIBRATION_TOL_DEG)
    with pytest.raises(ValueError, match="'gravity'"):
        identify.with_unknowns(base, {"gravity": 1.0})


def test_the_unknowns_the_first_identification_left_out_map_too():
    base = walking.WalkConfig()
    cfg = identify.with_unknowns(
        base,
        {
            "leg_damping_time_s": 0.05,
            "bias_pull_mm": 6.0,
            "pull_mm": 24.0,
            "o_reading": 0.9,
            "balloon_lift_mm": 50.0,
            "leg_spacing_mm": 55.0,
            "young_modulus_pa": 2.0e6,
        },
    )
    # damping survives the re-anchored leg (it does not move the static 25 deg)
    assert cfg.params.leg.damping_time_s == 0.05 and cfg.params.leg.young_modulus_pa == 2.0e6
    assert cfg.params.bias_pull_mm == 6.0 and cfg.pull_mm == 24.0
    assert cfg.gait == "straight_keep"
    assert cfg.params.balloon_lift_mm == 50.0 and cfg.params.leg_spacing_mm == 55.0
    assert identify.with_unknowns(base, {"o_reading": 0.2}).gait == "straight"
    with pytest.raises(ValueError, match="o_reading"):
        identify.with_unknowns(walking.WalkConfig(gait="left"), {"o_reading": 0.9})
    # the wet weight reaches a near-neutral robot; the discrete ones are not calibrated
    assert identify.UNKNOWNS["wet_weight_n"].low < 0.05
    assert "o_reading" not in identify.CONTINUOUS and "pull_mm" in identify.CONTINUOUS
    assert set(identify.FLAT_UNKNOWNS) <= set(identify.UNKNOWNS)


def test_defaults_lie_inside_their_ranges_and_log_grid_is_geometric():
    for u in identify.UNKNOWNS.values():
        assert u.low <= u.default <= u.high, u.name
    g = identify.calibration_grid("servo_speed_deg_s", 3)
    assert len(g) == 4 and g[0] == pytest.approx(200) and g[-1] == pytest.approx(1000)
    assert g[1] == 375.0 and g[2] == pytest.approx(np.sqrt(200 * 1000))  # default included
    # a log grid whose midpoint is the default (to the last bit) keeps it once
    e = identify.calibration_grid("young_modulus_pa", 3)
    assert e.tolist() == pytest.approx([0.5e6, 1e6, 2e6]) and len(e) == 3


def test_morris_ranks_a_known_function():
    design = identify.morris_design(8, seed=3)
    assert len(design) == 8 * (len(identify.FLAT_UNKNOWNS) + 1)
    u = design[[f"u_{n}" for n in identify.FLAT_UNKNOWNS]].to_numpy()
    k = identify.FLAT_UNKNOWNS.index("wet_weight_n")
    y = 5 * u[:, k] + 1 * u[:, 0] + 0 * u[:, 1] + 0.2 * u[:, 3]
    res = pd.DataFrame({o: y for o in identify.OUTPUTS})
    idx = identify.morris_indices(design, res, seed=3)
    assert identify.most_influential(idx) == "wet_weight_n"
    sp = idx[idx.output == "mean_speed_cm_s"].set_index("unknown")
    assert sp.loc["wet_weight_n", "mu_star"] == pytest.approx(5, rel=1e-9)
    assert sp.loc["floor_friction", "mu_star"] == pytest.approx(0, abs=1e-12)
    res.loc[0, "com_fluctuation_cm"] = np.nan
    with pytest.raises(ValueError, match="com_fluctuation_cm"):
        identify.morris_indices(design, res, seed=3)


def test_calibration_interpolates_a_bracket_and_reports_a_miss():
    x = np.array([200.0, 400.0, 800.0])
    v, ok = identify.calibrate(x, np.array([3.0, 9.0, 1.0]), "servo_speed_deg_s", 6.0)
    assert ok and v == pytest.approx(np.exp(np.log(200) + 0.5 * np.log(2)))
    v, ok = identify.calibrate(x, np.array([3.0, 4.0, 1.0]), "servo_speed_deg_s", 7.78)
    assert not ok and v == 400.0
    v, ok = identify.calibrate(np.array([0.5, 1.1]), np.array([7.0, 9.0]), "floor_friction", 8.0)
    assert ok and v == pytest.approx(0.8)


def test_legs_walked_are_both_default_legs_and_the_designs_ones():
    design = pd.DataFrame({"bend_reading": [0.2, 0.8, 0.3], "young_modulus_pa": [2e6, 5e5, 2e6]})
    assert identify.legs_walked(design) == {
        ("tangent", 1.0e6),
        ("chord", 1.0e6),
        ("tangent", 2.0e6),
        ("chord", 5.0e5),
    }
    assert identify.PREDICTION_COLUMNS[: len(identify.OUTPUTS)] == list(identify.OUTPUTS)
