"""The stereo rig and its calibration board: two parallel cameras (baseline, resolution, field
of view) with their true intrinsics and extrinsics for checking, and the chessboard (Wu et al.
2022, "Modeling of the single soft arm": calibrated binocular camera).

* :class:`StereoRig` - the two cameras, in mm, deg and px;
* :class:`Chessboard` - the board, its inner corners in its own frame;
* :func:`board_rotation_upright` - the board's axes when it faces the cameras upright.

(:mod:`octolib.arm.stereo_rig` puts both in front of the MuJoCo arm and renders them.)

Conventions (all stereo modules): OpenCV camera frames (x right, y down, z forward); ``R, T``
map left-camera coordinates to right-camera ones, ``X_r = R X_l + T``; lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
