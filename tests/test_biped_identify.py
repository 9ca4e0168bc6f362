"""octolib.biped.identify: unknowns, Morris screening (SALib) and the one-number calibration."""

import numpy as np
import pandas as pd
import pytest

from octolib.biped import identify, walking
from octolib.biped import twin as biped


def test_unknowns_map_onto_the_walk_config():
    base = walking.WalkConfig()
    cfg = identify.with_unknowns(
        base,
        {
            "servo_speed_deg_s": 500,
            "floor_friction": 1.0,
            "cable_stiffness_n_m": 200,
            "added_mass_scale": 0.5,
            "sand_scale": 1.5,
        },
    )
    assert cfg.servo_speed_deg_s == 500 and cfg.sand_scale == 1.5
    assert cfg.friction_scale * biped.floor_params("flat").friction == pytest.approx(1.0)
    assert cfg.params.leg.cable_stiffness_n_m == 200 and cfg.params.added_mass_scale == 0.5
    with pytest.raises(ValueError, match="'gravity'"):
        identify.with_unknowns(base, {"gravity": 1.0})


def test_defaults_lie_inside_their_ranges_and_log_grid_is_geometric():
    for u in identify.UNKNOWNS.values():
        assert u.lo <= u.default <= u.hi, u.name
    g = identify.calibration_grid("servo_speed_deg_s", 3)
    assert len(g) == 4 and g[0] == pytest.approx(200) and g[-1] == pytest.approx(1000)
    assert g[1] == 375.0 and g[2] == pytest.approx(np.sqrt(200 * 1000))  # default included


def test_morris_ranks_a_known_function():
    design = identify.morris_design(8, seed=3)
    assert len(design) == 8 * (len(identify.FLAT_UNKNOWNS) + 1)
    u = design[[f"u_{n}" for n in identify.FLAT_UNKNOWNS]].to_numpy()
    y = 5 * u[:, 2] + 1 * u[:, 0] + 0 * u[:, 1] + 0.2 * u[:, 3]
    res = pd.DataFrame({o: y for o in identify.OUTPUTS})
    idx = identify.morris_indices(design, res, seed=3)
    assert identify.most_influential(idx) == "cable_stiffness_n_m"
    sp = idx[idx.output == "mean_speed_cm_s"].set_index("unknown")
    assert sp.loc["cable_stiffness_n_m", "mu_star"] == pytest.approx(5, rel=1e-9)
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
