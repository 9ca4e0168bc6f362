"""The arm twin in front of the stereo rig: MuJoCo cameras, chessboard, backdrop, rendering.

This is the rendered stand-in for a lab's camera setup; everything that measures images lives
in :mod:`octolib.arm.stereo_calib` and :mod:`octolib.arm.stereo_measure` and works on real
images as well.

* :func:`add_rig` - cameras ``left``/``right`` of a :class:`~octolib.arm.stereo_board.StereoRig`,
  lights and a speckled backdrop (texture for SGBM) in a :class:`mujoco.MjSpec`;
* :func:`add_chessboard` - a chessboard on a mocap body (black boxes on a white plate, so the
  corner positions are exact); :func:`random_board_poses` - seeded calibration poses;
* :class:`StereoScene` - renders left/right RGB images of the arm, or of the board alone;
* :func:`build_scene` - the arm twin with all of the above; :func:`calibrate_rendered` - render
  the calibration and reference views (with sensor noise, :func:`add_noise`) and run
  :func:`octolib.arm.stereo_calib.calibrate` + :func:`octolib.arm.stereo_calib.register_base`
  on them.

Geom groups: 0 arm, 1 marker pins, 2 board, 3 backdrop (the board is rendered alone, as if the
calibration were done before the arm is mounted).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm.stereo_board import Chessboard, StereoRig, board_rotation_upright
from octolib.arm.stereo_calib import StereoCalibration, calibrate, register_base

GROUP_ARM, GROUP_PINS, GROUP_BOARD, GROUP_BACKDROP = 0, 1, 2, 3
# camera frame of MuJoCo (x right, y up, looking along -z) -> OpenCV (x right, y down, z fwd)
_MJ_TO_CV = np.diag([1.0, -1.0, -1.0])


def _quat_from_matrix(R: np.ndarray) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, float).reshape(-1))
    return q.tolist()


def add_rig(spec: mujoco.MjSpec, rig: StereoRig, backdrop: bool = True) -> None:
    """Add cameras ``left``/``right``, lights and a textured backdrop to ``spec`` (base frame =
    world frame)."""
    R_mj = rig.rotation_base_cv() @ _MJ_TO_CV  # columns: MuJoCo camera axes in the world
    for side in ("left", "right"):
        spec.worldbody.add_camera(
            name=side,
            pos=list(rig.camera_center_mm(side) * 1e-3),
            quat=_quat_from_matrix(R_mj),
            fovy=rig.fovy_deg,
        )
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, rig.width)
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, rig.height)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.worldbody.add_light(
        name="key",
        pos=[0.0, -0.3, 0.2],
        dir=[0.0, 0.6, -0.5],
        diffuse=[0.35, 0.35, 0.35],
        specular=[0, 0, 0],
        castshadow=False,
    )
    if backdrop:
        spec.add_texture(
            name="backdrop_tex",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
            mark=mujoco.mjtMark.mjMARK_RANDOM,
            random=0.35,
            rgb1=[0.18, 0.18, 0.2],
            markrgb=[0.55, 0.55, 0.55],
            width=512,
            height=512,
        )
        mat = spec.add_material(name="backdrop_mat", texrepeat=[3, 3])
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "backdrop_tex"
        spec.worldbody.add_geom(
            name="backdrop",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0.5, 0.5, 0.01],
            pos=[0, 0.18, -0.1],
            quat=_quat_from_matrix(np.column_stack([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])),
            material="backdrop_mat",
            contype=0,
            conaffinity=0,
            group=GROUP_BACKDROP,
        )


def add_arm_texture(spec: mujoco.MjSpec) -> str:
    """A speckled grey material for the arm (texture for SGBM, no colour for the markers)."""
    spec.add_texture(
        name="arm_tex",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
        mark=mujoco.mjtMark.mjMARK_RANDOM,
        random=0.25,
        rgb1=[0.72, 0.72, 0.70],
        markrgb=[0.35, 0.35, 0.35],
        width=256,
        height=256,
    )
    mat = spec.add_material(name="arm_mat", texrepeat=[2, 2], specular=0.1)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "arm_tex"
    return "arm_mat"


def add_chessboard(spec: mujoco.MjSpec, board: Chessboard) -> str:
    """A mocap body ``chessboard``: white plate with a one-square margin, black squares."""
    sq = board.square_mm * 1e-3
    nx, ny = board.squares
    body = spec.worldbody.add_body(name="chessboard", mocap=True, pos=[0, 0, 1.0])
    cx, cy = (nx / 2 - 1) * sq, (ny / 2 - 1) * sq  # plate centre in the board frame
    body.add_geom(
        name="board_plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[(nx + 2) * sq / 2, (ny + 2) * sq / 2, 0.002],
        pos=[cx, cy, 0.002],
        rgba=[0.95, 0.95, 0.95, 1],
        contype=0,
        conaffinity=0,
        group=GROUP_BOARD,
    )
    for a in range(nx):
        for b in range(ny):
            if (a + b) % 2:
                continue
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[sq / 2, sq / 2, 0.0001],
                pos=[(a - 0.5) * sq, (b - 0.5) * sq, -0.0001],
                rgba=[0.03, 0.03, 0.03, 1],
                contype=0,
                conaffinity=0,
                group=GROUP_BOARD,
            )
    return "chessboard"


def random_board_poses(
    n: int, rig: StereoRig, board: Chessboard, rng: np.random.Generator, tilt_deg: float = 30.0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` board poses (R 3x3, origin mm) spread over the rig's common field of view."""
    nx, ny = board.pattern
    half = np.array([(nx - 1) * board.square_mm / 2, (ny - 1) * board.square_mm / 2, 0])
    poses = []
    for _ in range(n):
        ax, ay, az = np.radians(rng.uniform(-tilt_deg, tilt_deg, 3) * np.array([1, 1, 0.5]))
        Rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
        Ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
        Rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
        R = board_rotation_upright() @ Rz @ Ry @ Rx
        centre = np.array(
            [rng.uniform(-45, 45), rng.uniform(-80, 60), rig.center_z_mm + rng.uniform(-40, 40)]
        )
        poses.append((R, centre - R @ half))
    return poses


# --------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------
class StereoScene:
    """Renders left/right images of a compiled model that holds a rig (and maybe a board)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, rig: StereoRig):
        from octolib.core import gl

        gl.require_backend()
        self.model, self.data, self.rig = model, data, rig
        self.renderer = mujoco.Renderer(model, rig.height, rig.width)
        self._board = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "chessboard")
        self.opt_arm = mujoco.MjvOption()
        self.opt_arm.geomgroup[:] = 0
        for g in (GROUP_ARM, GROUP_PINS, GROUP_BACKDROP):
            self.opt_arm.geomgroup[g] = 1
        self.opt_board = mujoco.MjvOption()
        self.opt_board.geomgroup[:] = 0
        self.opt_board.geomgroup[GROUP_BOARD] = 1
        self.opt_board.geomgroup[GROUP_BACKDROP] = 1
        for opt in (self.opt_arm, self.opt_board):
            opt.sitegroup[:] = 0
            opt.flags[mujoco.mjtVisFlag.mjVIS_TENDON] = 0

    def close(self) -> None:
        self.renderer.close()

    def render_pair(self, board: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Left and right RGB images (h, w, 3) uint8: the arm, or the board alone."""
        opt = self.opt_board if board else self.opt_arm
        out = []
        for cam in ("left", "right"):
            self.renderer.update_scene(self.data, camera=cam, scene_option=opt)
            out.append(self.renderer.render().copy())
        return out[0], out[1]

    def place_board(self, R_base: np.ndarray, origin_mm: ArrayLike) -> None:
        if self._board < 0:
            raise ValueError("this model has no chessboard (add_chessboard before compiling)")
        mocap = self.model.body_mocapid[self._board]
        self.data.mocap_pos[mocap] = np.asarray(origin_mm, float) * 1e-3
        self.data.mocap_quat[mocap] = _quat_from_matrix(R_base)
        mujoco.mj_forward(self.model, self.data)

    def hide_board(self) -> None:
        self.place_board(np.eye(3), [0, 0, 5000.0])

    def render_calibration(
        self, poses: list[tuple[np.ndarray, np.ndarray]]
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        pairs = []
        for R, o in poses:
            self.place_board(R, o)
            pairs.append(self.render_pair(board=True))
        self.hide_board()
        return pairs


# --------------------------------------------------------------------------------------------
# the twin in front of the rig
# --------------------------------------------------------------------------------------------
REFERENCE_BOARD_ORIGIN_MM = np.array([-70.0, -40.0, -40.0])  # reference view, base frame


def build_scene(
    params=None, medium: str = "air", rig: StereoRig = StereoRig(), board: Chessboard = Chessboard()
):
    """The arm twin with the rig, a backdrop and a chessboard: ``(ArmTwin, StereoScene)``."""
    from octolib.arm import twin as arm_twin

    params = params or arm_twin.ArmParams()
    spec, handle = arm_twin.build_spec(params, medium)
    mat = add_arm_texture(spec)
    for name in handle.disc_bodies:
        spec.geom(f"{name}_geom").material = mat
    add_rig(spec, rig)
    add_chessboard(spec, board)
    twin = arm_twin.ArmTwin(spec=spec, handle=handle, medium=medium)
    scene = StereoScene(twin.model, twin.data, rig)
    scene.hide_board()
    return twin, scene


def add_noise(image: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian sensor noise of ``sigma`` grey levels (0 returns the image unchanged)."""
    if sigma <= 0:
        return image
    noisy = image.astype(np.float32) + rng.normal(0.0, sigma, image.shape).astype(np.float32)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


@dataclass
class RenderedCalibration:
    """A calibration of the rendered rig with the views it used (for figures)."""

    calib: StereoCalibration
    views: list[tuple[np.ndarray, np.ndarray]]
    reference: tuple[np.ndarray, np.ndarray]


def calibrate_rendered(
    scene: StereoScene,
    board: Chessboard,
    n_views: int,
    seed: int,
    noise_sigma: float = 2.0,
    extra_views: list | None = None,
) -> RenderedCalibration:
    """Render ``n_views`` random board poses (seeded), calibrate, register the base frame with
    the reference board pose; ``extra_views`` are appended as given (e.g. a blank pair that
    must be skipped)."""
    rng = np.random.default_rng(seed)
    poses = random_board_poses(n_views, scene.rig, board, rng)
    views = [
        (add_noise(left, noise_sigma, rng), add_noise(right, noise_sigma, rng))
        for left, right in scene.render_calibration(poses)
    ]
    views += list(extra_views or [])
    calib = calibrate(views, board)
    scene.place_board(board_rotation_upright(), REFERENCE_BOARD_ORIGIN_MM)
    ref = scene.render_pair(board=True)
    ref = (add_noise(ref[0], noise_sigma, rng), add_noise(ref[1], noise_sigma, rng))
    scene.hide_board()
    register_base(calib, ref, board, board_rotation_upright(), REFERENCE_BOARD_ORIGIN_MM)
    return RenderedCalibration(calib, views, ref)
