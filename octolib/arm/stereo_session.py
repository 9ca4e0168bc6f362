"""A measurement session on disk: the folder layout a lab can fill with its own images
(:data:`FOLDER_LAYOUT`), written by :func:`save_session` and calibrated and registered by
:func:`load_session`; :func:`list_pairs` / :func:`load_pairs` read a folder of image pairs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from octolib.arm.stereo_board import Chessboard
from octolib.arm.stereo_calib import StereoCalibration, calibrate, register_base
from octolib.arm.stereo_images import read_image, write_image

FOLDER_LAYOUT = """\
<folder>/rig.json             board geometry and the reference board pose in the arm base frame
<folder>/calib/left_<id>.png  calibration views, one pair per <id>
<folder>/calib/right_<id>.png
<folder>/reference/left_ref.png   the board at its known pose (for the base frame)
<folder>/reference/right_ref.png
<folder>/pairs/left_<id>.png  arm images to measure
<folder>/pairs/right_<id>.png"""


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
