"""PPO (stable-baselines3) on :class:`octolib.snake.rl.SnakeSwimEnv`: hyperparameters beside
the paper's RLlib run, resumable training in iterations with checkpoints, the learning curve
and its plateau test and policies stored as tensors (no pickle); the notebook's sweep of
trainings is :mod:`octolib.snake.ppo_sweep`.

One **iteration** is one PPO rollout of ``n_envs x n_steps`` environment steps followed by
the update, as RLlib counts them: with 4 envs x 1024 steps an iteration is 4,096 steps
(RLlib's ``train_batch_size`` is 4,000), and the paper's 500 iterations are about 2 M steps.

Hyperparameters (:class:`Hyper`, ours / RLlib PPO defaults the paper ran, which it does not
list): policy and value nets 2 x 256 tanh (paper: 2 x 256; RLlib ``fcnet_hiddens``
[256, 256] tanh), learning rate 3e-4 / 5e-5, 10 / 30 epochs per iteration, minibatch 128 /
128, gamma 0.99 / 0.99, GAE lambda 0.95 / 1.0, clip 0.2 / 0.3, value coefficient 0.5 / 1.0,
no entropy bonus / none, gradient norm 0.5 / no clipping, KL penalty none / adaptive 0.2,
initial action std exp(-2.5) = 0.08 / 1 (SB3's default is 1: a uniform random policy pays
43 (soft) to 301 (rigid) reward units per step in energy on this twin against +0.5 for
swimming at the target on the grid's contour; on the former twin, with std 0.37 the rigid
robot paid 106 per step and PPO took 50k steps to halve it; with 0.08 it started at 8.6),
observations and rewards normalised by ``VecNormalize`` / RLlib's ``MeanStdFilter`` is off
by default. Actions in [-1, 1] (the env scales them).

**Plateau** (:func:`plateau`): the mean episode return of the last 10 % of iterations is
compared with that of the 10 % ending at 80 % of training; the run has converged if it
changed by less than :data:`PLATEAU_TOL` (5 %) of the larger magnitude of the two (at least
1 reward unit per episode), either way, and at least :data:`MIN_ITERATIONS` iterations ran.
A return that fell by more is a collapse, not a plateau (until the record's soft R1 run, which
fell from +45 to -14,792 per episode over its last 20 %, a fall counted as converged). A run
that has not converged is reported as such and not judged.

**Resuming** (:class:`Trainer`): every ``checkpoint_every`` iterations the policy,
optimiser, normaliser statistics, step count and curve are written atomically as tensors
(``torch.load(weights_only=True)``); a rerun continues from the last checkpoint with fresh
episodes (so a resumed run is not bit-identical to an uninterrupted one).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from octolib.core import cache
from octolib.snake import rl, twin

NET_ARCH = {"pi": [256, 256], "vf": [256, 256]}
PLATEAU_TOL = 0.05
MIN_ITERATIONS = 10
FORMAT = "policy-tensors-v2"


@dataclass(frozen=True)
class Hyper:
    """PPO hyperparameters (module docstring: ours beside RLlib's)."""

    n_envs: int = 4
    n_steps: int = 1024  # per env and iteration (4 x 1024 = 4,096 steps; RLlib 4,000)
    batch_size: int = 128
    n_epochs: int = 10
    learning_rate: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    vf_coef: float = 0.5
    ent_coef: float = 0.0
    max_grad_norm: float = 0.5
    log_std_init: float = -2.5

    @property
    def iteration_steps(self) -> int:
        return self.n_envs * self.n_steps

    def for_budget(self, timesteps: int) -> "Hyper":
        """The same, with ``n_steps`` shrunk (to a multiple of 32, at least 64) so that a small
        budget still has about 10 iterations; minibatches still divide the rollout."""
        per_env = max(64, min(self.n_steps, timesteps // (self.n_envs * 10)) // 32 * 32)
        return replace(self, n_steps=int(per_env), batch_size=min(self.batch_size, per_env))

    def as_dict(self) -> dict:
        return asdict(self)


#: RLlib PPO defaults (ray 1.x-2.x) beside :class:`Hyper`, for the notebook's table.
RLLIB_DEFAULTS = {
    "train_batch_size (n_envs x n_steps)": 4000,
    "sgd_minibatch_size (batch_size)": 128,
    "num_sgd_iter (n_epochs)": 30,
    "lr (learning_rate)": 5e-5,
    "gamma": 0.99,
    "lambda (gae_lambda)": 1.0,
    "clip_param (clip_range)": 0.3,
    "vf_loss_coeff (vf_coef)": 1.0,
    "entropy_coeff (ent_coef)": 0.0,
    "grad_clip (max_grad_norm)": None,
    "initial action std": 1.0,
    "iterations (paper)": 500,
}


def hyper_table(h: Hyper) -> pd.DataFrame:
    ours = [
        h.iteration_steps,
        h.batch_size,
        h.n_epochs,
        h.learning_rate,
        h.gamma,
        h.gae_lambda,
        h.clip_range,
        h.vf_coef,
        h.ent_coef,
        h.max_grad_norm,
        float(np.exp(h.log_std_init)),
        None,
    ]
    return pd.DataFrame(
        {"RLlib default (paper's framework)": list(RLLIB_DEFAULTS.values()), "ours": ours},
        index=list(RLLIB_DEFAULTS),
    )


def plateau(curve: pd.DataFrame, tol: float = PLATEAU_TOL) -> dict:
    """The plateau test of the module docstring on a curve with ``iteration`` and
    ``mean_return`` columns (NaN iterations, with no finished episode, are skipped).
    Returns ``converged``, ``rise`` (per episode), ``rel_rise`` and the two window means."""
    c = curve.dropna(subset=["mean_return"]).sort_values("iteration")
    n = len(c)
    if n < MIN_ITERATIONS:
        return {
            "converged": False,
            "rise": np.nan,
            "rel_rise": np.nan,
            "late": np.nan,
            "end": np.nan,
            "iterations": n,
        }
    w = max(1, n // 10)
    r = c.mean_return.to_numpy()
    end, late = float(r[-w:].mean()), float(r[int(0.8 * n) - w : int(0.8 * n)].mean())
    rise = end - late
    rel = rise / max(abs(late), abs(end), 1.0)
    return {
        "converged": bool(abs(rel) < tol),
        "rise": rise,
        "rel_rise": rel,
        "late": late,
        "end": end,
        "iterations": n,
    }


# ---- policies as tensors (no pickle) -------------------------------------------------------
def policy_tensors(model, venv) -> dict:
    """What :func:`load_policy` needs, as a dict of tensors: the PPO policy's ``state_dict``
    (keys ``policy.<name>``) and the ``VecNormalize`` observation statistics."""
    import torch

    out = {f"policy.{k}": v.detach().cpu().clone() for k, v in model.policy.state_dict().items()}
    rms = venv.obs_rms
    out["obs_mean"] = torch.as_tensor(np.asarray(rms.mean, np.float64))
    out["obs_var"] = torch.as_tensor(np.asarray(rms.var, np.float64))
    out["obs_clip"] = torch.tensor(float(venv.clip_obs), dtype=torch.float64)
    out["obs_epsilon"] = torch.tensor(float(venv.epsilon), dtype=torch.float64)
    return out


def build_policy(kind: twin.Kind, params: twin.SnakeParams = twin.SnakeParams()):
    """A fresh, untrained SB3 actor-critic policy with the training's spaces and networks."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    env = rl.SnakeSwimEnv(kind, "R1", params=params, episode_steps=1)
    return ActorCriticPolicy(
        env.observation_space, env.action_space, lambda _: 0.0, net_arch=NET_ARCH
    )


def load_policy(path: Path, kind: twin.Kind, params: twin.SnakeParams = twin.SnakeParams()):
    """The deterministic policy ``obs -> action`` saved at ``path`` by :func:`policy_tensors`.
    Reads with ``torch.load(weights_only=True)``: a file that is not plain tensors (a crafted
    pickle, say) is refused with ``pickle.UnpicklingError`` and runs no code."""
    import torch

    blob = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(blob, dict) or "obs_mean" not in blob:
        raise ValueError(
            f"{path}: not a snake PPO policy (expected policy tensors and obs statistics)"
        )
    policy = build_policy(kind, params)
    policy.load_state_dict(
        {k[len("policy.") :]: v for k, v in blob.items() if k.startswith("policy.")}
    )
    policy.set_training_mode(False)
    mean, var = blob["obs_mean"].numpy(), blob["obs_var"].numpy()
    clip, eps = float(blob["obs_clip"]), float(blob["obs_epsilon"])

    def act(obs):
        o = np.clip((np.asarray(obs, np.float64) - mean) / np.sqrt(var + eps), -clip, clip)
        return policy.predict(o.astype(np.float32), deterministic=True)[0]

    return act


# ---- training ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """One training: robot, reward kind, seed, R2's target speed, episode length."""

    robot: twin.Kind
    reward: str
    seed: int
    target_speed_m_s: float = rl.V_REF_M_S
    episode_steps: int = rl.MAX_EPISODE_STEPS

    def reward_config(self) -> rl.RewardConfig:
        return rl.default_reward(self.reward, self.target_speed_m_s)

    @property
    def label(self) -> str:
        return f"{self.robot}_{self.reward}_s{self.seed}"


def _curve_callback(store: list, iteration0: int, t_start: float, wall0: float):
    """An SB3 callback that books one curve row per rollout (iteration): mean return and
    length of the episodes that ended in it, and the per-step means of the reward terms."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Curve(BaseCallback):
        def _on_rollout_start(self) -> None:
            self.acc = {k: 0.0 for k in (*rl.REWARD_INFO_KEYS, "vel_x_m_s", "power_w")}
            self.n, self.returns, self.lengths = 0, [], []

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                for k in self.acc:
                    self.acc[k] += info.get(k, 0.0)
                self.n += 1
                if "episode" in info:
                    self.returns.append(info["episode"]["r"])
                    self.lengths.append(info["episode"]["l"])
            return True

        def _on_rollout_end(self) -> None:
            it = iteration0 + len(store) + 1
            store.append(
                {
                    "iteration": it,
                    "timestep": int(self.model.num_timesteps),
                    "mean_return": float(np.mean(self.returns)) if self.returns else np.nan,
                    "episodes": len(self.returns),
                    "mean_length": float(np.mean(self.lengths)) if self.lengths else np.nan,
                    **{f"mean_{k}": v / max(self.n, 1) for k, v in self.acc.items()},
                    "wall_s": wall0 + time.perf_counter() - t_start,
                }
            )

    return Curve()


class Trainer:
    """A resumable PPO training of one :class:`Run` (module docstring). ``checkpoint``: the
    checkpoint file (None: no checkpoints); ``subproc``: step the ``n_envs`` environments in
    worker processes (``SubprocVecEnv``) rather than in this one."""

    def __init__(
        self,
        run: Run,
        params: twin.SnakeParams = twin.SnakeParams(),
        hyper: Hyper = Hyper(),
        checkpoint: Path | None = None,
        subproc: bool = False,
    ):
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

        torch.set_num_threads(1)
        self.run, self.params, self.hyper, self.checkpoint = run, params, hyper, checkpoint
        cfg = run.reward_config()

        def make(i):
            def f():
                return Monitor(
                    rl.SnakeSwimEnv(run.robot, cfg, params=params, episode_steps=run.episode_steps)
                )

            return f

        fns = [make(i) for i in range(hyper.n_envs)]
        vec = SubprocVecEnv(fns) if subproc and hyper.n_envs > 1 else DummyVecEnv(fns)
        vec.seed(run.seed)
        self.venv = VecNormalize(vec, norm_obs=True, norm_reward=True, gamma=hyper.gamma)
        self.model = PPO(
            "MlpPolicy",
            self.venv,
            n_steps=hyper.n_steps,
            batch_size=hyper.batch_size,
            n_epochs=hyper.n_epochs,
            learning_rate=hyper.learning_rate,
            gamma=hyper.gamma,
            gae_lambda=hyper.gae_lambda,
            clip_range=hyper.clip_range,
            vf_coef=hyper.vf_coef,
            ent_coef=hyper.ent_coef,
            max_grad_norm=hyper.max_grad_norm,
            seed=run.seed,
            verbose=0,
            device="cpu",
            policy_kwargs={"net_arch": NET_ARCH, "log_std_init": hyper.log_std_init},
        )
        self.curve: list[dict] = []
        self.wall_s = 0.0
        if checkpoint is not None and Path(checkpoint).exists():
            self._restore(Path(checkpoint))

    # -- checkpoints
    def _state(self) -> dict:
        import torch

        v = self.venv
        out = policy_tensors(self.model, v)
        out.update(
            {f"optim.{k}": val for k, val in _flatten(self.model.policy.optimizer.state_dict())}
        )
        out["obs_count"] = torch.tensor(float(v.obs_rms.count), dtype=torch.float64)
        out["ret_mean"] = torch.as_tensor(np.asarray(v.ret_rms.mean, np.float64))
        out["ret_var"] = torch.as_tensor(np.asarray(v.ret_rms.var, np.float64))
        out["ret_count"] = torch.tensor(float(v.ret_rms.count), dtype=torch.float64)
        out["num_timesteps"] = torch.tensor(int(self.model.num_timesteps))
        out["wall_s"] = torch.tensor(float(self.wall_s), dtype=torch.float64)
        cols = list(self.curve[0]) if self.curve else []
        out["curve_columns"] = torch.tensor([ord(c) for c in ",".join(cols)], dtype=torch.int32)
        out["curve"] = torch.tensor(
            [[float(r[c]) for c in cols] for r in self.curve], dtype=torch.float64
        ).reshape(len(self.curve), len(cols))
        return out

    def save_checkpoint(self) -> None:
        import torch

        if self.checkpoint is None:
            return
        state = self._state()
        cache.write_atomic(Path(self.checkpoint), lambda p: torch.save(state, p))

    def _restore(self, path: Path) -> None:
        import torch

        blob = torch.load(path, map_location="cpu", weights_only=True)
        self.model.policy.load_state_dict(
            {k[len("policy.") :]: t for k, t in blob.items() if k.startswith("policy.")}
        )
        self.model.policy.optimizer.load_state_dict(
            _unflatten({k[len("optim.") :]: t for k, t in blob.items() if k.startswith("optim.")})
        )
        v = self.venv
        v.obs_rms.mean, v.obs_rms.var = blob["obs_mean"].numpy(), blob["obs_var"].numpy()
        v.obs_rms.count = float(blob["obs_count"])
        v.ret_rms.mean, v.ret_rms.var = blob["ret_mean"].numpy(), blob["ret_var"].numpy()
        v.ret_rms.count = float(blob["ret_count"])
        self.model.num_timesteps = int(blob["num_timesteps"])
        self.wall_s = float(blob["wall_s"])
        cols = "".join(chr(c) for c in blob["curve_columns"].tolist()).split(",")
        arr = blob["curve"].numpy()
        self.curve = [dict(zip(cols, row, strict=True)) for row in arr] if len(arr) else []
        for r in self.curve:
            for c in ("iteration", "timestep", "episodes"):
                r[c] = int(r[c])

    # -- training
    @property
    def timesteps(self) -> int:
        return int(self.model.num_timesteps)

    def learn(self, total_timesteps: int, checkpoint_every: int = 10, progress=None) -> "Trainer":
        """Train until ``total_timesteps`` (counting what a checkpoint already holds), saving
        a checkpoint every ``checkpoint_every`` iterations and at the end. ``progress``:
        None or a callable ``(timesteps, total, curve_row)`` called after each segment."""
        if not isinstance(checkpoint_every, (int, np.integer)) or checkpoint_every < 1:
            raise ValueError(
                f"checkpoint_every={checkpoint_every!r}: must be a whole number of iterations, >= 1"
            )
        per = self.hyper.iteration_steps
        while self.timesteps < total_timesteps:
            n_it = min(checkpoint_every, -(-(total_timesteps - self.timesteps) // per))
            store: list[dict] = []
            t0 = time.perf_counter()
            cb = _curve_callback(store, len(self.curve), t0, self.wall_s)
            self.model.learn(n_it * per, callback=cb, reset_num_timesteps=False)
            self.wall_s += time.perf_counter() - t0
            self.curve.extend(store)
            self.save_checkpoint()
            if progress is not None:
                progress(self.timesteps, total_timesteps, self.curve[-1])
        return self

    def curve_frame(self) -> pd.DataFrame:
        return pd.DataFrame(self.curve)

    def steps_per_s(self) -> float:
        return self.timesteps / self.wall_s if self.wall_s > 0 else float("nan")

    def act(self, obs):
        """The deterministic trained policy on a raw observation."""
        return self.model.predict(self.venv.normalize_obs(obs), deterministic=True)[0]

    def rollout_steps_per_s(self, n_steps: int) -> float:
        """Env steps/s of a bare rollout of the same model (deterministic actions, no
        learning) through the same vectorised environments."""
        venv = self.venv
        training, venv.training = venv.training, False
        obs = venv.reset()
        t0 = time.perf_counter()
        for _ in range(max(1, n_steps // self.hyper.n_envs)):
            obs, *_ = venv.step(self.model.predict(obs, deterministic=True)[0])
        wall = time.perf_counter() - t0
        venv.training = training
        return max(1, n_steps // self.hyper.n_envs) * self.hyper.n_envs / wall

    def tensors(self) -> dict:
        return policy_tensors(self.model, self.venv)

    def close(self) -> None:
        self.venv.close()


def _flatten(d, prefix=""):
    """(key, tensor) pairs of a nested optimiser state dict; numbers become 0-d tensors and
    the structure is kept in the keys (``state.3.exp_avg``, ``param_groups.0.lr``)."""
    import torch

    if isinstance(d, dict):
        for k, v in d.items():
            yield from _flatten(v, f"{prefix}{k}.")
    elif isinstance(d, (list, tuple)):
        yield f"{prefix}__len__", torch.tensor(len(d))
        for i, v in enumerate(d):
            yield from _flatten(v, f"{prefix}{i}.")
    elif isinstance(d, torch.Tensor):
        yield prefix[:-1], d.detach().clone()
    elif isinstance(d, bool):
        yield prefix[:-1] + ":bool", torch.tensor(int(d))
    elif isinstance(d, int):
        yield prefix[:-1] + ":int", torch.tensor(d)
    elif isinstance(d, float):
        yield prefix[:-1] + ":float", torch.tensor(d, dtype=torch.float64)
    elif d is None:
        yield prefix[:-1] + ":none", torch.tensor(0)
    else:
        raise TypeError(f"optimizer state entry {prefix!r} of type {type(d).__name__}")


def _unflatten(flat: dict):
    root: dict = {}
    for key, t in flat.items():
        name, _, typ = key.partition(":")
        parts = name.split(".")
        node = root
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        casts = {"bool": bool, "int": int, "float": float, "none": lambda _: None}
        node[parts[-1]] = casts[typ](t) if typ else t

    def fix(node):
        if not isinstance(node, dict):
            return node
        if "__len__" in node:
            return [fix(node[str(i)]) for i in range(int(node["__len__"]))]
        return {(int(k) if k.isdigit() else k): fix(v) for k, v in node.items()}

    return fix(root)


def evaluate(trainer_or_policy, run: Run, params: twin.SnakeParams, test_steps: int) -> dict:
    """Test metrics (:func:`octolib.snake.rl.test_policy`) of a trained policy."""
    act = trainer_or_policy.act if isinstance(trainer_or_policy, Trainer) else trainer_or_policy
    return rl.test_policy(act, run.robot, params, test_steps)


def train(
    run: Run,
    params: twin.SnakeParams,
    timesteps: int,
    test_steps: int,
    hyper: Hyper = Hyper(),
    model_path: Path | None = None,
) -> pd.DataFrame:
    """One training from scratch in this process (the notebook's sweep chunk): ``what`` =
    "curve" rows (one per iteration), "untrained" and "test" (test metrics from rest; "test"
    also the plateau verdict and the training's env steps/s)."""
    h = hyper.for_budget(timesteps)
    tr = Trainer(run, params, h)
    untrained = evaluate(tr, run, params, test_steps)
    tr.learn(timesteps, checkpoint_every=10**9)
    curve = tr.curve_frame()
    pl = plateau(curve)
    test = evaluate(tr, run, params, test_steps)
    if model_path is not None:
        import torch

        torch.save(tr.tensors(), model_path)
    rows = [{"what": "curve", **r} for r in curve.to_dict("records")]
    rows.append({"what": "untrained", **untrained})
    rows.append(
        {
            "what": "test",
            **test,
            "env_steps_per_s": tr.steps_per_s(),
            "timesteps": tr.timesteps,
            "converged": pl["converged"],
            "rel_rise": pl["rel_rise"],
            "final_return": pl["end"],
        }
    )
    tr.close()
    out = pd.DataFrame(rows)
    out["robot"], out["reward"], out["seed"] = run.robot, run.reward, run.seed
    return out
