"""The worlds a posture controller acts on (notebook 03): :class:`ModelPlant`, the forward
model (optionally with observation noise), and :class:`StereoPlant`, the physics twin measured
by the stereo chain (render -> markers -> act). Each has ``reset(pulls_mm, episode)``,
``observe(pulls_mm)`` and ``truth(pulls_mm, observed_mm)``, all markers ``(15,)`` mm."""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from octolib.arm import dataset as arm_dataset
from octolib.arm import stereo_measure, stereo_rig
from octolib.arm import twin as arm_twin
from octolib.arm.posture import PULL_MAX_MM, pulls_to_pulses


class Plant(Protocol):
    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray: ...
    def observe(self, pulls_mm: np.ndarray) -> np.ndarray: ...
    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray: ...


class ModelPlant:
    """The forward model as the world: markers ``predict(pulses)``, plus Gaussian noise of
    ``noise_mm`` per coordinate on what the controller observes (0: exact). The truth is the
    noise-free prediction."""

    def __init__(
        self, predict: Callable[[np.ndarray], np.ndarray], noise_mm: float = 0.0, seed: int = 0
    ):
        if not noise_mm >= 0:
            raise ValueError(f"noise_mm={noise_mm}: expected >= 0")
        self.predict, self.noise_mm, self.seed = predict, float(noise_mm), seed
        self.rng = np.random.default_rng(seed)

    def _exact(self, pulls_mm: np.ndarray) -> np.ndarray:
        return np.asarray(self.predict(pulls_to_pulses(pulls_mm)), float).reshape(15)

    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray:
        self.rng = np.random.default_rng([self.seed, episode])
        return self.observe(pulls_mm)

    def observe(self, pulls_mm: np.ndarray) -> np.ndarray:
        y = self._exact(pulls_mm)
        return y + self.rng.normal(0, self.noise_mm, 15) if self.noise_mm else y

    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray:
        return self._exact(pulls_mm) if self.noise_mm else observed_mm


class StereoPlant:
    """The physics twin in front of the stereo rig: every observation settles the twin from
    where it is at the new pulls, renders the pair with sensor noise and measures the markers
    (:func:`octolib.arm.stereo_measure.measure_pair`: colour blobs, rectification, triangulation,
    the epipolar and in-front-of-both-cameras checks, and the chain check against the arm's marker
    spacing, so a swapped pair is refused and a pair of two poses is not measured as one).
    The SGBM depth cross-check, a screening step of the dataset, is left out of the loop (it
    costs more than the rest of the measurement and changes no marker). A marker that is not
    measured ``ok`` keeps its last ``ok`` value (a measurement with any such marker is counted
    in ``failed``). The truth is the measurement itself; :attr:`true_mm` keeps the twin's own
    marker positions."""

    def __init__(self, station, seed: int = 0):
        self.w, self.seed = station, seed
        self.failed = 0
        self.last = np.full(15, np.nan)
        self.true_mm = np.full(15, np.nan)

    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray:
        self.rng = np.random.default_rng([self.seed, 31, episode])
        self.failed = 0
        self.last = np.full(15, np.nan)
        self.w.twin.settle_pull(np.clip(pulls_mm, 0, PULL_MAX_MM), from_rest=True)
        return self._measure()

    def observe(self, pulls_mm: np.ndarray) -> np.ndarray:
        self.w.twin.settle_pull(np.clip(pulls_mm, 0, PULL_MAX_MM), from_rest=False)
        return self._measure()

    def _measure(self) -> np.ndarray:
        w = self.w
        left, right = w.scene.render_pair()
        sigma = w.setup.noise_sigma
        left = stereo_rig.add_noise(left, sigma, self.rng)
        right = stereo_rig.add_noise(right, sigma, self.rng)
        meas = stereo_measure.measure_pair(
            left,
            right,
            w.calib,
            None,
            w.rectifier,
            max_row_diff_px=arm_dataset.MAX_ROW_DIFF_PX,
            spacing_mm=w.setup.arm.length_mm / arm_twin.N_MARKERS,
            max_spacing_diff_mm=arm_dataset.SPACING_TOL_MM,
        )
        y = meas.markers_mm.reshape(15).astype(float)
        bad = np.repeat([s != "ok" for s in meas.status], 3) | ~np.isfinite(y)
        if bad.any():
            self.failed += 1
            y[bad] = self.last[bad]
        self.last = y
        self.true_mm = w.twin.markers_mm().reshape(15)
        return y

    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray:
        return observed_mm
