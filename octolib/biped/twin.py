"""The octopus-inspired biped as a MuJoCo twin (Wu et al. 2022, Figs. 10-13, 17).

Two tapered three-cable legs built with :func:`octolib.arm.twin.add_arm` hang from a servo
platform that carries two balloons; the robot stands in a water tank 80 x 45 x 45 cm with
walls, on a ``flat`` floor or on ``sand``.

Frames and units: world x is the walking direction (forward, towards +x, the paper's X
axis), z up, y to the robot's left; the tank floor is at z = 0 and its centre at x = y = 0.
Leg 1 (cables 1-3) is the robot's right leg (y < 0), leg 2 (cables 4-6) its left leg.
Cable 1 (and 4) sits on the front of its leg (+x), so pulling it bends the leg forward;
cables 2 and 3 (5 and 6) sit 120 deg either side of it at the back, and pulling both bends
the leg backwards (Fig. 10B). Positions are in m unless a name says mm; pulls in mm.

Modelling choices (all documented in notebook 04):

- **Legs**: the arm builder with a 150 mm length and radii 15 -> 5 mm (taper 7.63 deg), ten
  discs. The builder makes its discs collision-free, so this module adds the contact
  geometry itself: a sphere at each foot (the tip radius) and capsules along the lowest
  three discs, so a bent leg can also touch the ground with its side.
- **Cable stiffness**: the one fitted number of the leg, chosen (see
  :func:`octolib.biped.legs.calibrate_cable_stiffness`) so that one 32 mm pull bends a leg 25 deg in air,
  the paper's Fig. 12 figure.
- **Mass and buoyancy**: legs of silicone (density from :class:`octolib.arm.twin.ArmParams`),
  the platform (servos and frame, density 3000 kg/m^3) the remainder of the dry mass. Every
  part gets the buoyancy of the water it displaces, as an upward force at its centre of mass
  (MuJoCo ``gravcomp``). The paper balances its 0.4 kg robot against the lift of two balloons
  of radius 3.5 cm only: 3.924 N against 3.517 N, leaving 0.41 N. Counting also the water the
  legs and the platform displace, full 3.5 cm balloons would make a 0.4 kg robot float, so one
  statement must give (:mod:`octolib.biped.float` measures the ways out). The default keeps
  two full 3.5 cm balloons resting on the platform and raises the dry mass until the wet
  weight ``wet_weight_n`` is left (default ``None``: the paper's budget, 0.41 N; 0.695 kg dry);
  ``float_resolution="balloons shrunk"`` keeps 0.4 kg and gives the balloons the lift that
  leaves it, reported as an effective balloon radius (:meth:`BipedTwin.buoyancy_budget`).
  On point feet side by side only the buoyancy, above the centre of mass, holds the pitch;
  notebook 04's hold test measures how firmly on each float.
- **Stance**: legs 40 mm apart (10 mm between the 15 mm bases), balloons resting on the
  platform, left and right (70 mm apart, the swing foot hardly clears the floor); the feet
  get torsional friction (condim 4, 1 cm) for the contact patch of a soft tip.
- **Water**: density and viscosity from :mod:`octolib.arm.twin`; MuJoCo's inertia-box fluid
  model gives drag on every body, and no added mass (nor does its ellipsoid model: a test
  pushes a sphere in still water and finds its bare mass). Each body therefore carries the
  potential-flow added mass of the water it displaces (:mod:`octolib.biped.buoyancy`, scaled by
  ``added_mass_scale``) as extra inertia whose weight ``gravcomp`` cancels.
- **Floors**: ``flat`` is a rigid plane (wet silicone on a plastic tank bottom, friction
  0.8). ``sand`` is a 1.5 cm layer of submerged quartz sand on that same rigid bottom: the
  feet meet granular resistive forces (:mod:`octolib.biped.sand`, Li, Zhang & Goldman 2013,
  buoyancy-reduced), applied as external forces each step; the tank bottom below the layer
  keeps its rigid contact. :class:`octolib.biped.params.FloorParams` holds
  the numbers.
- **Integration**: MuJoCo's semi-implicit ``euler`` (joint damping implicit) at 0.25 ms, the
  servos commanded every 1 ms (``walking.WalkConfig.control_dt_s``). ``implicitfast`` at 1 ms,
  the earlier setting, costs five times more per step (nearly all of it the fluid forces'
  derivatives) and its walks were not converged: at the paper's buoyancy their speed moved by
  half between 1 and 0.25 ms and a micrometre of cable moved it as much. From 0.25 ms on
  the two integrators agree, and what a micrometre still moves is the walk's own sensitivity
  (notebook 04's timestep and repeatability checks; docs/findings.md).

The twin is built bottom-up in five modules: the leg and its calibration
(:mod:`octolib.biped.legs`), the parameters of the robot, its floors and its integration
(:mod:`octolib.biped.params`), the water's buoyancy and added mass
(:mod:`octolib.biped.buoyancy`), the MuJoCo spec (:mod:`octolib.biped.build`), and here the
compiled twin at run time (:class:`BipedTwin`).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm import twin as arm_twin
from octolib.biped import sand, sand_feet
from octolib.biped.build import build_spec
from octolib.biped.buoyancy import BuoyancyBudget
from octolib.biped.params import (
    DEFAULT_INTEGRATOR,
    DEFAULT_TIMESTEP_S,
    N_CABLES,
    N_LEGS,
    BipedParams,
    G,
)
from octolib.core import mjlog


class BipedTwin:
    """The compiled biped: ``model``, ``data``, cable commands and read-outs.

    ``BipedTwin(params, floor="flat")``. Cable pulls are in mm, cables numbered 1..6 as in
    the paper (1-3 right leg, 4-6 left leg).
    """

    def __init__(
        self,
        params: BipedParams = BipedParams(),
        floor: str = "flat",
        timestep_s: float = DEFAULT_TIMESTEP_S,
        start_x_m: float = -0.28,
        seed: int = 0,
        start_yaw_deg: float = 0.0,
        friction_scale: float = 1.0,
        sand_scale: float = 1.0,
        integrator: str = DEFAULT_INTEGRATOR,
    ):
        self.params, self.floor_name, self.seed = params, floor, seed
        self.spec, self.handle = build_spec(
            params,
            floor,
            timestep_s,
            start_x_m,
            seed,
            friction_scale=friction_scale,
            integrator=integrator,
        )
        mjlog.route_mujoco_log()  # MUJOCO_LOG.TXT into build/, not the current folder
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._act = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in self.handle.actuators]
        )
        self._root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.handle.root_body)
        self._yaw_qpos = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root_yaw")]
        water = {
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in self.handle.added_bodies
        }
        self._water_bodies = np.array(sorted(water), int)
        self._dry_bodies = np.array([b for b in range(1, m.nbody) if b not in water], int)
        self._dry_mass = m.body_mass[self._dry_bodies].copy()
        self._feet = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in self.handle.foot_geoms]
        )
        self._floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self._leg_geoms = [
            set(
                int(g)
                for g in range(m.ngeom)
                if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) is not None
                and mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g).startswith(f"{lh.prefix}_")
                and m.geom_contype[g] | m.geom_conaffinity[g]
            )
            for lh in self.handle.legs
        ]
        self.start_yaw_deg = start_yaw_deg
        self.sand = None
        if self.handle.floor.granular:
            self.sand = sand_feet.SandFeet(
                m,
                self._feet,
                self.handle.floor.layer_m,
                sand.SandMedium(
                    scale=sand_scale, water_density_kg_m3=arm_twin.medium(params.medium).density
                ),
            )
        self.reset()
        self.rest_length_m = self.data.ten_length[
            [m.actuator_trnid[a, 0] for a in self._act]
        ].copy()
        self.reset()

    def reset(self) -> None:
        """Robot at its start pose (legs straight, slightly above the floor), cables at rest."""
        mujoco.mj_resetData(self.model, self.data)
        yaw = np.radians(self.start_yaw_deg)
        self.data.qpos[self._yaw_qpos] = yaw
        mujoco.mj_forward(self.model, self.data)
        if hasattr(self, "rest_length_m"):
            self.data.ctrl[self._act] = self.rest_length_m

    def step(self) -> None:
        """One physics step; on a granular floor the feet's RFT forces are set between
        ``mj_step1`` and ``mj_step2``, from the positions at the start of the step and the
        feet's velocities at its end (backward Euler, :class:`octolib.biped.sand_feet.SandFeet`)."""
        if self.sand is None:
            mujoco.mj_step(self.model, self.data)
            return
        mujoco.mj_step1(self.model, self.data)
        self.sand.apply(self.data)
        mujoco.mj_step2(self.model, self.data)

    def set_pull_mm(self, pull_mm: ArrayLike) -> None:
        """Free length of cables 1..6 = rest - pull; ``pull_mm`` shape (6,), mm, >= 0."""
        pull = np.asarray(pull_mm, dtype=float).reshape(N_CABLES)
        if np.any(~np.isfinite(pull)) or np.any(pull < 0):
            raise ValueError(f"pull_mm {pull.tolist()} must be finite and >= 0 (cables only pull)")
        self.data.ctrl[self._act] = self.rest_length_m - pull * 1e-3

    # -- read-outs ----------------------------------------------------------------------
    def com_m(self) -> np.ndarray:
        """Centre of mass of the whole robot, (3,), m, world."""
        xi = self.data.xipos[self._dry_bodies]
        return self._dry_mass @ xi / self._dry_mass.sum()

    def yaw_rad(self) -> float:
        """Heading of the platform: angle of its x axis about world z, rad."""
        R = self.data.xmat[self._root].reshape(3, 3)
        return float(np.arctan2(R[1, 0], R[0, 0]))

    def tilt_deg(self) -> float:
        """Angle between the platform's z axis and world z (deg): 90 would be lying down."""
        R = self.data.xmat[self._root].reshape(3, 3)
        return float(np.degrees(np.arccos(np.clip(R[2, 2], -1, 1))))

    def added_mass_total_kg(self) -> float:
        """Translational added mass carried by the point bodies (balloons' and leg discs'),
        kg; the platform's is armature, not mass (:func:`octolib.biped.buoyancy.platform_added_mass`)."""
        return (
            float(self.model.body_mass[self._water_bodies].sum())
            if len(self._water_bodies)
            else 0.0
        )

    def total_mass_kg(self) -> float:
        """Dry mass of the robot (kg): the compiled mass less the added-mass point bodies."""
        return float(self.model.body_subtreemass[self._root]) - self.added_mass_total_kg()

    def buoyancy_budget(self) -> BuoyancyBudget:
        """The vertical force balance (N) as compiled: weight, each part's lift, wet weight."""
        m = self.model
        p = self.params
        rho = arm_twin.medium(p.medium).density
        lift = m.body_gravcomp * m.body_mass * G
        if len(self._water_bodies):
            lift[self._water_bodies] = 0.0  # their weight is cancelled, they lift nothing
        leg_ids = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
            for lh in self.handle.legs
            for n in lh.disc_bodies
        ]
        bal_ids = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in self.handle.balloon_bodies
        ]
        weight = self.total_mass_kg() * G
        legs_l, bal_l, plat_l = (
            float(lift[leg_ids].sum()),
            float(lift[bal_ids].sum()),
            float(lift[self._root]),
        )
        r_eff = (bal_l / 2 / (rho * G) * 3 / (4 * np.pi)) ** (1 / 3) * 1e3
        paper_bal = p.paper_balloon_lift_n()
        return BuoyancyBudget(
            total_mass_kg=self.total_mass_kg(),
            weight_n=weight,
            legs_lift_n=legs_l,
            platform_lift_n=plat_l,
            balloon_lift_n=bal_l,
            paper_balloon_lift_n=paper_bal,
            wet_weight_n=weight - legs_l - plat_l - bal_l,
            effective_balloon_radius_mm=r_eff,
            paper_wet_weight_n=weight - legs_l - plat_l - paper_bal,
        )

    def height_m(self) -> float:
        """Height of the robot's highest point above the floor under it (m): the top of its
        spheres (balloons) and boxes (platform); legs are lower."""
        m, d = self.model, self.data
        top = -np.inf
        for g in range(m.ngeom):
            if m.geom_bodyid[g] == 0:
                continue
            top = max(
                top,
                d.geom_xpos[g, 2]
                + m.geom_rbound[g] * (m.geom_type[g] == 2)
                + (m.geom_size[g, 2] if m.geom_type[g] == 6 else 0),
            )
        return float(top - self.handle.floor_top_m)

    def legs_on_floor(self) -> np.ndarray:
        """Whether each leg touches the floor now, (2,) bool: its foot or lower discs in
        contact with the rigid floor, or (sand) its foot below the sand's surface."""
        d = self.data
        on = np.zeros(N_LEGS, bool) if self.sand is None else self.foot_clearance_m() < 0
        if d.ncon == 0:
            return on
        geom = np.asarray(d.contact.geom).reshape(-1, 2)[: d.ncon]
        hit = geom[(geom == self._floor).any(axis=1)]
        others = set(int(g) for g in hit.ravel()) - {self._floor}
        for i, gs in enumerate(self._leg_geoms):
            on[i] = bool(others & gs)
        return on

    def foot_clearance_m(self) -> np.ndarray:
        """Height of each foot's lowest point above the floor surface under it (m), (2,)."""
        r = self.params.foot_radius_m
        xyz = self.data.geom_xpos[self._feet]
        return np.array(
            [xyz[i, 2] - r - self.handle.surface(xyz[i, 0], xyz[i, 1]) for i in range(N_LEGS)]
        )

    def foot_heights_m(self) -> np.ndarray:
        """Height of the two feet's lowest points above z = 0 (m), shape (2,)."""
        r = self.params.foot_radius_m
        return self.data.geom_xpos[self._feet, 2] - r
