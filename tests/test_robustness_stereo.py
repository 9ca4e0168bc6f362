"""Stereo at the door: images that do not fit the calibration are refused with a clear
error naming the argument, never measured into markers marked "ok"."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from octolib.arm import stereo_board, stereo_calib, stereo_images, stereo_measure, stereo_rig
from octolib.arm import twin as arm_twin

RIG = stereo_board.StereoRig()
BOARD = stereo_board.Chessboard()


SECOND_POSE: dict[str, np.ndarray] = {}
SPACING_MM = arm_twin.ArmParams().length_mm / arm_twin.N_MARKERS


@pytest.fixture(scope="module")
def rig_and_pair():
    twin, sc = stereo_rig.build_scene(arm_twin.ArmParams(), "air", RIG, BOARD)
    try:
        cal = stereo_rig.calibrate_rendered(sc, BOARD, n_views=5, seed=2)
        twin.settle([2.0, 1.5, 1.0])
        left, right = sc.render_pair()
        twin.settle([1.0, 2.0, 2.4])  # another pose: its right image mismatches the left one
        _, other_right = sc.render_pair()
        SECOND_POSE["right"] = other_right
        yield cal, left, right
    finally:
        sc.close()


def test_the_rendered_pair_is_measured_ok(rig_and_pair):
    cal, left, right = rig_and_pair
    assert stereo_measure.measure_pair(left, right, cal.calib).status == ["ok"] * 5
    assert (
        stereo_measure.measure_pair(left, right, cal.calib, spacing_mm=SPACING_MM).status
        == ["ok"] * 5
    )


@pytest.mark.parametrize("pair", ["swapped", "left twice", "right twice"])
def test_swapped_pairs_and_one_image_twice_are_refused(rig_and_pair, pair):
    cal, left, right = rig_and_pair
    a, b = {"swapped": (right, left), "left twice": (left, left), "right twice": (right, right)}[
        pair
    ]
    with pytest.raises(
        ValueError, match=r"left/right: 5 of 5 markers triangulate behind a camera or beyond"
    ):
        stereo_measure.measure_pair(a, b, cal.calib)


def test_a_pair_of_two_poses_is_not_measured_ok(rig_and_pair):
    """The left image of one pose with the right image of another: the epipolar check flags
    the tip, and the chain check the links it breaks (without it, four markers pass as ok)."""
    cal, left, _ = rig_and_pair
    plain = stereo_measure.measure_pair(left, SECOND_POSE["right"], cal.calib)
    assert "epipolar" in plain.status
    checked = stereo_measure.measure_pair(
        left, SECOND_POSE["right"], cal.calib, spacing_mm=SPACING_MM
    )
    assert checked.status.count("ok") <= 1 and "spacing" in checked.status
    assert not checked.usable


@pytest.mark.parametrize("size", [(800, 600), (320, 240)])
def test_other_image_sizes_than_the_calibration_are_refused(rig_and_pair, size):
    cal, left, right = rig_and_pair
    l2, r2 = (cv2.resize(im, size, interpolation=cv2.INTER_LINEAR) for im in (left, right))
    w, h = size
    with pytest.raises(
        ValueError,
        match=rf"left: got a {w}x{h} px image, the calibration "
        r"is for 640x480 px",
    ):
        stereo_measure.measure_pair(l2, r2, cal.calib)
    with pytest.raises(ValueError, match=r"right: got a"):
        stereo_measure.measure_pair(left, r2, cal.calib)


def test_bgr_from_cv2_imread_is_refused_with_the_way_out(rig_and_pair, tmp_path):
    cal, left, right = rig_and_pair
    stereo_images.write_image(tmp_path / "l.png", left)
    stereo_images.write_image(tmp_path / "r.png", right)
    bl, br = cv2.imread(str(tmp_path / "l.png")), cv2.imread(str(tmp_path / "r.png"))
    with pytest.raises(ValueError, match=r"left: looks like a BGR image.*stereo_images.from_bgr"):
        stereo_measure.measure_pair(bl, br, cal.calib)
    # the documented ways in: read_image, or from_bgr on cv2.imread's output
    ok = stereo_measure.measure_pair(
        stereo_images.from_bgr(bl), stereo_images.read_image(tmp_path / "r.png"), cal.calib
    )
    assert ok.status == ["ok"] * 5


@pytest.mark.parametrize(
    "bad, message",
    [
        (None, r"left: got None, expected an RGB uint8 array .*cv2.imread returns None"),
        (np.zeros((0, 0, 3), np.uint8), r"left: got an empty array of shape \(0, 0, 3\)"),
        (np.zeros((480, 640), np.uint8), r"left: got a grey image of shape \(480, 640\)"),
        (np.zeros((480, 640, 1), np.uint8), r"left: got a grey image"),
        (np.zeros((480, 640, 4), np.uint8), r"left: got shape \(480, 640, 4\).*alpha"),
        (np.zeros((480, 640, 3), np.float64), r"left: got dtype float64, expected uint8"),
        ([[1, 2, 3]], r"left: got list, expected an RGB uint8 array"),
    ],
)
def test_none_empty_grey_and_float_images_name_the_argument(rig_and_pair, bad, message):
    cal, _, right = rig_and_pair
    with pytest.raises(ValueError, match=message):
        stereo_measure.measure_pair(bad, right, cal.calib)


def test_calibration_functions_check_their_images(rig_and_pair):
    cal, left, right = rig_and_pair
    grey = cv2.cvtColor(left, cv2.COLOR_RGB2GRAY)
    with pytest.raises(ValueError, match=r"calibration view view000 left: got a grey image"):
        stereo_calib.calibrate([(grey, right)] * 4, BOARD)
    with pytest.raises(ValueError, match=r"calibration view b right: got dtype float32"):
        stereo_calib.calibrate(
            [(left, right), (left, right.astype(np.float32))], BOARD, names=["a", "b"]
        )
    with pytest.raises(ValueError, match=r"calibration view view000 left: got None"):
        stereo_calib.calibrate([(None, right)], BOARD)
    small = cv2.resize(left, (320, 240))
    with pytest.raises(ValueError, match=r"reference_pair left: got a 320x240 px image"):
        stereo_calib.register_base(
            cal.calib, (small, small), BOARD, stereo_board.board_rotation_upright(), [0, 0, 0]
        )
    with pytest.raises(ValueError, match=r"image: got None"):
        stereo_calib.find_corners(None, BOARD)
