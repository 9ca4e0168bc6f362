"""Binocular measurement of the arm's feature points: the same OpenCV chain for rendered and
real images (Wu et al. 2022, "Modeling of the single soft arm": calibrated binocular camera,
SGBM depth map, 3-D of the marker points).

Pieces, in the order a lab uses them:

* :class:`StereoRig` - two parallel cameras (baseline, resolution, field of view), with the
  true intrinsics/extrinsics for checking; :class:`Chessboard` - the calibration board.
  (:mod:`octolib.arm.stereo_rig` puts both in front of the MuJoCo arm and renders them.)
* :func:`calibrate` - ``cv2.findChessboardCorners`` + ``cornerSubPix`` on every view pair,
  ``cv2.calibrateCameraExtended`` per camera, ``cv2.stereoCalibrateExtended`` (intrinsics
  fixed) and ``cv2.stereoRectify``; views where the board is not found are skipped and listed.
  :func:`register_base` then finds the camera pose in the arm's base frame from one reference
  view of the board at a known pose (stereo-triangulated corners, Kabsch fit).
* :func:`measure_pair` - colour detection of the five marker pins in both images, rectified
  triangulation, and an SGBM disparity/depth lookup at each marker as a cross-check; results in
  mm in the arm's base frame, with a status per marker (``ok``, ``missing``, ``ambiguous``,
  ``epipolar``, ``depth``, ``spacing``, ``model``); a swapped pair (or one image twice) is
  refused.
* :func:`save_session` / :func:`load_session` - the folder layout a lab can fill with its own
  images (see :data:`FOLDER_LAYOUT`).

Conventions: OpenCV camera frames (x right, y down, z forward); ``R, T`` map left-camera
coordinates to right-camera ones, ``X_r = R X_l + T``; lengths in mm; images PNG on disk.

Images in memory are **RGB, uint8, shape (height, width, 3)** - what :func:`read_image`
returns and what MuJoCo renders. ``cv2.imread`` gives BGR: read with :func:`read_image`, or
convert with :func:`from_bgr` (``cv2.cvtColor(img, cv2.COLOR_BGR2RGB)``). Every function here
that takes an image checks it at the door (:func:`check_image`) and raises ``ValueError``
naming the argument, what it got and what was expected: ``None`` (what ``cv2.imread``
returns for an unreadable file), empty, grey or 4-channel, not uint8, or (with a
calibration) not the calibrated image size. An image whose marker colours are found only
with the red and blue channels swapped is refused as BGR.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm.twin import MARKER_RGBA, N_MARKERS, ArmParams

FOLDER_LAYOUT = """\
<folder>/rig.json             board geometry and the reference board pose in the arm base frame
<folder>/calib/left_<id>.png  calibration views, one pair per <id>
<folder>/calib/right_<id>.png
<folder>/reference/left_ref.png   the board at its known pose (for the base frame)
<folder>/reference/right_ref.png
<folder>/pairs/left_<id>.png  arm images to measure
<folder>/pairs/right_<id>.png"""


# --------------------------------------------------------------------------------------------
# rig and board
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StereoRig:
    """Two parallel cameras looking along +y at the arm (mm, deg, px).

    The left camera's centre is at ``(-baseline/2, -distance, center_z)`` in the arm base frame,
    the right one at ``(+baseline/2, ...)``; both have square pixels and no distortion.
    """

    width: int = 640
    height: int = 480
    fovy_deg: float = 45.0
    baseline_mm: float = 80.0
    distance_mm: float = 380.0
    center_z_mm: float = -110.0

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16:
            raise ValueError(f"rig image size {self.width}x{self.height} px is too small (>= 16)")
        if not 1.0 < self.fovy_deg < 170.0:
            raise ValueError(f"rig fovy_deg={self.fovy_deg} must be between 1 and 170 deg")
        if self.baseline_mm <= 0 or self.distance_mm <= 0:
            raise ValueError(
                f"rig baseline_mm={self.baseline_mm} and distance_mm="
                f"{self.distance_mm} must be positive"
            )

    @property
    def focal_px(self) -> float:
        return (self.height / 2) / np.tan(np.radians(self.fovy_deg) / 2)

    def camera_matrix(self) -> np.ndarray:
        """True intrinsics K (3x3); principal point at the image centre, (w-1)/2, (h-1)/2."""
        f = self.focal_px
        return np.array([[f, 0, (self.width - 1) / 2], [0, f, (self.height - 1) / 2], [0, 0, 1.0]])

    def camera_center_mm(self, side: str) -> np.ndarray:
        sign = {"left": -1.0, "right": 1.0}[side]
        return np.array([sign * self.baseline_mm / 2, -self.distance_mm, self.center_z_mm])

    @staticmethod
    def rotation_base_cv() -> np.ndarray:
        """Columns: the OpenCV camera axes in the base frame (x -> +x, y -> -z, z -> +y)."""
        return np.column_stack([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])

    def true_extrinsics(self) -> tuple[np.ndarray, np.ndarray]:
        """True ``R`` (3x3) and ``T`` (mm, 3) with ``X_right = R X_left + T``."""
        Rb = self.rotation_base_cv()
        d = self.camera_center_mm("right") - self.camera_center_mm("left")
        return np.eye(3), -(Rb.T @ d)

    def true_base_from_left(self) -> np.ndarray:
        """4x4 transform taking left-camera (OpenCV, mm) coordinates to the base frame."""
        T = np.eye(4)
        T[:3, :3] = self.rotation_base_cv()
        T[:3, 3] = self.camera_center_mm("left")
        return T


@dataclass(frozen=True)
class Chessboard:
    """A chessboard of ``squares`` (cols, rows) of ``square_mm``; inner corners = squares - 1.

    Board frame: origin at the first inner corner, x along a row, y down the columns, z into
    the board (away from a camera that sees it upright).
    """

    squares: tuple[int, int] = (9, 6)
    square_mm: float = 20.0

    def __post_init__(self) -> None:
        if len(self.squares) != 2 or min(self.squares) < 3 or self.square_mm <= 0:
            raise ValueError(
                f"chessboard squares={self.squares} (need two counts >= 3) and "
                f"square_mm={self.square_mm} (> 0)"
            )

    @property
    def pattern(self) -> tuple[int, int]:
        return (self.squares[0] - 1, self.squares[1] - 1)

    def object_points(self) -> np.ndarray:
        """Inner corners in the board frame, OpenCV order (row by row), shape (n, 3), mm."""
        nx, ny = self.pattern
        g = np.mgrid[0:nx, 0:ny].T.reshape(-1, 2) * self.square_mm
        return np.column_stack([g, np.zeros(len(g))]).astype(np.float32)


def board_rotation_upright() -> np.ndarray:
    """Board axes in the base frame for a board facing the cameras upright."""
    return np.column_stack([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


# --------------------------------------------------------------------------------------------
# calibration
# --------------------------------------------------------------------------------------------
@dataclass
class StereoCalibration:
    """Result of :func:`calibrate` (+ :func:`register_base`). Lengths in mm, pixels in px."""

    image_size: tuple[int, int]  # (width, height)
    K1: np.ndarray
    D1: np.ndarray
    K2: np.ndarray
    D2: np.ndarray
    R: np.ndarray
    T: np.ndarray
    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    Q: np.ndarray
    rms_left_px: float
    rms_right_px: float
    rms_stereo_px: float
    per_view_error_px: np.ndarray  # (n_used, 2) stereo per-view RMS, left and right
    used_views: list[str] = field(default_factory=list)
    skipped_views: list[str] = field(default_factory=list)
    corners_left: list[np.ndarray] = field(default_factory=list)
    base_from_left: np.ndarray | None = None  # 4x4, left camera (mm) -> arm base frame (mm)
    registration_rms_mm: float = float("nan")

    @property
    def baseline_mm(self) -> float:
        return float(np.linalg.norm(self.T))

    def errors_vs(self, rig: StereoRig) -> dict[str, float]:
        """Recovered focal length, principal point and baseline against the rig's truth."""
        K = rig.camera_matrix()
        f_true = K[0, 0]
        f = np.array([self.K1[0, 0], self.K1[1, 1], self.K2[0, 0], self.K2[1, 1]])
        pp = np.array(
            [
                self.K1[0, 2] - K[0, 2],
                self.K1[1, 2] - K[1, 2],
                self.K2[0, 2] - K[0, 2],
                self.K2[1, 2] - K[1, 2],
            ]
        )
        out = {
            "focal_true_px": f_true,
            "focal_max_abs_err_px": float(np.max(np.abs(f - f_true))),
            "focal_max_rel_err_pct": float(100 * np.max(np.abs(f - f_true)) / f_true),
            "principal_max_abs_err_px": float(np.max(np.abs(pp))),
            "baseline_true_mm": rig.baseline_mm,
            "baseline_mm": self.baseline_mm,
            "baseline_err_mm": self.baseline_mm - rig.baseline_mm,
            "baseline_rel_err_pct": 100 * (self.baseline_mm - rig.baseline_mm) / rig.baseline_mm,
        }
        if self.base_from_left is not None:
            true = rig.true_base_from_left()
            out["camera_position_err_mm"] = float(
                np.linalg.norm(self.base_from_left[:3, 3] - true[:3, 3])
            )
            dR = self.base_from_left[:3, :3].T @ true[:3, :3]
            out["camera_rotation_err_deg"] = float(
                np.degrees(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1)))
            )
        return out

    _ARRAYS = ("K1", "D1", "K2", "D2", "R", "T", "R1", "R2", "P1", "P2", "Q", "per_view_error_px")

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Everything as numpy arrays (for ``octolib.core.cache.arrays``)."""
        out = {k: np.asarray(getattr(self, k)) for k in self._ARRAYS}
        out["image_size"] = np.array(self.image_size)
        out["rms_px"] = np.array([self.rms_left_px, self.rms_right_px, self.rms_stereo_px])
        out["used_views"] = np.array(self.used_views, dtype=str)
        out["skipped_views"] = np.array(self.skipped_views, dtype=str)
        out["base_from_left"] = (
            self.base_from_left if self.base_from_left is not None else np.full((4, 4), np.nan)
        )
        out["registration_rms_mm"] = np.array(self.registration_rms_mm)
        return out

    @classmethod
    def from_arrays(cls, a: dict[str, np.ndarray]) -> "StereoCalibration":
        base = a["base_from_left"]
        return cls(
            image_size=tuple(int(v) for v in a["image_size"]),
            **{k: a[k] for k in cls._ARRAYS if k != "per_view_error_px"},
            rms_left_px=float(a["rms_px"][0]),
            rms_right_px=float(a["rms_px"][1]),
            rms_stereo_px=float(a["rms_px"][2]),
            per_view_error_px=a["per_view_error_px"],
            used_views=[str(v) for v in a["used_views"]],
            skipped_views=[str(v) for v in a["skipped_views"]],
            base_from_left=None if np.isnan(base).any() else base,
            registration_rms_mm=float(a["registration_rms_mm"]),
        )


# --------------------------------------------------------------------------------------------
# images at the door
# --------------------------------------------------------------------------------------------
def from_bgr(image: np.ndarray) -> np.ndarray:
    """An image in OpenCV's BGR order (``cv2.imread``, ``cv2.VideoCapture``) as RGB."""
    check_image("image", image)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def check_image(name: str, image, image_size: tuple[int, int] | None = None) -> np.ndarray:
    """``image`` if it is an RGB uint8 array ``(height, width, 3)`` (of ``image_size`` =
    (width, height) px when given), else ``ValueError`` naming ``name``, what it is and what
    was expected."""
    want = "an RGB uint8 array (height, width, 3)"
    if image is None:
        raise ValueError(
            f"{name}: got None, expected {want} (cv2.imread returns None for a file "
            "it cannot read; stereo.read_image(path) names the file instead)"
        )
    if not isinstance(image, np.ndarray):
        raise ValueError(f"{name}: got {type(image).__name__}, expected {want}")
    if image.size == 0:
        raise ValueError(f"{name}: got an empty array of shape {image.shape}, expected {want}")
    if image.ndim == 2 or (image.ndim == 3 and image.shape[2] == 1):
        raise ValueError(
            f"{name}: got a grey image of shape {image.shape}, expected {want} "
            "(a grey camera's frames convert with cv2.cvtColor(image, cv2.COLOR_GRAY2RGB))"
        )
    if image.ndim != 3 or image.shape[2] != 3:
        hint = (
            " (drop the alpha channel: image[..., :3])"
            if image.ndim == 3 and image.shape[2] == 4
            else ""
        )
        raise ValueError(f"{name}: got shape {image.shape}, expected {want}{hint}")
    if image.dtype != np.uint8:
        raise ValueError(
            f"{name}: got dtype {image.dtype}, expected uint8 (0-255); a float "
            "image in 0-1 converts with (image * 255).round().astype(np.uint8)"
        )
    if image_size is not None:
        w, h = (int(v) for v in image_size)
        if image.shape[:2] != (h, w):
            raise ValueError(
                f"{name}: got a {image.shape[1]}x{image.shape[0]} px image, the "
                f"calibration is for {w}x{h} px (measure at the calibrated "
                "resolution, or calibrate at this one)"
            )
    return image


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
            "read with stereo.read_image, or convert cv2.imread's output with "
            "stereo.from_bgr"
        )


def find_corners(image: np.ndarray, board: Chessboard) -> np.ndarray | None:
    """Sub-pixel inner corners (n, 1, 2) float32 of an RGB image, or None when the board is
    not found."""
    check_image("image", image)
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK
    found, corners = cv2.findChessboardCorners(grey, board.pattern, flags=flags)
    if not found:
        return None
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)
    corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), crit)
    # canonical order: the first corner is the top-left one in the image
    if corners[0, 0].sum() > corners[-1, 0].sum():
        corners = corners[::-1].copy()
    return corners


def calibrate(
    view_pairs: list[tuple[np.ndarray, np.ndarray]],
    board: Chessboard,
    names: list[str] | None = None,
    min_views: int = 4,
) -> StereoCalibration:
    """Calibrate both cameras and the pair from chessboard views (see the module docstring).

    Views where the board is not found in either image are skipped and listed in
    ``skipped_views``; fewer than ``min_views`` usable views raise ``ValueError``.
    """
    if not view_pairs:
        raise ValueError("no calibration views given")
    names = names or [f"view{i:03d}" for i in range(len(view_pairs))]
    if len(names) != len(view_pairs):
        raise ValueError(f"names: got {len(names)} names for {len(view_pairs)} view pairs")
    first = check_image(f"calibration view {names[0]} left", view_pairs[0][0])
    h, w = first.shape[:2]
    obj, img_l, img_r, used, skipped = [], [], [], [], []
    for name, (left, right) in zip(names, view_pairs, strict=False):
        for side, img in (("left", left), ("right", right)):
            check_image(f"calibration view {name} {side}", img)
        if left.shape[:2] != (h, w) or right.shape[:2] != (h, w):
            raise ValueError(
                f"calibration view {name}: image size {left.shape[:2]}/"
                f"{right.shape[:2]} differs from the first view's {(h, w)}"
            )
        cl, cr = find_corners(left, board), find_corners(right, board)
        if cl is None or cr is None:
            skipped.append(name)
            continue
        obj.append(board.object_points())
        img_l.append(cl)
        img_r.append(cr)
        used.append(name)
    if len(used) < min_views:
        raise ValueError(
            f"only {len(used)} usable calibration views (board found in both images),"
            f" need at least {min_views}; skipped: {', '.join(skipped) or 'none'}"
        )
    flags = cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-9)
    rms_l, K1, D1, *_ = cv2.calibrateCameraExtended(
        obj, img_l, (w, h), None, None, flags=flags, criteria=crit
    )
    rms_r, K2, D2, *_ = cv2.calibrateCameraExtended(
        obj, img_r, (w, h), None, None, flags=flags, criteria=crit
    )
    out = cv2.stereoCalibrateExtended(
        obj,
        img_l,
        img_r,
        K1,
        D1,
        K2,
        D2,
        (w, h),
        None,
        None,
        flags=cv2.CALIB_FIX_INTRINSIC,
        criteria=crit,
    )
    rms_s, K1, D1, K2, D2, R, T = out[:7]
    per_view = out[-1]  # the last output is the per-view error (n_views, 2) in every version
    if np.asarray(per_view).size != 2 * len(used):
        raise RuntimeError(
            f"unexpected stereoCalibrateExtended outputs: {[np.shape(o) for o in out]}"
        )
    R1, R2, P1, P2, Q, *_ = cv2.stereoRectify(
        K1, D1, K2, D2, (w, h), R, T, flags=cv2.CALIB_ZERO_DISPARITY, alpha=0
    )
    return StereoCalibration(
        image_size=(w, h),
        K1=K1,
        D1=D1,
        K2=K2,
        D2=D2,
        R=R,
        T=T.reshape(3),
        R1=R1,
        R2=R2,
        P1=P1,
        P2=P2,
        Q=Q,
        rms_left_px=float(rms_l),
        rms_right_px=float(rms_r),
        rms_stereo_px=float(rms_s),
        per_view_error_px=np.asarray(per_view).reshape(-1, 2),
        used_views=used,
        skipped_views=skipped,
        corners_left=img_l,
    )


def _rectified_points(
    calib: StereoCalibration, pts_l: np.ndarray, pts_r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    rl = cv2.undistortPoints(
        pts_l.reshape(-1, 1, 2).astype(np.float64), calib.K1, calib.D1, R=calib.R1, P=calib.P1
    ).reshape(-1, 2)
    rr = cv2.undistortPoints(
        pts_r.reshape(-1, 1, 2).astype(np.float64), calib.K2, calib.D2, R=calib.R2, P=calib.P2
    ).reshape(-1, 2)
    return rl, rr


def rectified_points(
    calib: StereoCalibration, pts_l: np.ndarray, pts_r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel points ``(n, 2)`` of the left and right images moved into the rectified views
    (undistorted, rotated by R1/R2 and projected by P1/P2): where they lie in the rectified
    pair and its SGBM depth map."""
    return _rectified_points(calib, pts_l, pts_r)


def triangulate_left_mm(
    calib: StereoCalibration, pts_l: np.ndarray, pts_r: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """3-D points (n, 3) in the left camera frame (mm) from raw pixel points (n, 2) in both
    images, and the rectified row difference (n,) in px (0 for a perfect match)."""
    rl, rr = _rectified_points(calib, pts_l, pts_r)
    X = cv2.triangulatePoints(calib.P1, calib.P2, rl.T, rr.T)
    X = (X[:3] / X[3]).T  # rectified left frame
    return X @ calib.R1, rl[:, 1] - rr[:, 1]  # R1^T X, row by row


def _kabsch(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """R, t minimising |R A + t - B| over rows."""
    ca, cb = A.mean(0), B.mean(0)
    U, _, Vt = np.linalg.svd((A - ca).T @ (B - cb))
    S = np.diag([1, 1, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ S @ U.T
    return R, cb - R @ ca


def register_base(
    calib: StereoCalibration,
    reference_pair: tuple[np.ndarray, np.ndarray],
    board: Chessboard,
    board_R_base: np.ndarray,
    board_origin_mm: ArrayLike,
) -> StereoCalibration:
    """Set ``calib.base_from_left`` from a view pair of the board at a known pose in the base
    frame (rotation ``board_R_base``, first-corner position ``board_origin_mm``)."""
    for side, img in zip(("left", "right"), reference_pair, strict=False):
        check_image(f"reference_pair {side}", img, calib.image_size)
    cl, cr = find_corners(reference_pair[0], board), find_corners(reference_pair[1], board)
    if cl is None or cr is None:
        raise ValueError(
            f"reference view: chessboard not found in the {'left' if cl is None else 'right'} image"
        )
    X_left, _ = triangulate_left_mm(calib, cl.reshape(-1, 2), cr.reshape(-1, 2))
    X_base = board.object_points() @ np.asarray(board_R_base).T + np.asarray(board_origin_mm)
    R, t = _kabsch(X_left, X_base)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    calib.base_from_left = T
    calib.registration_rms_mm = float(np.sqrt(np.mean(np.sum((X_left @ R.T + t - X_base) ** 2, 1))))
    return calib


# --------------------------------------------------------------------------------------------
# markers, SGBM, measurement
# --------------------------------------------------------------------------------------------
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
        rl, _ = _rectified_points(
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


# --------------------------------------------------------------------------------------------
# images on disk
# --------------------------------------------------------------------------------------------
def read_image(path: str | Path) -> np.ndarray:
    """An RGB uint8 image; ``FileNotFoundError``/``ValueError`` naming the file otherwise."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"image file not found: {path}")
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ValueError(f"cannot read image file {path} (not an image OpenCV can decode)")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def write_image(path: str | Path, rgb: np.ndarray) -> None:
    """Write an RGB uint8 image (PNG by the file's suffix)."""
    check_image("rgb", rgb)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise ValueError(f"cannot write image file {path}")


def list_pairs(folder: str | Path) -> list[tuple[str, Path, Path]]:
    """``(id, left_path, right_path)`` for every ``left_<id>.png`` in ``folder`` (sorted);
    a left image without its right partner is an error naming the missing file."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"image folder not found: {folder}")
    out = []
    for left in sorted(folder.glob("left_*.png")):
        ident = left.stem[len("left_") :]
        right = folder / f"right_{ident}.png"
        if not right.is_file():
            raise FileNotFoundError(f"right image missing for {left}: expected {right}")
        out.append((ident, left, right))
    return out


def load_pairs(folder: str | Path) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Every image pair of ``folder`` as ``(id, left_rgb, right_rgb)``."""
    return [(i, read_image(lp), read_image(rp)) for i, lp, rp in list_pairs(folder)]


def save_session(
    folder: str | Path,
    board: Chessboard,
    calib_pairs: list[tuple[np.ndarray, np.ndarray]],
    reference_pair: tuple[np.ndarray, np.ndarray],
    board_R_base: np.ndarray,
    board_origin_mm: ArrayLike,
    arm_pairs: list[tuple[np.ndarray, np.ndarray]] = (),
) -> Path:
    """Write a measurement session in :data:`FOLDER_LAYOUT` (what a lab would record)."""
    folder = Path(folder)
    for i, (left, right) in enumerate(calib_pairs):
        write_image(folder / "calib" / f"left_{i:03d}.png", left)
        write_image(folder / "calib" / f"right_{i:03d}.png", right)
    write_image(folder / "reference" / "left_ref.png", reference_pair[0])
    write_image(folder / "reference" / "right_ref.png", reference_pair[1])
    for i, (left, right) in enumerate(arm_pairs):
        write_image(folder / "pairs" / f"left_{i:04d}.png", left)
        write_image(folder / "pairs" / f"right_{i:04d}.png", right)
    meta = {
        "board": {"squares": list(board.squares), "square_mm": board.square_mm},
        "reference_board_pose_base": {
            "R": np.asarray(board_R_base).tolist(),
            "origin_mm": np.asarray(board_origin_mm, float).tolist(),
        },
    }
    (folder / "rig.json").write_text(json.dumps(meta, indent=2) + "\n")
    return folder


def load_session(folder: str | Path, min_views: int = 4) -> tuple[StereoCalibration, Chessboard]:
    """Calibrate and register from a folder in :data:`FOLDER_LAYOUT`; returns the calibration
    (with its base frame) and the board. Measure ``folder/pairs`` with :func:`load_pairs`."""
    folder = Path(folder)
    meta_path = folder / "rig.json"
    if not meta_path.is_file():
        raise FileNotFoundError(f"rig description not found: {meta_path}")
    try:
        meta = json.loads(meta_path.read_text())
        board = Chessboard(tuple(meta["board"]["squares"]), float(meta["board"]["square_mm"]))
        ref = meta["reference_board_pose_base"]
        R_ref, o_ref = np.array(ref["R"], float), np.array(ref["origin_mm"], float)
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as err:
        raise ValueError(f"{meta_path}: malformed rig description ({err!r})") from None
    views = load_pairs(folder / "calib")
    if not views:
        raise ValueError(
            f"no calibration views (left_<id>.png/right_<id>.png) in {folder / 'calib'}"
        )
    calib = calibrate(
        [(left, right) for _, left, right in views],
        board,
        names=[i for i, _, _ in views],
        min_views=min_views,
    )
    ref_pairs = load_pairs(folder / "reference")
    if len(ref_pairs) != 1:
        raise ValueError(
            f"{folder / 'reference'}: expected one left/right pair, found {len(ref_pairs)}"
        )
    register_base(calib, (ref_pairs[0][1], ref_pairs[0][2]), board, R_ref, o_ref)
    return calib, board
