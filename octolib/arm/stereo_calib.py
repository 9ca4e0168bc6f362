"""Calibration of the stereo pair from chessboard views, and its base frame (Wu et al. 2022,
"Modeling of the single soft arm": calibrated binocular camera).

* :class:`StereoCalibration` - intrinsics, extrinsics, rectification and their errors;
* :func:`calibrate` - ``cv2.findChessboardCorners`` + ``cornerSubPix`` on every view pair
  (:func:`find_corners`), ``cv2.calibrateCameraExtended`` per camera,
  ``cv2.stereoCalibrateExtended`` (intrinsics fixed) and ``cv2.stereoRectify``; views where
  the board is not found are skipped and listed;
* :func:`register_base` - the camera pose in the arm's base frame from one reference view of
  the board at a known pose (stereo-triangulated corners, Kabsch fit);
* :func:`rectified_points`, :func:`triangulate_left_mm` - pixel points into the rectified
  views, and pairs of them into 3-D in the left camera frame (mm).

Conventions: OpenCV camera frames (x right, y down, z forward); ``R, T`` map left-camera
coordinates to right-camera ones, ``X_r = R X_l + T``; lengths in mm, pixels in px.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm.stereo_board import Chessboard, StereoRig
from octolib.arm.stereo_images import check_image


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
