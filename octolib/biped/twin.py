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
  :func:`calibrate_cable_stiffness`) so that one 32 mm pull bends a leg 25 deg in air,
  the paper's Fig. 12 figure.
- **Mass and buoyancy**: total dry mass 0.4 kg (paper); legs of silicone (density from
  :class:`octolib.arm.twin.ArmParams`), the platform (servos and frame, density 3000 kg/m^3) the
  remainder. Every part gets the buoyancy of the water it displaces, as an upward force at
  its centre of mass (MuJoCo ``gravcomp``). The paper balances its robot by its weight
  against the lift of two balloons of radius 3.5 cm only: 0.4 kg x g = 3.924 N against
  3.517 N, leaving 0.41 N. Counting also the water the legs and the platform displace, full
  3.5 cm balloons would make a 0.4 kg robot float; so the balloons get the lift that leaves
  the wet weight ``wet_weight_n`` (default ``None``: the paper's budget, 0.4 kg x g minus
  the two 3.5 cm balloons' lift, 0.41 N; the earlier twin's 0.10 N is a value to pass),
  reported as an effective balloon radius (:meth:`BipedTwin.buoyancy_budget`). A
  side-by-side biped on point feet can stand on one leg only while the buoyancy, above the
  centre of mass, carries nearly all of it; with the paper's 0.41 N the twin leans over and
  barely advances (notebook 04 measures the alternatives).
- **Stance**: legs 40 mm apart (10 mm between the 15 mm bases), balloons resting on the
  platform, left and right (70 mm apart, the swing foot hardly clears the floor); the feet
  get torsional friction (condim 4, 1 cm) for the contact patch of a soft tip.
- **Water**: density and viscosity from :mod:`octolib.arm.twin`; MuJoCo's inertia-box fluid
  model gives drag on every body, and no added mass (nor does its ellipsoid model: a test
  pushes a sphere in still water and finds its bare mass). Each body therefore carries the
  potential-flow added mass of the water it displaces (:data:`ADDED_MASS_COEF`, scaled by
  ``added_mass_scale``) as extra inertia whose weight ``gravcomp`` cancels.
- **Floors**: ``flat`` is a rigid plane (wet silicone on a plastic tank bottom, friction
  0.8). ``sand`` is a 1.5 cm layer of submerged quartz sand on that same rigid bottom: the
  feet meet granular resistive forces (:mod:`octolib.biped.sand`, Li, Zhang & Goldman 2013,
  buoyancy-reduced), applied as external forces each step; the tank bottom below the layer
  keeps its rigid contact. :class:`FloorParams` holds the numbers.
- **Integration**: MuJoCo's semi-implicit ``euler`` (joint damping implicit) at 0.25 ms, the
  servos commanded every 1 ms (``walking.WalkConfig.control_dt_s``). ``implicitfast`` at 1 ms,
  the earlier setting, costs five times more per step (nearly all of it the fluid forces'
  derivatives) and its walks were not converged: at the paper's buoyancy their speed moved by
  half between 1 and 0.25 ms and a micrometre of cable moved it as much. From 0.25 ms on
  the two integrators agree, and what a micrometre still moves is the walk's own sensitivity
  (notebook 04's timestep and repeatability checks; docs/findings.md).
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, field, replace

import mujoco
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from octolib.arm import twin as arm
from octolib.biped import sand
from octolib.core import fluid, mjlog

G = 9.81
N_LEGS = 2
N_CABLES = 6
TANK_M = (0.80, 0.45, 0.45)  # inner length, width, depth of the paper's tank
FLOORS = ("flat", "sand")


BEND_READINGS = ("tangent", "chord")
# What the paper's "bending angle 25 deg at 32 mm" (Fig. 12) measures: the angle of the tip's
# axis from the base axis ("tangent") or of the base-to-tip line ("chord"). The paper's walking
# statements favour the chord (only it lets 14.5 cm per cycle be walked without slip, and only
# its bent leg clearly leaves the ground), but the twin's walk with chord-fitted cables does not
# converge in the timestep (notebook 04), so the default stays on the tangent reading.
DEFAULT_BEND_READING = "tangent"
# fitted once with calibrate_cable_stiffness() for each reading (25 deg at 32 mm in air);
# tests/test_biped_stroke.py re-fits them
LEG_CABLE_STIFFNESS_N_M = {"tangent": 95.0, "chord": 455.0}

INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
DEFAULT_INTEGRATOR = "euler"
DEFAULT_TIMESTEP_S = 2.5e-4
# the timestep check of notebook 04: the chosen step, then halved twice
CHECK_STEPS_S = (DEFAULT_TIMESTEP_S, DEFAULT_TIMESTEP_S / 2, DEFAULT_TIMESTEP_S / 4)
CONTROL_DT_S = 1e-3  # servo command period (s): the gait's clock, not the integrator's


def check_integrator(name: str) -> str:
    """``name`` if it is one of :data:`INTEGRATORS`, else ``ValueError`` naming it."""
    if name not in INTEGRATORS:
        raise ValueError(f"integrator {name!r}: expected one of {', '.join(INTEGRATORS)}")
    return name


def check_reading(reading: str) -> str:
    """``reading`` if it is one of :data:`BEND_READINGS`, else ``ValueError`` naming it."""
    if reading not in BEND_READINGS:
        raise ValueError(f"bend reading {reading!r}: expected one of {', '.join(BEND_READINGS)}")
    return reading


def leg_params(reading: str = DEFAULT_BEND_READING, **changes) -> arm.ArmParams:
    """The biped's leg: 150 mm, radius 15 -> 5 mm (taper 7.63 deg), ten discs, no pins.

    ``cable_stiffness_n_m`` is the value :func:`calibrate_cable_stiffness` finds for a
    25 deg bend at 32 mm in air under ``reading`` (see :data:`BEND_READINGS`, rounded);
    ``changes`` override any field.
    """
    base = dict(
        length_mm=150.0,
        base_radius_mm=15.0,
        tip_radius_mm=5.0,
        n_discs=10,
        cable_stiffness_n_m=LEG_CABLE_STIFFNESS_N_M[check_reading(reading)],
        first_cable_deg=0.0,
        marker_side_deg=-90.0,
    )
    base.update(changes)
    return arm.ArmParams(**base)


@dataclass(frozen=True)
class FloorParams:
    """Contact model of one floor. Lengths in m, time constant in s.

    ``friction`` is the sliding friction coefficient of foot on the rigid tank bottom;
    ``solref_s`` that contact's time constant and ``solimp_width_m`` the depth over which it
    stiffens; ``layer_m`` the thickness of a granular layer on it (0: none) whose resistance
    on the feet is RFT (:mod:`octolib.biped.sand`) when ``granular``.
    """

    name: str
    friction: float
    solref_s: float
    solimp_width_m: float
    layer_m: float = 0.0
    granular: bool = False


FLOOR_PARAMS: dict[str, FloorParams] = {
    "flat": FloorParams("flat", friction=0.8, solref_s=0.005, solimp_width_m=0.001),
    # the paper's 1-2 cm of sand: a 1.5 cm layer, flat, over the same rigid tank bottom
    "sand": FloorParams(
        "sand", friction=0.8, solref_s=0.005, solimp_width_m=0.001, layer_m=0.015, granular=True
    ),
}


def floor_params(name: str) -> FloorParams:
    """The floor called ``name`` (``flat`` or ``sand``); ``ValueError`` naming it otherwise."""
    try:
        return FLOOR_PARAMS[name]
    except KeyError:
        raise ValueError(f"unknown floor {name!r}: expected one of {', '.join(FLOORS)}") from None


# How the twin meets the paper's buoyancy statements, which cannot all hold
# (octolib.biped.float): "balloons shrunk" keeps 0.4 kg and gives the balloons the radius that
# leaves the wet weight; "3.5 cm balloons, mass raised" keeps two full 3.5 cm balloons and
# raises the dry mass (all of it in the platform, at its density) until the wet weight is left.
FLOAT_RESOLUTIONS = ("balloons shrunk", "3.5 cm balloons, mass raised")


@dataclass(frozen=True)
class BipedParams:
    """The whole robot. Masses in kg, lengths in mm unless named _m, forces in N.

    Paper values: total mass 0.4 kg, height about 0.2 m, legs 150 mm at 7.63 deg, two
    balloons of radius 3.5 cm. The platform's size and the leg spacing are not given in the
    text; they are chosen to fit two 15 mm legs side by side under a box holding six servos
    (see the module docstring for the stance, buoyancy and wet-weight choices).
    """

    leg: arm.ArmParams = field(default_factory=leg_params)
    reading: str = DEFAULT_BEND_READING  # the bend reading ``leg`` is calibrated under (label)
    total_mass_kg: float = 0.4
    platform_footprint_mm: tuple[float, float] = (70.0, 100.0)  # x, y of the servo box
    platform_density_kg_m3: float = 3000.0  # servos (metal gears) + frame: sets its volume
    leg_spacing_mm: float = 40.0  # distance between the two leg axes (along y)
    balloon_radius_mm: float = 35.0  # the paper's: sets its budget (0.4 kg g - 2 balloons)
    # balloon centres above the platform's top face: where the paper's 3.5 cm balloons,
    # resting on it, have theirs (the twin's smaller balloons ride on a short stalk)
    balloon_lift_mm: float = 35.0
    balloon_inset_mm: float = 15.0  # balloon centres from the platform's side edges
    balloon_shell_kg: float = 0.003  # rubber of one balloon
    wet_weight_n: float | None = None  # None: the paper's budget, 0.4 kg g - balloons' lift
    medium: str = "water"
    bias_pull_mm: float = 4.0  # cable 1/4 pull of the "original" (O) state
    foot_friction_torsional: float = 0.01  # m: torque per normal force of a foot's patch
    added_mass_scale: float = 1.0  # x the potential-flow added mass (0: none)
    foot_radius_mm: float | None = None  # the foot sphere (foot shape); None: the tip radius
    floor_contact_time_s: float | None = None  # rigid floor's contact time; None: the floor's
    float_resolution: str = "balloons shrunk"  # one of FLOAT_RESOLUTIONS

    @property
    def dry_mass_kg(self) -> float:
        """The twin's dry mass (kg): ``total_mass_kg`` (the paper's 0.4 kg), or under
        "3.5 cm balloons, mass raised" the mass at which two balloons of ``balloon_radius_mm``
        leave :meth:`target_wet_weight_n`, every extra kg in the platform at its density:
        ``M g (1 - rho/rho_p) = W + rho g (2 V_leg - (2 m_leg + 2 m_shell)/rho_p) + L``."""
        if self.float_resolution not in FLOAT_RESOLUTIONS:
            raise ValueError(
                f"float_resolution {self.float_resolution!r}: expected one of "
                + ", ".join(FLOAT_RESOLUTIONS)
            )
        if self.float_resolution == "balloons shrunk":
            return self.total_mass_kg
        rho = arm.medium(self.medium).density
        rho_p = self.platform_density_kg_m3
        if not rho_p > rho:
            raise ValueError(f"platform_density_kg_m3={rho_p} must exceed the water's {rho}")
        leg_m, leg_v = _leg_mass_volume(self.leg)
        fixed_m = N_LEGS * leg_m + 2 * self.balloon_shell_kg
        rhs = (
            self.target_wet_weight_n()
            + rho * G * (N_LEGS * leg_v - fixed_m / rho_p)
            + self.paper_balloon_lift_n()
        )
        return float(rhs / (G * (1 - rho / rho_p)))

    @property
    def platform_mass_kg(self) -> float:
        """Dry mass of the platform: the dry mass - two legs - two balloon shells (kg)."""
        leg_m, _ = _leg_mass_volume(self.leg)
        return self.dry_mass_kg - N_LEGS * leg_m - 2 * self.balloon_shell_kg

    @property
    def platform_half_mm(self) -> tuple[float, float, float]:
        """Half sizes (x, y, z) of the platform box (mm): footprint fixed, thickness from
        the platform's mass and density."""
        fx, fy = self.platform_footprint_mm
        vol_mm3 = self.platform_mass_kg / self.platform_density_kg_m3 * 1e9
        return (fx / 2, fy / 2, vol_mm3 / (fx * fy) / 2)

    def paper_balloon_lift_n(self, density: float | None = None) -> float:
        """Lift of both balloons at the paper's radius: rho V g (N), 3.52 N in water."""
        rho = arm.medium(self.medium).density if density is None else density
        return 2 * rho * 4 / 3 * np.pi * (self.balloon_radius_mm * 1e-3) ** 3 * G

    def target_wet_weight_n(self) -> float:
        """Weight minus buoyancy the twin keeps (N): the paper's budget unless set."""
        if self.wet_weight_n is not None:
            return float(self.wet_weight_n)
        return self.total_mass_kg * G - self.paper_balloon_lift_n()

    @property
    def foot_radius_m(self) -> float:
        """Radius of the foot sphere (m): ``foot_radius_mm``, or the leg's tip radius."""
        r = self.leg.tip_radius_mm if self.foot_radius_mm is None else self.foot_radius_mm
        if not r > 0:
            raise ValueError(f"foot_radius_mm={self.foot_radius_mm} must be positive")
        return float(r) * 1e-3

    def twin_balloon_radius_mm(self) -> float:
        """Radius (mm) of the twin's balloons: the one radius that gives them the lift which,
        with the water the legs and platform displace, leaves :meth:`target_wet_weight_n`.
        Their collision, drawing, drag and added mass use this same radius."""
        rho = arm.medium(self.medium).density
        _, leg_v = _leg_mass_volume(self.leg)
        hx, hy, hz = (v * 1e-3 for v in self.platform_half_mm)
        other = (N_LEGS * leg_v + 8 * hx * hy * hz) * rho * G
        lift = self.dry_mass_kg * G - self.target_wet_weight_n() - other
        if lift <= 0:
            raise ValueError(
                f"wet weight {self.target_wet_weight_n():.3f} N needs negative balloon "
                "lift: the legs and platform alone displace too little water"
            )
        return float((lift / 2 / (rho * G) * 3 / (4 * np.pi)) ** (1 / 3) * 1e3)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class BipedHandle:
    """Names created by :func:`build_spec`, for look-ups in the compiled model."""

    params: BipedParams
    floor: FloorParams
    root_body: str = "platform"
    legs: list[arm.ArmHandle] = field(default_factory=list)
    foot_geoms: list[str] = field(default_factory=list)
    balloon_bodies: list[str] = field(default_factory=list)
    start_pos_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    floor_top_m: float = 0.0
    surface: object = None  # surface(x, y): floor height (m) at a point
    added_mass: dict = field(default_factory=dict)  # body name -> fluid.AddedMass (its axes)
    added_bodies: list[str] = field(default_factory=list)  # point bodies carrying added mass

    @property
    def actuators(self) -> list[str]:
        """Cable actuators 1..6 (leg 1's three, then leg 2's)."""
        return [a for leg in self.legs for a in leg.actuators]


def _add_tank(spec: mujoco.MjSpec, fp: FloorParams, seed: int):
    """Floor and four walls; returns ``surface(x, y)``, the floor height (m) at a point."""
    wb = spec.worldbody
    L, W, D = TANK_M
    wall_rgba = [0.55, 0.70, 0.85, 0.25]
    t = 0.01
    for name, pos, size in (
        ("wall_back", [-L / 2 - t, 0, D / 2], [t, W / 2 + 2 * t, D / 2]),
        ("wall_front", [L / 2 + t, 0, D / 2], [t, W / 2 + 2 * t, D / 2]),
        ("wall_right", [0, -W / 2 - t, D / 2], [L / 2, t, D / 2]),
        ("wall_left", [0, W / 2 + t, D / 2], [L / 2, t, D / 2]),
    ):
        # the near wall (y < 0, between the tank and the side camera) is in group 3, which
        # renders hidden by default; all walls collide
        wb.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=pos,
            size=size,
            rgba=wall_rgba,
            group=3 if name == "wall_right" else 2,
        )
    solref = [fp.solref_s, 1.0]
    solimp = [0.9, 0.95, fp.solimp_width_m, 0.5, 2.0]
    friction = [fp.friction, 0.005, 0.0001]
    wb.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[1.0, 1.0, 0.01],
        rgba=[0.82, 0.84, 0.86, 1.0],
        friction=friction,
        solref=solref,
        solimp=solimp,
        material="floor_mat",
    )
    if fp.layer_m <= 0:
        return lambda x, y: 0.0
    # the sand layer: drawn only (the feet meet it through RFT forces, not contacts)
    wb.add_geom(
        name="sand_layer",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[0, 0, fp.layer_m / 2],
        size=[L / 2, W / 2, fp.layer_m / 2],
        rgba=[0.85, 0.76, 0.55, 0.55],
        contype=0,
        conaffinity=0,
        group=2,
    )
    return lambda x, y: float(fp.layer_m)


def build_spec(
    params: BipedParams = BipedParams(),
    floor: str = "flat",
    timestep_s: float = DEFAULT_TIMESTEP_S,
    start_x_m: float = -0.28,
    seed: int = 0,
    camera_size: tuple[int, int] = (480, 320),
    friction_scale: float = 1.0,
    integrator: str = DEFAULT_INTEGRATOR,
) -> tuple[mujoco.MjSpec, BipedHandle]:
    """The biped standing in the tank on ``floor``; start at ``start_x_m`` (m, world x).

    ``seed`` is kept for callers (the flat sand layer draws nothing); ``friction_scale``
    multiplies the rigid floor's friction (trial-to-trial variation). Raises ``ValueError``
    naming an unknown floor. Cameras: ``side`` (looks along +y at the walking line),
    ``top`` (from above), ``follow`` (side view tracking the robot).
    """
    fp = floor_params(floor)
    if not friction_scale > 0:
        raise ValueError(f"friction_scale={friction_scale} must be positive")
    fp = replace(fp, friction=fp.friction * friction_scale)
    p = params
    if p.floor_contact_time_s is not None:
        if not p.floor_contact_time_s > 0:
            raise ValueError(f"floor_contact_time_s={p.floor_contact_time_s} must be positive")
        fp = replace(fp, solref_s=float(p.floor_contact_time_s))
    spec = mujoco.MjSpec()
    spec.modelname = f"octopus_biped_{floor}"
    spec.option.timestep = timestep_s
    spec.option.integrator = INTEGRATORS[check_integrator(integrator)]
    spec.option.gravity = [0.0, 0.0, -G]
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.visual.global_.offwidth = max(640, camera_size[0])
    spec.visual.global_.offheight = max(480, camera_size[1])
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.78, 0.80, 0.83],
        rgb2=[0.70, 0.72, 0.76],
    )
    mat = spec.add_material(name="floor_mat", texrepeat=[8, 4.5])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    surface = _add_tank(spec, fp, seed)
    spec.worldbody.add_light(
        name="sun", pos=[0, -0.3, 1.2], dir=[0, 0.25, -1], diffuse=[0.8, 0.8, 0.8]
    )

    leg = p.leg
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
    leg_len = leg.length_mm * 1e-3
    half = p.leg_spacing_mm / 2e3
    foot_floor = max(surface(start_x_m + dx, dy) for dx in (-0.01, 0, 0.01) for dy in (-half, half))
    floor_top = float(np.mean([surface(start_x_m, -half), surface(start_x_m, half)]))
    foot_r = p.foot_radius_m
    z0 = foot_floor + leg_len + hz + foot_r + 0.001
    start = np.array([start_x_m, 0.0, z0])
    h = BipedHandle(params=p, floor=fp, start_pos_m=start, floor_top_m=floor_top, surface=surface)
    body = spec.worldbody.add_body(name=h.root_body, pos=list(start))
    _add_root_joints(body)
    plat = body.add_geom(
        name="platform_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, hz],
        rgba=[0.25, 0.28, 0.32, 1.0],
        mass=0.1,
        contype=1,
        conaffinity=1,
    )
    plat.friction = [0.5, 0.005, 0.0001]
    # balloons on the platform, left and right of its centre line
    br = p.twin_balloon_radius_mm() * 1e-3
    for side, y in (("right", -1.0), ("left", 1.0)):
        name = f"balloon_{side}"
        b = body.add_body(
            name=name,
            pos=[0.0, y * (hy - p.balloon_inset_mm * 1e-3), hz + p.balloon_lift_mm * 1e-3],
        )
        b.add_geom(
            name=f"{name}_geom",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[br, 0, 0],
            mass=p.balloon_shell_kg,
            rgba=[0.95, 0.35, 0.30, 0.85],
            contype=1,
            conaffinity=1,
        )
        h.balloon_bodies.append(name)
    for i, y in enumerate((-p.leg_spacing_mm / 2e3, p.leg_spacing_mm / 2e3)):
        lh = arm.add_arm(
            body,
            leg,
            prefix=f"leg{i + 1}",
            pos_m=(0.0, y, -hz),
            spec=spec,
            pins=False,
            rgba=(0.80, 0.78, 0.70, 1.0),
        )
        h.legs.append(lh)
        ds = leg.disc_length_mm * 1e-3
        # contact geometry (the builder's discs have none): lowest three discs and the foot
        for k, dname in enumerate(lh.disc_bodies[-3:]):
            s_mid = (leg.n_discs - 3 + k + 0.5) * leg.disc_length_mm
            r = float(leg.radius_mm(s_mid)) * 1e-3
            spec.body(dname).add_geom(
                name=f"{lh.prefix}_shin{k}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[r, ds / 2 - r / 2 if ds / 2 > r else 1e-4, 0],
                pos=[0, 0, -ds / 2],
                density=0,
                rgba=[0.8, 0.78, 0.7, 0.0],
                group=3,
                friction=[fp.friction, p.foot_friction_torsional, 1e-4],
            )
        foot = f"{lh.prefix}_foot"
        spec.body(lh.disc_bodies[-1]).add_geom(
            name=foot,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[foot_r, 0, 0],
            pos=[0, 0, -ds],
            density=0,
            rgba=[0.35, 0.32, 0.28, 1.0],
            condim=4,
            friction=[fp.friction, p.foot_friction_torsional, 1e-4],
        )
        h.foot_geoms.append(foot)
    # cameras: side (fixed, looks along +y), top (fixed), follow (tracks the platform)
    spec.worldbody.add_camera(
        name="side", pos=[-0.20, -0.62, 0.13], xyaxes=[1, 0, 0, 0, 0.12, 1], fovy=38
    )
    spec.worldbody.add_camera(name="top", pos=[0.0, 0.0, 0.95], xyaxes=[1, 0, 0, 0, 1, 0], fovy=50)
    body.add_camera(
        name="follow",
        pos=[0.0, -0.42, -0.03],
        xyaxes=[1, 0, 0, 0, 0.05, 1],
        fovy=40,
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
    )
    _set_mass_and_buoyancy(spec, h)
    return spec, h


def _leg_mass_volume(leg: arm.ArmParams) -> tuple[float, float]:
    """Mass (kg) and volume (m^3) of one leg's discs, as the builder makes them."""
    ds = leg.disc_length_mm * 1e-3
    s_mid = (np.arange(leg.n_discs) + 0.5) * leg.disc_length_mm
    vol = float(np.sum(np.pi * (leg.radius_mm(s_mid) * 1e-3) ** 2 * ds))
    return vol * leg.density_kg_m3, vol


ROOT_JOINTS = ("root_x", "root_y", "root_z", "root_yaw", "root_pitch", "root_roll")
# A leg disc's added mass rides on a point body that slides freely along the disc's axis (a
# slender leg moves no water along itself) and is held near the disc's centre by a spring this
# soft and this little damped: its natural frequency is far below a gait's (1-3 Hz actions), so
# it follows the disc across the axis and hardly along it.
AXIAL_FREE_HZ = 0.15
AXIAL_FREE_DAMPING_RATIO = 0.1
_POINT_INERTIA = 1e-12  # kg m^2: a point body still needs a positive inertia in MuJoCo


def _add_root_joints(body: mujoco.MjsBody) -> None:
    """The platform's six degrees of freedom as three slides along world x, y, z and three
    hinges (yaw about world z, then pitch, then roll about the platform's own x), so that each
    carries its own added mass as armature (a free joint has one armature for all six)."""
    for name, axis in zip(ROOT_JOINTS[:3], np.eye(3), strict=True):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(axis))
    for name, axis in zip(ROOT_JOINTS[3:], ([0, 0, 1], [0, 1, 0], [1, 0, 0]), strict=True):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis)


def _add_point_added_mass(
    spec: mujoco.MjSpec, parent: mujoco.MjsBody, name: str, pos_m, mass_kg: float
) -> None:
    """A weightless point body of ``mass_kg`` welded to ``parent`` at ``pos_m``: isotropic
    translational added mass there, no rotational one (a sphere's)."""
    b = parent.add_body(name=name, pos=list(pos_m))
    b.explicitinertial = True
    b.mass = mass_kg
    b.inertia = [_POINT_INERTIA] * 3
    b.gravcomp = 1.0


def _add_axial_free_added_mass(
    spec: mujoco.MjSpec, parent: mujoco.MjsBody, name: str, pos_m, am: fluid.AddedMass
) -> None:
    """A weightless point body carrying ``am``'s transverse added mass (``am`` as from
    :func:`octolib.core.fluid.added_mass_slender_segment`: x = y, z = 0) and its rotational
    one about the transverse axes, on a soft slide along the parent's z axis: it moves with
    the parent across the axis and stays behind along it (:data:`AXIAL_FREE_HZ`)."""
    m = float(am.translation_kg[0])
    b = parent.add_body(name=name, pos=list(pos_m))
    w = 2 * np.pi * AXIAL_FREE_HZ
    b.add_joint(
        name=f"{name}_axial",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        stiffness=[m * w * w, 0, 0],
        damping=2 * AXIAL_FREE_DAMPING_RATIO * m * w,
    )
    b.explicitinertial = True
    b.mass = m
    i = max(float(am.rotation_kg_m2[0]), 2 * _POINT_INERTIA)
    b.inertia = [i, i, _POINT_INERTIA]
    b.gravcomp = 1.0


def balloon_added_mass(p: BipedParams) -> fluid.AddedMass:
    """Water's added mass on one balloon of the twin's radius (scaled): 1/2 rho V on each
    translation axis, none on rotation."""
    rho = arm.medium(p.medium).density
    return fluid.added_mass_sphere(
        p.twin_balloon_radius_mm() * 1e-3, replace(fluid.WATER, density_kg_m3=rho)
    ).scaled(p.added_mass_scale)


def platform_added_mass(p: BipedParams) -> fluid.AddedMass:
    """Water's added mass on the platform box (its axes, scaled): the ellipsoid of its
    proportions and volume (:func:`octolib.core.fluid.added_mass_box`)."""
    rho = arm.medium(p.medium).density
    half = tuple(v * 1e-3 for v in p.platform_half_mm)
    return fluid.added_mass_box(half, replace(fluid.WATER, density_kg_m3=rho)).scaled(
        p.added_mass_scale
    )


def disc_added_mass(p: BipedParams) -> list[fluid.AddedMass]:
    """Water's added mass on each leg disc, base to tip (its axes, scaled): a strip of a
    slender body (:func:`octolib.core.fluid.added_mass_slender_segment`)."""
    rho = arm.medium(p.medium).density
    w = replace(fluid.WATER, density_kg_m3=rho)
    leg = p.leg
    s_mid = (np.arange(leg.n_discs) + 0.5) * leg.disc_length_mm
    return [
        fluid.added_mass_slender_segment(
            float(leg.radius_mm(s)) * 1e-3, leg.disc_length_mm * 1e-3, w
        ).scaled(p.added_mass_scale)
        for s in s_mid
    ]


def _set_mass_and_buoyancy(spec: mujoco.MjSpec, h: BipedHandle) -> None:
    """Platform mass = total - legs - balloons; buoyancy on every body via ``gravcomp``;
    water's added mass by shape and per axis, entered so that MuJoCo integrates it.

    MuJoCo's fluid models give drag and lift but no added mass (tests/test_biped_added_mass.py),
    so ``added_mass_scale`` x the potential-flow added mass of each body's shape
    (:mod:`octolib.core.fluid`) is entered as inertia only (its weight cancelled):

    - platform (a flat box): per world axis as armature of its three slides, per rotation axis
      as armature of its yaw, pitch and roll hinges (the platform stays near upright and
      heads near +x on a straight walk; a turn mixes its x and y values);
    - balloons (spheres): a welded weightless point mass of 1/2 rho V at each centre (no
      rotational added mass);
    - leg discs (strips of a slender leg): a weightless point mass of rho pi r^2 ds that
      follows the disc across its axis and not along it (:func:`_add_axial_free_added_mass`),
      with the strips' rotational added mass about the transverse axes.
    """
    p = h.params
    if p.added_mass_scale < 0:
        raise ValueError(f"added_mass_scale={p.added_mass_scale} must be >= 0")
    rho = arm.medium(p.medium).density
    spec.option.density = rho
    spec.option.viscosity = arm.medium(p.medium).viscosity
    leg_m, leg_v = _leg_mass_volume(p.leg)
    plat_m = p.dry_mass_kg - N_LEGS * leg_m - 2 * p.balloon_shell_kg
    if plat_m <= 0:
        raise ValueError(
            f"legs and balloons ({N_LEGS * leg_m + 2 * p.balloon_shell_kg:.3f} kg) "
            f"outweigh the dry mass {p.dry_mass_kg} kg"
        )
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
    plat_v = 8 * hx * hy * hz
    spec.geom("platform_geom").mass = plat_m
    spec.body(h.root_body).gravcomp = plat_v * rho / plat_m
    plat_am = platform_added_mass(p)
    h.added_mass[h.root_body] = plat_am
    arm_v = (*plat_am.translation_kg, plat_am.rotation_kg_m2[2], *plat_am.rotation_kg_m2[1::-1])
    for name, v in zip(ROOT_JOINTS, arm_v, strict=True):
        spec.joint(name).armature = float(v)
    # legs: fully immersed silicone, lift = rho/rho_silicone of its dry weight
    rho_leg = p.leg.density_kg_m3
    discs_am = disc_added_mass(p)
    ds = p.leg.disc_length_mm * 1e-3
    for lh in h.legs:
        for i, name in enumerate(lh.disc_bodies):
            spec.geom(f"{name}_geom").density = rho_leg
            spec.body(name).gravcomp = rho / rho_leg
            h.added_mass[name] = discs_am[i]
            if p.added_mass_scale > 0:
                _add_axial_free_added_mass(
                    spec, spec.body(name), f"{name}_water", [0, 0, -ds / 2], discs_am[i]
                )
                h.added_bodies.append(f"{name}_water")
    other_lift = (N_LEGS * leg_v + plat_v) * rho * G
    balloon_lift = p.dry_mass_kg * G - p.target_wet_weight_n() - other_lift
    bal_am = balloon_added_mass(p)
    for name in h.balloon_bodies:
        spec.geom(f"{name}_geom").mass = p.balloon_shell_kg
        spec.body(name).gravcomp = balloon_lift / 2 / G / p.balloon_shell_kg
        h.added_mass[name] = bal_am
        if p.added_mass_scale > 0:
            _add_point_added_mass(
                spec, spec.body(name), f"{name}_water", [0, 0, 0], bal_am.translation_kg[0]
            )
            h.added_bodies.append(f"{name}_water")


AXES = ("x", "y", "z")


def _added_mass_test_model(p: BipedParams, kind: str, timestep_s: float):
    """One body of the twin's construction alone in still water, no gravity, on three slides
    and three hinges about its centre: (spec, its shape's
    :class:`~octolib.core.fluid.AddedMass`)."""
    rho = arm.medium(p.medium).density
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
    leg = p.leg
    ds = leg.disc_length_mm * 1e-3
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep_s
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.density = rho
    spec.option.viscosity = arm.medium(p.medium).viscosity
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    b = spec.worldbody.add_body(name="body")
    _add_root_joints(b)
    if kind == "platform":
        b.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[hx, hy, hz], mass=1.0)
        am = platform_added_mass(p)
        v = (*am.translation_kg, am.rotation_kg_m2[2], *am.rotation_kg_m2[1::-1])
        for name, a in zip(ROOT_JOINTS, v, strict=True):
            spec.joint(name).armature = float(a)
        return spec, am
    # no armature here: the added mass must come from the point body
    if kind == "balloon":
        br = p.twin_balloon_radius_mm() * 1e-3
        b.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[br, 0, 0], mass=p.balloon_shell_kg)
        am = balloon_added_mass(p)
        _add_point_added_mass(spec, b, "water", [0, 0, 0], am.translation_kg[0])
        return spec, am
    i = 0 if kind == "disc (base)" else leg.n_discs - 1
    r = float(leg.radius_mm((i + 0.5) * leg.disc_length_mm)) * 1e-3
    b.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, ds / 2, 0], density=leg.density_kg_m3)
    am = disc_added_mass(p)[i]
    _add_axial_free_added_mass(spec, b, "water", [0, 0, 0], am)
    return spec, am


def added_mass_check(
    p: BipedParams = BipedParams(), push: float = 1e-3, timestep_s: float = 1e-4, steps: int = 1
) -> pd.DataFrame:
    """A check of the added mass as MuJoCo integrates it: each kind of body (the platform, a
    balloon, the thickest and thinnest leg disc), built with the twin's own construction,
    floats free in still water without gravity on three slides and three hinges about its
    centre; it is pushed from rest along (then about) each of its axes by ``push`` (N, N m)
    for ``steps`` steps, and force / acceleration minus its dry mass (inertia) is set against
    the potential-flow formula of its shape. One row per (body, kind, axis): ``formula``,
    ``measured`` (kg, kg m^2), ``rel_error``."""
    rows = []
    mjlog.route_mujoco_log()
    for kind in ("platform", "balloon", "disc (base)", "disc (tip)"):
        spec, am = _added_mass_test_model(p, kind, timestep_s)
        m = spec.compile()
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "body")
        dry_mass = float(m.body_mass[bid])
        dry_inertia = m.body_inertia[bid]
        for what in ("translation", "rotation"):
            for k, axis in enumerate(AXES):
                d = mujoco.MjData(m)
                if what == "translation":
                    d.xfrc_applied[bid, k] = push
                else:
                    d.xfrc_applied[bid, 3 + k] = push
                for _ in range(steps):
                    mujoco.mj_step(m, d)
                if what == "translation":
                    a = d.qvel[k] / d.time
                    measured = push / a - dry_mass
                    formula = am.translation_kg[k]
                else:
                    # hinge order yaw (z), pitch (y), roll (x): dof 3 + (2 - k)
                    a = d.qvel[3 + (2 - k)] / d.time
                    measured = push / a - float(dry_inertia[k])
                    formula = am.rotation_kg_m2[k]
                rows.append(
                    {
                        "body": kind,
                        "kind": what,
                        "axis": axis,
                        "formula": float(formula),
                        "measured": float(measured),
                        "dry": dry_mass if what == "translation" else float(dry_inertia[k]),
                    }
                )
    df = pd.DataFrame(rows)
    # error relative to the formula, or to 1 % of the body's largest term of that kind (or of
    # its dry value) where the formula is 0 (a sphere's rotation, a slender strip's axis)
    floor = df.groupby(["body", "kind"])[["formula", "dry"]].transform("max").max(axis=1)
    df["rel_error"] = (df.measured - df.formula).abs() / np.maximum(df.formula.abs(), 0.01 * floor)
    return df


@dataclass(frozen=True)
class BuoyancyBudget:
    """Vertical force balance in water, N (weights and lifts as positive numbers)."""

    total_mass_kg: float
    weight_n: float
    legs_lift_n: float
    platform_lift_n: float
    balloon_lift_n: float  # the twin's (keeps the wet weight)
    paper_balloon_lift_n: float  # two 3.5 cm balloons
    wet_weight_n: float  # weight - all lifts (what presses the feet down)
    effective_balloon_radius_mm: float
    paper_wet_weight_n: float  # the twin's parts with full 3.5 cm balloons

    def as_dict(self) -> dict:
        return asdict(self)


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
            self.sand = sand.SandFeet(
                m,
                self._feet,
                self.handle.floor.layer_m,
                sand.SandMedium(
                    scale=sand_scale, water_density_kg_m3=arm.medium(params.medium).density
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
        feet's velocities at its end (backward Euler, :class:`octolib.biped.sand.SandFeet`)."""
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
        kg; the platform's is armature, not mass (:func:`platform_added_mass`)."""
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
        rho = arm.medium(p.medium).density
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


def _settle_leg(pull_mm: ArrayLike, leg: arm.ArmParams, medium: str) -> arm.SettleResult:
    twin = arm.ArmTwin(leg, medium=medium)
    return twin.settle_pull(
        np.asarray(pull_mm, float), arm.SettleOptions(max_time_s=4.0, tol_mm=0.01)
    )


def chord_deg(tip_mm: ArrayLike) -> float:
    """Angle (deg) between the base axis (-z, hanging) and the base-to-tip line of a leg whose
    tip is at ``tip_mm`` (3,) in the base frame."""
    x, y, z = np.asarray(tip_mm, float)
    return float(np.degrees(np.arctan2(np.hypot(x, y), -z)))


def leg_bend_deg(
    pull_mm: ArrayLike,
    leg: arm.ArmParams | None = None,
    medium: str = "air",
    reading: str = "tangent",
) -> tuple[float, float]:
    """Static bend of one leg (clamped at its base, hanging) under cable pulls (mm, (3,)):
    returns (bend, bend direction about the axis from cable 1), deg. ``reading`` picks the
    bend: ``tangent`` the tip axis from the base axis, ``chord`` the base-to-tip line."""
    check_reading(reading)
    res = _settle_leg(pull_mm, leg or leg_params(), medium)
    bend = res.tip_bend_deg if reading == "tangent" else chord_deg(res.centerline_mm[-1])
    return bend, res.bend_azimuth_deg


def calibrate_cable_stiffness(
    target_deg: float = 25.0,
    pull_mm: float = 32.0,
    lo: float = 10.0,
    hi: float = 2000.0,
    iters: int = 14,
    medium: str = "air",
    reading: str = "tangent",
    **leg_changes,
) -> float:
    """Cable series stiffness (N/m) at which one ``pull_mm`` pull bends the leg
    ``target_deg`` under ``reading`` (bisection on a log scale; the bend grows with the
    stiffness); ``leg_changes`` go to :func:`leg_params` (another modulus, say)."""
    check_reading(reading)
    for _ in range(iters):
        mid = float(np.sqrt(lo * hi))
        bend, _ = leg_bend_deg(
            [pull_mm, 0, 0], leg_params(**leg_changes, cable_stiffness_n_m=mid), medium, reading
        )
        lo, hi = (mid, hi) if bend < target_deg else (lo, mid)
    return float(np.sqrt(lo * hi))


@dataclass(frozen=True)
class LegStroke:
    """What one leg's three states (O, F, B) do to its foot, clamped at its base (mm, deg).

    Tip positions are in the base frame (x forward = cable 1's side, z up; the leg hangs
    along -z). ``travel_mm`` is the fore-aft distance between the F and B tips; ``lift_*_mm``
    how far a state raises the tip above the straight leg's; ``push_mm`` the fore-aft
    distance between the O and B tips (the stance stroke of the paper's gait, which lands a
    foot in O and pushes in B). A leg stepping without slip moves the body at most its
    travel per stance, two stances per cycle: ``bound_cm_per_cycle = 2 travel``.
    """

    reading: str
    cable_stiffness_n_m: float
    tangent_f_deg: float
    chord_f_deg: float
    tip_o_mm: tuple[float, float, float]
    tip_f_mm: tuple[float, float, float]
    tip_b_mm: tuple[float, float, float]
    travel_mm: float
    push_mm: float
    lift_f_mm: float
    lift_b_mm: float
    bound_cm_per_cycle: float
    push_bound_cm_per_cycle: float

    def as_dict(self) -> dict:
        return asdict(self)


def leg_stroke(
    leg: arm.ArmParams | None = None,
    pull_mm: float = 32.0,
    bias_mm: float = 4.0,
    medium: str = "air",
    reading: str = "",
) -> LegStroke:
    """Tip travel, foot lift and the no-slip distance bound of ``leg`` (default: the twin's),
    from its own settled poses: straight, O (``bias_mm`` on cable 1), F (``pull_mm`` on
    cable 1) and B (``pull_mm`` on cables 2 and 3). ``reading`` only labels the result."""
    leg = leg or leg_params()
    tips = {}
    res_f = None
    for key, pull in (
        ("straight", [0, 0, 0]),
        ("O", [bias_mm, 0, 0]),
        ("F", [pull_mm, 0, 0]),
        ("B", [0, pull_mm, pull_mm]),
    ):
        res = _settle_leg(pull, leg, medium)
        tips[key] = res.centerline_mm[-1].copy()
        if key == "F":
            res_f = res
    z0 = tips["straight"][2]
    travel = float(tips["F"][0] - tips["B"][0])
    push = float(tips["O"][0] - tips["B"][0])
    return LegStroke(
        reading=reading,
        cable_stiffness_n_m=float(leg.cable_stiffness_n_m),
        tangent_f_deg=float(res_f.tip_bend_deg),
        chord_f_deg=chord_deg(tips["F"]),
        tip_o_mm=tuple(map(float, tips["O"])),
        tip_f_mm=tuple(map(float, tips["F"])),
        tip_b_mm=tuple(map(float, tips["B"])),
        travel_mm=travel,
        push_mm=push,
        lift_f_mm=float(tips["F"][2] - z0),
        lift_b_mm=float(tips["B"][2] - z0),
        bound_cm_per_cycle=2 * travel / 10,
        push_bound_cm_per_cycle=2 * push / 10,
    )


CALIBRATION_TOL_DEG = 1.0  # every walked leg bends 25 deg at 32 mm within this


@functools.lru_cache(maxsize=64)
def anchored_leg(
    reading: str = DEFAULT_BEND_READING, young_modulus_pa: float = 1.0e6
) -> arm.ArmParams:
    """The leg of modulus ``young_modulus_pa`` (the bending stiffness along it, E I(r)) with
    its cable stiffness re-fitted so that one 32 mm pull still bends it 25 deg under
    ``reading``: the quantities an identification may vary while keeping the paper's one
    calibration. The default modulus returns the committed fit (:data:`LEG_CABLE_STIFFNESS_N_M`)."""
    check_reading(reading)
    if np.isclose(young_modulus_pa, arm.ArmParams().young_modulus_pa, rtol=1e-9, atol=0.0):
        return leg_params(reading)
    k = calibrate_cable_stiffness(reading=reading, young_modulus_pa=young_modulus_pa, iters=16)
    return leg_params(reading, young_modulus_pa=young_modulus_pa, cable_stiffness_n_m=k)


def leg_calibration_deg(leg: arm.ArmParams, reading: str) -> float:
    """The bend (deg) of ``leg`` under one 32 mm pull in air, read as ``reading``."""
    return leg_bend_deg([32.0, 0, 0], leg, "air", reading)[0]


def params_for_reading(reading: str, **changes) -> BipedParams:
    """The biped with legs calibrated under ``reading``; ``changes`` go to :class:`BipedParams`."""
    return BipedParams(leg=leg_params(reading), reading=check_reading(reading), **changes)


def with_params(params: BipedParams, **changes) -> BipedParams:
    return replace(params, **changes)
