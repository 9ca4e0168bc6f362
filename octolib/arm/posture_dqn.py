"""DQN training for the posture task (notebook 03): :func:`train_dqn` trains the
stable-baselines3 DQN on :class:`~octolib.arm.posture.PostureEnv`, :func:`train_dqn_seeds`
one per seed on the sweep executor.

The policy is cached as a ``state_dict`` of tensors (``torch.save``) and loaded with
``torch.load(weights_only=True)`` into a freshly built policy: nothing from ``data/`` is ever
unpickled. A file that does not load is reported in one line and the policy is trained
again. torch and stable-baselines3 are imported inside the functions that need them: the
rest of the posture code (and every importer of this module's names) runs without them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable

import pandas as pd

from octolib.arm.posture import PostureEnv
from octolib.arm.posture_controllers import QPolicy
from octolib.core import cache, sweep
from octolib.core.progress import bar as progress_bar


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

        def __init__(self, bar=None):
            """``bar``: a :func:`octolib.core.progress.bar` advanced to the timestep, or None."""
            super().__init__()
            self.rows: list[dict] = []
            self.bar = bar

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"], strict=False):
                if done:
                    self.rows.append(
                        {
                            "timestep": self.num_timesteps,
                            "success": bool(info["is_success"]),
                            "error_mm": float(info["error_mm"]),
                            "steps": int(info["steps"]),
                        }
                    )
            if self.bar is not None:
                self.bar.update(self.num_timesteps - self.bar.n)
            return True

    return EpisodeLog


def rolling_success(log: pd.DataFrame, window: int = 100) -> pd.DataFrame:
    """Success rate over the last ``window`` training episodes, against timestep."""
    out = log.copy()
    out["success_rate"] = out["success"].astype(float).rolling(window, min_periods=1).mean()
    return out


def fresh_policy(env: PostureEnv, config: DQNConfig):
    """An untrained SB3 ``DQNPolicy`` shaped like the one :func:`train_dqn` trains."""
    from stable_baselines3.dqn.policies import DQNPolicy

    return DQNPolicy(
        env.observation_space,
        env.action_space,
        lambda _: config.learning_rate,
        net_arch=[config.net_width] * config.net_depth,
    )


def load_policy(path, env: PostureEnv, config: DQNConfig) -> QPolicy:
    """A saved policy: ``torch.load(weights_only=True)`` (tensors only, no code can run) into
    a freshly built policy (``load_state_dict``, strict: every tensor must fit)."""
    import torch

    state = torch.load(path, weights_only=True, map_location="cpu")
    if not isinstance(state, dict):
        raise ValueError(f"{path} holds a {type(state).__name__}, expected a state_dict")
    policy = fresh_policy(env, config)
    policy.load_state_dict(state)
    return QPolicy.from_state_dict(policy.state_dict())


def train_dqn(
    make_env: Callable[[], PostureEnv], config: DQNConfig, cache_config: dict, progress: bool = True
) -> tuple[QPolicy, pd.DataFrame]:
    """Train (or load from ``data/``) a DQN agent; returns ``(policy, episode_log)``.

    ``cache_config`` names everything the environment depends on (forward-model hash, task,
    pool); it is hashed together with ``config`` so an agent is reused only for the same
    setup. The cached policy is a ``state_dict`` (see :func:`load_policy`); one that does not
    load is reported and trained again.
    """

    key = {"dqn": asdict(config), **cache_config}
    entry = cache.entry("dqn_posture", key, "pt", "arm")
    log_entry = cache.entry("dqn_posture_log", key, "parquet", "arm")
    env = make_env()
    with entry.lock():  # a second run on this data folder waits, then loads this one's agent
        return _load_or_learn(entry, log_entry, env, config, progress)


def _load_or_learn(entry, log_entry, env, config: DQNConfig, progress: bool):
    import torch
    from stable_baselines3 import DQN

    if entry.exists() and log_entry.exists():
        try:
            return load_policy(entry.path, env, config), pd.read_parquet(log_entry.path)
        except Exception as err:  # a damaged or foreign file: never trusted, trained again
            print(
                f"dqn_posture: {entry.path.name} does not load as a policy "
                f"({type(err).__name__}: {str(err).splitlines()[0][:120]}); training again"
            )
    torch.manual_seed(config.seed)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a 2 x 256 MLP on batches of 128 runs fastest on one thread
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=config.learning_rate,
        buffer_size=config.buffer_size,
        batch_size=config.batch_size,
        gamma=config.gamma,
        train_freq=config.train_freq,
        target_update_interval=config.target_update_interval,
        exploration_fraction=config.exploration_fraction,
        exploration_initial_eps=1.0,
        exploration_final_eps=config.final_eps,
        learning_starts=config.learning_starts,
        policy_kwargs={"net_arch": [config.net_width] * config.net_depth},
        seed=config.seed,
        device="cpu",
        verbose=0,
    )
    # plain text in an executed notebook (SB3's own progress_bar is a rich bar, not ours)
    bar = progress_bar(config.timesteps, unit="step", desc="DQN training", disable=not progress)
    callback = _episode_log()(bar if progress else None)
    try:
        model.learn(total_timesteps=config.timesteps, callback=callback)
    finally:
        torch.set_num_threads(threads)
        bar.close()
    log = pd.DataFrame(callback.rows, columns=["timestep", "success", "error_mm", "steps"])
    state = {k: v.detach().cpu().clone() for k, v in model.policy.state_dict().items()}
    entry.commit(lambda p: torch.save(state, p))
    log_entry.commit(lambda p: log.to_parquet(p, index=False))
    return QPolicy.from_state_dict(state), log


def _dqn_seed_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Items: seeds; trains (or loads) each seed's DQN, which caches itself; its log back."""
    env_args, config, cache_config = shared
    logs = []
    for seed in chunk.items:
        _, log = train_dqn(
            lambda: PostureEnv(*env_args),
            DQNConfig(**{**asdict(config), "seed": int(seed)}),
            cache_config,
            progress=False,
        )
        logs.append(log.assign(seed=int(seed)))
    return pd.concat(logs, ignore_index=True)


def train_dqn_seeds(
    env_args: tuple,
    config: DQNConfig,
    seeds: list[int],
    cache_config: dict,
    executor=None,
    progress: bool = True,
) -> tuple[dict[int, QPolicy], pd.DataFrame]:
    """One DQN per seed of ``seeds`` (``config`` with its seed replaced), trained in parallel
    on the sweep executor, one seed per chunk; each agent is cached as :func:`train_dqn` caches
    it. ``env_args``: the arguments of :class:`~octolib.arm.posture.PostureEnv` (picklable).
    Returns ``({seed: policy}, training log with column seed)``."""
    sw = sweep.Sweep(
        "dqn_posture_seeds",
        {"dqn": asdict(config), "seeds": [int(s) for s in seeds], **cache_config},
        sweep.chunked([int(s) for s in seeds], 1, config.seed),
        _dqn_seed_chunk,
        shared=(env_args, config, cache_config),
        desc=f"DQN training, {len(seeds)} seeds of {config.timesteps} steps",
    )
    log = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    policies = {
        int(s): train_dqn(
            lambda: PostureEnv(*env_args),
            DQNConfig(**{**asdict(config), "seed": int(s)}),
            cache_config,
            progress=False,
        )[0]
        for s in seeds
    }
    return policies, log
