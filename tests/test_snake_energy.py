"""Energy budget, eq. 6 per segment, iso-speed interpolation and sensitivity helpers (issue 16)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.snake import analysis as sa
from octolib.snake import budget, twin
from octolib.snake import grid as snake_grid

P = twin.SnakeParams()


@pytest.mark.parametrize("kind", ["soft", "rigid"])
def test_energy_budget_closes(kind):
    r = budget.simulate_gait(kind, 0.5, 2.1, 72.0, 100, P)
    b = r["budget"]
    assert b["actuator"] > 0 and b["fluid"] > 0 and b["limits"] >= 0 and b["damping_active"] > 0
    assert b["closure"] < 0.02
    # the booked actuator work is eq. 6's signed counterpart: |tau omega| is at least as large
    assert b["actuator_abs_hinge"] >= b["actuator"]
    assert b["actuator_abs_hinge"] / (100 * twin.CONTROL_DT_S) == pytest.approx(
        r["power_step_w"][0], rel=0.05
    )  # the physics-step average (ours); eq. 6 per control step samples it once per 20 ms


def test_budget_residual_sees_a_missing_loss():
    """The budget can fail: leave out a loss and the residual is that loss."""
    r = budget.simulate_gait("rigid", 0.5, 2.1, 72.0, 100, P)
    b = dict(r["budget"])
    assert b["damping_active"] / b["actuator"] > 0.05  # so dropping it must show
    losses = b["fluid"] + b["damping_passive"] + b["limits"]
    assert abs(b["actuator"] - losses - b["elastic"] - b["kinetic"]) / b["actuator"] > 0.05


def test_power_per_segment_is_at_most_per_hinge_and_equal_on_the_rigid_robot():
    g = pd.DataFrame({"omega": [2.1], "amplitude": [0.5], "phi_deg": [72.0]})
    for kind in ("soft", "rigid"):
        with snake_grid.Engine(kind, P, nthread=1) as e:
            r = e.run(g, 60)
        if kind == "rigid":
            assert r.power_seg_w[0] == pytest.approx(r.power_w[0], rel=1e-12)
        else:
            assert 0 < r.power_seg_w[0] < r.power_w[0]


def _lines():
    rows = []
    for w, scale in ((1.0, 1.0), (2.0, 3.0)):
        for a in (0.1, 0.2, 0.4):
            rows.append(
                {
                    "robot": "soft",
                    "omega": w,
                    "phi_deg": 72.0,
                    "amplitude": a,
                    "speed_m_s": 0.1 * a,
                    "power_w": scale * a,
                    "power_seg_w": scale * a / 2,
                    "unstable": False,
                }
            )
    return pd.DataFrame(rows)


def test_iso_speed_power_interpolates_along_amplitude():
    best = sa.iso_speed_power(_lines(), 0.03)  # V = 0.1 A: A = 0.3 on both lines
    assert best["amplitude"] == pytest.approx(0.3) and best["omega"] == 1.0
    assert best["power_w"] == pytest.approx(0.3) and best["n_lines"] == 2
    assert np.isnan(sa.iso_speed_power(_lines(), 0.5)["power_w"])  # no line reaches it
    assert sa.iso_speed_power(_lines(), 0.03, "power_seg_w")["power_w"] == pytest.approx(0.15)


def test_headline_table_has_both_readings_and_methods():
    soft = _lines()
    rigid = soft.assign(robot="rigid", power_w=soft.power_w * 4, power_seg_w=soft.power_w * 4)
    h = sa.headline(pd.concat([soft, rigid]), 0.03)
    assert set(zip(h.reading, h.method, strict=False)) == {
        (r, m) for r in ("per hinge", "per segment") for m in ("contour", "iso-speed")
    }
    iso = h[(h.reading == "per hinge") & (h.method == "iso-speed")].ratio_pct.iloc[0]
    assert iso == pytest.approx(25.0)


def test_sensitivity_parameters_and_binding_limits():
    p = snake_grid.sensitivity_params(P, "elastomer_modulus_pa", 4e6)
    assert p.hinge_stiffness_nm_per_rad() == pytest.approx(4 * P.hinge_stiffness_nm_per_rad())
    assert p.hinge_damping_nms() == pytest.approx(4 * P.hinge_damping_nms())
    assert snake_grid.sensitivity_params(P, "armature_kgm2", 1e-7).armature_kgm2 == 1e-7
    with pytest.raises(ValueError, match="unknown sensitivity parameter"):
        snake_grid.sensitivity_params(P, "colour", 1.0)
    g = snake_grid.table1_gaits()
    b = sa.binding_limits(g, (0.5, 1.0, 2.0, 12.0))
    assert b[2.0] == 0 and b[12.0] == 0 and b[1.0] == pytest.approx(50.0) and b[0.5] > b[1.0]


def test_standard_sub_grid_covers_table1_evenly():
    from octolib.core import profiles

    for name in ("standard", "paper"):
        S = profiles.get(name).snake
        g = snake_grid.gaits_for(S)
        assert S.control_steps == 1000
        assert {54.0, 90.0} <= set(g.phi_deg) and g.amplitude.min() == 0.1
        assert g.omega.min() == 0.1 and g.omega.max() == 8.6 and g.amplitude.max() == 2.0
        assert {0.25, 0.5, 1, 2, 3, 6, 9, 12} <= set(S.ablation_torques)
