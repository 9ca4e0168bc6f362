"""PPO (stable-baselines3) on the soft and rigid snake swimmers: environment, rewards,
training and test runs (Li et al. 2023, section 3.2, eqs. 2-4, Figs 3, 5, 6).

Observation (eq. 4, 15 values): x and y velocities of the five segments' centres (finite
differences over one control step, m/s) and their y positions relative to the mean of the
five (m). The paper's eq. 4 names the last five ``Pos_x`` while its text says displacements
on the y axis; we follow the text. Segments: the soft robot's 5 actuated segments; for the
rigid robot, links 1-5 (each the child of one motorised joint).

Action: 5 values in [-1, 1], scaled inside the environment to the actuator range (+-1 soft,
+-12 rigid paper units, times ``SnakeParams.torque_scale_nm``) and applied at 50 Hz like the
gait equation. Observations are bounded: velocities by +-:data:`MAX_SPEED_M_S` (the grid's
instability threshold; a faster segment ends the episode as unstable), y positions by the
body length. Rendering (``render_mode="rgb_array"``): a top view through ``mujoco.Renderer``.

Training normalises observations and rewards with ``VecNormalize``; the trained policy is
saved without pickle, as tensors (the policy's ``state_dict`` and the normaliser's running
means and variances) that :func:`load_policy` reads with ``torch.load(weights_only=True)``
into a freshly built policy, through :func:`octolib.core.cache.entry` (with a sidecar).

Rewards per control step (dt = 0.02 s): R1 = alpha Vel_x - beta E (eq. 2) and
R2 = alpha f(Vel_x; mu, sigma) - beta E (eq. 3), with E = sum_j |tau_j omega_j| dt the
actuator energy of the step (J) and f a normal density. Fig. 3's margin point
(0.003 m/s, 0.1) is read as f(mu + 0.003) = 0.1, which gives sigma = :data:`SIGMA_R2`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pandas as pd
from scipy.optimize import brentq

from octolib.core import cache, sweep
from octolib.snake import twin as snake


def _sigma_from_margin(dv: float = 0.003, value: float = 0.1) -> float:
    """The narrow sigma with N(mu + dv; mu, sigma) = value (normal density)."""

    def f(s):
        return np.exp(-(dv**2) / (2 * s**2)) / (s * np.sqrt(2 * np.pi)) - value

    peak_sigma = dv  # density at mu + dv is largest near sigma = dv
    return float(brentq(f, dv / 20, peak_sigma))


SIGMA_R2 = _sigma_from_margin()


@dataclass(frozen=True)
class RewardConfig:
    """``kind`` "R1" or "R2"; ``alpha`` per m/s (R1) or per density unit (R2); ``beta`` per
    J; ``mu_m_s`` target speed of R2; ``sigma_m_s`` its width."""

    kind: str = "R1"
    alpha: float = 100.0
    beta: float = 1.0e5
    mu_m_s: float = 0.024
    sigma_m_s: float = SIGMA_R2

    def speed_term(self, vel_x: float) -> float:
        if self.kind == "R1":
            return self.alpha * vel_x
        if self.kind == "R2":
            z = (vel_x - self.mu_m_s) / self.sigma_m_s
            return self.alpha * np.exp(-0.5 * z * z) / (self.sigma_m_s * np.sqrt(2 * np.pi))
        raise ValueError(f"reward kind must be 'R1' or 'R2', not {self.kind!r}")


def default_reward(kind: str) -> RewardConfig:
    """R1 with alpha 100 /(m/s), beta 1e5 /J; R2 with alpha set so that its peak is 2.4,
    R1's value at 0.024 m/s."""
    if kind == "R1":
        return RewardConfig("R1")
    peak = 1.0 / (SIGMA_R2 * np.sqrt(2 * np.pi))
    return RewardConfig("R2", alpha=2.4 / peak)


MAX_SPEED_M_S = 1.0  # segment speeds above this end an episode as unstable (as in the grid)
NET_ARCH = {"pi": [256, 256], "vf": [256, 256]}


class SnakeSwimEnv(gym.Env):
    """One snake robot swimming from rest for ``episode_steps`` 50 Hz control steps.

    ``robot`` "soft" or "rigid"; ``reward`` "R1", "R2" or a :class:`RewardConfig`;
    ``target_speed_m_s`` R2's target mu (ignored by R1); ``render_mode`` None or "rgb_array".
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": int(round(1 / snake.CONTROL_DT_S))}

    def __init__(
        self,
        robot: snake.Kind = "soft",
        reward: "str | RewardConfig" = "R1",
        target_speed_m_s: float = 0.024,
        params: snake.SnakeParams = snake.SnakeParams(),
        episode_steps: int = 1000,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 240,
    ):
        if robot not in ("soft", "rigid"):
            raise ValueError(f"robot must be 'soft' or 'rigid', not {robot!r}")
        if isinstance(reward, str):
            if reward not in ("R1", "R2"):
                raise ValueError(f"reward must be 'R1', 'R2' or a RewardConfig, not {reward!r}")
            reward = replace(default_reward(reward), mu_m_s=float(target_speed_m_s))
        if not (np.isfinite(target_speed_m_s) and target_speed_m_s > 0):
            raise ValueError(
                f"target_speed_m_s must be a positive speed in m/s, not {target_speed_m_s!r}"
            )
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        if episode_steps < 1:
            raise ValueError(f"episode_steps must be >= 1, not {episode_steps}")
        self.kind, self.reward_cfg, self.params = robot, reward, params
        self.episode_steps, self.render_mode = episode_steps, render_mode
        self.model = snake.build_model(robot, params)
        self.data = mujoco.MjData(self.model)
        self.channels = snake.channel_map(self.model)
        self.limit = params.soft_torque_limit if robot == "soft" else params.rigid_torque_limit
        self.action_space = gym.spaces.Box(-1.0, 1.0, (snake.N_SEGMENTS,), np.float32)
        hi = np.r_[np.full(10, MAX_SPEED_M_S), np.full(5, snake.LENGTH_M)].astype(np.float32)
        self.observation_space = gym.spaces.Box(-hi, hi, (15,), np.float32)
        # body ids of each observed segment
        nb = self.model.nbody - 1
        if robot == "soft":
            per = nb // snake.N_SEGMENTS
            self.groups = [
                np.arange(1 + k * per, 1 + (k + 1) * per) for k in range(snake.N_SEGMENTS)
            ]
        else:
            self.groups = [np.array([2 + k]) for k in range(snake.N_SEGMENTS)]
        self.mass = self.model.body_mass
        self._t = 0
        self._prev = None
        self._size = (height, width)
        self._renderer = None

    def _segment_xy(self) -> np.ndarray:
        xp = self.data.xipos
        return np.stack(
            [(xp[g, :2] * self.mass[g, None]).sum(0) / self.mass[g].sum() for g in self.groups]
        )  # (5, 2)

    def _obs(self, xy: np.ndarray) -> np.ndarray:
        vel = (xy - self._prev) / snake.CONTROL_DT_S
        rel_y = xy[:, 1] - xy[:, 1].mean()
        return np.concatenate([vel[:, 0], vel[:, 1], rel_y])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        self._t = 0
        self._prev = self._segment_xy()
        return self._obs(self._prev).astype(np.float32), {}

    def torques_nm(self, action) -> np.ndarray:
        """The 5 channel torques (N m) of an action in [-1, 1] (clipped)."""
        a = np.clip(np.asarray(action, float), -1.0, 1.0)
        return a * self.limit * self.params.torque_scale_nm

    def step(self, action):
        self.data.ctrl[:] = self.torques_nm(action)[self.channels]
        energy_j = 0.0
        dt = self.model.opt.timestep
        for _ in range(self.params.substeps):
            mujoco.mj_step(self.model, self.data)
            energy_j += (
                float(np.abs(self.data.actuator_force * self.data.actuator_velocity).sum()) * dt
            )
        self._t += 1
        com_vel = self.data.sensordata[:2]
        vel_x = float(com_vel[0])
        xy = self._segment_xy()
        obs = self._obs(xy)
        self._prev = xy
        bad = (
            not np.all(np.isfinite(self.data.qpos))
            or not np.all(np.isfinite(obs))
            or self.data.time < self._t * snake.CONTROL_DT_S - 1e-9
            or bool(np.any(np.abs(obs[:10]) > MAX_SPEED_M_S))
        )
        reward = self.reward_cfg.speed_term(vel_x) - self.reward_cfg.beta * energy_j
        info = {
            "power_w": energy_j / snake.CONTROL_DT_S,
            "com_speed_m_s": float(np.hypot(*com_vel)),
            "vel_x_m_s": vel_x,
            "unstable": bad,
        }
        if bad:
            obs = np.zeros(15)
            reward = -10.0
        obs = np.clip(obs, self.observation_space.low, self.observation_space.high)
        return obs.astype(np.float32), float(reward), bool(bad), self._t >= self.episode_steps, info

    def render(self):
        """Top view (height, width, 3) uint8 centred on the robot, or None without a render mode."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, *self._size)
            self._cam = mujoco.MjvCamera()
            self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
            self._cam.elevation, self._cam.azimuth, self._cam.distance = -90.0, 90.0, 0.35
        self._cam.lookat[:] = self.data.xpos[1:].mean(axis=0)
        self._renderer.update_scene(self.data, camera=self._cam)
        return self._renderer.render().copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def make_env(kind: snake.Kind, reward: RewardConfig, params: snake.SnakeParams, episode_steps: int):
    def _f():
        from stable_baselines3.common.monitor import Monitor

        return Monitor(SnakeSwimEnv(kind, reward, params=params, episode_steps=episode_steps))

    return _f


def test_policy(policy, kind: snake.Kind, params: snake.SnakeParams, n_steps: int) -> dict:
    """Run a policy (``policy(obs) -> action`` in [-1, 1]) for ``n_steps`` control steps
    from rest; eq. 5 speed and eq. 6 power (W) as in the grid, plus the CoM speed's CV."""
    env = SnakeSwimEnv(kind, RewardConfig(), params=params, episode_steps=n_steps)
    obs, _ = env.reset(seed=0)
    speeds, powers, unstable = [], [], False
    for _ in range(n_steps):
        obs, _, term, trunc, info = env.step(policy(obs))
        speeds.append(info["com_speed_m_s"])
        powers.append(info["power_w"])
        unstable |= info["unstable"]
        if term or trunc:
            break
    s = np.array(speeds)
    return {
        "speed_m_s": float(s.mean()),
        "power_w": float(np.mean(powers)),
        "speed_cv": float(s.std() / s.mean()) if s.mean() > 0 else float("nan"),
        "unstable": bool(unstable),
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


def build_policy(kind: snake.Kind, params: snake.SnakeParams = snake.SnakeParams()):
    """A fresh, untrained SB3 actor-critic policy with the training's spaces and networks."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    env = SnakeSwimEnv(kind, "R1", params=params, episode_steps=1)
    return ActorCriticPolicy(
        env.observation_space, env.action_space, lambda _: 0.0, net_arch=NET_ARCH
    )


def load_policy(path: Path, kind: snake.Kind, params: snake.SnakeParams = snake.SnakeParams()):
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


def train(
    kind: snake.Kind,
    reward: RewardConfig,
    params: snake.SnakeParams,
    timesteps: int,
    episode_steps: int,
    seed: int,
    n_envs: int = 2,
    test_steps: int = 1000,
    model_path: Path | None = None,
) -> pd.DataFrame:
    """Train PPO (policy and value nets 2 x 256, ``VecNormalize`` on observations and
    rewards) on ``n_envs`` environments stepped in this process (parallelism comes from
    running several trainings at once, one per core, see :func:`ppo_results`) and test the
    deterministic policy, untrained and trained. Returns rows ``what`` = "curve" (episode,
    timestep, episode reward), "untrained" and "test" (test metrics; "test" also
    ``env_steps_per_s`` of the training). ``model_path``: where :func:`policy_tensors` go."""
    import time

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    fns = [make_env(kind, reward, params, episode_steps) for _ in range(n_envs)]
    venv = VecNormalize(DummyVecEnv(fns), norm_obs=True, norm_reward=True, gamma=0.99)
    n_steps = max(64, min(1024, timesteps // n_envs))
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=n_steps,
        batch_size=min(256, n_steps * n_envs),
        seed=seed,
        verbose=0,
        device="cpu",
        policy_kwargs={"net_arch": NET_ARCH},
    )

    def act(o):
        return model.predict(venv.normalize_obs(o), deterministic=True)[0]

    untrained = test_policy(act, kind, params, test_steps)
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    wall = time.perf_counter() - t0
    mon = venv.venv
    # each environment's episodes end at its own step count; with n_envs stepped in lockstep
    # the training has taken n_envs times as many steps by then; sort the episodes by that
    ends = [
        (int(t) * n_envs, float(r))
        for rs, ls in zip(
            mon.get_attr("episode_returns"), mon.get_attr("episode_lengths"), strict=False
        )
        for t, r in zip(np.cumsum(ls), rs, strict=False)
    ]
    ends.sort()
    ep_t, ep_rewards = [t for t, _ in ends], [r for _, r in ends]
    venv.training = False
    if model_path is not None:
        torch.save(policy_tensors(model, venv), model_path)
    rows = [
        {"what": "curve", "episode": i, "timestep": int(t), "episode_reward": float(r)}
        for i, (t, r) in enumerate(zip(ep_t, ep_rewards, strict=False))
    ]
    rows.append({"what": "untrained", **untrained})
    test = test_policy(act, kind, params, test_steps)
    rows.append({"what": "test", **test, "env_steps_per_s": model.num_timesteps / wall})
    venv.close()
    out = pd.DataFrame(rows)
    out["robot"], out["reward"], out["seed"] = kind, reward.kind, seed
    return out


def _ppo_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> sweep.Part:
    """One PPO training (items: a single (robot, reward kind, seed)); the model comes back
    as a file for ``data/`` so that it lands on the driver's disk, not a worker's."""
    import hashlib
    import tempfile

    params, timesteps, episode_steps, test_steps = shared
    ((kind, rk, s),) = chunk.items
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.pt"
        df = train(
            kind,
            default_reward(rk),
            params,
            timesteps,
            episode_steps,
            s,
            test_steps=test_steps,
            model_path=path,
        )
        model = path.read_bytes()
    # the table (checked by its own sidecar) names the policy it came with, so that only
    # these bytes are ever committed as this training's policy (_commit_models)
    df["model_sha256"] = hashlib.sha256(model).hexdigest()
    return sweep.Part(df, {f"{model_file_stem(chunk.items[0], shared)}.incoming": model})


def model_config(run: tuple, shared: tuple) -> dict:
    """The cache configuration of one training (robot, reward kind, seed) and its sizes."""
    params, timesteps, episode_steps, test_steps = shared
    kind, rk, s = run
    return {
        "kind": kind,
        "reward": asdict(default_reward(rk)),
        "params": params.as_dict(),
        "timesteps": timesteps,
        "episode_steps": episode_steps,
        "test_steps": test_steps,
        "seed": s,
        "format": "policy-tensors-v1",
    }


def model_entry(run: tuple, shared: tuple):
    """The :func:`octolib.core.cache.entry` (``snake_ppo_model-<key>.pt`` plus sidecar) of one
    training's policy tensors."""
    return cache.entry("snake_ppo_model", model_config(run, shared), "pt", system="snake")


def model_file_stem(run: tuple, shared: tuple) -> str:
    """Name stem under which a worker returns one training's policy tensors (the driver then
    commits them to :func:`model_entry`)."""
    return f"snake_ppo_incoming-{cache.config_hash(model_config(run, shared))}"


def _commit_models(runs: list[tuple], shared: tuple, results: pd.DataFrame) -> None:
    """Move the policies the workers returned into their cache entries (with sidecars). An
    ``.incoming`` file is committed only when its sha256 is the one its training's rows
    record (``model_sha256``) and the entry is not already whole; any other is reported in
    one line and removed, never used."""
    import hashlib

    from octolib.core import paths

    for run in runs:
        raw = paths.data_dir() / f"{model_file_stem(run, shared)}.incoming"
        e = model_entry(run, shared)
        with e.lock():
            if cache.odd_file(raw) is not None:
                odd = cache.odd_file(raw)
                cache.report_damage(raw.name, f"is {odd}", f"moved to {cache.move_aside(raw)}")
                continue
            if not raw.exists():
                continue
            mine = results[
                (results.robot == run[0]) & (results.reward == run[1]) & (results.seed == run[2])
            ]
            want = set(mine["model_sha256"]) if "model_sha256" in mine else set()
            data = raw.read_bytes()
            if hashlib.sha256(data).hexdigest() not in want:
                cache.report_damage(
                    raw.name,
                    "not the policy this training returned (its sha256 is not the one its "
                    "rows record)",
                    "removed, not used",
                )
            elif not e.exists():
                e.commit(
                    lambda p, d=data: p.write_bytes(d),
                    extra={"robot": run[0], "reward": run[1], "seed": run[2]},
                )
            raw.unlink(missing_ok=True)


def saved_policy(run: tuple, sizes, params: snake.SnakeParams = snake.SnakeParams()):
    """The trained policy of ``run`` (robot, reward kind, seed) at ``sizes`` from its cache
    entry (:func:`load_policy`), or None if it is not there."""
    shared = (params, sizes.ppo_timesteps, sizes.ppo_episode_steps, sizes.control_steps)
    e = model_entry(run, shared)
    return load_policy(e.path, run[0], params) if e.exists() else None


def ppo_results(
    sizes,
    params: snake.SnakeParams = snake.SnakeParams(),
    seed: int = 0,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """PPO for both robots, both rewards and ``sizes.ppo_seeds`` seeds (from ``seed``): one
    training a chunk of an :mod:`octolib.core.sweep` on ``executor``, cached in ``data/`` (the
    trained policies as tensors in :func:`model_entry`, read back by :func:`saved_policy`)."""
    runs = [
        (kind, rk, s)
        for kind in ("soft", "rigid")
        for rk in ("R1", "R2")
        for s in range(seed, seed + sizes.ppo_seeds)
    ]
    shared = (params, sizes.ppo_timesteps, sizes.ppo_episode_steps, sizes.control_steps)
    config = {
        "runs": runs,
        "rewards": {rk: asdict(default_reward(rk)) for rk in ("R1", "R2")},
        "params": params.as_dict(),
        "timesteps": sizes.ppo_timesteps,
        "episode_steps": sizes.ppo_episode_steps,
        "test_steps": sizes.control_steps,
        "format": "policy-tensors-v1",
    }
    sw = sweep.Sweep(
        "snake_ppo",
        config,
        sweep.chunked(runs, 1, seed),
        _ppo_chunk,
        shared,
        desc=f"PPO trainings ({len(runs)})",
    )
    out = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    _commit_models(runs, shared, out)
    return out.drop(columns="model_sha256")
