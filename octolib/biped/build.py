"""Building the biped as a MuJoCo spec: the tank and floor, the platform, balloons and legs,
contact geometry, cameras, and the mass, buoyancy and added mass entered into the spec.

Frames and units as in :mod:`octolib.biped.twin`: world x forward, z up, the tank floor at
z = 0; positions in m.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from octolib.arm import twin as arm_twin
from octolib.biped import buoyancy
from octolib.biped.legs import leg_mass_volume
from octolib.biped.params import (
    DEFAULT_INTEGRATOR,
    DEFAULT_TIMESTEP_S,
    INTEGRATORS,
    N_LEGS,
    TANK_M,
    BipedParams,
    FloorParams,
    G,
    check_integrator,
    floor_params,
)


@dataclass
class BipedHandle:
    """Names created by :func:`build_spec`, for look-ups in the compiled model."""

    params: BipedParams
    floor: FloorParams
    root_body: str = "platform"
    legs: list[arm_twin.ArmHandle] = field(default_factory=list)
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


def _floor_for(params: BipedParams, floor: str, friction_scale: float) -> FloorParams:
    """The floor's parameters with its friction scaled and, if the robot sets one, its own
    floor contact time; ``ValueError`` for an unknown floor or a non-positive scale or time."""
    fp = floor_params(floor)
    if not friction_scale > 0:
        raise ValueError(f"friction_scale={friction_scale} must be positive")
    fp = replace(fp, friction=fp.friction * friction_scale)
    if params.floor_contact_time_s is not None:
        if not params.floor_contact_time_s > 0:
            raise ValueError(f"floor_contact_time_s={params.floor_contact_time_s} must be positive")
        fp = replace(fp, solref_s=float(params.floor_contact_time_s))
    return fp


def _new_spec(
    floor: str, timestep_s: float, integrator: str, camera_size: tuple[int, int]
) -> mujoco.MjSpec:
    """An empty spec with the integration, gravity, cone and offscreen size set, and the
    floor's checker material."""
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
    return spec


def _add_platform(body: mujoco.MjsBody, p: BipedParams, h: BipedHandle) -> None:
    """The platform's box (its mass set later by :func:`_set_mass_and_buoyancy`) and the two
    balloons on it, left and right of its centre line."""
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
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


def _add_leg(
    spec: mujoco.MjSpec,
    body: mujoco.MjsBody,
    p: BipedParams,
    fp: FloorParams,
    i: int,
    y_m: float,
    h: BipedHandle,
) -> None:
    """Leg ``i + 1`` under the platform at ``y_m`` (m): the arm builder's leg, and the contact
    geometry its discs lack: capsules along the lowest three discs and a sphere at the foot."""
    leg = p.leg
    hz = p.platform_half_mm[2] * 1e-3
    lh = arm_twin.add_arm(
        body,
        leg,
        prefix=f"leg{i + 1}",
        pos_m=(0.0, y_m, -hz),
        spec=spec,
        pins=False,
        rgba=(0.80, 0.78, 0.70, 1.0),
    )
    h.legs.append(lh)
    ds = leg.disc_length_mm * 1e-3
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
        size=[p.foot_radius_m, 0, 0],
        pos=[0, 0, -ds],
        density=0,
        rgba=[0.35, 0.32, 0.28, 1.0],
        condim=4,
        friction=[fp.friction, p.foot_friction_torsional, 1e-4],
    )
    h.foot_geoms.append(foot)


def _add_cameras(spec: mujoco.MjSpec, body: mujoco.MjsBody) -> None:
    """Cameras: ``side`` (fixed, looks along +y), ``top`` (fixed), ``follow`` (tracks the
    platform)."""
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
    p = params
    fp = _floor_for(p, floor, friction_scale)
    spec = _new_spec(floor, timestep_s, integrator, camera_size)
    surface = _add_tank(spec, fp, seed)
    spec.worldbody.add_light(
        name="sun", pos=[0, -0.3, 1.2], dir=[0, 0.25, -1], diffuse=[0.8, 0.8, 0.8]
    )
    # the start height: the feet 1 mm above the highest floor under them, legs straight
    hz = p.platform_half_mm[2] * 1e-3
    half = p.leg_spacing_mm / 2e3
    foot_floor = max(surface(start_x_m + dx, dy) for dx in (-0.01, 0, 0.01) for dy in (-half, half))
    floor_top = float(np.mean([surface(start_x_m, -half), surface(start_x_m, half)]))
    z0 = foot_floor + p.leg.length_mm * 1e-3 + hz + p.foot_radius_m + 0.001
    start = np.array([start_x_m, 0.0, z0])
    h = BipedHandle(params=p, floor=fp, start_pos_m=start, floor_top_m=floor_top, surface=surface)
    body = spec.worldbody.add_body(name=h.root_body, pos=list(start))
    buoyancy.add_root_joints(body)
    _add_platform(body, p, h)
    for i, y in enumerate((-p.leg_spacing_mm / 2e3, p.leg_spacing_mm / 2e3)):
        _add_leg(spec, body, p, fp, i, y, h)
    _add_cameras(spec, body)
    _set_mass_and_buoyancy(spec, h)
    return spec, h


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
      follows the disc across its axis and not along it (:func:`octolib.biped.buoyancy.add_axial_free_added_mass`),
      with the strips' rotational added mass about the transverse axes.
    """
    p = h.params
    if p.added_mass_scale < 0:
        raise ValueError(f"added_mass_scale={p.added_mass_scale} must be >= 0")
    rho = arm_twin.medium(p.medium).density
    spec.option.density = rho
    spec.option.viscosity = arm_twin.medium(p.medium).viscosity
    leg_m, leg_v = leg_mass_volume(p.leg)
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
    plat_am = buoyancy.platform_added_mass(p)
    h.added_mass[h.root_body] = plat_am
    arm_v = (*plat_am.translation_kg, plat_am.rotation_kg_m2[2], *plat_am.rotation_kg_m2[1::-1])
    for name, v in zip(buoyancy.ROOT_JOINTS, arm_v, strict=True):
        spec.joint(name).armature = float(v)
    # legs: fully immersed silicone, lift = rho/rho_silicone of its dry weight
    rho_leg = p.leg.density_kg_m3
    discs_am = buoyancy.disc_added_mass(p)
    ds = p.leg.disc_length_mm * 1e-3
    for lh in h.legs:
        for i, name in enumerate(lh.disc_bodies):
            spec.geom(f"{name}_geom").density = rho_leg
            spec.body(name).gravcomp = rho / rho_leg
            h.added_mass[name] = discs_am[i]
            if p.added_mass_scale > 0:
                buoyancy.add_axial_free_added_mass(
                    spec, spec.body(name), f"{name}_water", [0, 0, -ds / 2], discs_am[i]
                )
                h.added_bodies.append(f"{name}_water")
    other_lift = (N_LEGS * leg_v + plat_v) * rho * G
    balloon_lift = p.dry_mass_kg * G - p.target_wet_weight_n() - other_lift
    bal_am = buoyancy.balloon_added_mass(p)
    for name in h.balloon_bodies:
        spec.geom(f"{name}_geom").mass = p.balloon_shell_kg
        spec.body(name).gravcomp = balloon_lift / 2 / G / p.balloon_shell_kg
        h.added_mass[name] = bal_am
        if p.added_mass_scale > 0:
            buoyancy.add_point_added_mass(
                spec, spec.body(name), f"{name}_water", [0, 0, 0], bal_am.translation_kg[0]
            )
            h.added_bodies.append(f"{name}_water")
