import math

import numpy as np
import pytest

from octolib.arm import servo


def test_angle_endpoints_and_midpoint():
    assert servo.pulse_to_angle(0.5) == pytest.approx(math.pi)
    assert servo.pulse_to_angle(2.5) == pytest.approx(0.0, abs=1e-12)
    assert servo.pulse_to_angle(1.5) == pytest.approx(math.pi / 2)


def test_pull_against_hand_computed_values():
    # 2.5 ms: theta = 0, l1 = |(r + l0) - r| = l0 -> 0 mm
    assert servo.pulse_to_pull(2.5) == pytest.approx(0.0, abs=1e-9)
    # 0.5 ms: theta = pi, l1 = r + (r + l0) = 47 mm -> 32 mm
    assert servo.pulse_to_pull(0.5) == pytest.approx(32.0)
    # 1.5 ms: theta = pi/2, l1 = sqrt(16^2 + 31^2) = sqrt(1217) -> 19.886 mm
    assert servo.pulse_to_pull(1.5) == pytest.approx(math.sqrt(1217) - 15)
    # 1.0 ms: theta = 3 pi/4, l1^2 = 256 + 961 + 2*16*31*cos(pi/4)
    l1 = math.sqrt(256 + 961 + 2 * 16 * 31 * math.sqrt(0.5))
    assert servo.pulse_to_pull(1.0) == pytest.approx(l1 - 15)


def test_vectorised_and_monotonic():
    x = np.linspace(0.5, 2.5, 101)
    pull = servo.pulse_to_pull(x)
    assert pull.shape == x.shape
    assert np.all(np.diff(pull) < 0)


def test_overridable_geometry():
    # r = 10, l0 = 5: full pull is 2 r = 20 mm
    assert servo.pulse_to_pull(0.5, r_mm=10, l0_mm=5) == pytest.approx(20.0)


def test_inverse_round_trip():
    x = np.linspace(0.5, 2.5, 37)
    assert servo.pull_to_pulse(servo.pulse_to_pull(x)) == pytest.approx(x, abs=1e-6)


@pytest.mark.parametrize("bad", [0.49, 2.51, -1.0, float("nan")])
def test_out_of_range_pulse_names_value_and_range(bad):
    with pytest.raises(ValueError, match=r"0\.5-2\.5 ms") as err:
        servo.pulse_to_pull(bad)
    assert "outside" in str(err.value)


def test_out_of_range_inside_array():
    with pytest.raises(ValueError, match="3.0"):
        servo.pulse_to_pull(np.array([1.0, 3.0, 2.0]))


def test_servos_are_rate_limited_and_reach_the_target():
    s = servo.Servos(np.zeros(6), speed_deg_s=375.0)
    for _ in range(300):  # 0.3 s: 112.5 deg of the 180 deg travel
        p = s.update(np.full(6, 32.0), 1e-3)
    assert 20 < p[0] < 30
    for _ in range(300):
        p = s.update(np.full(6, 32.0), 1e-3)
    assert p[0] == pytest.approx(32.0, abs=1e-6)
    assert servo.angle_to_pull_mm(servo.pull_to_angle_rad(np.array([7.0])))[0] == pytest.approx(7.0)


@pytest.mark.parametrize(
    "target, message",
    [
        ([np.inf, 0, 0, 0, 0, 0], r"target_mm\[0\] = inf mm: expected finite pulls"),
        ([0, 0, 0, np.nan, 0, 0], r"target_mm\[3\] = nan mm"),
        ([0, 0, -np.inf, 0, 0, 0], r"target_mm\[2\] = -inf mm"),
        (np.zeros(3), r"target_mm has shape \(3,\), expected \(6,\)"),
        (np.zeros((2, 6)), r"target_mm has shape \(2, 6\), expected \(6,\)"),
    ],
)
def test_servos_refuse_non_finite_and_misshapen_commands(target, message):
    s = servo.Servos(np.zeros(6))
    before = s.pull_mm.copy()
    with pytest.raises(ValueError, match=message):
        s.update(np.array(target, float), 0.01)
    np.testing.assert_array_equal(s.pull_mm, before)  # a refused command moves nothing
    with pytest.raises(ValueError, match=r"start_mm\[1\] = nan"):
        servo.Servos(np.array([0, np.nan, 0, 0, 0, 0]))


def test_servos_clip_finite_commands_to_the_turntable():
    s = servo.Servos(np.zeros(6), speed_deg_s=np.inf)
    assert s.update(np.full(6, 40.0), 0.01) == pytest.approx(np.full(6, 32.0))
