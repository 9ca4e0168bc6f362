"""How firmly the standing twin holds its pitch: a hold test on the twin and the rigid-body
estimate it is checked against.

Why it matters: on two point feet side by side nothing but the balloons' lift, acting above
the robot's centre of mass, resists a forward or backward lean. Whether the paper's wet
weight (0.41 N) leaves the stance any pitch stiffness at all decides whether a walk at that
buoyancy can settle into a periodic gait (notebook 04, docs/findings.md).

The hold test (:func:`hold_torque_n_m`): the twin stands on the flat floor in the gait's
original pose (``O``: the small bias pull on the front cables) while a stiff PD torque on
the platform's pitch hinge holds it at a set angle; every other degree of freedom, the legs'
included, is free, so the legs bend and the feet roll and slip as they would. Once it has
settled, the mean torque the hold applies is minus the moment of gravity, buoyancy and the
floor about the pitch axis, and the slope of that torque over the angle is the stance's
pitch stiffness k (N m/rad): ``k > 0`` pulls the robot back upright, ``k < 0`` tips it over.
A torque about the platform's hinge is a couple, so the slope is the same about any axis.

The estimate (:func:`rigid_pitch_stiffness_n_m_rad`): a rigid robot rocking on spherical
feet, whose centres stay at one height, has ``k = sum_b (L_b - W_b) (z_b - z_feet)`` over its
bodies, with each body's lift ``L_b`` (``gravcomp``) and weight ``W_b`` acting at its centre
of mass ``z_b`` and ``z_feet`` the height of the foot spheres' centres. The same hold test on
the twin with its leg joints frozen (``rigid_legs=True``: damping so high that the legs keep
their shape over the test) must give this number: that checks the test, not the robot.

On one leg (:func:`single_support`): when the swing leg lifts, the net weight (weight less
lift) hangs beside the stance foot, half the leg spacing away, and tips the robot towards
the swing side. A rigid robot on that one foot has the roll stiffness of the same formula
(the heights are the pitch test's), so it leans until ``W_net d = k theta``. Frozen legs
make this a bound: bending legs only soften the stance (the pitch test shows by how much on
two feet), so a robot whose rigid lean already exceeds the angle at which the lifted foot
touches down (``atan(lift / spacing)``, the lift of the leg's F bend under water) cannot
stand on one leg at all, and its swing foot stays on the floor.

Angles in degrees (positive: nose down, the platform's x axis tipping towards -z, MuJoCo's
sense for a hinge along +y), torques in N m, stiffness in N m/rad, times in s.
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, replace

import mujoco
import numpy as np
import pandas as pd

from octolib.arm import twin as arm_twin
from octolib.biped import gait as gaits
from octolib.biped import legs, walking
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin
from octolib.core import cache

# the PD hold: 20 N m/rad is 130 x the default float's stance at 0.10 N (0.15 N m/rad) and
# 200 x at 0.41 N, so the angles are held to about 1 %; the slope is taken over the angles
# actually held. (It was 2 N m/rad on the earlier float, whose stance was 10 x softer.)
HOLD_STIFFNESS_N_M_RAD = 20.0
HOLD_DAMPING_N_M_S = 0.63  # about critical for the platform's pitch inertia with added mass
RIGID_LEG_DAMPING = 1e4  # N m s/rad on every leg joint: a frozen leg (Euler takes it implicitly)
# at 0.41 N the bending legs take seconds to settle: the slope is -0.0011, -0.0037, -0.0035
# N m/rad after 3, 5 and 8 s; frozen legs settle within 3 s (torques move by < 1e-6 N m)
SETTLE_S = 8.0
RIGID_SETTLE_S = 3.0
AVERAGE_S = 0.5  # the torque is averaged over the last half second of the test
ANGLES_DEG = (-2.0, 0.0, 2.0)


def _pitch_dof(model: mujoco.MjModel) -> int:
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "root_pitch")
    return int(model.jnt_dofadr[jid])


def _leg_dofs(twin: biped_twin.BipedTwin) -> np.ndarray:
    """Degrees of freedom of the legs' own joints (discs' hinges and balls), not the root's
    nor the added-mass point bodies'."""
    m = twin.model
    prefixes = tuple(f"{lh.prefix}_" for lh in twin.handle.legs)
    added = set(twin.handle.added_bodies)
    out = []
    for j in range(m.njnt):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
        body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[j]) or ""
        if name.startswith(prefixes) and body not in added:
            n = {0: 6, 1: 3, 2: 1, 3: 1}[int(m.jnt_type[j])]
            out += range(m.jnt_dofadr[j], m.jnt_dofadr[j] + n)
    return np.array(out, int)


def _standing_twin(params: biped_params.BipedParams, timestep_s: float, rigid_legs: bool):
    twin = biped_twin.BipedTwin(params, "flat", timestep_s=timestep_s)
    if rigid_legs:
        twin.model.dof_damping[_leg_dofs(twin)] = RIGID_LEG_DAMPING
    cfg = walking.WalkConfig(gait=gaits.PAPER_GAIT, floor="flat", params=params)
    twin.set_pull_mm(walking.make_sequencer(cfg).start())  # the walks' stand, exactly
    return twin


def hold_torque_n_m(
    params: biped_params.BipedParams,
    angle_deg: float,
    rigid_legs: bool = False,
    settle_s: float = SETTLE_S,
    timestep_s: float = biped_params.DEFAULT_TIMESTEP_S,
) -> tuple[float, float, float]:
    """Stand the twin in the original pose with its pitch held at ``angle_deg`` for
    ``settle_s``; return (mean pitch angle held, deg; mean hold torque, N m; the mean torque's
    change between the last two half-seconds, N m: how far from settled it still is)."""
    if not settle_s > 2 * AVERAGE_S:
        raise ValueError(f"settle_s={settle_s} must exceed twice the {AVERAGE_S} s average")
    twin = _standing_twin(params, timestep_s, rigid_legs)
    m, d = twin.model, twin.data
    dof = _pitch_dof(m)
    qadr = m.jnt_qposadr[m.dof_jntid[dof]]
    target = np.radians(angle_deg)
    d.qpos[qadr] = target
    mujoco.mj_forward(m, d)
    n = round(settle_s / m.opt.timestep)
    n_avg = round(AVERAGE_S / m.opt.timestep)
    tau = np.empty(n)
    q = np.empty(n)
    for i in range(n):
        tau[i] = (
            -HOLD_STIFFNESS_N_M_RAD * (d.qpos[qadr] - target) - HOLD_DAMPING_N_M_S * d.qvel[dof]
        )
        d.qfrc_applied[dof] = tau[i]
        twin.step()
        q[i] = d.qpos[qadr]
        if not np.isfinite(q[i]):
            raise FloatingPointError(f"hold test at {angle_deg} deg blew up at t = {d.time:.3f} s")
    last, before = tau[-n_avg:].mean(), tau[-2 * n_avg : -n_avg].mean()
    return float(np.degrees(q[-n_avg:].mean())), float(last), float(last - before)


def rigid_pitch_stiffness_n_m_rad(params: biped_params.BipedParams) -> float:
    """``sum_b (L_b - W_b) (z_b - z_feet)`` (N m/rad) for the twin standing upright in the
    original pose, its bodies where :func:`hold_torque_n_m` starts them (module docstring)."""
    twin = _standing_twin(params, biped_params.DEFAULT_TIMESTEP_S, rigid_legs=True)
    m, d = twin.model, twin.data
    mujoco.mj_forward(m, d)
    up_n = (m.body_gravcomp - 1.0) * m.body_mass * biped_params.G  # net upward force of each body
    z_feet = float(d.geom_xpos[twin._feet, 2].mean())
    return float(up_n[1:] @ (d.xipos[1:, 2] - z_feet))


@dataclass(frozen=True)
class PitchStiffness:
    """One hold test over ``angles_deg`` (see the module docstring)."""

    wet_weight_n: float
    rigid_legs: bool
    angles_deg: tuple[float, ...]  # the angles held (measured means), deg
    torques_n_m: tuple[float, ...]  # mean hold torque at each, N m
    drift_n_m: float  # largest change of a mean torque over the last second, N m
    stiffness_n_m_rad: float  # least-squares slope of torque over angle (rad)

    def as_dict(self) -> dict:
        return {
            "wet_weight_n": self.wet_weight_n,
            "rigid_legs": self.rigid_legs,
            "stiffness_n_m_rad": self.stiffness_n_m_rad,
            "drift_n_m": self.drift_n_m,
            "angles_deg": list(self.angles_deg),
            "torques_n_m": list(self.torques_n_m),
        }


def pitch_stiffness(
    params: biped_params.BipedParams,
    rigid_legs: bool = False,
    angles_deg: tuple[float, ...] = ANGLES_DEG,
    settle_s: float = SETTLE_S,
) -> PitchStiffness:
    """The stance's pitch stiffness from hold tests at ``angles_deg``: the slope of the hold
    torque over the angle held (N m/rad; > 0 restores)."""
    if len(angles_deg) < 2:
        raise ValueError(f"angles_deg={angles_deg} needs at least two angles for a slope")
    held = [hold_torque_n_m(params, a, rigid_legs, settle_s) for a in angles_deg]
    q = np.radians([h[0] for h in held])
    tau = np.array([h[1] for h in held])
    slope = float(np.polyfit(q, tau, 1)[0])
    return PitchStiffness(
        params.target_wet_weight_n(),
        rigid_legs,
        tuple(float(h[0]) for h in held),
        tuple(float(t) for t in tau),
        float(max(abs(h[2]) for h in held)),
        slope,
    )


def stiffness_table(
    wet_weights_n: tuple[float, ...], params: biped_params.BipedParams | None = None
) -> pd.DataFrame:
    """Pitch stiffness of the standing twin at each wet weight (N): measured with bending legs
    and with frozen ones, and the rigid-body estimate; and the rigid bound on one leg
    (:func:`single_support`: ``one_leg_lean_deg``, ``one_leg_touchdown_deg``,
    ``one_leg_offset_mm``), one row per wet weight (cached)."""
    params = biped_params.BipedParams() if params is None else params
    weights = [float(w) for w in wet_weights_n]
    if not weights or any(not np.isfinite(w) or w <= 0 for w in weights):
        raise ValueError(f"wet_weights_n={wet_weights_n} must be positive forces in N")
    config = {
        "params": params.as_dict(),
        "wet_weights_n": weights,
        "angles_deg": list(ANGLES_DEG),
        "settle_s": [SETTLE_S, RIGID_SETTLE_S],
        "hold": [HOLD_STIFFNESS_N_M_RAD, HOLD_DAMPING_N_M_S, RIGID_LEG_DAMPING],
    }

    def compute() -> pd.DataFrame:
        rows = []
        for w in weights:
            p = replace(params, wet_weight_n=w)
            flex = pitch_stiffness(p)
            rigid = pitch_stiffness(p, rigid_legs=True, settle_s=RIGID_SETTLE_S)
            rows.append(
                {
                    "wet_weight_n": w,
                    "stiffness_n_m_rad": flex.stiffness_n_m_rad,
                    "rigid_legs_n_m_rad": rigid.stiffness_n_m_rad,
                    "rigid_estimate_n_m_rad": rigid_pitch_stiffness_n_m_rad(p),
                    "drift_n_m": max(flex.drift_n_m, rigid.drift_n_m),
                    **{
                        f"one_leg_{k}": v
                        for k, v in asdict(single_support(p)).items()
                        if k in ("lean_deg", "touchdown_deg", "offset_mm")
                    },
                }
            )
        return pd.DataFrame(rows)

    return cache.frame("biped_stance_stiffness", config, compute)


@dataclass(frozen=True)
class SingleSupport:
    """The rigid-body bound of standing on one leg (module docstring), lengths in mm."""

    wet_weight_n: float
    offset_mm: float  # net weight's line from the stance foot's centre, across (y)
    moment_n_m: float  # W_net d, tipping towards the swing side
    stiffness_n_m_rad: float  # roll stiffness of the rigid robot about the stance foot
    lean_deg: float  # W_net d / k; inf when k <= 0 (no upright equilibrium)
    lift_mm: float  # how far the swing leg's F bend raises its foot (under water)
    touchdown_deg: float  # atan(lift / leg spacing): the lean at which the swing foot lands

    @property
    def possible(self) -> bool:
        """Whether the rigid bound leaves the swing foot off the floor."""
        return bool(self.lean_deg < self.touchdown_deg)


@functools.lru_cache(maxsize=8)
def _swing_lift_mm(leg: arm_twin.ArmParams, pull_mm: float, bias_mm: float, medium: str) -> float:
    return legs.leg_stroke(leg, pull_mm=pull_mm, bias_mm=bias_mm, medium=medium).lift_f_mm


def single_support(params: biped_params.BipedParams, pull_mm: float = 32.0) -> SingleSupport:
    """Standing on the right leg (leg 1) with the left one lifted by its F bend: the rigid
    robot's lean (small-angle, ``W_net d / k``) and the lean at which the lifted foot lands
    (module docstring). The sums take the bodies where the original pose puts them; the
    swing leg's bend moves silicone that is nearly neutrally buoyant, so it hardly moves them."""
    twin = _standing_twin(params, biped_params.DEFAULT_TIMESTEP_S, rigid_legs=True)
    m, d = twin.model, twin.data
    mujoco.mj_forward(m, d)
    down_n = (1.0 - m.body_gravcomp[1:]) * m.body_mass[1:] * biped_params.G  # weight less lift
    w_net = float(down_n.sum())
    foot = d.geom_xpos[twin._feet[0]]
    offset_m = float(down_n @ (d.xipos[1:, 1] - foot[1]) / w_net)
    k = float(-down_n @ (d.xipos[1:, 2] - foot[2]))
    moment = w_net * abs(offset_m)
    lean = float(np.degrees(moment / k)) if k > 0 else float("inf")
    lift = _swing_lift_mm(params.leg, pull_mm, params.bias_pull_mm, params.medium)
    touchdown = float(np.degrees(np.arctan2(lift, params.leg_spacing_mm)))
    return SingleSupport(w_net, abs(offset_m) * 1e3, moment, k, lean, lift, touchdown)


def single_support_alternatives(params: biped_params.BipedParams) -> dict[str, SingleSupport]:
    """:func:`single_support` of the twin ``params`` and of its documented alternatives, one
    changed at a time: legs touching (30 mm apart), balloons 30 mm higher, an 8 mm foot."""
    return {
        "the twin (40 mm apart)": single_support(params),
        "legs touching (30 mm apart)": single_support(replace(params, leg_spacing_mm=30.0)),
        "balloons 30 mm higher": single_support(
            replace(params, balloon_lift_mm=params.balloon_lift_mm + 30)
        ),
        "foot radius 8 mm": single_support(replace(params, foot_radius_mm=8.0)),
    }


def single_support_table(bounds: dict[str, SingleSupport]) -> pd.DataFrame:
    """One row a bound of ``bounds`` (by its label): its fields and ``possible``. The table is
    of object dtype (the bools), so its ``round(3)`` leaves the numbers as they are."""
    return pd.DataFrame(
        {k: {**asdict(b), "possible": b.possible} for k, b in bounds.items()}
    ).T.round(3)


def zero_crossing_n(table: pd.DataFrame, column: str = "stiffness_n_m_rad") -> float | None:
    """The wet weight (N) where ``column`` changes sign, linearly interpolated between the
    first pair of rows (by wet weight) that straddle zero; None when it does not."""
    t = table.sort_values("wet_weight_n")
    w, k = t["wet_weight_n"].to_numpy(), t[column].to_numpy()
    for i in range(len(w) - 1):
        if k[i] == 0:
            return float(w[i])
        if k[i] * k[i + 1] < 0:
            return float(w[i] + (w[i + 1] - w[i]) * k[i] / (k[i] - k[i + 1]))
    return None
