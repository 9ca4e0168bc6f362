"""The leg's stroke under both readings of "25 deg at 32 mm" (tip tangent, base-to-tip chord)."""

from __future__ import annotations

import numpy as np
import pytest

from octolib.biped import legs


@pytest.mark.parametrize("reading", legs.BEND_READINGS)
def test_committed_stiffness_is_the_fit_of_each_reading(reading):
    k = legs.calibrate_cable_stiffness(reading=reading)
    assert k == pytest.approx(legs.LEG_CABLE_STIFFNESS_N_M[reading], rel=0.03)
    bend, az = legs.leg_bend_deg([32, 0, 0], legs.leg_params(reading), reading=reading)
    assert bend == pytest.approx(25, abs=1.0) and abs(az) < 2


def test_chord_of_crafted_tips():
    assert legs.chord_deg([0, 0, -100]) == pytest.approx(0)
    assert legs.chord_deg([100, 0, -100]) == pytest.approx(45)
    assert legs.chord_deg([0, 50, -50 * np.sqrt(3)]) == pytest.approx(30)


def test_tangent_reading_bounds_the_step_below_the_papers_14p5_cm_and_chord_above():
    t = legs.leg_stroke(legs.leg_params("tangent"), reading="tangent")
    c = legs.leg_stroke(legs.leg_params("chord"), reading="chord")
    # the tangent leg: tip about +-20 mm, lifting about 4 mm, so two legs <= about 8 cm
    assert 35 < t.travel_mm < 45 and 3 < t.lift_f_mm < 6
    assert t.bound_cm_per_cycle < 14.5 < c.bound_cm_per_cycle
    assert c.chord_f_deg == pytest.approx(25, abs=1) and c.tangent_f_deg > 2 * c.chord_f_deg
    assert c.lift_f_mm > 5 * t.lift_f_mm
    assert t.bound_cm_per_cycle == pytest.approx(2 * t.travel_mm / 10)


def test_unknown_reading_is_named():
    with pytest.raises(ValueError, match="'arc'"):
        legs.leg_params("arc")
    with pytest.raises(ValueError, match="'arc'"):
        legs.calibrate_cable_stiffness(reading="arc")


def test_strokes_by_reading_and_their_table():
    strokes = legs.strokes_by_reading(bias_mm=4.0)
    assert list(strokes) == list(legs.BEND_READINGS)
    for r, s in strokes.items():
        assert s == legs.leg_stroke(legs.leg_params(r), bias_mm=4.0, reading=r)
    table = legs.stroke_table(strokes)
    assert list(table.columns) == list(legs.BEND_READINGS) and "reading" not in table.index
    assert table.loc["travel_mm", "chord"] == strokes["chord"].travel_mm
    assert table.loc["cable_stiffness_n_m", "tangent"] == legs.LEG_CABLE_STIFFNESS_N_M["tangent"]


def test_calibration_table_anchors_every_walked_leg_at_25_deg():
    walked = {("tangent", 1.0e6), ("chord", 1.0e6), ("tangent", 2.0e6)}
    table = legs.calibration_table(walked)
    assert list(zip(table.reading, table.young_modulus_pa, strict=True)) == sorted(walked)
    assert np.allclose(table.bend_deg, 25, atol=legs.CALIBRATION_TOL_DEG)
    k = table.set_index(["reading", "young_modulus_pa"])["cable_stiffness_n_m"]
    assert k["chord", 1.0e6] == legs.LEG_CABLE_STIFFNESS_N_M["chord"]
    assert k["tangent", 2.0e6] > k["tangent", 1.0e6]  # a stiffer silicone needs a stiffer cable
