"""Eq. 5 (speed) and eq. 6 (power) of Li et al. 2023 from the snakes' rollout output.

The grid's engine (:mod:`octolib.snake.grid`) and the reference ``mj_step`` run
(:func:`octolib.snake.budget.simulate_gait`) record, after every physics step, the
full-physics state and the sensors of :func:`octolib.snake.twin.build_spec`;
:func:`block_series` reduces one block of that output to the time series the metrics need
(CoM velocity, power per control step and per physics step), :func:`concat_series` joins
consecutive blocks and :func:`summarize` gives each gait's V, P and stability flags.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from octolib.snake import twin


@dataclass(frozen=True)
class SensorLayout:
    """Slices of ``sensordata`` (nsensordata,) for one model."""

    com_vel: slice
    force: slice
    velocity: slice


def sensor_layout(model: mujoco.MjModel) -> SensorLayout:
    """Where :func:`octolib.snake.twin.build_spec`'s sensors lie in ``sensordata``: the
    CoM velocity (3, m/s), then one actuator force (nu, N m) and one velocity (nu, rad/s)."""
    nu = model.nu
    return SensorLayout(slice(0, 3), slice(3, 3 + nu), slice(3 + nu, 3 + 2 * nu))


def actuated_qvel_index(model: mujoco.MjModel) -> np.ndarray:
    """For each actuator, the column of its joint's velocity in a full-physics state row
    (time, qpos, qvel, ...). (nu,)"""
    dof = model.jnt_dofadr[model.actuator_trnid[:, 0]]
    return 1 + model.nq + dof


def block_series(
    state: np.ndarray, sensordata: np.ndarray, model: mujoco.MjModel, substeps: int
) -> dict[str, np.ndarray]:
    """Reduce one block of rollout output to the time series the metrics need.

    ``state`` (nbatch, nstep, nstate): full-physics states after each physics step (time
    first, then qpos, qvel); ``sensordata`` (nbatch, nstep, nsensordata). MuJoCo evaluates
    sensors at the start of ``mj_step``, so row k holds actuator force and velocity *before*
    step k integrates, with control k applied. ``nstep`` must be a multiple of ``substeps``.

    Eq. 6 as the paper writes it, P = (1/T) sum_t sum_j |tau_j(t) omega_j(t)| Delta t with
    T = 1,000 time steps of Delta t = 0.02 s, samples once per 50 Hz control step; the torque
    tau_j(t) is the one held over control interval t (zero-order hold), and omega_j(t) is read
    two ways: at the end of the interval, the joint velocity a controller observes at the next
    control instant (``power_w``, the headline), and its mean over the interval, the angle
    swept over Delta t, so that tau omega Delta t is the interval's work exactly
    (``power_mean_w``). Returns, per control step (nbatch, nctrl): ``power_w`` /
    ``power_mean_w``, sum_j |tau_j omega_j| over the actuators (W); ``power_seg_w`` /
    ``power_mean_seg_w``, one actuator per segment, sum_n |sum_{j in n} tau_j omega_j| (equal
    to the per-hinge values for the rigid robot); ``net_power_w``, sum_j tau_j omega_j with
    the interval mean (signed: the motors' net work rate). Per physics step (nbatch, nstep),
    ours: ``power_step_w`` / ``power_step_seg_w``, the same sums at every physics step, and
    ``net_step_w``, signed. Also ``com_vel`` (nbatch, nctrl, 2) m/s at the control instants,
    ``time_s`` (nbatch, nstep) and ``head_xy`` (nbatch, nctrl, 2) m, the head slice's centre.
    """
    lay = sensor_layout(model)
    onehot = channel_onehot(model)
    force = sensordata[..., lay.force]  # (nbatch, nstep, nu) N m
    work = force * sensordata[..., lay.velocity]  # W, every physics step
    nb, nstep, nu = force.shape
    nctrl = nstep // substeps
    qvel = state[..., actuated_qvel_index(model)].reshape(nb, nctrl, substeps, nu)
    tau = force[:, ::substeps]  # held over each control interval
    w_end = qvel[:, :, -1]
    w_mean = qvel.mean(axis=2)  # q_{n+1} = q_n + h v_{n+1}: the interval's mean velocity
    p_end, p_mean = tau * w_end, tau * w_mean
    return {
        "com_vel": sensordata[:, ::substeps, lay.com_vel][..., :2],
        "power_w": np.abs(p_end).sum(-1),
        "power_seg_w": np.abs(p_end @ onehot).sum(-1),
        "power_mean_w": np.abs(p_mean).sum(-1),
        "power_mean_seg_w": np.abs(p_mean @ onehot).sum(-1),
        "net_power_w": p_mean.sum(-1),
        "power_step_w": np.abs(work).sum(-1),
        "power_step_seg_w": np.abs(work @ onehot).sum(-1),
        "net_step_w": work.sum(-1),
        "time_s": state[..., 0],
        "head_xy": twin.head_xy(model, state[:, ::substeps, 1 : 1 + model.nq]),
    }


#: the power columns of :func:`summarize` (W): eq. 6 per control step with omega at the end
#: of the interval (the headline) or its mean, per hinge and per segment; the physics-step
#: average (ours); the net (signed) power
POWER_COLUMNS = (
    "power_w",
    "power_seg_w",
    "power_mean_w",
    "power_mean_seg_w",
    "power_step_w",
    "power_step_seg_w",
    "net_power_w",
)


def channel_onehot(model: mujoco.MjModel) -> np.ndarray:
    """(nu, 5) matrix that sums per-actuator values into their control channels."""
    return np.eye(twin.N_SEGMENTS)[twin.channel_map(model)]


def concat_series(blocks: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Join :func:`block_series` outputs of consecutive blocks along time."""
    return {k: np.concatenate([b[k] for b in blocks], axis=1) for k in blocks[0]}


def summarize(series: dict[str, np.ndarray], max_speed_m_s: float = 1.0) -> dict[str, np.ndarray]:
    """Eq. 5 and eq. 6 per gait from :func:`block_series` output (each result (nbatch,)).

    ``speed_m_s``: eq. 5, mean over the T control steps of the CoM speed sqrt(vx^2 + vy^2).
    The :data:`POWER_COLUMNS`, each the time mean of its series in W: ``power_w`` is eq. 6 as
    written (once per control step, omega at the interval's end, per hinge) without its extra
    Delta t, so the paper's printed P equals ``power_w * 0.02 s`` (J per control step);
    ``power_seg_w`` per segment; ``power_mean_w`` / ``power_mean_seg_w`` with omega's interval
    mean; ``power_step_w`` / ``power_step_seg_w`` averaged over every physics step (ours, the
    former metric); ``net_power_w`` signed. ``reactive_share``: the share of the physics-step
    sum |tau omega| that is negative work, (P_step - net_step) / (2 P_step): power the motors
    take back (counted as spent by |.|). ``net_speed_m_s``: straight-line head displacement
    over the run / duration. ``speed_cv``: std / mean of the CoM speed.
    ``unstable``: NaN/inf, a MuJoCo reset (time not increasing) or a CoM speed above
    ``max_speed_m_s``; flagged gaits are kept (their numbers are not trusted).
    """
    vel = series["com_vel"]
    speed = np.linalg.norm(vel, axis=-1)
    t = series["time_s"]
    finite = (
        np.isfinite(vel).all(axis=(1, 2))
        & np.isfinite(series["power_step_w"]).all(axis=1)
        & np.isfinite(series["power_w"]).all(axis=1)
        & np.isfinite(series["head_xy"]).all(axis=(1, 2))
    )
    reset = (np.diff(t, axis=1) <= 0).any(axis=1)
    too_fast = ~(np.nan_to_num(speed, nan=np.inf).max(axis=1) <= max_speed_m_s)
    xy = series["head_xy"]  # sampled every control step
    duration = max(xy.shape[1] - 1, 1) * twin.CONTROL_DT_S
    p_step = series["power_step_w"].mean(axis=1)
    net_step = series["net_step_w"].mean(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        net = np.hypot(*(xy[:, -1] - xy[:, 0]).T) / duration
        mean_speed = speed.mean(axis=1)
        cv = speed.std(axis=1) / mean_speed
        reactive = (p_step - net_step) / (2 * p_step)
    out = {"speed_m_s": mean_speed}
    out.update({c: series[c].mean(axis=1) for c in POWER_COLUMNS})
    out.update(
        {
            "reactive_share": reactive,
            "net_speed_m_s": net,
            "speed_cv": cv,
            "unstable": ~finite | reset | too_fast,
        }
    )
    return out
