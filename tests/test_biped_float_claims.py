"""Claims rows of the float, the flight and the envelope (octolib.biped.float_claims) on
crafted tables: each verdict can fail."""

import pandas as pd
import pytest

from octolib.biped import float as floats
from octolib.biped import float_claims
from octolib.biped import params as biped_params


def _resolutions(stiff_raised=0.1):
    common = {
        "wet_weight_n": 0.41,
        "com_mm": 150.0,
        "cob_mm": 170.0,
        "rigid_estimate_n_m_rad": 0.1,
        "one_leg_lean_deg": 4.0,
        "one_leg_touchdown_deg": 6.0,
        "mean_speed_cm_s": 1.0,
        "distance_per_cycle_cm": 2.0,
        "max_tilt_deg": 5.0,
    }
    return pd.DataFrame(
        [
            {
                **common,
                "resolution": "balloons shrunk",
                "mass_kg": 0.4,
                "balloon_radius_mm": 26.9,
                "balloon_lift_mm": 35.0,
                "stiffness_n_m_rad": -0.002,
            },
            {
                **common,
                "resolution": floats.HEADLINE,
                "mass_kg": 0.695,
                "balloon_radius_mm": 35.0,
                "balloon_lift_mm": 35.0,
                "stiffness_n_m_rad": stiff_raised,
            },
        ]
    )


def _by_claim(rows):
    return {r.claim: r for r in rows}


def test_float_rows_say_the_mass_gives_and_flag_a_default_on_the_old_float():
    old = biped_params.BipedParams(float_resolution="balloons shrunk")
    rows = float_claims.float_rows(_resolutions(), floats.float_arithmetic(), old)
    r = _by_claim(rows)
    budget = next(v for k, v in r.items() if k.startswith("0.4 kg with two full"))
    assert budget.holds == "false" and budget.kind == "check"
    together = next(v for k, v in r.items() if k.startswith("the paper's float statements"))
    assert together.holds == "false" and "the mass gives" in together.ours
    stands = [v for k, v in r.items() if k.startswith("float '")]
    assert [s.holds for s in stands] == ["false", "true"]
    default = r["the notebook's other walks use the float chosen by the paper's text"]
    assert default.holds == "false" and default.ours == "no: balloons shrunk"
    for on in (floats.headline_params(), biped_params.BipedParams()):  # the default is it
        on_new = _by_claim(float_claims.float_rows(_resolutions(), floats.float_arithmetic(), on))
        assert (
            on_new["the notebook's other walks use the float chosen by the paper's text"].holds
            == "true"
        )
    # no resolution stands at rest: the choice row says so instead of naming one
    none = _by_claim(
        float_claims.float_rows(
            _resolutions(-0.1), floats.float_arithmetic(), biped_params.BipedParams()
        )
    )
    together = next(v for k, v in none.items() if k.startswith("the paper's float statements"))
    assert "no resolution keeps" in together.ours


def _flight(share=0.0, peak=0.97):
    return pd.DataFrame(
        [
            {
                "lever": "servo speed factor",
                "value": 1.0,
                "flight_share": share,
                "glide_cm_per_cycle": 0.0,
                "longest_flight_s": 0.0,
                "peak_height_fraction": peak,
                "peak_airborne_share": 0.0,
                "distance_per_cycle_cm": 5.0,
                "mean_speed_cm_s": 2.7,
            },
            {
                "lever": "wet weight (N)",
                "value": 0.1,
                "flight_share": 0.27,
                "glide_cm_per_cycle": 0.3,
                "longest_flight_s": 0.39,
                "peak_height_fraction": 0.0,
                "peak_airborne_share": 0.0,
                "distance_per_cycle_cm": 0.9,
                "mean_speed_cm_s": 0.46,
            },
        ]
    )


def test_flight_rows_can_fail_and_name_the_levers_that_fly():
    fly, peak, lever = float_claims.flight_rows(_flight())
    assert fly.holds == "false" and peak.holds == "true"
    assert lever.holds == "true" and lever.ours == "wet weight (N) 0.1"
    fly, peak, _ = float_claims.flight_rows(_flight(share=0.05, peak=0.2))
    assert fly.holds == "true" and peak.holds == "false"
    with pytest.raises(ValueError, match="servo speed factor 1.0"):
        float_claims.flight_rows(_flight().iloc[1:])


def test_envelope_rows_against_14_5_cm_the_bound_and_the_step():
    rows = []
    for reading, d in (("tangent", 4.0), ("chord", 12.5)):
        for dt, f in ((2.5e-4, 1.0), (1.25e-4, 1.02), (6.25e-5, 1.01)):
            rows.append(
                {
                    "reading": reading,
                    "period_s": 0.466,
                    "timestep_s": dt,
                    "distance_per_cycle_cm": d * f,
                }
            )
        rows.append(
            {
                "reading": reading,
                "period_s": 1.0,
                "timestep_s": 2.5e-4,
                "distance_per_cycle_cm": d / 2,
            }
        )
    t = pd.DataFrame(rows).assign(
        landing_gap_mm=1.0, floor_gap_mm=2.0, reentries=1, max_landing_depth_mm=5.0
    )
    out = float_claims.envelope_rows(t, {"tangent": 8.0, "chord": 22.0})
    reach, _, _, conv, landing = out
    # the best over the periods at the step all were walked at (0.25 ms), not the finest
    assert reach.holds == "true" and reach.ours.startswith("12.5")
    assert {r.holds for r in out[1:3]} == {"true"}
    assert conv.holds == "true" and landing.holds == "true"
    t.loc[t.timestep_s == 6.25e-5, "distance_per_cycle_cm"] *= 2
    t["landing_gap_mm"] = 3.0
    out = float_claims.envelope_rows(t, {"tangent": 1.0, "chord": 22.0})
    assert out[3].holds == "false"  # not converged
    assert out[4].holds == "false"  # a landing floor pressed deeper than the tank's
    assert any(r.holds == "false" for r in out[1:3])  # tangent beyond its bound
    t.loc[t.period_s == 1.0, "distance_per_cycle_cm"] = 20.0
    reach = float_claims.envelope_rows(t, {"tangent": 8.0, "chord": 22.0})[0]
    assert reach.ours.startswith("20")  # chord at T = 1 s, within its 22 cm bound
    assert "left out beyond the bound: tangent T = 1 s" in reach.note  # 20 cm > tangent's 8
