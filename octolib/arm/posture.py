"""Posture control of the soft arm inside a forward model (Wu et al. 2022, Figs. 8-9).

:class:`PostureEnv` (``gym.make("octolib/Posture-v0")``) is a Gymnasium environment: the
agent changes the three cable pulls by a fixed step until the arm's five feature points (as
``predict`` says they are for the current pulls) match a target posture. Start pulls and
target postures come from a pool of **measured** postures (``pulls_mm`` with the
stereo-measured markers ``targets_mm`` at those pulls), so a target is the measurement of a
real pose, which the model reaches only up to its own error: no target is exactly reachable
by construction.

Action space
    ``Discrete(27)`` (not a Box: continuous-action agents such as SAC do not apply): action
    ``a`` moves cable ``i`` by ``ACTIONS[a, i] * step_mm`` with ``ACTIONS`` every combination
    of (-1, 0, +1) on the three cables (``HOLD`` = 13 holds all three), so several cables may
    move in one step; pulls are clipped to 0-32 mm. Anything else (a float, NaN, an array, a
    number outside 0-26) is refused with ``ValueError`` naming it.
Observation space
    ``Box(-20, 20, (33,), float32)``: the current 15 marker coordinates and the target's 15,
    standardised with ``y_mean``/``y_std``, then the three pulls scaled to [-1, 1]
    (:func:`observation`), clipped to +-:data:`OBS_LIMIT`.
Rewards
    ``reward = reward_progress + reward_step + reward_success``: progress
    ``(e_prev - e_new) / progress_scale_mm`` with ``e`` the posture error (mean Euclidean
    distance of the five markers, mm; :func:`octolib.arm.pose_metrics.posture_error_mm`), a
    step cost ``-step_cost`` and ``success_bonus`` when the error falls under ``success_mm``.
    ``info`` carries the three terms, the error (``error_mm``), ``is_success``, the pulls,
    the target's pulls and the step count (``reset`` gives the same keys, terms 0).
Starting state
    ``reset(seed=...)`` seeds the environment's generator, which draws the (start, target)
    pair of the pool; with ``episodes`` the pairs are used in turn instead (the seed then
    changes nothing).
Episode end
    terminated when the error is under ``success_mm``; truncated after ``task.max_steps``
    steps (default :data:`MAX_EPISODE_STEPS` = 60, the ``max_episode_steps`` of the
    registered id), by the environment itself, so an env built directly truncates too.
Arguments
    ``predict`` (pulses ``(3,)`` ms -> markers ``(15,)`` mm; default :func:`default_predict`,
    the analytic constant-curvature arm, no data needed), ``pulls_mm``/``targets_mm`` (the
    pool; default 200 random pulls and ``predict`` there), ``y_mean``/``y_std``,
    ``task`` (:class:`PostureTask`: step, threshold, horizon, reward shape), ``episodes``
    (fixed pairs), ``render_mode`` (``None`` or ``"rgb_array"``: the MuJoCo twin settled at
    the current pulls). Notebook 03 passes the learned model and measured postures.
Version history
    v0: the environment as described (the reward terms in ``info`` were added without
    changing any observation, reward or episode end).

Choices where the paper is silent (its Tables S2-S3 are not in the text): the actions, the
observation, the error measure and the reward above.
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
HOLD = int(np.flatnonzero((ACTIONS == 0).all(axis=1))[0])
OBS_LIMIT = 20.0
RENDER_FPS = 4
MAX_EPISODE_STEPS = 60  # default horizon: PostureTask.max_steps and the registered id's limit


@dataclass(frozen=True)
class PostureTask:
    """Episode settings: action step, success threshold, horizon and reward shape."""

    step_mm: float = 1.0
    success_mm: float = 1.5
    max_steps: int = MAX_EPISODE_STEPS
    progress_scale_mm: float = 2.0
    step_cost: float = 0.02
    success_bonus: float = 5.0

    def __post_init__(self) -> None:
        if not (self.step_mm > 0 and self.success_mm > 0 and self.max_steps >= 1):
            raise ValueError(
                f"step_mm={self.step_mm}, success_mm={self.success_mm} must be > 0 "
                f"and max_steps={self.max_steps} >= 1"
            )


def pulls_to_pulses(pulls_mm: np.ndarray) -> np.ndarray:
    return servo.pull_to_pulse(np.clip(pulls_mm, 0.0, PULL_MAX_MM))


def observation(
    current_mm: np.ndarray,
    target_mm: np.ndarray,
    pulls_mm: np.ndarray,
    y_mean: np.ndarray,
    y_std: np.ndarray,
) -> np.ndarray:
    """The 33-value observation (float32): standardised current and target markers, pulls in
    [-1, 1]; clipped to +-:data:`OBS_LIMIT`."""
    cur = (np.asarray(current_mm, float) - y_mean) / y_std
    tgt = (np.asarray(target_mm, float) - y_mean) / y_std
    pulls = np.asarray(pulls_mm, float) / PULL_MAX_MM * 2 - 1
    return np.clip(np.concatenate([cur, tgt, pulls]), -OBS_LIMIT, OBS_LIMIT).astype(np.float32)


def default_predict() -> Callable[[np.ndarray], np.ndarray]:
    """The analytic constant-curvature model of the default arm (:mod:`octolib.arm.pcc`, its
    geometric moment arm, no axial shortening): pulses ``(3,)`` or ``(n, 3)`` ms -> markers
    ``(15,)`` or ``(n, 15)`` mm. A stand-in that needs no data; it is not the learned model."""
    from octolib.arm import models, pcc

    params = pcc.PCCParams(d_mm=models.geometric_moment_arm_mm())

    def predict(pulses_ms: np.ndarray) -> np.ndarray:
        x = np.asarray(pulses_ms, float)
        y = models.pcc_predict(servo.pulse_to_pull(np.atleast_2d(x)), params)
        return y[0] if x.ndim == 1 else y

    return predict


def default_pool(
    predict: Callable[[np.ndarray], np.ndarray], n: int = 200, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random pull settings ``(n, 3)`` mm and ``predict``'s markers there ``(n, 15)``."""
    pulls = np.random.default_rng(seed).uniform(0, PULL_MAX_MM, (n, 3))
    return pulls, np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(n, 15)


class PostureEnv(gym.Env):
    """Move the arm from a start pose to a target posture by stepping cable pulls.

    ``predict`` maps pulses ``(3,)`` ms to markers ``(15,)`` mm (a trained
    :class:`octolib.arm.forward_model.ForwardModel`'s ``predict``). ``pulls_mm`` ``(n, 3)`` and
    ``targets_mm`` ``(n, 15)`` are a pool of poses: the pulls and the measured markers there.
    An episode starts at the pulls of one pose and aims at the markers of another.
    ``y_mean``/``y_std`` ``(15,)`` standardise coordinates in the observation (default: the
    pool's statistics). ``episodes`` ``(m, 2)`` fixes (start, target) index pairs, used in
    turn; otherwise they are drawn at random on reset.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        predict: Callable[[np.ndarray], np.ndarray] | None = None,
        pulls_mm: np.ndarray | None = None,
        targets_mm: np.ndarray | None = None,
        y_mean: np.ndarray | None = None,
        y_std: np.ndarray | None = None,
        task: PostureTask = PostureTask(),
        episodes: np.ndarray | None = None,
        render_mode: str | None = None,
    ):
        super().__init__()
        if predict is None:
            predict = default_predict()
        if pulls_mm is None:
            pulls_mm, default_targets = default_pool(predict)
            targets_mm = default_targets if targets_mm is None else targets_mm
        pulls = np.asarray(pulls_mm, dtype=float)
        if pulls.ndim != 2 or pulls.shape[1] != 3 or len(pulls) < 2:
            raise ValueError(f"pulls_mm has shape {pulls.shape}, expected (n >= 2, 3)")
        if not np.isfinite(pulls).all() or pulls.min() < 0 or pulls.max() > PULL_MAX_MM:
            raise ValueError(
                f"pulls_mm must be finite and lie in 0-{PULL_MAX_MM:g} mm, "
                f"got {np.nanmin(pulls):.3g}-{np.nanmax(pulls):.3g}"
            )
        if targets_mm is None:
            targets_mm = np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(len(pulls), 15)
        targets = np.asarray(targets_mm, dtype=float)
        if targets.shape != (len(pulls), 15) or not np.isfinite(targets).all():
            raise ValueError(
                f"targets_mm has shape {targets.shape} (or NaN), expected finite "
                f"({len(pulls)}, 15): one measured posture per row of pulls_mm"
            )
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode={render_mode!r}, expected None or 'rgb_array'")
        self.predict, self.pulls_pool, self.targets_pool, self.task = predict, pulls, targets, task
        self.y_mean = targets.mean(0) if y_mean is None else np.asarray(y_mean, float)
        self.y_std = targets.std(0) + 1e-6 if y_std is None else np.asarray(y_std, float)
        self.episodes = None if episodes is None else np.asarray(episodes, dtype=int)
        if self.episodes is not None and (
            self.episodes.ndim != 2
            or self.episodes.shape[1] != 2
            or self.episodes.min() < 0
            or self.episodes.max() >= len(pulls)
        ):
            raise ValueError(f"episodes must be (m, 2) indices into the pool of {len(pulls)}")
        self.render_mode = render_mode
        self._episode_no = 0
        self.action_space = gym.spaces.Discrete(len(ACTIONS))
        self.observation_space = gym.spaces.Box(
            -OBS_LIMIT, OBS_LIMIT, shape=(33,), dtype=np.float32
        )
        self._done = True
        self._renderer = None
        self.pulls = pulls[0].copy()
        self.target = targets[1].copy()
        self.target_pulls = pulls[1].copy()

    # -- helpers -------------------------------------------------------------------------
    def _markers(self, pulls_mm: np.ndarray) -> np.ndarray:
        return np.asarray(self.predict(pulls_to_pulses(pulls_mm)), dtype=float).reshape(15)

    def _obs(self) -> np.ndarray:
        return observation(self.current, self.target, self.pulls, self.y_mean, self.y_std)

    def _info(self, terms: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> dict:
        return {
            "reward_progress": terms[0],
            "reward_step": terms[1],
            "reward_success": terms[2],
            "error_mm": self.error_mm,
            "is_success": self.error_mm < self.task.success_mm,
            "pulls_mm": self.pulls.copy(),
            "target_pulls_mm": self.target_pulls.copy(),
            "steps": self.steps,
        }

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
        self.target = self.targets_pool[j].copy()
        self.current = self._markers(self.pulls)
        self.error_mm = float(posture_error_mm(self.target, self.current)[0])
        self.steps = 0
        self._done = False
        return self._obs(), self._info()

    def step(self, action):
        if self._done:
            raise RuntimeError("step() called on a finished episode: call reset() first")
        if not self.action_space.contains(action):
            raise ValueError(
                f"action {action!r} is not in {self.action_space}: expected one integer "
                f"0-{len(ACTIONS) - 1}, an index into posture.ACTIONS (each cable -1, 0 or +1 "
                "step)"
            )
        t = self.task
        self.pulls = np.clip(self.pulls + ACTIONS[int(action)] * t.step_mm, 0.0, PULL_MAX_MM)
        self.current = self._markers(self.pulls)
        new_error = float(posture_error_mm(self.target, self.current)[0])
        terminated = new_error < t.success_mm
        terms = (
            (self.error_mm - new_error) / t.progress_scale_mm,
            -t.step_cost,
            t.success_bonus if terminated else 0.0,
        )
        self.error_mm = new_error
        self.steps += 1
        truncated = not terminated and self.steps >= t.max_steps
        self._done = terminated or truncated
        return self._obs(), float(sum(terms)), terminated, truncated, self._info(terms)

    def render(self):
        """``rgb_array``: the MuJoCo twin settled at the current pulls, (240, 320, 3) uint8."""
        if self.render_mode is None:
            return None
        import mujoco

        from octolib.arm import twin as arm_twin
        from octolib.core import gl

        if self._renderer is None:
            gl.require_backend()
            self._twin = arm_twin.ArmTwin()
            self._renderer = mujoco.Renderer(self._twin.model, 240, 320)
            self._camera = mujoco.MjvCamera()
            self._camera.lookat[:] = [0.0, 0.0, -0.1]
            self._camera.distance, self._camera.elevation, self._camera.azimuth = 0.5, -10, 60
        self._twin.settle_pull(self.pulls, from_rest=False)
        self._renderer.update_scene(self._twin.data, camera=self._camera)
        return self._renderer.render().copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
