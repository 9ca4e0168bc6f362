"""Writers for rendered frames: RGB uint8 arrays of shape (n, height, width, 3) to an
animated GIF (plays inline in every browser) or an mp4."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_gif(frames: np.ndarray, path: Path, fps: int) -> Path:
    """Write RGB ``frames`` (n, h, w, 3) as a looping animated GIF (Pillow), which every
    browser plays inline, unlike the ``mp4v`` codec of :func:`write_mp4`."""
    from PIL import Image

    frames = np.asarray(frames)
    if frames.ndim != 4 or len(frames) == 0:
        raise ValueError(f"frames must have shape (n, h, w, 3) with n > 0, got {frames.shape}")
    images = [Image.fromarray(f) for f in frames]
    path = Path(path)
    images[0].save(
        path, save_all=True, append_images=images[1:], loop=0, duration=int(round(1000 / fps))
    )
    return path


def write_mp4(frames: np.ndarray, path: Path, fps: int) -> Path:
    """Write RGB ``frames`` (n, h, w, 3) as an mp4 (MPEG-4 part 2, ``mp4v``: the codec that
    opencv-python-headless can write without extra libraries)."""
    import cv2

    frames = np.asarray(frames)
    if frames.ndim != 4 or len(frames) == 0:
        raise ValueError(f"frames must have shape (n, h, w, 3) with n > 0, got {frames.shape}")
    h, w = frames.shape[1:3]
    path = Path(path)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"mp4v"), float(fps), (w, h))
    if not writer.isOpened():
        raise RuntimeError(f"OpenCV could not open an mp4v writer for {path}")
    try:
        for f in frames:
            writer.write(np.ascontiguousarray(f[:, :, ::-1]))
    finally:
        writer.release()
    return path
