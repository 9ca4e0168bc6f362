"""The posture pool of notebook 03: stereo-measured poses that are the starts and targets of
every posture-control episode (:class:`TargetPool`), the random (start, target) pairs drawn
from it and the stereo chain's RMS marker error, the unit of the success threshold."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.arm import dataset as arm_dataset
from octolib.arm import models


@dataclass(frozen=True)
class TargetPool:
    """Stereo-measured poses: pulls ``(n, 3)`` mm, measured markers ``(n, 15)`` mm (what a
    target is), the twin's true markers ``(n, 15)`` mm and where each pose comes from
    (``source``: ``test`` split or ``fresh`` random pulses)."""

    pulls_mm: np.ndarray
    measured_mm: np.ndarray
    true_mm: np.ndarray
    source: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.pulls_mm)
        if self.pulls_mm.shape != (n, 3) or self.measured_mm.shape != (n, 15) or n < 2:
            raise ValueError(
                f"pool arrays have shapes {self.pulls_mm.shape} and "
                f"{self.measured_mm.shape}, expected (n >= 2, 3) and (n, 15)"
            )

    def __len__(self) -> int:
        return len(self.pulls_mm)


def target_pool(fitted: "models.Fitted", fresh: pd.DataFrame) -> "TargetPool":
    """The posture pool of notebook 03: the test split's poses and the usable fresh ones,
    all stereo-measured at pulses the network was not trained on
    (:class:`TargetPool`); ``fitted`` from :func:`octolib.arm.models.fitted_model`."""
    d, t = fitted.data, fitted.test_idx
    ok = fresh[fresh["usable"]]
    return TargetPool(
        np.vstack([d.pulls_mm[t], ok[arm_dataset.PULL_COLUMNS].to_numpy(float)]),
        np.vstack([d.measured_mm[t], ok[arm_dataset.MARKER_COLUMNS].to_numpy(float)]),
        np.vstack([d.true_mm[t], ok[arm_dataset.TRUE_COLUMNS].to_numpy(float)]),
        np.array(["test"] * len(t) + ["fresh"] * len(ok)),
    )


def episode_pairs(n_pool: int, n: int, seed: int) -> np.ndarray:
    """``n`` random (start, target) index pairs ``(n, 2)`` into a pool of ``n_pool``, start
    and target different."""
    if n_pool < 2:
        raise ValueError(f"a pool of {n_pool} poses has no two different poses")
    rng = np.random.default_rng(seed)
    return np.array([rng.choice(n_pool, 2, replace=False) for _ in range(n)], dtype=int)


def stereo_rms_mm(measured_mm: np.ndarray, true_mm: np.ndarray) -> float:
    """RMS 3-D marker error of the stereo chain (mm) over poses ``(n, 15)``: the root mean
    square of ``|measured - true|`` over every marker of every pose."""
    d = np.linalg.norm((np.asarray(measured_mm) - np.asarray(true_mm)).reshape(-1, 3), axis=1)
    if not len(d) or not np.isfinite(d).all():
        raise ValueError("stereo_rms_mm needs finite measured and true markers")
    return float(np.sqrt(np.mean(d**2)))
