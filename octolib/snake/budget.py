"""The reference run of one snake gait: a plain ``mj_step`` loop with its energy budget.

:func:`simulate_gait` runs one gait of :mod:`octolib.snake.twin` step by step (the grid's
engine, :mod:`octolib.snake.grid`, batches the same physics with ``mujoco.rollout``), gives
the eq. 5/6 metrics of :mod:`octolib.snake.metrics` for it and, from :class:`_Ledger`, the
work of every generalised force over the run: :func:`energy_budget_terms` closes the budget
(motor work = fluid, damping and stop losses + elastic and kinetic energy left at the end).
Used by the picks, the widgets and the tests.
"""

from __future__ import annotations

import mujoco
import numpy as np

from octolib.snake import metrics, twin


def simulate_gait(
    kind: twin.Kind,
    amplitude: float,
    omega: float,
    phi_deg: float,
    n_control_steps: int,
    params: twin.SnakeParams = twin.SnakeParams(),
) -> dict[str, np.ndarray]:
    """One gait with a plain ``mj_step`` loop (reference, energy budget and tests). Returns
    the metrics of :func:`octolib.snake.metrics.summarize` for a batch of one plus
    ``com_vel`` (T, 2) at 50 Hz, ``qpos`` (T, nq) at 50 Hz, ``net_step_power_w`` (mean over
    physics steps of sum_j tau_j omega_j, signed),
    ``negative_work_fraction`` (share of sum |tau omega| that is negative work),
    ``time_at_limit`` (mean share of actuated joints within 5 % of their range limit) and
    ``budget``, the run's energy budget (J, see :func:`energy_budget_terms`)."""
    model = twin.build_model(kind, params)
    data = mujoco.MjData(model)
    limit = params.soft_torque_limit if kind == "soft" else params.rigid_torque_limit
    tau = twin.gait_torques(
        amplitude, omega, np.radians(phi_deg), n_control_steps, limit, params.torque_scale_nm
    )
    ctrl = twin.expand_controls(tau, model, params.substeps)
    nstep = ctrl.shape[0]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty((1, nstep, mujoco.mj_stateSize(model, spec)))
    sens = np.empty((1, nstep, model.nsensordata))
    active = np.array([model.actuator_trnid[i, 0] for i in range(model.nu)])
    qadr, top = model.jnt_qposadr[active], model.jnt_range[active, 1]
    at_limit = np.empty(nstep)
    ledger = _Ledger(model)
    for k in range(nstep):
        data.ctrl[:] = ctrl[k]
        v0 = data.qvel.copy()
        mujoco.mj_step(model, data)
        ledger.add(data, v0)
        mujoco.mj_getState(model, data, state[0, k], spec)
        sens[0, k] = data.sensordata
        at_limit[k] = np.mean(np.abs(data.qpos[qadr]) > 0.95 * top)
    series = metrics.block_series(state, sens, model, params.substeps)
    out = metrics.summarize(series)
    lay = metrics.sensor_layout(model)
    work = sens[0, :, lay.force] * sens[0, :, lay.velocity]  # (nstep, nu) W
    out["net_step_power_w"] = float(work.sum(1).mean())
    out["negative_work_fraction"] = float(-work[work < 0].sum() / max(np.abs(work).sum(), 1e-300))
    out["time_at_limit"] = float(at_limit.mean())
    out["com_vel"] = series["com_vel"][0]
    out["qpos"] = state[0, :: params.substeps, 1 : 1 + model.nq]
    out["budget"] = ledger.terms(data)
    return out


class _Ledger:
    """Accumulates the work of each generalised force over ``mj_step`` calls (semi-implicit
    Euler with implicit joint damping): the forces MuJoCo evaluated at the start of a step
    times the step's mean velocity (v_k + v_k+1) / 2 times dt; damping acts at v_k+1."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.dt = model.opt.timestep
        self.w = {
            "actuator": 0.0,
            "fluid": 0.0,
            "damping_active": 0.0,
            "damping_passive": 0.0,
            "limits": 0.0,
            "spring": 0.0,
            "actuator_abs_hinge": 0.0,
        }
        dofs = model.jnt_dofadr
        self.active = np.zeros(model.nv, bool)
        self.passive = np.zeros(model.nv, bool)
        for j in range(1, model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and j > 2:
                (self.active if model.jnt_limited[j] else self.passive)[dofs[j]] = True
        self.e_spring0 = 0.0

    def add(self, data: mujoco.MjData, v0: np.ndarray) -> None:
        v1 = data.qvel
        vm = 0.5 * (v0 + v1) * self.dt
        d = self.model.dof_damping
        self.w["actuator"] += float(data.qfrc_actuator @ vm)
        self.w["actuator_abs_hinge"] += (
            float(np.abs(data.actuator_force * data.actuator_velocity).sum()) * self.dt
        )
        self.w["fluid"] += float(data.qfrc_fluid @ vm)
        damp = -d * v1 * vm
        self.w["damping_active"] += float(damp[self.active].sum())
        self.w["damping_passive"] += float(damp[self.passive].sum())
        self.w["limits"] += float(data.qfrc_constraint @ vm)
        self.w["spring"] += float(data.qfrc_spring @ vm)

    def terms(self, data: mujoco.MjData) -> dict[str, float]:
        return energy_budget_terms(self.model, data, self.w)


def energy_budget_terms(
    model: mujoco.MjModel, data: mujoco.MjData, work: dict[str, float]
) -> dict[str, float]:
    """The energy budget of a run from rest (J): ``actuator`` net work of the motors on the
    joints, the losses ``fluid``, ``damping_active`` (actuated hinges' damping),
    ``damping_passive`` (the elastomer's damping) and ``limits`` (work absorbed by the joint
    limit constraints), the stored ``elastic`` (passive springs) and ``kinetic`` energy at
    the end (rotor inertia included), ``residual`` = actuator - losses - stored and
    ``closure`` = |residual| / actuator. ``actuator_abs_hinge``: eq. 6's sum |tau omega| dt."""
    q = data.qpos
    k = model.jnt_stiffness
    elastic = 0.0
    for j in range(model.njnt):
        if k[j] > 0:
            a = model.jnt_qposadr[j]
            elastic += 0.5 * k[j] * (q[a] - model.qpos_spring[a]) ** 2
    mujoco.mj_forward(model, data)
    mv = np.zeros(model.nv)
    mujoco.mj_mulM(model, data, mv, data.qvel)  # M includes the rotor inertia (armature)
    kinetic = 0.5 * float(data.qvel @ mv)
    out = {
        "actuator": work["actuator"],
        "actuator_abs_hinge": work["actuator_abs_hinge"],
        "fluid": -work["fluid"],
        "damping_active": -work["damping_active"],
        "damping_passive": -work["damping_passive"],
        "limits": -work["limits"],
        "elastic": elastic,
        "kinetic": kinetic,
        "spring_work": work["spring"],
    }
    losses = out["fluid"] + out["damping_active"] + out["damping_passive"] + out["limits"]
    out["residual"] = out["actuator"] - losses - elastic - kinetic
    out["closure"] = abs(out["residual"]) / max(abs(out["actuator"]), 1e-300)
    return out
