"""Measurement of the arm's five marker pins in a calibrated image pair (Wu et al. 2022,
"Modeling of the single soft arm": SGBM depth map, 3-D of the marker points).

* :func:`detect_markers` - colour detection of the five pins in one image;
* :func:`sgbm_matcher`, :class:`Rectifier`, :func:`disparity_map`, :func:`depth_map_mm` -
  the rectified pair and its SGBM disparity and depth;
* :func:`measure_pair` - the pins in both images, rectified triangulation, and an SGBM
  disparity/depth lookup at each marker as a cross-check; results in mm in the arm's base
  frame, with a status per marker (``ok``, ``missing``, ``ambiguous``, ``epipolar``,
  ``depth``, ``spacing``, ``model``); a swapped pair (or one image twice) is refused, and so
  is an image whose marker colours are found only with red and blue swapped (BGR).

Images are RGB uint8 (:mod:`octolib.arm.stereo_images`); lengths in mm, pixels in px.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm.stereo_calib import StereoCalibration, rectified_points, triangulate_left_mm
from octolib.arm.stereo_images import check_image
from octolib.arm.twin import MARKER_RGBA, N_MARKERS, ArmParams


def _marker_hues() -> np.ndarray:
    rgb = (MARKER_RGBA[:, :3] * 255).astype(np.uint8).reshape(-1, 1, 3)
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[:, 0, 0].astype(int)


MARKER_HUES = _marker_hues()  # OpenCV hue (0-179) of each pin colour


@dataclass(frozen=True)
class MarkerDetection:
    """Pixel centroid per marker (5, 2) (NaN when not found), blob areas and a status each."""

    centers_px: np.ndarray
    areas_px: np.ndarray
    status: list[str]


def detect_markers(
    image: np.ndarray,
    min_area_px: int = 4,
    hue_tol: int = 10,
    min_saturation: int = 110,
    min_value: int = 50,
    *,
    _checked: bool = False,
) -> MarkerDetection:
    """Find the five coloured pins in an RGB image by hue; the largest blob of each colour is
    the pin. ``missing`` when none is found, ``ambiguous`` when a second blob at least half as
    big exists."""
    if not _checked:
        check_image("image", image)
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    hue = hsv[..., 0].astype(int)
    sat_ok = (hsv[..., 1] >= min_saturation) & (hsv[..., 2] >= min_value)
    centers = np.full((N_MARKERS, 2), np.nan)
    areas = np.zeros(N_MARKERS)
    status = []
    for m, h0 in enumerate(MARKER_HUES):
        dh = np.abs(hue - h0)
        dh = np.minimum(dh, 180 - dh)
        mask = (sat_ok & (dh <= hue_tol)).astype(np.uint8)
        n, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
        blobs = sorted(range(1, n), key=lambda k: -stats[k, cv2.CC_STAT_AREA])
        blobs = [k for k in blobs if stats[k, cv2.CC_STAT_AREA] >= min_area_px]
        if not blobs:
            status.append("missing")
            continue
        k = blobs[0]
        areas[m] = stats[k, cv2.CC_STAT_AREA]
        # intensity-weighted centroid of the blob (sub-pixel)
        ys, xs = np.nonzero(labels == k)
        wgt = hsv[ys, xs, 1].astype(float)
        centers[m] = [np.sum(xs * wgt) / wgt.sum(), np.sum(ys * wgt) / wgt.sum()]
        if len(blobs) > 1 and stats[blobs[1], cv2.CC_STAT_AREA] >= 0.5 * areas[m]:
            status.append("ambiguous")
        else:
            status.append("ok")
    return MarkerDetection(centers, areas, status)


def sgbm_matcher(
    calib: StereoCalibration,
    depth_range_mm: tuple[float, float] = (200.0, 600.0),
    block_size: int = 5,
) -> cv2.StereoSGBM:
    """An SGBM matcher whose disparity range covers ``depth_range_mm`` for this calibration."""
    f = calib.P1[0, 0]
    b = calib.baseline_mm
    d_min = int(np.floor(f * b / depth_range_mm[1] / 16) * 16)
    d_max = f * b / depth_range_mm[0]
    n_disp = int(np.ceil((d_max - d_min) / 16) * 16)
    return cv2.StereoSGBM.create(
        minDisparity=d_min,
        numDisparities=max(16, n_disp),
        blockSize=block_size,
        P1=8 * 3 * block_size**2,
        P2=32 * 3 * block_size**2,
        disp12MaxDiff=2,
        uniquenessRatio=5,
        speckleWindowSize=50,
        speckleRange=2,
        mode=cv2.StereoSGBM_MODE_SGBM_3WAY,
    )


class Rectifier:
    """Rectification maps for one calibration (computed once)."""

    def __init__(self, calib: StereoCalibration):
        w, h = calib.image_size
        self.maps_l = cv2.initUndistortRectifyMap(
            calib.K1, calib.D1, calib.R1, calib.P1, (w, h), cv2.CV_16SC2
        )
        self.maps_r = cv2.initUndistortRectifyMap(
            calib.K2, calib.D2, calib.R2, calib.P2, (w, h), cv2.CV_16SC2
        )

    def __call__(self, left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            cv2.remap(left, *self.maps_l, cv2.INTER_LINEAR),
            cv2.remap(right, *self.maps_r, cv2.INTER_LINEAR),
        )


def disparity_map(
    left_rect: np.ndarray, right_rect: np.ndarray, matcher: cv2.StereoSGBM
) -> np.ndarray:
    """SGBM disparity in px (float32, NaN where invalid) of a rectified RGB pair."""
    gl = cv2.cvtColor(left_rect, cv2.COLOR_RGB2GRAY)
    gr = cv2.cvtColor(right_rect, cv2.COLOR_RGB2GRAY)
    disp = matcher.compute(gl, gr).astype(np.float32) / 16.0
    disp[disp < matcher.getMinDisparity()] = np.nan
    return disp


def depth_map_mm(disparity: np.ndarray, calib: StereoCalibration) -> np.ndarray:
    """Depth Z (mm) in the rectified left frame for every pixel, NaN where invalid."""
    pts = cv2.reprojectImageTo3D(np.nan_to_num(disparity, nan=-1.0), calib.Q)
    z = pts[..., 2].copy()
    z[~np.isfinite(disparity)] = np.nan
    return z


@dataclass
class PairMeasurement:
    """Markers of one image pair in the arm base frame (mm); NaN rows where not measured."""

    markers_mm: np.ndarray  # (5, 3) triangulated
    markers_sgbm_mm: np.ndarray  # (5, 3) from the SGBM depth at the left centroid
    row_diff_px: np.ndarray  # (5,) rectified row mismatch
    status: list[str]  # per marker: ok / missing / ambiguous / epipolar / depth / spacing / model
    disparity: np.ndarray | None = None
    left_px: np.ndarray | None = None
    right_px: np.ndarray | None = None

    @property
    def usable(self) -> bool:
        return all(s == "ok" for s in self.status)


MAX_RANGE_MM = 10_000.0  # a triangulated marker farther than this is a wrong match


def _in_front(calib: StereoCalibration, X_left: np.ndarray, max_range_mm: float) -> np.ndarray:
    """Per point (n, 3) in the left camera frame (mm): in front of both cameras and within
    ``max_range_mm`` of the left one (False for NaN)."""
    z_left = X_left[:, 2]
    z_right = (X_left @ calib.R.T + calib.T.reshape(1, 3))[:, 2]
    with np.errstate(invalid="ignore"):
        return (z_left > 0) & (z_right > 0) & (np.linalg.norm(X_left, axis=1) <= max_range_mm)


def _check_in_front(
    calib: StereoCalibration, X_left: np.ndarray, found: np.ndarray, max_range_mm: float
) -> None:
    """``ValueError`` when most found markers lie behind a camera or beyond ``max_range_mm``:
    the left and right images are swapped, or the same image twice."""
    n_found = int(found.sum())
    bad = found & ~_in_front(calib, X_left, max_range_mm)
    if n_found >= 2 and bad.sum() > n_found / 2:
        z = X_left[found, 2]
        raise ValueError(
            f"left/right: {int(bad.sum())} of {n_found} markers triangulate behind a camera or "
            f"beyond {max_range_mm:g} mm (depth {np.min(z):.4g} to {np.max(z):.4g} mm): the "
            "images look swapped (the right camera's image given as left) or are the same "
            "image twice; pass measure_pair(left, right, ...) as the calibration's cameras"
        )


def _flag_broken_links(
    markers_mm: np.ndarray, status: list[str], spacing_mm: float, tol_mm: float
) -> None:
    """Mark ``spacing`` (in place) both ``ok`` markers of every link whose length differs
    from ``spacing_mm`` by more than ``tol_mm``; a link to a missing marker is not judged."""
    links = np.linalg.norm(np.diff(markers_mm, axis=0), axis=1)
    with np.errstate(invalid="ignore"):
        broken = np.abs(links - spacing_mm) > tol_mm
    for m in np.flatnonzero(broken):
        for k in (m, m + 1):
            status[k] = "spacing" if status[k] == "ok" else status[k]


#: arc spacing of neighbouring markers on the paper's arm (mm): what :func:`measure_pair`
#: checks the measured chain against unless told otherwise
MARKER_SPACING_MM = ArmParams().length_mm / N_MARKERS
#: how far a marker may lie from its predicted position (``expected_mm``) to stay ``ok`` (mm):
#: above the forward model's own error (tip test RMSE 0.38 mm, docs/findings.md), below the
#: 5-8 mm a pair of poses 0.1 ms apart triangulates to (docs/reliability.md)
MAX_EXPECTED_DIFF_MM = 3.0


def _flag_unexpected(
    markers_mm: np.ndarray, status: list[str], expected_mm: ArrayLike, tol_mm: float
) -> None:
    """Mark ``model`` (in place) every ``ok`` marker farther than ``tol_mm`` from its
    predicted position ``expected_mm`` (5, 3), mm in the base frame."""
    expected = np.asarray(expected_mm, dtype=float)
    if expected.shape != (N_MARKERS, 3) or not np.all(np.isfinite(expected)):
        raise ValueError(
            f"expected_mm: got shape {expected.shape}, expected ({N_MARKERS}, 3) finite "
            "marker positions in mm (the base frame)"
        )
    with np.errstate(invalid="ignore"):
        off = np.linalg.norm(markers_mm - expected, axis=1) > tol_mm
    for m in np.flatnonzero(off):
        status[m] = "model" if status[m] == "ok" else status[m]


def measure_pair(
    left: np.ndarray,
    right: np.ndarray,
    calib: StereoCalibration,
    matcher: cv2.StereoSGBM | None = None,
    rectifier: Rectifier | None = None,
    max_row_diff_px: float = 1.5,
    max_depth_diff_mm: float = 15.0,
    depth_window_px: int = 6,
    keep_disparity: bool = False,
    max_range_mm: float = MAX_RANGE_MM,
    spacing_mm: float | None = MARKER_SPACING_MM,
    max_spacing_diff_mm: float = 6.0,
    expected_mm: ArrayLike | None = None,
    max_expected_diff_mm: float = MAX_EXPECTED_DIFF_MM,
) -> PairMeasurement:
    """Measure the five markers of an image pair (see the module docstring).

    A marker found in both images but whose rectified rows differ by more than
    ``max_row_diff_px``, or whose triangulated point is not in front of both cameras within
    ``max_range_mm``, is ``epipolar`` (wrong match); one where the SGBM depth map shows no
    surface within ``max_depth_diff_mm`` of the triangulated point around its pixel is
    ``depth``. Without SGBM (``matcher=None``) the depth check is skipped. With
    ``spacing_mm`` (the arc spacing of neighbouring markers; by default the paper's arm's,
    :data:`MARKER_SPACING_MM`; ``None`` switches it off), both markers of a link whose
    measured length differs from it by more than ``max_spacing_diff_mm`` are ``spacing``: a
    pair whose images show different poses triangulates to a broken chain.

    A pair of two *nearby* poses keeps its chain whole and passes those checks (a right image
    0.1 ms away on one cable: tip 3-8 mm off, every marker ``ok``; docs/reliability.md). With
    ``expected_mm`` (5, 3), the markers predicted for the commanded pulses (the twin's
    :meth:`~octolib.arm.twin.ArmTwin.settle`, or the forward model), a marker farther than
    ``max_expected_diff_mm`` from its prediction is ``model``; the tolerance must exceed the
    predictor's own error, so a mismatch smaller than that still passes.

    A pair where most markers lie behind the cameras or at infinity is refused with
    ``ValueError``: its images are swapped (right given as left) or the same image twice.
    """
    if calib.base_from_left is None:
        raise ValueError("calibration has no base frame: call register_base first")
    check_image("left", left, calib.image_size)
    check_image("right", right, calib.image_size)
    det_l, det_r = detect_markers(left, _checked=True), detect_markers(right, _checked=True)
    for name, img, det in (("left", left, det_l), ("right", right, det_r)):
        _check_colour_order(name, img, sum(s != "missing" for s in det.status))
    status = []
    for sl, sr in zip(det_l.status, det_r.status, strict=False):
        status.append(
            "missing" if "missing" in (sl, sr) else "ambiguous" if "ambiguous" in (sl, sr) else "ok"
        )
    found = np.array([s != "missing" for s in status])
    X_left = np.full((N_MARKERS, 3), np.nan)
    row_diff = np.full(N_MARKERS, np.nan)
    if found.any():
        X, dy = triangulate_left_mm(calib, det_l.centers_px[found], det_r.centers_px[found])
        X_left[found], row_diff[found] = X, dy
    _check_in_front(calib, X_left, found, max_range_mm)
    in_front = _in_front(calib, X_left, max_range_mm)
    with np.errstate(invalid="ignore"):
        geometric = (np.abs(row_diff) <= max_row_diff_px) & in_front
    status = [
        ("epipolar" if s == "ok" and not g else s) for s, g in zip(status, geometric, strict=True)
    ]
    T = calib.base_from_left
    markers = X_left @ T[:3, :3].T + T[:3, 3]
    if spacing_mm is not None:
        _flag_broken_links(markers, status, spacing_mm, max_spacing_diff_mm)
    if expected_mm is not None:
        _flag_unexpected(markers, status, expected_mm, max_expected_diff_mm)
    sgbm = np.full((N_MARKERS, 3), np.nan)
    disp = None
    if matcher is not None:
        rectifier = rectifier or Rectifier(calib)
        lr, rr = rectifier(left, right)
        disp = disparity_map(lr, rr, matcher)
        rl, _ = rectified_points(
            calib, np.nan_to_num(det_l.centers_px), np.nan_to_num(det_r.centers_px)
        )
        for m in np.flatnonzero(found):
            sgbm[m], near = _sgbm_point(disp, rl[m], X_left[m], markers[m], calib, depth_window_px)
            if status[m] == "ok" and not (near is not None and near <= max_depth_diff_mm):
                status[m] = "depth"
    return PairMeasurement(
        markers,
        sgbm,
        row_diff,
        status,
        disparity=disp if keep_disparity else None,
        left_px=det_l.centers_px,
        right_px=det_r.centers_px,
    )


def _sgbm_point(
    disp: np.ndarray,
    rect_px: np.ndarray,
    x_left_mm: np.ndarray,
    marker_mm: np.ndarray,
    calib: StereoCalibration,
    window_px: int,
) -> tuple[np.ndarray, float | None]:
    """The SGBM point of one marker in the base frame (NaN without a valid disparity near its
    rectified pixel ``rect_px``), and its distance (mm) from the triangulated ``marker_mm``
    (None without one).

    The SGBM surface nearest the marker: among the valid disparities of a window of
    +-``window_px`` around its rectified pixel, the one closest to the triangulated disparity.
    SGBM smears the far backdrop over the arm's silhouette by a few pixels (the tip pin sits on
    it), so a single pixel or a median often reads the backdrop."""
    T = calib.base_from_left
    h, w = disp.shape
    u, v = int(round(rect_px[0])), int(round(rect_px[1]))
    k = window_px
    win = disp[max(0, v - k) : min(h, v + k + 1), max(0, u - k) : min(w, u + k + 1)]
    win = win[np.isfinite(win)]
    if not win.size:
        return np.full(3, np.nan), None
    x_rect = x_left_mm @ calib.R1.T  # triangulated, rectified left frame
    d_tri = -calib.P2[0, 3] / x_rect[2]
    d = float(win[np.argmin(np.abs(win - d_tri))])
    p = calib.Q @ np.array([rect_px[0], rect_px[1], d, 1.0])
    point = (p[:3] / p[3]) @ calib.R1 @ T[:3, :3].T + T[:3, 3]
    return point, float(np.linalg.norm(point - marker_mm))


def _check_colour_order(name: str, image: np.ndarray, found: int) -> None:
    """Refuse an image whose markers are found only with red and blue swapped (BGR)."""
    if found == N_MARKERS:
        return
    swapped = detect_markers(image[..., ::-1], _checked=True)
    n_swapped = sum(s != "missing" for s in swapped.status)
    if n_swapped > found:
        raise ValueError(
            f"{name}: looks like a BGR image ({found} of {N_MARKERS} marker colours "
            f"found as RGB, {n_swapped} with red and blue swapped); images are RGB: "
            "read with stereo_images.read_image, or convert cv2.imread's output with "
            "stereo_images.from_bgr"
        )
