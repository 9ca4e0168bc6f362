"""The four posture controllers of notebook 03, each a small class with ``reset()`` and
``act(pulls_mm, observed_mm, target_mm) -> new pulls (3,) mm or None`` (None: it stops):

- :class:`RandomController`: one of the 27 actions of :data:`~octolib.arm.posture.ACTIONS`
  at random every step (the floor).
- :class:`GreedyController`: one-step search on the model: of the 27 moves it takes the one
  whose *predicted change* of the markers, added to the observed markers, lands closest to the
  target; it stops when holding still is best.
- :class:`InverseController`: the bounded least-squares inverse of the model
  (:func:`inverse_solve`), one shot: it moves the pulls once to the solution and stops.
- :class:`DQNController`: the greedy action of a trained Q-network (:class:`QPolicy`) on the
  same observation as :class:`~octolib.arm.posture.PostureEnv`; it stops when it chooses to
  hold (a deterministic policy that holds in a deterministic world would hold for ever).

:func:`make_controllers` builds them by name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import least_squares

from octolib.arm.pose_metrics import posture_error_mm
from octolib.arm.posture import ACTIONS, HOLD, PULL_MAX_MM, observation, pulls_to_pulses


class RandomController:
    """A random one of the 27 actions every step (never stops by itself)."""

    name = "random"

    def __init__(self, step_mm: float = 1.0, seed: int = 0):
        self.step_mm, self.seed = step_mm, seed
        self.rng = np.random.default_rng(seed)

    def reset(self, episode: int = 0) -> None:
        self.rng = np.random.default_rng([self.seed, episode])

    def act(self, pulls_mm, observed_mm, target_mm):
        return pulls_mm + ACTIONS[self.rng.integers(len(ACTIONS))] * self.step_mm


class GreedyController:
    """One-step search on the model: the move (of the 27) whose predicted marker change,
    added to the observation, comes closest to the target; None when holding is best."""

    name = "greedy"

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], step_mm: float = 1.0):
        self.predict, self.step_mm = predict, step_mm

    def reset(self, episode: int = 0) -> None:
        pass

    def act(self, pulls_mm, observed_mm, target_mm):
        cands = np.clip(pulls_mm + ACTIONS * self.step_mm, 0, PULL_MAX_MM)
        pred = np.asarray(self.predict(pulls_to_pulses(cands)), float).reshape(len(cands), 15)
        est = observed_mm + pred - pred[HOLD]
        best = int(np.argmin(posture_error_mm(target_mm, est)))
        return None if best == HOLD or np.allclose(cands[best], pulls_mm) else cands[best]


def inverse_solve(
    predict: Callable[[np.ndarray], np.ndarray], target_mm: np.ndarray, start_pulls_mm: np.ndarray
) -> tuple[np.ndarray, float]:
    """Pulls (mm, ``(3,)``) that best reproduce ``target_mm`` ``(15,)`` through ``predict``.

    Bounded least squares from ``start_pulls_mm``; returns the pulls and the model's posture
    error there (mm)."""
    target_mm = np.asarray(target_mm, float).reshape(15)

    def residual(pulls: np.ndarray) -> np.ndarray:
        return np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(15) - target_mm

    sol = least_squares(
        residual, np.clip(start_pulls_mm, 0, PULL_MAX_MM), bounds=(0.0, PULL_MAX_MM), diff_step=1e-3
    )
    return sol.x, float(posture_error_mm(target_mm, predict(pulls_to_pulses(sol.x)))[0])


class InverseController:
    """The least-squares inverse of the model, one shot: the first call returns the solution,
    the next ones None."""

    name = "inverse"

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray]):
        self.predict = predict
        self.done = False

    def reset(self, episode: int = 0) -> None:
        self.done = False

    def act(self, pulls_mm, observed_mm, target_mm):
        if self.done:
            return None
        self.done = True
        return inverse_solve(self.predict, target_mm, pulls_mm)[0]


@dataclass
class QPolicy:
    """The Q-network of an SB3 ``DQNPolicy`` as numpy layers (ReLU MLP): ``action(obs)`` is
    the arg-max of the Q-values. Built from the policy's ``state_dict``; picklable."""

    layers: list[tuple[np.ndarray, np.ndarray]]

    @classmethod
    def from_state_dict(cls, state: dict) -> "QPolicy":
        keys = sorted(
            {k.rsplit(".", 1)[0] for k in state if k.startswith("q_net.q_net.")},
            key=lambda k: int(k.rsplit(".", 1)[1]),
        )
        if not keys:
            raise ValueError("state_dict has no q_net.q_net.* layers: not an SB3 DQN policy")
        return cls(
            [
                (
                    state[f"{k}.weight"].detach().cpu().numpy().T.astype(np.float64),
                    state[f"{k}.bias"].detach().cpu().numpy().astype(np.float64),
                )
                for k in keys
            ]
        )

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        h = np.asarray(obs, np.float64)
        for w, b in self.layers[:-1]:
            h = np.maximum(h @ w + b, 0.0)
        w, b = self.layers[-1]
        return h @ w + b

    def action(self, obs: np.ndarray) -> int:
        return int(np.argmax(self.q_values(obs)))


class DQNController:
    """The greedy action of a trained :class:`QPolicy` on the env's observation; None when it
    chooses to hold."""

    name = "DQN"

    def __init__(
        self, policy: QPolicy, y_mean: np.ndarray, y_std: np.ndarray, step_mm: float = 1.0
    ):
        self.policy, self.y_mean, self.y_std, self.step_mm = policy, y_mean, y_std, step_mm
        self.name = "DQN"

    def reset(self, episode: int = 0) -> None:
        pass

    def act(self, pulls_mm, observed_mm, target_mm):
        a = self.policy.action(
            observation(observed_mm, target_mm, pulls_mm, self.y_mean, self.y_std)
        )
        return None if a == HOLD else pulls_mm + ACTIONS[a] * self.step_mm


def make_controllers(
    predict, qpolicy: QPolicy | None, y_mean, y_std, step_mm: float = 1.0, seed: int = 0
) -> dict:
    """The four controllers (random, greedy, inverse, DQN) by name; DQN only with a policy."""
    out = {
        "random": RandomController(step_mm, seed),
        "greedy": GreedyController(predict, step_mm),
        "inverse": InverseController(predict),
    }
    if qpolicy is not None:
        out["DQN"] = DQNController(qpolicy, y_mean, y_std, step_mm)
    return out
