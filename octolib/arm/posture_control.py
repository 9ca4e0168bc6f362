"""Train and evaluate posture controllers for :class:`octolib.arm.posture.PostureEnv`.

- :func:`train_dqn`: stable-baselines3 DQN with epsilon-greedy exploration that decays from
  1.0 (explore) to ``final_eps`` (exploit) over ``exploration_fraction`` of training, and a
  rolling success rate over training episodes (the counterpart of the paper's Fig. 9).
- :func:`run_episodes`: a policy on fixed (start, target) pairs, one row per episode.
- :func:`inverse_solve`: the baseline without RL, a bounded least-squares solve of the three
  pulls through the forward model.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from tqdm.auto import tqdm

from octolib.core import cache
from octolib.arm.posture import PULL_MAX_MM, PostureEnv, pulls_to_pulses
from octolib.arm.pose_metrics import posture_error_mm


@dataclass(frozen=True)
class DQNConfig:
    timesteps: int = 50_000
    net_width: int = 256
    net_depth: int = 2
    learning_rate: float = 5e-4
    buffer_size: int = 100_000
    batch_size: int = 128
    gamma: float = 0.95
    train_freq: int = 4
    target_update_interval: int = 1_000
    exploration_fraction: float = 0.5
    final_eps: float = 0.05
    learning_starts: int = 1_000
    seed: int = 0


def _episode_log() -> "object":
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeLog(BaseCallback):
        """Records every finished training episode: timestep, success, final error, steps."""

        def __init__(self, bar: tqdm | None):
            super().__init__()
            self.rows: list[dict] = []
            self.bar = bar

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self.rows.append({"timestep": self.num_timesteps,
                                      "success": bool(info["is_success"]),
                                      "error_mm": float(info["error_mm"]),
                                      "steps": int(info["steps"])})
            if self.bar is not None:
                self.bar.update(self.num_timesteps - self.bar.n)
            return True

    return EpisodeLog


def rolling_success(log: pd.DataFrame, window: int = 100) -> pd.DataFrame:
    """Success rate over the last ``window`` training episodes, against timestep."""
    out = log.copy()
    out["success_rate"] = out["success"].astype(float).rolling(window, min_periods=1).mean()
    return out


def train_dqn(make_env: Callable[[], PostureEnv], config: DQNConfig, cache_config: dict,
              progress: bool = True):
    """Train (or load from ``data/``) a DQN agent; returns ``(model, episode_log)``.

    ``cache_config`` names everything the environment depends on (forward-model hash, task);
    it is hashed together with ``config`` so an agent is reused only for the same setup.
    """
    from stable_baselines3 import DQN
    import torch

    key = {"dqn": asdict(config), **cache_config}
    entry = cache.entry("dqn_posture", key, "zip")
    log_entry = cache.entry("dqn_posture_log", key, "parquet")
    env = make_env()
    if entry.exists() and log_entry.exists():
        return DQN.load(entry.path, env=env, device="cpu"), pd.read_parquet(log_entry.path)
    torch.manual_seed(config.seed)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a 2 x 256 MLP on batches of 128 runs fastest on one thread
    model = DQN("MlpPolicy", env, learning_rate=config.learning_rate,
                buffer_size=config.buffer_size, batch_size=config.batch_size,
                gamma=config.gamma, train_freq=config.train_freq,
                target_update_interval=config.target_update_interval,
                exploration_fraction=config.exploration_fraction,
                exploration_initial_eps=1.0, exploration_final_eps=config.final_eps,
                learning_starts=config.learning_starts,
                policy_kwargs={"net_arch": [config.net_width] * config.net_depth},
                seed=config.seed, device="cpu", verbose=0)
    bar = tqdm(total=config.timesteps, desc="DQN", unit="step", disable=not progress)
    callback = _episode_log()(bar if progress else None)
    try:
        model.learn(total_timesteps=config.timesteps, callback=callback)
    finally:
        torch.set_num_threads(threads)
        bar.close()
    log = pd.DataFrame(callback.rows, columns=["timestep", "success", "error_mm", "steps"])
    entry.commit(lambda p: model.save(p))
    log_entry.commit(lambda p: log.to_parquet(p, index=False))
    return model, log


def run_episodes(policy: Callable[[np.ndarray], int], env: PostureEnv, n: int,
                 record: bool = False, progress: bool = False) -> pd.DataFrame:
    """Run ``n`` episodes; one row each (success, final error, steps, start/target indices).

    With ``record`` the row also holds the markers at every step (for drawing an episode).
    """
    rows = []
    for k in tqdm(range(n), desc="episodes", disable=not progress):
        obs, info = env.reset(seed=k)
        trace = [env.current.copy()]
        start_error = info["error_mm"]
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            done = terminated or truncated
            if record:
                trace.append(env.current.copy())
        row = {"episode": k, "success": bool(terminated), "start_error_mm": start_error,
               "final_error_mm": info["error_mm"], "steps": info["steps"]}
        if record:
            row["trace"] = np.array(trace)
            row["target"] = env.target.copy()
        rows.append(row)
    return pd.DataFrame(rows)


def inverse_solve(predict: Callable[[np.ndarray], np.ndarray], target_mm: np.ndarray,
                  start_pulls_mm: np.ndarray) -> tuple[np.ndarray, float]:
    """Pulls (mm, shape ``(3,)``) that best reproduce ``target_mm`` ``(15,)`` through ``predict``.

    Bounded least squares from ``start_pulls_mm``; returns the pulls and the posture error (mm).
    """
    def residual(pulls: np.ndarray) -> np.ndarray:
        return np.asarray(predict(pulls_to_pulses(pulls)), float) - target_mm

    sol = least_squares(residual, np.clip(start_pulls_mm, 0, PULL_MAX_MM),
                        bounds=(0.0, PULL_MAX_MM), diff_step=1e-3)
    err = float(posture_error_mm(target_mm, predict(pulls_to_pulses(sol.x)))[0])
    return sol.x, err


def inverse_baseline(env: PostureEnv, n: int, success_mm: float) -> pd.DataFrame:
    """The least-squares inverse on the same ``n`` episodes as :func:`run_episodes`."""
    rows = []
    for k in range(n):
        env.reset(seed=k)
        t0 = time.perf_counter()
        pulls, err = inverse_solve(env.predict, env.target, env.pulls)
        rows.append({"episode": k, "success": err < success_mm, "final_error_mm": err,
                     "seconds": time.perf_counter() - t0})
    return pd.DataFrame(rows)


def success_vs_threshold(final_error_mm: np.ndarray, thresholds_mm: np.ndarray) -> np.ndarray:
    """Share of episodes whose final posture error is below each threshold."""
    e = np.asarray(final_error_mm)[:, None]
    return (e < np.asarray(thresholds_mm)[None, :]).mean(axis=0)
