"""The stance's pitch stiffness: the hold test against the rigid-body formula, the sign at the
paper's wet weight and at the earlier twin's, the sign-change read-out and its claims rows."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from octolib.biped import claims_stance, stance
from octolib.biped import params as biped_params


@pytest.mark.parametrize("wet_weight_n", [0.10, 0.41])
def test_hold_test_on_frozen_legs_gives_the_rigid_body_formula(wet_weight_n):
    # a check of the test itself: frozen legs make the robot the rigid body of the formula
    p = biped_params.BipedParams(wet_weight_n=wet_weight_n)
    k = stance.pitch_stiffness(p, rigid_legs=True, settle_s=stance.RIGID_SETTLE_S)
    formula = stance.rigid_pitch_stiffness_n_m_rad(p)
    assert k.drift_n_m < 1e-5
    assert k.stiffness_n_m_rad == pytest.approx(formula, rel=0.05)
    # the angles are held where asked (the hold is 30-500 x stiffer than the stance)
    assert np.allclose(k.angles_deg, stance.ANGLES_DEG, atol=0.1)


def test_the_paper_budget_leaves_the_shrunk_float_without_pitch_stiffness_the_default_has_it():
    # a finding, not a wish: on the shrunk float (0.4 kg, 26.9 mm balloons) the bending legs
    # take away the little the buoyancy gives at 0.41 N; the lighter twin and the default
    # float (full 3.5 cm balloons, mass raised) keep it
    shrunk = biped_params.BipedParams(float_resolution="balloons shrunk")
    heavy = stance.pitch_stiffness(shrunk, settle_s=5.0)
    light = stance.pitch_stiffness(replace(shrunk, wet_weight_n=0.10), settle_s=5.0)
    default = stance.pitch_stiffness(biped_params.BipedParams(), settle_s=5.0)
    assert heavy.stiffness_n_m_rad < 0 < light.stiffness_n_m_rad
    assert default.stiffness_n_m_rad > 0
    # stiffness falls with wet weight: the formula's lift term shrinks, weight stays
    assert stance.rigid_pitch_stiffness_n_m_rad(shrunk) < (
        stance.rigid_pitch_stiffness_n_m_rad(replace(shrunk, wet_weight_n=0.10))
    )


def test_on_one_leg_the_rigid_bound_allows_the_earlier_twin_and_not_the_paper_budget():
    # on the shrunk float (0.4 kg) the twin at the paper's 0.41 N cannot stand on one leg
    shrunk = biped_params.BipedParams(float_resolution="balloons shrunk")
    light = stance.single_support(replace(shrunk, wet_weight_n=0.10))
    heavy = stance.single_support(shrunk)
    # the net weight hangs half the leg spacing beside the stance foot (a centred robot)
    assert light.offset_mm == pytest.approx(biped_params.BipedParams().leg_spacing_mm / 2, abs=0.5)
    assert light.moment_n_m == pytest.approx(light.wet_weight_n * light.offset_mm * 1e-3)
    assert 2 < light.lift_mm < 10 and light.touchdown_deg == heavy.touchdown_deg
    assert light.possible and light.lean_deg < 3
    assert not heavy.possible and heavy.lean_deg > 45


def test_zero_crossing_is_interpolated_between_the_straddling_rows():
    t = pd.DataFrame({"wet_weight_n": [0.4, 0.1, 0.2], "stiffness_n_m_rad": [-0.002, 0.06, 0.002]})
    assert stance.zero_crossing_n(t) == pytest.approx(0.3)
    assert stance.zero_crossing_n(t.assign(stiffness_n_m_rad=[0.1, 0.2, 0.3])) is None


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="wet_weights_n"):
        stance.stiffness_table((0.1, -0.2))
    with pytest.raises(ValueError, match="at least two angles"):
        stance.pitch_stiffness(biped_params.BipedParams(), angles_deg=(0.0,))
    with pytest.raises(ValueError, match="settle_s=0.5"):
        stance.hold_torque_n_m(biped_params.BipedParams(), 0.0, settle_s=0.5)


PAPER = biped_params.BipedParams()  # the paper's budget: 0.4 kg g - two 3.5 cm balloons, 0.407 N


def _table(flex, rigid, formula):
    return pd.DataFrame(
        {
            "wet_weight_n": [0.1, 0.3, 0.41],
            "stiffness_n_m_rad": flex,
            "rigid_legs_n_m_rad": rigid,
            "rigid_estimate_n_m_rad": formula,
            "drift_n_m": [1e-7, 1e-7, 1e-6],
            "one_leg_lean_deg": [1.8, 13.4, np.inf],
            "one_leg_touchdown_deg": [6.0, 6.0, 6.0],
            "one_leg_offset_mm": [20.0, 20.0, 20.0],
        }
    )


def test_stance_rows_judge_the_sign_and_the_check():
    rows = claims_stance.stance(
        _table([0.06, 0.01, -0.003], [0.065, 0.02, 0.004], [0.065, 0.021, 0.0039]), PAPER
    )
    check, at_paper, crossing, one_leg, heaviest = rows
    assert check.kind == "check" and check.holds == "true"
    assert at_paper.kind == "measured" and at_paper.holds == "false" and "0.41 N" in at_paper.claim
    assert float(crossing.ours) == pytest.approx(0.3 + 0.11 * 0.01 / 0.013, abs=1e-3)
    # 0.023 N below the budget; the two balloons lift 3 L / r = 0.30 N more per mm of radius
    assert (
        "+0.023 N from it, as far as 0.08 mm of balloon radius" in crossing.note
        and "0.30 N more per mm" in crossing.note
    )
    assert one_leg.kind == "by-construction" and one_leg.holds == "false"
    assert one_leg.ours == "no upright equilibrium" and "lands at 6.0 deg" in one_leg.note
    # k theta - W d: 0.065 x 0.1047 - 0.002 at 0.1 N, 0.021 x 0.1047 - 0.006 at 0.3 N
    m1, m3 = 0.065 * np.radians(6) - 0.1 * 0.02, 0.021 * np.radians(6) - 0.3 * 0.02
    assert float(heaviest.ours) == pytest.approx(0.1 + 0.2 * m1 / (m1 - m3), abs=1e-3)
    assert heaviest.kind == "by-construction" and heaviest.holds == "n/a"
    # a test that no longer reads the formula fails its check; a stiff stance holds
    bad, good, none, *_ = claims_stance.stance(
        _table([0.06, 0.03, 0.002], [0.065, 0.02, 0.006], [0.065, 0.021, 0.0039]), PAPER
    )
    assert bad.holds == "false" and good.holds == "true" and none.ours == "none in the range"


def test_one_leg_alternatives_row_holds_when_any_alternative_stands():
    # on the shrunk float (0.4 kg) the twin at the paper's 0.41 N cannot stand on one leg
    shrunk = biped_params.BipedParams(float_resolution="balloons shrunk")
    light = stance.single_support(replace(shrunk, wet_weight_n=0.10))
    heavy = stance.single_support(shrunk)
    r = claims_stance.one_leg_alternatives({"paper": heavy})
    assert r.holds == "false" and r.ours == "none" and "paper: lean" in r.note
    r = claims_stance.one_leg_alternatives({"paper": heavy, "light": light})
    assert r.holds == "true" and r.ours == "light"
    with pytest.raises(ValueError, match="at least one"):
        claims_stance.one_leg_alternatives({})


def test_stance_rows_end_with_the_alternatives_row_when_given():
    t = _table([0.06, 0.01, -0.003], [0.065, 0.02, 0.004], [0.065, 0.021, 0.0039])
    heavy = stance.single_support(biped_params.BipedParams())
    rows = claims_stance.stance(t, PAPER, {"the twin": heavy})
    assert (
        len(rows) == 6 and rows[-1].claim == claims_stance.one_leg_alternatives({"x": heavy}).claim
    )


def test_single_support_alternatives_change_one_thing_each_and_tabulate():
    params = biped_params.BipedParams()
    alts = stance.single_support_alternatives(params)
    twin, touching, higher, foot = alts.values()
    assert twin == stance.single_support(params)
    # legs closer: the net weight hangs nearer the stance foot, the lifted foot lands sooner
    assert touching.offset_mm < twin.offset_mm and touching.touchdown_deg > twin.touchdown_deg
    # higher balloons: the same weight and lift, a stiffer (less negative) roll
    assert higher.wet_weight_n == pytest.approx(twin.wet_weight_n)
    assert higher.stiffness_n_m_rad > twin.stiffness_n_m_rad
    assert foot.lift_mm == twin.lift_mm
    table = stance.single_support_table(alts)
    assert list(table.index) == list(alts) and table.columns[-1] == "possible"
    assert list(table["possible"]) == [b.possible for b in alts.values()]
    offset_mm = table.loc["legs touching (30 mm apart)", "offset_mm"]
    assert offset_mm == pytest.approx(touching.offset_mm, abs=1e-3)
