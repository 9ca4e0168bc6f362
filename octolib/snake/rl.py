"""PPO (stable-baselines3) on the soft and rigid snake swimmers: environment, rewards,
training and test runs (Li et al. 2023, section 3.2, eqs. 2-4, Figs 3, 5, 6).

Observation (eq. 4, 15 values): x and y velocities of the five segments' centres (finite
differences over one control step, m/s) and their y positions relative to the mean of the
five (m). The paper's eq. 4 names the last five ``Pos_x`` while its text says displacements
on the y axis; we follow the text. Segments: the soft robot's 5 actuated segments; for the
rigid robot, links 1-5 (each the child of one motorised joint).

Action: 5 torques in paper units within the actuator range (+-1 soft, +-12 rigid), scaled
by ``SnakeParams.torque_scale_nm`` and applied at 50 Hz like the gait equation.

Rewards per control step (dt = 0.02 s): R1 = alpha Vel_x - beta E (eq. 2) and
R2 = alpha f(Vel_x; mu, sigma) - beta E (eq. 3), with E = sum_j |tau_j omega_j| dt the
actuator energy of the step (J) and f a normal density. Fig. 3's margin point
(0.003 m/s, 0.1) is read as f(mu + 0.003) = 0.1, which gives sigma = :data:`SIGMA_R2`.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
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
    f = lambda s: np.exp(-dv ** 2 / (2 * s ** 2)) / (s * np.sqrt(2 * np.pi)) - value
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


class SnakeSwimEnv(gym.Env):
    """One snake robot swimming from rest for ``episode_steps`` 50 Hz control steps."""

    metadata = {"render_modes": []}

    def __init__(self, kind: snake.Kind = "soft", reward: RewardConfig = RewardConfig(),
                 params: snake.SnakeParams = snake.SnakeParams(), episode_steps: int = 1000):
        self.kind, self.reward_cfg, self.params = kind, reward, params
        self.episode_steps = episode_steps
        self.model = snake.build_model(kind, params)
        self.data = mujoco.MjData(self.model)
        self.channels = snake.channel_map(self.model)
        self.limit = params.soft_torque_limit if kind == "soft" else params.rigid_torque_limit
        self.action_space = gym.spaces.Box(-self.limit, self.limit, (snake.N_SEGMENTS,), np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (15,), np.float64)
        # body ids of each observed segment
        nb = self.model.nbody - 1
        if kind == "soft":
            per = nb // snake.N_SEGMENTS
            self.groups = [np.arange(1 + k * per, 1 + (k + 1) * per) for k in range(snake.N_SEGMENTS)]
        else:
            self.groups = [np.array([2 + k]) for k in range(snake.N_SEGMENTS)]
        self.mass = self.model.body_mass
        self._t = 0
        self._prev = None

    def _segment_xy(self) -> np.ndarray:
        xp = self.data.xipos
        return np.stack([(xp[g, :2] * self.mass[g, None]).sum(0) / self.mass[g].sum()
                         for g in self.groups])  # (5, 2)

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
        return self._obs(self._prev), {}

    def step(self, action):
        a = np.clip(np.asarray(action, float), -self.limit, self.limit)
        self.data.ctrl[:] = a[self.channels] * self.params.torque_scale_nm
        energy_j = 0.0
        dt = self.model.opt.timestep
        for _ in range(self.params.substeps):
            mujoco.mj_step(self.model, self.data)
            energy_j += float(np.abs(self.data.actuator_force * self.data.actuator_velocity).sum()) * dt
        self._t += 1
        bad = not np.all(np.isfinite(self.data.qpos)) or self.data.time < self._t * snake.CONTROL_DT_S - 1e-9
        com_vel = self.data.sensordata[:2]
        vel_x = float(com_vel[0])
        xy = self._segment_xy()
        obs = self._obs(xy)
        self._prev = xy
        reward = self.reward_cfg.speed_term(vel_x) - self.reward_cfg.beta * energy_j
        info = {"power_w": energy_j / snake.CONTROL_DT_S, "com_speed_m_s": float(np.hypot(*com_vel)),
                "vel_x_m_s": vel_x, "unstable": bad}
        if bad:
            obs = np.zeros(15)
            reward = -10.0
        return obs, float(reward), bool(bad), self._t >= self.episode_steps, info


def make_env(kind: snake.Kind, reward: RewardConfig, params: snake.SnakeParams,
             episode_steps: int):
    def _f():
        from stable_baselines3.common.monitor import Monitor
        return Monitor(SnakeSwimEnv(kind, reward, params, episode_steps))
    return _f


def test_policy(policy, kind: snake.Kind, params: snake.SnakeParams, n_steps: int) -> dict:
    """Run a policy (``policy(obs) -> action``) for ``n_steps`` control steps from rest;
    eq. 5 speed and eq. 6 power (W) as in the grid, plus the CoM speed's CV."""
    env = SnakeSwimEnv(kind, RewardConfig(), params, n_steps)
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
    return {"speed_m_s": float(s.mean()), "power_w": float(np.mean(powers)),
            "speed_cv": float(s.std() / s.mean()) if s.mean() > 0 else float("nan"),
            "unstable": bool(unstable)}


def train(kind: snake.Kind, reward: RewardConfig, params: snake.SnakeParams, timesteps: int,
          episode_steps: int, seed: int, n_envs: int = 2, test_steps: int = 1000,
          model_path: Path | None = None) -> pd.DataFrame:
    """Train PPO (policy and value nets 2 x 256) on ``n_envs`` environments stepped in this
    process (parallelism comes from running several trainings at once, see
    :func:`ppo_results`) and test the deterministic policy. Returns rows ``what`` = "curve"
    (episode, timestep, episode reward) and one row ``what`` = "test" with the test metrics."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch.set_num_threads(1)
    fns = [make_env(kind, reward, params, episode_steps) for _ in range(n_envs)]
    venv = DummyVecEnv(fns)
    n_steps = max(64, min(1024, timesteps // n_envs))
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=min(256, n_steps * n_envs),
                seed=seed, verbose=0, device="cpu",
                policy_kwargs={"net_arch": {"pi": [256, 256], "vf": [256, 256]}})
    model.learn(total_timesteps=timesteps)
    ep_rewards = [r for e in venv.get_attr("episode_returns") for r in e]
    ep_t = np.cumsum([l for e in venv.get_attr("episode_lengths") for l in e])
    venv.close()
    if model_path is not None:
        model.save(model_path)
    rows = [{"what": "curve", "episode": i, "timestep": int(t), "episode_reward": float(r)}
            for i, (t, r) in enumerate(zip(ep_t, ep_rewards))]
    test = test_policy(lambda o: model.predict(o, deterministic=True)[0], kind, params, test_steps)
    rows.append({"what": "test", **test})
    out = pd.DataFrame(rows)
    out["robot"], out["reward"], out["seed"] = kind, reward.kind, seed
    return out


def _ppo_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> sweep.Part:
    """One PPO training (items: a single (robot, reward kind, seed)); the model comes back
    as a file for ``data/`` so that it lands on the driver's disk, not a worker's."""
    import tempfile

    params, timesteps, episode_steps, test_steps = shared
    (kind, rk, s), = chunk.items
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.zip"
        df = train(kind, default_reward(rk), params, timesteps, episode_steps, s,
                   test_steps=test_steps, model_path=path)
        model = path.read_bytes()
    return sweep.Part(df, {f"{model_file_stem(chunk.items[0], shared)}.zip": model})


def model_file_stem(run: tuple, shared: tuple) -> str:
    """``snake_ppo_model-<hash>`` of one training (robot, reward kind, seed) and its sizes."""
    params, timesteps, episode_steps, test_steps = shared
    kind, rk, s = run
    cfg = {"kind": kind, "reward": asdict(default_reward(rk)), "params": params.as_dict(),
           "timesteps": timesteps, "episode_steps": episode_steps, "test_steps": test_steps,
           "seed": s}
    return f"snake_ppo_model-{cache.config_hash(cfg)}"


def ppo_results(sizes, params: snake.SnakeParams = snake.SnakeParams(), seed: int = 0,
                executor: sweep.Executor | None = None, progress: bool = True) -> pd.DataFrame:
    """PPO for both robots, both rewards and ``sizes.ppo_seeds`` seeds (from ``seed``): one
    training a chunk of an :mod:`octolib.core.sweep` on ``executor``, cached in ``data/`` (the
    trained models are saved beside the table as ``snake_ppo_model-<hash>.zip``, see
    :func:`model_file_stem`)."""
    runs = [(kind, rk, s) for kind in ("soft", "rigid") for rk in ("R1", "R2")
            for s in range(seed, seed + sizes.ppo_seeds)]
    shared = (params, sizes.ppo_timesteps, sizes.ppo_episode_steps, sizes.control_steps)
    config = {"runs": runs, "rewards": {rk: asdict(default_reward(rk)) for rk in ("R1", "R2")},
              "params": params.as_dict(), "timesteps": sizes.ppo_timesteps,
              "episode_steps": sizes.ppo_episode_steps, "test_steps": sizes.control_steps}
    sw = sweep.Sweep("snake_ppo", config, sweep.chunked(runs, 1, seed), _ppo_chunk, shared,
                     desc=f"PPO trainings ({len(runs)})")
    return sweep.run(sw, executor, progress=progress).drop(columns="chunk")
