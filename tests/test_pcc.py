import numpy as np
import pytest

from octolib.arm import pcc

S = np.linspace(40, 200, 5)


def test_straight_when_unpulled_and_equal_pulls():
    m = pcc.markers(np.array([[0, 0, 0], [5, 5, 5]]), S, 200, pcc.PCCParams(10, 0)).reshape(2, 5, 3)
    np.testing.assert_allclose(m[:, :, :2], 0, atol=1e-9)
    np.testing.assert_allclose(m[0, :, 2], -S)


def test_single_cable_bends_towards_its_side_and_keeps_arc_length():
    for i, beta in enumerate(pcc.CABLE_ANGLES_RAD):
        pulls = np.zeros((1, 3))
        pulls[0, i] = 10.0
        tip = pcc.markers(pulls, S, 200, pcc.PCCParams(10, 0)).reshape(5, 3)[-1]
        assert np.degrees(np.angle(tip[0] + 1j * tip[1])) == pytest.approx(
            np.degrees(np.angle(np.exp(1j * beta))), abs=1e-6
        )
    # curvature from the closed form: kappa d s = 2/3 * 10 -> bend angle kappa s = 2/3 rad
    pulls = np.array([[10.0, 0, 0]])
    tip = pcc.markers(pulls, S, 200, pcc.PCCParams(10, 0)).reshape(5, 3)[-1]
    theta = 2 / 3
    assert tip[0] == pytest.approx((1 - np.cos(theta)) / theta * 200)
    assert tip[2] == pytest.approx(-np.sin(theta) / theta * 200)


def test_fit_recovers_parameters():
    rng = np.random.default_rng(0)
    pulls = rng.uniform(0, 32, (80, 3))
    truth = pcc.PCCParams(d_mm=12.0, axial_ratio=0.6)
    y = pcc.markers(pulls, S, 200, truth) + rng.normal(0, 0.05, (80, 15))
    got = pcc.fit(pulls, y, S, 200)
    assert got.d_mm == pytest.approx(12.0, rel=0.01)
    assert got.axial_ratio == pytest.approx(0.6, abs=0.05)


def test_offsets_turn_with_the_cross_section():
    off = np.tile([0.0, -6.0, 0.0], (5, 1))
    straight = pcc.markers(np.zeros((1, 3)), S, 200, pcc.PCCParams(10, 0), offsets_mm=off)
    np.testing.assert_allclose(straight.reshape(5, 3)[:, 1], -6.0)
    # bending in the x-z plane turns a radial offset along x into -z... and leaves y alone
    offx = np.tile([5.0, 0.0, 0.0], (5, 1))
    pulls = np.array([[10.0, 0, 0]])
    a = pcc.markers(pulls, S, 200, pcc.PCCParams(10, 0), offsets_mm=offx).reshape(5, 3)
    b = pcc.markers(pulls, S, 200, pcc.PCCParams(10, 0)).reshape(5, 3)
    theta = 2 / 3 * S / 200  # bend angle at each marker
    np.testing.assert_allclose(
        a - b, np.stack([5 * np.cos(theta), 0 * theta, 5 * np.sin(theta)], 1), atol=1e-9
    )
