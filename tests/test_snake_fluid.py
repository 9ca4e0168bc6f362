"""Issue 16 item 1: the snakes' fluid forces do not depend on the discretisation."""

from __future__ import annotations

import pytest

from octolib.snake import fluid, twin


@pytest.fixture(scope="module")
def tow():
    return fluid.tow_table(speed_m_s=0.024, yaw_rad_s=1.0)


@pytest.mark.parametrize("robot", ["soft", "soft_half", "rigid"])
@pytest.mark.parametrize("direction", ["along", "across"])
@pytest.mark.parametrize("term", ["viscous", "quadratic"])
def test_towed_robot_meets_the_drag_of_one_continuous_body(tow, robot, direction, term):
    """Towed straight at 0.024 m/s, each robot (116, 56 or 6 bodies) meets the drag of one
    27 x 1.5 x 0.5 cm box within 5 %, for each term of MuJoCo's inertia-based model."""
    assert tow.loc[robot, f"{direction}_{term}"] > 0
    assert tow.loc[robot, f"{direction}_{term}_vs_box"] == pytest.approx(1.0, abs=0.05)


def test_uncorrected_viscosity_would_fail_the_tow_test():
    """The test can fail: with water's viscosity on every slice the soft robot's viscous drag
    is the sum of 116 slices' sides, about 7 x the continuous body's."""
    m = twin.build_model("soft")
    box = fluid.tow_force(fluid.continuous_body_model(), "along", 0.024, "viscous")
    m.opt.viscosity = twin.FLUID_VISCOSITY
    assert fluid.tow_force(m, "along", 0.024, "viscous") / box > 5


def test_yaw_drag_is_set_by_the_slices_lateral_drag(tow):
    """Angular terms: spun about its centre at 1 rad/s, the chains' quadratic yaw torque is
    the continuous body's (soft within 1 %; the rigid robot's six lumped links 5 % below,
    MuJoCo puts each link's lateral drag at its centre), and the viscous yaw torque, where
    the chains differ from the box's sphere-like formula, is under 1 % of the quadratic one,
    and 1.5x-2x the box's on every chain alike (soft and rigid within 2 % of each other)."""
    for r in ("soft", "soft_half"):
        assert tow.loc[r, "yaw_quadratic_vs_box"] == pytest.approx(1.0, abs=0.01)
    assert tow.loc["rigid", "yaw_quadratic_vs_box"] == pytest.approx(1.0, abs=0.06)
    for r in ("soft", "soft_half", "rigid"):
        assert tow.loc[r, "yaw_viscous"] < 0.01 * tow.loc[r, "yaw_quadratic"]
    assert tow.loc["soft", "yaw_viscous"] == pytest.approx(
        tow.loc["rigid", "yaw_viscous"], rel=0.02
    )


def test_half_slices_model_is_a_valid_soft_robot():
    m = twin.build_model("soft", active_per_segment=6)
    assert m.nbody - 1 == 56 and m.nu == 30
    assert m.body_mass.sum() == pytest.approx(twin.MASS_KG)
