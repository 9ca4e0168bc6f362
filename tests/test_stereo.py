"""The stereo chain on rendered images: calibration vs truth, markers vs truth, folders, errors."""

from __future__ import annotations

import numpy as np
import pytest

from octolib.arm import (
    stereo_board,
    stereo_calib,
    stereo_images,
    stereo_measure,
    stereo_rig,
    stereo_session,
)
from octolib.arm import twin as arm_twin

RIG = stereo_board.StereoRig()
BOARD = stereo_board.Chessboard()


@pytest.fixture(scope="module")
def scene():
    twin, sc = stereo_rig.build_scene(arm_twin.ArmParams(), "air", RIG, BOARD)
    yield twin, sc
    sc.close()


@pytest.fixture(scope="module")
def calibrated(scene):
    _, sc = scene
    blank = sc.render_pair()  # the arm, no board: must be skipped
    return stereo_rig.calibrate_rendered(sc, BOARD, n_views=6, seed=1, extra_views=[blank])


def test_true_rig_geometry():
    K = RIG.camera_matrix()
    assert K[0, 0] == pytest.approx(240 / np.tan(np.radians(22.5)))
    R, T = RIG.true_extrinsics()
    np.testing.assert_allclose(R, np.eye(3))
    np.testing.assert_allclose(T, [-80, 0, 0], atol=1e-12)


def test_calibration_recovers_focal_length_and_baseline(calibrated):
    calib = calibrated.calib
    assert calib.skipped_views == ["view006"]
    assert len(calib.used_views) == 6
    assert calib.rms_stereo_px < 0.3
    err = calib.errors_vs(RIG)
    assert err["focal_max_rel_err_pct"] < 1.0
    assert abs(err["baseline_rel_err_pct"]) < 1.0
    assert err["camera_position_err_mm"] < 5.0 and err["camera_rotation_err_deg"] < 0.5


def test_too_few_views_is_a_clear_error(scene):
    _, sc = scene
    blank = sc.render_pair()
    with pytest.raises(ValueError, match=r"only 0 usable calibration views.*skipped: a, b"):
        stereo_calib.calibrate([blank, blank], BOARD, names=["a", "b"])


def test_triangulated_markers_match_ground_truth(scene, calibrated):
    twin, sc = scene
    calib = calibrated.calib
    matcher = stereo_measure.sgbm_matcher(calib, (250, 550))
    errors = []
    for x in ([2.5, 2.5, 2.5], [0.5, 2.5, 2.5], [1.5, 1.0, 2.5]):
        res = twin.settle(x)
        left, right = sc.render_pair()
        meas = stereo_measure.measure_pair(left, right, calib, matcher)
        assert meas.status == ["ok"] * 5, meas.status
        errors.append(np.linalg.norm(meas.markers_mm - res.markers_mm, axis=1))
        # the SGBM depth lookup agrees roughly with triangulation
        assert np.nanmax(np.linalg.norm(meas.markers_sgbm_mm - meas.markers_mm, axis=1)) < 15
    errors = np.concatenate(errors)
    assert errors.mean() < 1.0 and errors.max() < 2.5


def test_marker_detection_reports_missing():
    grey = np.full((60, 80, 3), 120, np.uint8)
    det = stereo_measure.detect_markers(grey)
    assert det.status == ["missing"] * 5 and np.isnan(det.centers_px).all()
    img = grey.copy()
    img[10:16, 10:16] = (255, 13, 13)  # red pin 1
    img[40:46, 60:66] = (255, 13, 13)  # a second red blob of the same size
    det = stereo_measure.detect_markers(img)
    assert det.status[0] == "ambiguous"
    np.testing.assert_allclose(det.centers_px[0], [12.5, 12.5], atol=0.01)


def test_folder_session_round_trip(tmp_path, scene, calibrated):
    twin, sc = scene
    res = twin.settle([2.5, 1.0, 2.5])
    pair = sc.render_pair()
    stereo_session.save_session(
        tmp_path / "lab",
        BOARD,
        calibrated.views[:6],
        calibrated.reference,
        stereo_board.board_rotation_upright(),
        stereo_rig.REFERENCE_BOARD_ORIGIN_MM,
        arm_pairs=[pair],
    )
    calib, board = stereo_session.load_session(tmp_path / "lab")
    assert board == BOARD
    assert calib.errors_vs(RIG)["focal_max_rel_err_pct"] < 1.0
    pairs = stereo_session.load_pairs(tmp_path / "lab" / "pairs")
    assert [p[0] for p in pairs] == ["0000"]
    meas = stereo_measure.measure_pair(pairs[0][1], pairs[0][2], calib)
    assert np.linalg.norm(meas.markers_mm - res.markers_mm, axis=1).mean() < 1.0


def test_bad_rig_and_board_values_are_named():
    with pytest.raises(ValueError, match="baseline_mm=-5"):
        stereo_board.StereoRig(baseline_mm=-5)
    with pytest.raises(ValueError, match="fovy_deg=0"):
        stereo_board.StereoRig(fovy_deg=0)
    with pytest.raises(ValueError, match=r"squares=\(2, 6\)"):
        stereo_board.Chessboard(squares=(2, 6))


def test_bad_images_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.png"):
        stereo_images.read_image(tmp_path / "nothere.png")
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    with pytest.raises(ValueError, match="broken.png"):
        stereo_images.read_image(bad)
    folder = tmp_path / "pairs"
    stereo_images.write_image(folder / "left_7.png", np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(FileNotFoundError, match="right_7.png"):
        stereo_session.list_pairs(folder)
    with pytest.raises(FileNotFoundError, match="rig.json"):
        stereo_session.load_session(tmp_path)
