"""Soft and rigid snake swimmers of Li et al. 2023: their parameters, build and gait controller.

Both robots are built with :class:`mujoco.MjSpec` as a planar chain of boxes, 27.0 cm long,
1.5 cm tall and 0.5 cm thick, 7.93 g in all, swimming in MuJoCo's inertia-based fluid model
(density 1000 kg/m^3, viscosity 0.0009 Pa s) without gravity. The root of each chain is the
head body with two slide joints (x, y) and one yaw hinge (z), so the robot swims in the
horizontal x-y plane and bends about z; the 0.5 cm thickness is the bending direction (y in
the body frame), the 1.5 cm width is vertical, as for a flat DEA sheet swimming on its edge.

* soft: 5 segments; each segment is a series of 24 thin slices joined alternately by
  12 active and 11 passive hinges (A P A ... P A). Active hinges have a +-3 deg range and a
  motor each; the 12 motors of a segment share one control input. Consecutive segments are
  welded (their boundary slices share one body), so the chain has 116 slices and 115 hinges.

  The paper's segment (the headline twin, ``active_elastic=False``, the default): the active
  joints "were controlled by the output torque of the simulated motor set on it" and "the
  characteristics of the DEAs can be adjusted by tuning the attributes of passive joints"
  (Li et al. 2023, section 2). So the elastomer sits on the 55 passive hinges only: each is
  a Kelvin-Voigt spring-damper of stiffness k = E I / l and damping c = k t_r
  (:meth:`SnakeParams.hinge_stiffness_nm_per_rad`), with I = w h^3 / 12 the second moment of
  the bending elastomer layer (w = 1.5 cm, the body's vertical width; h its thickness), l
  the slice pitch (27 cm / 116) and t_r the elastomer's retardation time; the 60 driven
  hinges carry their motor, the +-3 deg range and a small joint damping only.
  ``active_elastic=True`` is our variant (the former headline): the same elastomer on the
  driven hinges too, so that each motor also works against its own spring.

  The paper names DEAs but gives no material. Our choice (an assumption, stated): a
  silicone elastomer with Young's modulus E = 1.0 MPa (the silicones used for DEAs, e.g.
  Elastosil or Sylgard 186, are about 0.5-1.5 MPa), a bending layer h = 1.0 mm thick and
  t_r = 10 ms (loss tangent omega t_r = 0.02 at 2 rad/s: a low-loss silicone). Then
  k = 5.4e-4 N m/rad per hinge; a hinge of that stiffness driven by the full torque (1 paper
  unit = ``torque_scale_nm`` = 3e-5 N m) would deflect by tau / k = 3.2 deg, about the
  paper's +-3 deg range: this is what ties our torque scale to a physical actuator. The
  stiffness is swept over 1/16-64 x (E) to move the body's natural frequency across the gait
  band (:mod:`octolib.snake.modes`).
* rigid: 6 links of 4.5 cm joined by 5 motorised hinges with a +-36 deg range.

The paper's torque limits (1 N m soft, 12 N m rigid) are not physical on a 7.93 g body; we
keep its ratios (12x torque, 12x range) and scale all torques by ``torque_scale_nm``:
an actuator limit of 1 (soft) or 12 (rigid) paper units is ``torque_scale_nm`` or
``12 torque_scale_nm`` newton metres, and the gait amplitude ``A`` (paper units, 0.1-2.0)
becomes ``A * torque_scale_nm`` N m.

Eqs. 5 and 6 from rollout output are in :mod:`octolib.snake.metrics`, the reference
``mj_step`` run with its energy budget in :mod:`octolib.snake.budget`; neither is imported
here.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import mujoco
import numpy as np

from octolib.core.fluid import SNAKE_WATER

Kind = Literal["soft", "rigid"]

LENGTH_M = 0.270
WIDTH_M = 0.015  # vertical extent (z)
THICKNESS_M = 0.005  # bending direction (body y)
MASS_KG = 7.93e-3
N_SEGMENTS = 5
ACTIVE_PER_SEGMENT = 12
PASSIVE_PER_SEGMENT = 11
RIGID_LINKS = 6
CONTROL_DT_S = 0.02  # 50 Hz control
FLUID_DENSITY = SNAKE_WATER.density_kg_m3  # kg/m^3 (octolib.core.fluid)
FLUID_VISCOSITY = SNAKE_WATER.viscosity_pa_s  # Pa s

#: The rules for the rigid robot's joint damping and armature relative to one soft hinge
#: (values of ``SnakeParams.rigid_hinge_scale``); the paper is silent.
RIGID_HINGE_RULES = {
    "same hinge": 1.0,
    "series (1/12)": 1.0 / ACTIVE_PER_SEGMENT,
    "capacity (x12)": float(ACTIVE_PER_SEGMENT),
}

#: MuJoCo integrators the twin may use (``SnakeParams.integrator``)
INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
}

# Table 1 of the paper
TABLE1_OMEGA = np.round(np.arange(0.1, 8.6 + 1e-9, 0.5), 3)  # rad/s, 18 values
TABLE1_AMPLITUDE = np.round(np.arange(0.1, 2.0 + 1e-9, 0.1), 3)  # paper torque units, 20
TABLE1_PHI_DEG = np.arange(18.0, 180.0 + 1e-9, 18.0)  # deg, 10 values


@dataclass(frozen=True)
class SnakeParams:
    """Documented physical parameters shared by both robots (SI units).

    ``torque_scale_nm``: newton metres per paper torque unit (paper: 1 N m).
    ``soft_range_deg`` / ``rigid_range_deg``: active joint range (paper +-3 / +-36 deg).
    ``soft_torque_limit`` / ``rigid_torque_limit``: actuator limits in paper units (1 / 12).
    ``elastomer_modulus_pa`` (Pa), ``elastomer_layer_m`` (m) and ``elastomer_retardation_s``
    (s): the soft robot's elastomer (see the module docstring); every passive soft hinge gets
    :meth:`hinge_stiffness_nm_per_rad` and :meth:`hinge_damping_nms`, the active ones too only
    when ``active_elastic`` (our variant; the paper's segment has them on the passive joints).
    ``passive_stiffness_nm_per_rad`` / ``passive_damping_nms``:
    when set, they override the elastomer on every elastic hinge (N m/rad, N m s/rad; tests
    and the former twin). ``joint_damping_nms``: small damping on every actuated hinge of
    both robots. ``armature_kgm2``: rotor inertia added to every hinge (keeps the 2.3 mm
    slices integrable at millisecond steps; same value on both robots).
    ``rigid_hinge_scale``: multiplies the rigid robot's joint damping and armature. The paper
    gives neither; three rules are defensible (see :data:`RIGID_HINGE_RULES`): the same
    hinge hardware on every joint (1, the default, what one MuJoCo joint default class gives
    both models), series mechanics (1/12: twelve hinges in series bent to the same segment
    angle dissipate and store a twelfth of what one hinge does), and the paper's own capacity
    rule for torque (12: the rigid joint stands for the segment's twelve actuators).
    ``limit_timeconst_s``: time constant of the joint-limit constraints (MuJoCo solref; with
    solimp 0.99-0.999 so that limits hold to a fraction of a degree on the light slices).
    The stops of both robots are hard; the time constant is a numerical softening, and the
    default (2.5 ms, MuJoCo's stiffest at the 1.25 ms step: 2 steps) is within 2 % of the
    crossed step x stop x armature limit on the headline gaits (convergence section; the
    former 5 ms at a 2.5 ms step put eq. 6 of the soft robot 4-5 % above it, because
    |tau omega| grows with the stops' softness at order about 1). It must be >= 2 physics
    steps (MuJoCo would silently raise it). ``integrator``: "euler" (default),
    "implicitfast" or "implicit" (:data:`INTEGRATORS`). ``physics_dt_s``: physics step
    (1.25 ms, the coarsest that allows the 2.5 ms stop); control is held for
    ``CONTROL_DT_S / physics_dt_s`` steps (16).
    ``viscosity_literal_share``: 0 (default) gives the model the tow-matched viscosity of
    :func:`fluid_viscosity_pa_s` (ours: 0.144 x water for the soft chain, 0.795 x for the
    rigid one, so that the chain's viscous drag is one continuous body's); 1 gives every body
    water's 0.0009 Pa s, MuJoCo's fluid model read literally with the paper's stated value;
    in between, the geometric interpolation (a continuous unknown for the sensitivity study).
    """

    torque_scale_nm: float = 3.0e-5
    soft_range_deg: float = 3.0
    rigid_range_deg: float = 36.0
    soft_torque_limit: float = 1.0
    rigid_torque_limit: float = 12.0
    elastomer_modulus_pa: float = 1.0e6
    elastomer_layer_m: float = 1.0e-3
    elastomer_retardation_s: float = 0.010
    active_elastic: bool = False
    passive_stiffness_nm_per_rad: float | None = None
    passive_damping_nms: float | None = None
    joint_damping_nms: float = 1.0e-6
    armature_kgm2: float = 3.0e-8
    rigid_hinge_scale: float = 1.0
    physics_dt_s: float = 0.00125
    limit_timeconst_s: float = 0.0025
    integrator: str = "euler"
    viscosity_literal_share: float = 0.0

    @property
    def substeps(self) -> int:
        """Physics steps per 50 Hz control step."""
        n = CONTROL_DT_S / self.physics_dt_s
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            raise ValueError(f"physics_dt_s {self.physics_dt_s} must divide {CONTROL_DT_S} s")
        return int(round(n))

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(
                f"integrator must be one of {list(INTEGRATORS)}, not {self.integrator!r}"
            )
        if not self.limit_timeconst_s >= 2 * self.physics_dt_s * (1 - 1e-9):
            raise ValueError(
                f"limit_timeconst_s {self.limit_timeconst_s!r} must be >= 2 physics steps "
                f"(2 x physics_dt_s = {2 * self.physics_dt_s:g} s); MuJoCo would raise it silently"
            )
        if not 0.0 <= self.viscosity_literal_share <= 1.0:
            raise ValueError(
                f"viscosity_literal_share must lie in [0, 1], not {self.viscosity_literal_share!r}"
            )
        if not (np.isfinite(self.rigid_hinge_scale) and self.rigid_hinge_scale > 0):
            raise ValueError(
                f"rigid_hinge_scale must be a positive finite number, "
                f"not {self.rigid_hinge_scale!r}"
            )

    def hinge_stiffness_nm_per_rad(self, nbody: int = 0) -> float:
        """k = E I / l (N m/rad) of one soft hinge: I = w h^3 / 12 of the elastomer layer
        (w = 1.5 cm), l = 27 cm / ``nbody`` (default: the 116-slice soft robot)."""
        if self.passive_stiffness_nm_per_rad is not None:
            return float(self.passive_stiffness_nm_per_rad)
        nbody = nbody or soft_bodies()
        second_moment = WIDTH_M * self.elastomer_layer_m**3 / 12
        return self.elastomer_modulus_pa * second_moment / (LENGTH_M / nbody)

    def hinge_damping_nms(self, nbody: int = 0) -> float:
        """c = k t_r (N m s/rad) of one soft hinge (Kelvin-Voigt elastomer)."""
        if self.passive_damping_nms is not None:
            return float(self.passive_damping_nms)
        return self.hinge_stiffness_nm_per_rad(nbody) * self.elastomer_retardation_s

    def as_dict(self) -> dict:
        return asdict(self)

    def with_(self, **changes) -> "SnakeParams":
        return replace(self, **changes)


def soft_bodies(active_per_segment: int = ACTIVE_PER_SEGMENT) -> int:
    """Slices of the soft robot (116 at the paper's 12 active hinges per segment)."""
    return N_SEGMENTS * (2 * active_per_segment - 1) + 1


def _slices(kind: Kind, active_per_segment: int = ACTIVE_PER_SEGMENT) -> tuple[int, list[str]]:
    """Number of bodies and the type of each hinge between consecutive bodies.
    ``active_per_segment`` (soft only; default 12) sets the discretisation: a segment has
    that many active hinges alternating with one fewer passive ones."""
    if kind == "rigid":
        return RIGID_LINKS, ["active"] * (RIGID_LINKS - 1)
    if kind != "soft":
        raise ValueError(f"kind must be 'soft' or 'rigid', not {kind!r}")
    if active_per_segment < 1:
        raise ValueError(f"active_per_segment must be >= 1, not {active_per_segment}")
    seg = ["active" if i % 2 == 0 else "passive" for i in range(2 * active_per_segment - 1)]
    hinges = seg * N_SEGMENTS
    return len(hinges) + 1, hinges


def fluid_thickness_m(nbody: int) -> float:
    """Thickness (m) of each of ``nbody`` bodies' boxes as MuJoCo's fluid model sees it.

    The inertia-based fluid model (MuJoCo documentation, "Fluid forces") gives each body
    of equivalent-inertia box sides (s_x, s_y, s_z) a quadratic drag -rho/2 s_j s_k |v_i| v_i
    along each body axis i and a linear viscous drag -3 pi beta d v with
    d = (s_x + s_y + s_z) / 3. A chain of n bodies meets axial flow with n frontal faces
    where the real, continuous robot has one; each body therefore gets a fluid thickness of
    0.5 cm / n: the chain then has the frontal area of one 1.5 x 0.5 cm cross-section and the
    full lateral area (27 x 1.5 cm), so its quadratic drag along and across equals that of
    one continuous box. The same box sets the body's inertia (inertia about the bending
    axis m (l^2 + t_eff^2) / 12, slightly below the solid slice's; mass and centre
    unchanged). The viscous term is corrected by :func:`fluid_viscosity_pa_s`.
    """
    return THICKNESS_M / nbody


def fluid_viscosity_pa_s(nbody: int) -> float:
    """The model viscosity (Pa s) that gives a chain of ``nbody`` fluid boxes
    (:func:`fluid_thickness_m`) the linear viscous drag of one continuous 27 x 1.5 x 0.5 cm
    box in water (0.0009 Pa s).

    The viscous force is isotropic and proportional to the sum of each body's box sides, so
    n boxes of sides (L/n, T/n, W) sum to L + T + n W where the continuous body has
    L + T + W (116 slices: 2.015 m against 0.29 m). MuJoCo has one viscosity per model, so
    the model's viscosity is scaled by (L + T + W) / (L + T + n W): 0.144 x water for the
    116-slice soft robot, 0.795 x for the 6-link rigid one. Translational drag then matches
    in every direction; the angular viscous term of each slice (proportional to d^3) is
    negligible and the chain's yaw drag is set by the lateral drag of its slices, which is
    discretisation-independent (tested in ``tests/test_snake_fluid.py``).
    """
    sides_chain = LENGTH_M + THICKNESS_M + nbody * WIDTH_M
    return FLUID_VISCOSITY * (LENGTH_M + THICKNESS_M + WIDTH_M) / sides_chain


def model_viscosity_pa_s(nbody: int, params: "SnakeParams") -> float:
    """The model viscosity (Pa s) of a chain of ``nbody`` bodies: the tow-matched value of
    :func:`fluid_viscosity_pa_s` moved towards water's by ``params.viscosity_literal_share``
    (geometrically; 1 = water's 0.0009 Pa s on every body)."""
    tow = fluid_viscosity_pa_s(nbody)
    return float(tow * (FLUID_VISCOSITY / tow) ** params.viscosity_literal_share)


def _add_slice(
    parent,
    i: int,
    dx_m: float,
    hinge: int | None,
    toward_head: bool,
    kind: str,
    nbody: int,
    seg_len: float,
    mass: float,
    armature: float,
):
    """Slice ``i`` as a child of ``parent`` at ``dx_m`` along x, with the root joints
    (``hinge`` None) or hinge ``hinge``; returns (body, hinge joint or None)."""
    body = parent.add_body(name=f"b{i}", pos=[dx_m, 0.0, 0.0])
    joint = None
    if hinge is None:
        body.add_joint(name="root_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        body.add_joint(name="root_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
        body.add_joint(name="root_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    else:
        # toward the head the child is slice i-1: the hinge sits at its tail end and its
        # axis is flipped, so that the angle is still theta_i - theta_(i-1)
        joint = body.add_joint(
            name=f"j{hinge}",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0, 0, -1] if toward_head else [0, 0, 1],
            pos=[-seg_len / 2, 0, 0] if toward_head else [seg_len / 2, 0, 0],
            armature=armature,
        )
    # inertia of the *fluid-equivalent* box (see fluid_thickness_m): MuJoCo's
    # inertia-based fluid model reads each body's box dimensions from its inertia
    t_eff = fluid_thickness_m(nbody)
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = [
        mass / 12 * (t_eff**2 + WIDTH_M**2),
        mass / 12 * (seg_len**2 + WIDTH_M**2),
        mass / 12 * (seg_len**2 + t_eff**2),
    ]
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[seg_len / 2, THICKNESS_M / 2, WIDTH_M / 2],
        mass=0.0,
        contype=0,
        conaffinity=0,
        rgba=[0.1, 0.62, 0.47, 1] if kind == "soft" else [0.85, 0.37, 0.01, 1],
    )
    return body, joint


def build_spec(
    kind: Kind,
    params: SnakeParams = SnakeParams(),
    active_per_segment: int = ACTIVE_PER_SEGMENT,
    root_slice: int | None = None,
) -> mujoco.MjSpec:
    """The MjSpec of the ``kind`` robot, lying along +x with its head at the origin.
    ``active_per_segment`` changes the soft robot's discretisation (tests only).
    ``root_slice``: the slice that carries the planar root joints (default: the middle one;
    0 gives the head-rooted chain of the former twin, for tests and benchmarks).

    Actuators are named ``m<segment>_<k>`` (soft, 12 per segment) or ``m<joint>`` (rigid);
    sensors: ``com_vel`` (subtree linear velocity of the root, 3), then one ``actuatorfrc``
    and one ``actuatorvel`` per actuator.
    """
    nbody, hinges = _slices(kind, active_per_segment)
    seg_len = LENGTH_M / nbody
    mass = MASS_KG / nbody
    spec = mujoco.MjSpec()
    spec.modelname = f"snake_{kind}"
    opt = spec.option
    opt.timestep = params.physics_dt_s
    opt.gravity = [0.0, 0.0, 0.0]
    opt.density = FLUID_DENSITY
    opt.viscosity = model_viscosity_pa_s(nbody, params)
    # Euler: implicit joint damping; implicitfast's fluid derivatives cost 15x,
    # kept as an option for the convergence study (octolib.snake.convergence)
    opt.integrator = INTEGRATORS[params.integrator]
    # measured (benchmarks/grid_throughput.py --solvers): on the soft robot's 115 hinges the
    # dense Jacobian with PGS is about 1.3x faster than the sparse Newton default, with V
    # equal to 1e-5 relative
    opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    opt.solver = mujoco.mjtSolver.mjSOL_PGS
    spec.compiler.degree = False  # ranges below are given in radians

    hinge_scale = params.rigid_hinge_scale if kind == "rigid" else 1.0
    k_hinge = params.hinge_stiffness_nm_per_rad(nbody)
    c_hinge = params.hinge_damping_nms(nbody)
    rng_active = np.radians(params.soft_range_deg if kind == "soft" else params.rigid_range_deg)
    limit = params.soft_torque_limit if kind == "soft" else params.rigid_torque_limit
    limit_nm = limit * params.torque_scale_nm

    # visuals only (no contact, no mass): a light and a sea floor 5 cm below the robot
    spec.worldbody.add_light(pos=[0.0, 0.0, 1.0], dir=[0.0, 0.0, -1.0], diffuse=[0.5, 0.5, 0.5])
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2.0, 2.0, 0.1],
        pos=[0.0, 0.0, -0.05],
        contype=0,
        conaffinity=0,
        rgba=[0.75, 0.85, 0.95, 1.0],
    )
    # The tree is rooted at the middle slice, with the head and tail halves as two branches:
    # the same mechanism (every hinge still joins slices i-1 and i, with the same sign), but
    # MuJoCo's tree-sparse factorisations of the 118-dof mass matrix cost about a quarter of
    # a chain rooted at the head (the soft robot steps about 1.8x faster, with the shape
    # dynamics equal
    # to the solver's tolerance; benchmarks/grid_throughput.py --roots, tests/test_snake.py). Bodies keep
    # their names b0 (head) .. b{n-1}; use body_ids / hinge_joint_ids for body order.
    root_index = nbody // 2 if root_slice is None else int(root_slice)
    if not 0 <= root_index < nbody:
        raise ValueError(f"root_slice must be in [0, {nbody - 1}], not {root_slice!r}")
    bodies: dict[int, Any] = {}
    hinge_of: dict[int, Any] = {}  # hinge i (joining slices i-1 and i) -> its joint
    shape = (kind, nbody, seg_len, mass, params.armature_kgm2 * hinge_scale)
    # slice i's centre at x = -i * seg_len (the head's at the origin)
    bodies[root_index], _ = _add_slice(
        spec.worldbody, root_index, -root_index * seg_len, None, False, *shape
    )
    for i in range(root_index - 1, -1, -1):  # the head half: hinge i + 1 joins i and i + 1
        bodies[i], hinge_of[i + 1] = _add_slice(bodies[i + 1], i, seg_len, i + 1, True, *shape)
    for i in range(root_index + 1, nbody):  # the tail half: hinge i joins i - 1 and i
        bodies[i], hinge_of[i] = _add_slice(bodies[i - 1], i, -seg_len, i, False, *shape)

    actuated: list[tuple[str, int]] = []  # (joint name, control channel), head first
    for i in range(1, nbody):
        j = hinge_of[i]
        if hinges[i - 1] == "active":
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            j.range = [-rng_active, rng_active]
            j.solref_limit = [params.limit_timeconst_s, 1.0]
            j.solimp_limit = [0.99, 0.999, 0.001, 0.5, 2.0]
            damping = params.joint_damping_nms * hinge_scale
            if kind == "soft" and params.active_elastic:  # the DEA's own elastomer
                j.stiffness = [k_hinge, 0.0, 0.0]
                damping += c_hinge
            j.damping = [damping, 0.0, 0.0]
            n = len(actuated)
            actuated.append((j.name, n // active_per_segment if kind == "soft" else n))
        else:
            j.stiffness = [k_hinge, 0.0, 0.0]
            j.damping = [c_hinge, 0.0, 0.0]

    for jname, channel in actuated:
        k = sum(1 for a in spec.actuators)
        name = f"m{channel}_{k % active_per_segment}" if kind == "soft" else f"m{channel}"
        act = spec.add_actuator(name=name, target=jname, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gainprm[0] = 1.0
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-limit_nm, limit_nm]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-limit_nm, limit_nm]

    spec.add_sensor(
        name="com_vel",
        type=mujoco.mjtSensor.mjSENS_SUBTREELINVEL,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        objname=f"b{root_index}",  # the root: its subtree is the whole robot
    )
    for a in spec.actuators:
        spec.add_sensor(
            name=f"frc_{a.name}",
            type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
            objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
            objname=a.name,
        )
    for a in spec.actuators:
        spec.add_sensor(
            name=f"vel_{a.name}",
            type=mujoco.mjtSensor.mjSENS_ACTUATORVEL,
            objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
            objname=a.name,
        )
    return spec


def build_model(
    kind: Kind,
    params: SnakeParams = SnakeParams(),
    active_per_segment: int = ACTIVE_PER_SEGMENT,
    root_slice: int | None = None,
) -> mujoco.MjModel:
    """Compiled model of :func:`build_spec`."""
    return build_spec(kind, params, active_per_segment, root_slice).compile()


def body_ids(model: mujoco.MjModel) -> np.ndarray:
    """Body ids of the slices b0 (head) .. b{n-1} (tail), in body order. (nbody - 1,)"""
    return np.array([model.body(f"b{i}").id for i in range(model.nbody - 1)])


def hinge_joint_ids(model: mujoco.MjModel) -> np.ndarray:
    """Joint ids of the body hinges j1 .. j{n-1} (hinge i joins slices i-1 and i), in body
    order; the tree is rooted mid-body, so joint ids are not in body order. (nbody - 2,)"""
    return np.array([model.joint(f"j{i}").id for i in range(1, model.nbody - 1)])


def head_xy(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """World position (m) of the head slice's centre from joint positions ``qpos`` (..., nq):
    planar kinematics from the mid-body root along the head half. (..., 2)"""
    root = model.body("b0").rootid[0]
    root_index = int(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, root)[1:])
    seg = float(np.linalg.norm(model.body(f"b{root_index}").pos[:2])) / max(root_index, 1)
    adr = model.jnt_qposadr[[model.joint(n).id for n in ("root_x", "root_y", "root_yaw")]]
    q = np.asarray(qpos)
    xy = model.body(f"b{root_index}").pos[:2] + q[..., adr[:2]]
    if root_index == 0:
        return xy
    hinge = model.jnt_qposadr[[model.joint(f"j{k}").id for k in range(1, root_index + 1)]]
    # theta_(k-1) = theta_k - q_k, from theta_root = yaw; slice k's centre to slice k-1's is
    # seg/2 along each of their directions (a slice's +x points to the head)
    rel = np.cumsum(q[..., hinge[::-1]], axis=-1)  # q_m, q_m + q_(m-1), ...
    yaw = q[..., adr[2], None]
    theta = np.concatenate([yaw, yaw - rel], axis=-1)  # theta_m .. theta_0
    step = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    return xy + seg / 2 * (step[..., :-1, :] + step[..., 1:, :]).sum(axis=-2)


def channel_map(model: mujoco.MjModel) -> np.ndarray:
    """For each actuator, its control channel 0..4 (segment for soft, joint for rigid). (nu,)"""
    out = np.empty(model.nu, dtype=int)
    for i in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        out[i] = int(name[1:].split("_")[0])
    return out


def torque_limit_nm(model: mujoco.MjModel) -> float:
    """The actuators' (common) torque limit in N m."""
    return float(model.actuator_ctrlrange[0, 1])


# ---------------------------------------------------------------------------------------
# gait equation controller


def gait_torques(
    amplitude: float,
    omega: float,
    phi_rad: float,
    n_steps: int,
    limit_paper: float,
    torque_scale_nm: float,
) -> np.ndarray:
    """Eq. 1, tau(n, t) = A sin(omega t + n phi), for channels n = 0..4 at the 50 Hz control
    times t = k * 0.02 s, k = 0..n_steps-1, clipped at +-``limit_paper``; returned in N m,
    shape (n_steps, 5). ``amplitude`` and ``limit_paper`` in paper torque units, ``omega``
    in rad/s, ``phi_rad`` in rad."""
    t = np.arange(n_steps) * CONTROL_DT_S
    n = np.arange(N_SEGMENTS)
    tau = amplitude * np.sin(omega * t[:, None] + n[None, :] * phi_rad)
    return np.clip(tau, -limit_paper, limit_paper) * torque_scale_nm


def expand_controls(
    channel_torques: np.ndarray, model: mujoco.MjModel, substeps: int
) -> np.ndarray:
    """(..., n_steps, 5) channel torques -> (..., n_steps * substeps, nu) per-actuator
    controls, each control held for ``substeps`` physics steps (zero-order hold)."""
    ctrl = channel_torques[..., channel_map(model)]
    return np.repeat(ctrl, substeps, axis=-2)


def initial_state(model: mujoco.MjModel) -> np.ndarray:
    """Full-physics state of the straight robot at rest. (nstate,)"""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out
