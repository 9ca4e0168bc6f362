"""Images at the door of the stereo chain, and on disk.

Images in memory are **RGB, uint8, shape (height, width, 3)** - what :func:`read_image`
returns and what MuJoCo renders. ``cv2.imread`` gives BGR: read with :func:`read_image`, or
convert with :func:`from_bgr` (``cv2.cvtColor(img, cv2.COLOR_BGR2RGB)``). Every stereo function
that takes an image checks it at the door (:func:`check_image`) and raises ``ValueError``
naming the argument, what it got and what was expected: ``None`` (what ``cv2.imread``
returns for an unreadable file), empty, grey or 4-channel, not uint8, or (with a
calibration) not the calibrated image size. :func:`octolib.arm.stereo_measure.measure_pair`
refuses an image whose marker colours are found only with the red and blue channels swapped
as BGR. Images on disk are PNG (:func:`write_image`).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np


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
            "it cannot read; stereo_images.read_image(path) names the file instead)"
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
