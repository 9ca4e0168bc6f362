"""Posture control of the soft arm inside the learned forward model (Wu et al. 2022, Figs. 8-9).

:class:`PostureEnv` is a Gymnasium environment: the agent changes the three cable pulls by a
fixed step until the arm's five feature points (as the forward model predicts them) match a
target posture. Start and target postures are drawn from the dataset's servo settings, so
every target is reachable by construction.

Choices where the paper is silent (its Tables S2-S3 are not in the text):

- **actions**: ``Discrete(27)``, every combination of (-step, hold, +step) on the three
  cables, so the agent may move several cables in one step; pulls are clipped to 0-32 mm.
- **observation** (33 values, float32): current 15 coordinates and target 15 coordinates,
  standardised with the model's output statistics, and the three pulls scaled to [-1, 1].
- **posture error**: mean Euclidean distance of the five markers, mm
  (:func:`octolib.arm.pose_metrics.posture_error_mm`).
- **reward**: progress ``(e_prev - e_new) / progress_scale_mm`` minus a step cost, plus
  ``success_bonus`` when the error falls under ``success_mm`` (which ends the episode);
  episodes are truncated after ``max_steps``.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Callable

import gymnasium as gym
import numpy as np

from octolib.arm import servo
from octolib.arm.pose_metrics import posture_error_mm

PULL_MAX_MM = 2 * servo.TURNTABLE_RADIUS_MM  # 32 mm at 0.5 ms
ACTIONS = np.array(list(itertools.product((-1, 0, 1), repeat=3)), dtype=float)  # (27, 3)


@dataclass(frozen=True)
class PostureTask:
    """Episode settings: action step, success threshold, horizon and reward shape."""

    step_mm: float = 1.0
    success_mm: float = 1.5
    max_steps: int = 60
    progress_scale_mm: float = 2.0
    step_cost: float = 0.02
    success_bonus: float = 5.0


def pulls_to_pulses(pulls_mm: np.ndarray) -> np.ndarray:
    return servo.pull_to_pulse(np.clip(pulls_mm, 0.0, PULL_MAX_MM))


class PostureEnv(gym.Env):
    """Move the arm from a start posture to a target posture by stepping cable pulls.

    ``predict`` maps pulses ``(3,)`` in ms to markers ``(15,)`` in mm (a trained
    :class:`octolib.arm.forward_model.ForwardModel`'s ``predict``, or the twin's measurement).
    ``pulls_mm`` ``(n, 3)`` are the dataset's pull settings that start and target postures
    are drawn from. ``y_mean``/``y_std`` ``(15,)`` standardise coordinates in the observation.
    """

    metadata = {"render_modes": []}

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], pulls_mm: np.ndarray,
                 y_mean: np.ndarray, y_std: np.ndarray, task: PostureTask = PostureTask(),
                 episodes: np.ndarray | None = None):
        super().__init__()
        pulls = np.asarray(pulls_mm, dtype=float)
        if pulls.ndim != 2 or pulls.shape[1] != 3 or len(pulls) < 2:
            raise ValueError(f"pulls_mm has shape {pulls.shape}, expected (n >= 2, 3)")
        if pulls.min() < 0 or pulls.max() > PULL_MAX_MM:
            raise ValueError(f"pulls_mm must lie in 0-{PULL_MAX_MM:g} mm, "
                             f"got {pulls.min():.3g}-{pulls.max():.3g}")
        self.predict, self.pulls_pool, self.task = predict, pulls, task
        self.y_mean, self.y_std = np.asarray(y_mean, float), np.asarray(y_std, float)
        # fixed (start, target) index pairs for evaluation; None draws at random on reset
        self.episodes = None if episodes is None else np.asarray(episodes, dtype=int)
        self._episode_no = 0
        self.action_space = gym.spaces.Discrete(len(ACTIONS))
        self.observation_space = gym.spaces.Box(-20.0, 20.0, shape=(33,), dtype=np.float32)
        self._done = True

    # -- helpers -------------------------------------------------------------------------
    def _markers(self, pulls_mm: np.ndarray) -> np.ndarray:
        return np.asarray(self.predict(pulls_to_pulses(pulls_mm)), dtype=float)

    def _obs(self) -> np.ndarray:
        cur = (self.current - self.y_mean) / self.y_std
        tgt = (self.target - self.y_mean) / self.y_std
        pulls = self.pulls / PULL_MAX_MM * 2 - 1
        return np.clip(np.concatenate([cur, tgt, pulls]), -20, 20).astype(np.float32)

    def _info(self) -> dict:
        return {"error_mm": self.error_mm, "is_success": self.error_mm < self.task.success_mm,
                "pulls_mm": self.pulls.copy(), "target_pulls_mm": self.target_pulls.copy(),
                "steps": self.steps}

    # -- gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self.episodes is not None:
            i, j = self.episodes[self._episode_no % len(self.episodes)]
            self._episode_no += 1
        else:
            i, j = self.np_random.choice(len(self.pulls_pool), size=2, replace=False)
        self.pulls = self.pulls_pool[i].copy()
        self.target_pulls = self.pulls_pool[j].copy()
        self.target = self._markers(self.target_pulls)
        self.current = self._markers(self.pulls)
        self.error_mm = float(posture_error_mm(self.target, self.current)[0])
        self.steps = 0
        self._done = False
        return self._obs(), self._info()

    def step(self, action):
        if self._done:
            raise RuntimeError("step() called on a finished episode: call reset() first")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        t = self.task
        self.pulls = np.clip(self.pulls + ACTIONS[int(action)] * t.step_mm, 0.0, PULL_MAX_MM)
        self.current = self._markers(self.pulls)
        new_error = float(posture_error_mm(self.target, self.current)[0])
        reward = (self.error_mm - new_error) / t.progress_scale_mm - t.step_cost
        self.error_mm = new_error
        self.steps += 1
        terminated = new_error < t.success_mm
        if terminated:
            reward += t.success_bonus
        truncated = not terminated and self.steps >= t.max_steps
        self._done = terminated or truncated
        return self._obs(), float(reward), terminated, truncated, self._info()
