"""The snake swimming task of Li et al. 2023 (section 3.2, eqs. 2-4, Fig. 3) as a Gymnasium
environment, its rewards, and test rollouts of a policy with the grid's metrics.

Training lives in :mod:`octolib.snake.ppo_train`, the paper-budget run on record in
:mod:`octolib.snake.ppo_record`. This module only needs the twin's public API
(:func:`~octolib.snake.twin.build_model`, :func:`~octolib.snake.twin.channel_map`,
:data:`~octolib.snake.twin.CONTROL_DT_S`, ...), so it runs unchanged on a rebuilt twin.

Rewards (paper eqs. 2-3, per 50 Hz control step, Delta t = 0.02 s):

* R1 = alpha Vel_x - beta E,  R2 = alpha g(Vel_x; mu, sigma) - beta E,
  E = sum_j |tau_j omega_j| Delta t (J, every actuated hinge, as the grid's eq. 6).
* The paper's f in R2 is a normal density, so alpha there also absorbs 1 / (sigma sqrt(2 pi)).
  We write g = exp(-(Vel_x - mu)^2 / (2 sigma^2)), the density scaled to peak 1 (the paper's
  alpha is ours times sigma sqrt(2 pi), :meth:`RewardConfig.alpha_paper`).
* Fig. 3's "margin point (0.003, 0.1)" is read as the tolerance margin of dm_control's
  Gaussian reward (value 0.1 at 0.003 m/s from the target, the library's default value at the
  margin): g(mu +- 0.003) = 0.1, so sigma = 0.003 / sqrt(2 ln 10) = :data:`SIGMA_R2`
  (1.40 mm/s). The earlier reading, a density equal to 0.1 there, gives 0.72 mm/s; both give
  0.1 at mu + 0.003 when alpha = 1 and differ only in the width.
* alpha, beta: the paper's text says it "obtained two groups of training results" by
  adjusting alpha and beta, while Fig. 5's caption speaks of "seven groups of parameters";
  it lists the values of neither (nor says what the other five groups vary), so they cannot
  be rebuilt. We run one group, per reward, for both robots. Our stated choice: the speed term
  is 1 at the reference speed :data:`V_REF_M_S` (0.024 m/s, the headline speed; R1 alpha =
  1 / V_REF, R2 alpha = 1 at its peak), and the energy term is half of it at the grid's
  cheapest power there, :data:`P_REF_W` (16.4 uW, the geometric mean of the soft (12.4 uW) and
  rigid (21.5 uW) lower contours of the full Table 1 grid on record at 0.024 m/s, twin
  0f5e28e49fee; tests/test_snake_rl.py checks it against a current record), so
  beta = 0.5 / (P_REF dt) = 1.52e6 per J, the same for both robots and both rewards. A gait
  on the grid's contour at 0.024 m/s earns +0.5 per step. With contour power growing about
  as V^2.4, R1's optimum on the contour lies near 0.9 x 0.024 m/s.
* Instability (NaN, a MuJoCo reset, a segment faster than :data:`MAX_SPEED_M_S`) ends the
  episode (``terminated``) with reward :data:`UNSTABLE_REWARD` and a zero observation; a
  MuJoCo bad-state warning (which resets the simulation) counts as instability.

Version history: v0 (commits up to 4d5f35b) had alpha 100 /(m/s), beta 1e5 /J and a density
of sigma 0.72 mm/s peaking at 2.4, no reset noise, no reward terms in ``info``; it stays
registered for old scripts (:func:`make_v0`, the same rewards and start). v1 (this module's
default) has the rewards above, seeded initial states, the reward terms in ``info``; both
refuse non-finite or wrong-shape actions. v2 (the default since the twin's tenth round) samples
E as the grid's headline eq. 6 does, once per control step; v1 (``energy="step"``) averages
|tau omega| over the physics steps; ``info`` carries both powers (``power_w``,
``power_step_w``) in either.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import gymnasium as gym
import mujoco
import numpy as np

from octolib.snake import twin

ENV_ID = "octolib/SnakeSwim-v2"
#: what E in the rewards integrates: "control" (v2), eq. 6 once per control step with the
#: joint velocity at the interval's end, as the grid's ``power_w``; "step" (v1), |tau omega|
#: averaged over every physics step (the grid's ``power_step_w``, ours)
ENERGY_SAMPLINGS = ("control", "step")
#: The default episode length in 50 Hz control steps (the paper's 1000-step, 20 s tests).
MAX_EPISODE_STEPS = 1000
V_REF_M_S = 0.024  # reference (and R2's default target) speed, the paper's headline speed
P_REF_W = 1.64e-5  # grid contour power at V_REF (geometric mean of soft and rigid), see above
ENERGY_SHARE_AT_REF = 0.5  # energy term / speed term at V_REF on the contour
MARGIN_M_S, VALUE_AT_MARGIN = 0.003, 0.1  # Fig. 3's margin point
SIGMA_R2 = MARGIN_M_S / float(np.sqrt(-2.0 * np.log(VALUE_AT_MARGIN)))
MAX_SPEED_M_S = 1.0  # segment speeds above this end an episode as unstable (as in the grid)
UNSTABLE_REWARD = -100.0
REWARD_INFO_KEYS = ("speed_term", "energy_term", "target_error_m_s")
_BAD_STATE_WARNINGS = [
    int(getattr(mujoco.mjtWarning, n))
    for n in ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")
]


def _beta() -> float:
    return ENERGY_SHARE_AT_REF / (P_REF_W * twin.CONTROL_DT_S)


@dataclass(frozen=True)
class RewardConfig:
    """One reward of eqs. 2-3. ``kind`` "R1" or "R2"; ``alpha`` per m/s (R1) or at R2's peak;
    ``beta`` per J of actuator energy in a control step; ``mu_m_s`` R2's target speed (R1 uses
    it only for ``info["target_error_m_s"]``); ``sigma_m_s`` R2's width."""

    kind: str = "R2"
    alpha: float = 1.0
    beta: float = _beta()
    mu_m_s: float = V_REF_M_S
    sigma_m_s: float = SIGMA_R2

    def __post_init__(self) -> None:
        if self.kind not in ("R1", "R2"):
            raise ValueError(f"reward kind must be 'R1' or 'R2', not {self.kind!r}")
        for name in ("alpha", "beta", "mu_m_s", "sigma_m_s"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0 and (v > 0 or name == "beta")):
                raise ValueError(f"RewardConfig.{name} must be a positive finite number, not {v!r}")

    def speed_term(self, vel_x: float) -> float:
        if self.kind == "R1":
            return self.alpha * vel_x
        z = (vel_x - self.mu_m_s) / self.sigma_m_s
        return float(self.alpha * np.exp(-0.5 * z * z))

    def energy_term(self, energy_j: float) -> float:
        return self.beta * energy_j

    def alpha_paper(self) -> float:
        """alpha in the paper's notation (R2's f is a normal density)."""
        return self.alpha * (self.sigma_m_s * np.sqrt(2 * np.pi) if self.kind == "R2" else 1.0)

    def as_dict(self) -> dict:
        return asdict(self)


def default_reward(kind: str, target_speed_m_s: float = V_REF_M_S) -> RewardConfig:
    """The stated alpha, beta of the module docstring: speed term 1 at :data:`V_REF_M_S` (R1)
    or at the target (R2), energy term :data:`ENERGY_SHARE_AT_REF` of that at :data:`P_REF_W`."""
    if kind == "R1":
        return RewardConfig("R1", alpha=1.0 / V_REF_M_S, mu_m_s=float(target_speed_m_s))
    if kind == "R2":
        return RewardConfig("R2", alpha=1.0, mu_m_s=float(target_speed_m_s))
    raise ValueError(f"reward must be 'R1', 'R2' or a RewardConfig, not {kind!r}")


def route_mujoco_log() -> str:
    """Send MuJoCo's warning log (``MUJOCO_LOG.TXT``, by default written into the current
    folder) to ``build/MUJOCO_LOG.TXT`` of the project (:func:`octolib.core.paths.build_dir`),
    through ``mujoco.MjLogConfig``; the warnings still print to the console. Process-wide;
    returns the log's path."""
    from octolib.core import paths

    path = str(paths.build_dir() / "MUJOCO_LOG.TXT")
    cfg = mujoco.MjLogConfig.get()
    if cfg.logfile != path:
        cfg.logfile = path
        cfg.set()
    return path


class SnakeSwimEnv(gym.Env):
    """One snake robot (Li et al. 2023) swimming in the horizontal plane for
    ``episode_steps`` 50 Hz control steps (``octolib/SnakeSwim-v2``).

    ## Action space
    ``Box(-1, 1, (5,), float32)``: one torque command per actuation channel (soft: a segment's
    12 hinge motors; rigid: one joint), scaled to the actuator limit (+-1 soft, +-12 rigid paper
    units, times ``SnakeParams.torque_scale_nm`` N m) and held for the control step. Finite
    actions outside [-1, 1] are clipped; NaN/inf or a shape other than (5,) raise ValueError.

    ## Observation space
    ``Box((15,), float32)``, eq. 4: x velocities (0-4) and y velocities (5-9) of the five
    segments' mass centres (m/s, finite differences over one control step, bounded by
    +-:data:`MAX_SPEED_M_S`), then their y positions relative to the mean of the five (10-14,
    m, bounded by the body length). Eq. 4 names these ``Pos_x`` while the paper's text says
    y displacements; we follow the text. Segments: the soft robot's 5 actuated segments; the
    rigid robot's links 1-5 (each the child of one motorised joint).

    ## Rewards
    ``reward = speed_term - energy_term`` (module docstring): R1's speed term
    ``alpha Vel_x``, R2's ``alpha exp(-(Vel_x - mu)^2 / (2 sigma^2))``, the energy term
    ``beta sum_j |tau_j omega_j| dt``. ``info`` carries both terms and ``target_error_m_s``
    (Vel_x - mu).

    ## Starting state
    The straight robot at rest, each hinge angle drawn uniformly within +-``reset_noise_scale``
    of its range (soft passive hinges: of the active range) from the generator that
    ``reset(seed=...)`` seeds; ``reset_noise_scale=0`` gives the grid's start from rest.

    ## Episode end
    Terminated when unstable (NaN, a MuJoCo reset, a segment faster than 1 m/s; reward
    :data:`UNSTABLE_REWARD`, zero observation); truncated after ``episode_steps`` steps (the
    registered id also sets ``max_episode_steps`` to :data:`MAX_EPISODE_STEPS`).

    ## Arguments
    ``robot`` "soft" or "rigid"; ``reward`` "R1", "R2" or a :class:`RewardConfig`;
    ``target_speed_m_s`` R2's mu (default 0.024 m/s); ``params`` the twin's
    :class:`~octolib.snake.twin.SnakeParams`; ``episode_steps`` (default 1000);
    ``reset_noise_scale`` (default 0.1); ``render_mode`` None, "rgb_array" or "depth_array"
    (a top view through ``mujoco.Renderer``; no "human" mode: the workbook runs headless);
    ``width``, ``height`` of the frame.

    ## Version history
    v1: rewards with the stated scales (speed and energy terms of the same order at 0.024 m/s),
    reward terms in ``info``, seeded initial state, checked actions, "depth_array".
    v0: alpha 100 /(m/s), beta 1e5 /J, R2 a density of sigma 0.72 mm/s, always from rest.
    """

    metadata = {
        "render_modes": ["rgb_array", "depth_array"],
        "render_fps": int(round(1 / twin.CONTROL_DT_S)),
    }

    def __init__(
        self,
        robot: twin.Kind = "soft",
        reward: "str | RewardConfig" = "R1",
        target_speed_m_s: float = V_REF_M_S,
        params: twin.SnakeParams = twin.SnakeParams(),
        episode_steps: int = MAX_EPISODE_STEPS,
        reset_noise_scale: float = 0.1,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 240,
        energy: str = "control",
    ):
        if robot not in ("soft", "rigid"):
            raise ValueError(f"robot must be 'soft' or 'rigid', not {robot!r}")
        if not (np.isfinite(target_speed_m_s) and target_speed_m_s > 0):
            raise ValueError(
                f"target_speed_m_s must be a positive speed in m/s, not {target_speed_m_s!r}"
            )
        if isinstance(reward, str):
            reward = default_reward(reward, float(target_speed_m_s))
        elif not isinstance(reward, RewardConfig):
            raise ValueError(f"reward must be 'R1', 'R2' or a RewardConfig, not {reward!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None, 'rgb_array' or 'depth_array', not {render_mode!r}"
            )
        if energy not in ENERGY_SAMPLINGS:
            raise ValueError(f"energy must be one of {ENERGY_SAMPLINGS}, not {energy!r}")
        if int(episode_steps) != episode_steps or episode_steps < 1:
            raise ValueError(f"episode_steps must be an integer >= 1, not {episode_steps!r}")
        if not (np.isfinite(reset_noise_scale) and 0 <= reset_noise_scale <= 1):
            raise ValueError(f"reset_noise_scale must be in [0, 1], not {reset_noise_scale!r}")
        route_mujoco_log()
        self.kind, self.reward_cfg, self.params = robot, reward, params
        self.episode_steps, self.render_mode = int(episode_steps), render_mode
        self.reset_noise_scale = float(reset_noise_scale)
        self.energy = energy
        self.model = twin.build_model(robot, params)
        self.data = mujoco.MjData(self.model)
        self.channels = twin.channel_map(self.model)
        self._act_dofs = self.model.jnt_dofadr[self.model.actuator_trnid[:, 0]]
        self.limit = params.soft_torque_limit if robot == "soft" else params.rigid_torque_limit
        self.action_space = gym.spaces.Box(-1.0, 1.0, (twin.N_SEGMENTS,), np.float32)
        hi = np.r_[np.full(10, MAX_SPEED_M_S), np.full(5, twin.LENGTH_M)].astype(np.float32)
        self.observation_space = gym.spaces.Box(-hi, hi, (15,), np.float32)
        ids = twin.body_ids(self.model)  # b0 (head) .. tail, in body order
        if robot == "soft":
            per = len(ids) // twin.N_SEGMENTS
            self.groups = [ids[k * per : (k + 1) * per] for k in range(twin.N_SEGMENTS)]
        else:
            self.groups = [ids[1 + k : 2 + k] for k in range(twin.N_SEGMENTS)]
        self.mass = self.model.body_mass
        self._hinges, self._hinge_span = self._hinge_noise_span()
        self._t = 0
        self._prev = None
        self._size = (height, width)
        self._renderer = None

    def _hinge_noise_span(self) -> tuple[np.ndarray, np.ndarray]:
        """qpos addresses of the body hinges (not the root) and their +- noise half-widths."""
        m = self.model
        hinge = mujoco.mjtJoint.mjJNT_HINGE
        joints = [j for j in range(m.njnt) if m.jnt_type[j] == hinge and m.jnt_bodyid[j] != 1]
        limited = [j for j in joints if m.jnt_limited[j]]
        ref = float(m.jnt_range[limited[0], 1]) if limited else 0.0
        span = [float(m.jnt_range[j, 1]) if m.jnt_limited[j] else ref for j in joints]
        return m.jnt_qposadr[joints], np.asarray(span)

    def _segment_xy(self) -> np.ndarray:
        xp = self.data.xipos
        return np.stack(
            [(xp[g, :2] * self.mass[g, None]).sum(0) / self.mass[g].sum() for g in self.groups]
        )  # (5, 2)

    def _obs(self, xy: np.ndarray) -> np.ndarray:
        vel = (xy - self._prev) / twin.CONTROL_DT_S
        rel_y = xy[:, 1] - xy[:, 1].mean()
        return np.concatenate([vel[:, 0], vel[:, 1], rel_y])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        if self.reset_noise_scale > 0:
            s = self.reset_noise_scale * self._hinge_span
            self.data.qpos[self._hinges] = self.np_random.uniform(-s, s)
        mujoco.mj_forward(self.model, self.data)
        self._t = 0
        self._prev = self._segment_xy()
        obs = np.clip(
            self._obs(self._prev), self.observation_space.low, self.observation_space.high
        )
        return obs.astype(np.float32), self._position_info()

    def _position_info(self) -> dict:
        xy = self.data.subtree_com[1, :2]
        return {"x_position_m": float(xy[0]), "y_position_m": float(xy[1])}

    def check_action(self, action) -> np.ndarray:
        """The action as 5 floats; ValueError naming the value for a wrong shape or NaN/inf."""
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"action must be 5 numbers in [-1, 1], not {action!r}") from e
        if a.shape != (twin.N_SEGMENTS,):
            raise ValueError(
                f"action must have shape ({twin.N_SEGMENTS},) (one torque per channel, in "
                f"[-1, 1]), not shape {a.shape}: {action!r}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (no NaN or inf), not {a.tolist()}")
        return a

    def torques_nm(self, action) -> np.ndarray:
        """The 5 channel torques (N m) of an action in [-1, 1] (clipped)."""
        a = np.clip(self.check_action(action), -1.0, 1.0)
        return a * self.limit * self.params.torque_scale_nm

    def _bad_state_warnings(self) -> int:
        """MuJoCo's count of NaN/inf/huge-state warnings (each one resets the data)."""
        w = self.data.warning
        return sum(int(w[i].number) for i in _BAD_STATE_WARNINGS)

    def step(self, action):
        self.data.ctrl[:] = self.torques_nm(action)[self.channels]
        warned = self._bad_state_warnings()
        step_energy_j = 0.0
        dt = self.model.opt.timestep
        for _ in range(self.params.substeps):
            mujoco.mj_step(self.model, self.data)
            step_energy_j += (
                float(np.abs(self.data.actuator_force * self.data.actuator_velocity).sum()) * dt
            )
        # Eq. 6 as the grid computes it (metrics.block_series' power_w): once per control step,
        # the held torque times the joint velocity at the interval's end, times Delta t
        omega_end = self.data.qvel[self._act_dofs]
        control_energy_j = (
            float(np.abs(self.data.actuator_force * omega_end).sum()) * twin.CONTROL_DT_S
        )
        energy_j = control_energy_j if self.energy == "control" else step_energy_j
        self._t += 1
        com_vel = self.data.sensordata[:2]
        vel_x = float(com_vel[0])
        xy = self._segment_xy()
        obs = self._obs(xy)
        self._prev = xy
        bad = (
            not np.all(np.isfinite(self.data.qpos))
            or not np.all(np.isfinite(obs))
            or not np.isfinite(control_energy_j)
            or not np.isfinite(step_energy_j)
            or self._bad_state_warnings() > warned
            or self.data.time < self._t * twin.CONTROL_DT_S - 1e-9
            or bool(np.any(np.abs(obs[:10]) > MAX_SPEED_M_S))
        )
        cfg = self.reward_cfg
        speed_term, energy_term = cfg.speed_term(vel_x), cfg.energy_term(energy_j)
        info = {
            "speed_term": speed_term,
            "energy_term": energy_term,
            "target_error_m_s": vel_x - cfg.mu_m_s,
            # the same two terms under Gymnasium Swimmer-v5's key names (its cost negated)
            "reward_forward": speed_term,
            "reward_ctrl": -energy_term,
            "energy_j": energy_j,
            "power_w": control_energy_j / twin.CONTROL_DT_S,
            "power_step_w": step_energy_j / twin.CONTROL_DT_S,
            "vel_x_m_s": vel_x,
            "com_speed_m_s": float(np.hypot(*com_vel)),
            "unstable": bad,
            **self._position_info(),
        }
        reward = speed_term - energy_term
        if bad:
            obs = np.zeros(15)
            reward = UNSTABLE_REWARD
        obs = np.clip(obs, self.observation_space.low, self.observation_space.high)
        return obs.astype(np.float32), float(reward), bool(bad), self._t >= self.episode_steps, info

    def render(self):
        """Top view (height, width, 3) uint8 (``rgb_array``) or (height, width) float32 depth
        in m (``depth_array``), centred on the robot; None without a render mode."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, *self._size)
            if self.render_mode == "depth_array":
                self._renderer.enable_depth_rendering()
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


# ---- test rollouts with the grid's metrics ----------------------------------------------
def test_policy(
    policy,
    kind: twin.Kind,
    params: twin.SnakeParams,
    n_steps: int,
    seed: int = 0,
    target_speed_m_s: float = V_REF_M_S,
) -> dict:
    """Run ``policy(obs) -> action`` for ``n_steps`` control steps from rest (no reset noise,
    as the grid's gaits start) and score it like the grid: eq. 5 speed ``speed_m_s``, eq. 6
    power ``power_w`` (mean over the run), plus the mean forward velocity ``vel_x_m_s``, the
    CoM speed's CV, whether it went unstable, and the run's return under each default reward
    (``return_R1``, ``return_R2``, R2 at ``target_speed_m_s``). ``seed`` seeds the env."""
    env = SnakeSwimEnv(kind, "R1", params=params, episode_steps=n_steps, reset_noise_scale=0.0)
    rewards = {rk: default_reward(rk, target_speed_m_s) for rk in ("R1", "R2")}
    obs, _ = env.reset(seed=seed)
    speeds, vx, powers, unstable = [], [], [], False
    ret = dict.fromkeys(rewards, 0.0)
    for _ in range(n_steps):
        obs, _, term, trunc, info = env.step(policy(obs))
        speeds.append(info["com_speed_m_s"])
        vx.append(info["vel_x_m_s"])
        powers.append(info["power_w"])
        unstable |= info["unstable"]
        for rk, cfg in rewards.items():
            ret[rk] += (
                UNSTABLE_REWARD
                if info["unstable"]
                else cfg.speed_term(info["vel_x_m_s"]) - cfg.energy_term(info["energy_j"])
            )
        if term or trunc:
            break
    s = np.array(speeds)
    return {
        "speed_m_s": float(s.mean()),
        "vel_x_m_s": float(np.mean(vx)),
        "power_w": float(np.mean(powers)),
        "speed_cv": float(s.std() / s.mean()) if s.mean() > 0 else float("nan"),
        "unstable": bool(unstable),
        "return_R1": float(ret["R1"]),
        "return_R2": float(ret["R2"]),
    }


def zero_policy(obs) -> np.ndarray:
    """The zero-torque baseline."""
    return np.zeros(twin.N_SEGMENTS, np.float32)


def random_policy(seed: int):
    """A uniform random policy on [-1, 1]^5 with its own seeded generator."""
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(-1.0, 1.0, twin.N_SEGMENTS).astype(np.float32)


def baselines(kind: twin.Kind, params: twin.SnakeParams, n_steps: int, seed: int = 0) -> list:
    """Test rows (``what`` = "zero torque", "random") of the two policy baselines."""
    out = []
    for what, pol in (("zero torque", zero_policy), ("random", random_policy(seed))):
        out.append({"what": what, "robot": kind, **test_policy(pol, kind, params, n_steps)})
    return out


def with_target(cfg: RewardConfig, target_speed_m_s: float) -> RewardConfig:
    return replace(cfg, mu_m_s=float(target_speed_m_s))


# ---- v0, kept for old scripts ------------------------------------------------------------
def _v0_sigma(dv: float = MARGIN_M_S, value: float = VALUE_AT_MARGIN) -> float:
    """v0's reading of Fig. 3: the narrow sigma whose normal density is 0.1 at mu + 0.003."""
    from scipy.optimize import brentq

    def f(s):
        return np.exp(-(dv**2) / (2 * s**2)) / (s * np.sqrt(2 * np.pi)) - value

    return float(brentq(f, dv / 20, dv))


def v0_reward(kind: str, target_speed_m_s: float = V_REF_M_S) -> RewardConfig:
    """v0's rewards: R1 alpha 100 /(m/s), beta 1e5 /J; R2 the density of sigma 0.72 mm/s
    scaled to peak 2.4 (R1's value at 0.024 m/s), same beta."""
    if kind == "R1":
        return RewardConfig("R1", alpha=100.0, beta=1.0e5, mu_m_s=float(target_speed_m_s))
    if kind == "R2":
        return RewardConfig(
            "R2", alpha=2.4, beta=1.0e5, mu_m_s=float(target_speed_m_s), sigma_m_s=_v0_sigma()
        )
    raise ValueError(f"reward must be 'R1', 'R2' or a RewardConfig, not {kind!r}")


def make_v1(**kwargs):
    """``octolib/SnakeSwim-v1``: v2 with E averaged over the physics steps (``energy="step"``)."""
    kwargs.setdefault("energy", "step")
    return SnakeSwimEnv(**kwargs)


def make_v0(reward: "str | RewardConfig" = "R1", target_speed_m_s: float = V_REF_M_S, **kwargs):
    """``octolib/SnakeSwim-v0``: the env with v0's rewards and start from rest (the same task
    as before v1; actions are checked and ``info`` carries the reward terms as in v1)."""
    if isinstance(reward, str):
        reward = v0_reward(reward, target_speed_m_s)
    kwargs.setdefault("reset_noise_scale", 0.0)
    kwargs.setdefault("energy", "step")
    return SnakeSwimEnv(reward=reward, target_speed_m_s=target_speed_m_s, **kwargs)
