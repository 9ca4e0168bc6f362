"""Buoyancy and added mass: the water's forces on the biped that MuJoCo does not give.

MuJoCo's fluid models give drag and lift but no added mass, so each body of the twin carries
the potential-flow added mass of its shape (:mod:`octolib.core.fluid`) as extra inertia whose
weight ``gravcomp`` cancels; :func:`added_mass_check` pushes each kind of body in still water
and measures what MuJoCo integrates. :class:`BuoyancyBudget` is the vertical force balance a
compiled twin reports. Masses in kg, inertias in kg m^2, forces in N.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import mujoco
import numpy as np
import pandas as pd

from octolib.arm import twin as arm_twin
from octolib.biped.params import BipedParams
from octolib.core import fluid, mjlog

ROOT_JOINTS = ("root_x", "root_y", "root_z", "root_yaw", "root_pitch", "root_roll")
# A leg disc's added mass rides on a point body that slides freely along the disc's axis (a
# slender leg moves no water along itself) and is held near the disc's centre by a spring this
# soft and this little damped: its natural frequency is far below a gait's (1-3 Hz actions), so
# it follows the disc across the axis and hardly along it.
AXIAL_FREE_HZ = 0.15
AXIAL_FREE_DAMPING_RATIO = 0.1
_POINT_INERTIA = 1e-12  # kg m^2: a point body still needs a positive inertia in MuJoCo


def add_root_joints(body: mujoco.MjsBody) -> None:
    """The platform's six degrees of freedom as three slides along world x, y, z and three
    hinges (yaw about world z, then pitch, then roll about the platform's own x), so that each
    carries its own added mass as armature (a free joint has one armature for all six)."""
    for name, axis in zip(ROOT_JOINTS[:3], np.eye(3), strict=True):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(axis))
    for name, axis in zip(ROOT_JOINTS[3:], ([0, 0, 1], [0, 1, 0], [1, 0, 0]), strict=True):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis)


def add_point_added_mass(
    spec: mujoco.MjSpec, parent: mujoco.MjsBody, name: str, pos_m, mass_kg: float
) -> None:
    """A weightless point body of ``mass_kg`` welded to ``parent`` at ``pos_m``: isotropic
    translational added mass there, no rotational one (a sphere's)."""
    b = parent.add_body(name=name, pos=list(pos_m))
    b.explicitinertial = True
    b.mass = mass_kg
    b.inertia = [_POINT_INERTIA] * 3
    b.gravcomp = 1.0


def add_axial_free_added_mass(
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
    rho = arm_twin.medium(p.medium).density
    return fluid.added_mass_sphere(
        p.twin_balloon_radius_mm() * 1e-3, replace(fluid.WATER, density_kg_m3=rho)
    ).scaled(p.added_mass_scale)


def platform_added_mass(p: BipedParams) -> fluid.AddedMass:
    """Water's added mass on the platform box (its axes, scaled): the ellipsoid of its
    proportions and volume (:func:`octolib.core.fluid.added_mass_box`)."""
    rho = arm_twin.medium(p.medium).density
    half = tuple(v * 1e-3 for v in p.platform_half_mm)
    return fluid.added_mass_box(half, replace(fluid.WATER, density_kg_m3=rho)).scaled(
        p.added_mass_scale
    )


def disc_added_mass(p: BipedParams) -> list[fluid.AddedMass]:
    """Water's added mass on each leg disc, base to tip (its axes, scaled): a strip of a
    slender body (:func:`octolib.core.fluid.added_mass_slender_segment`)."""
    rho = arm_twin.medium(p.medium).density
    w = replace(fluid.WATER, density_kg_m3=rho)
    leg = p.leg
    s_mid = (np.arange(leg.n_discs) + 0.5) * leg.disc_length_mm
    return [
        fluid.added_mass_slender_segment(
            float(leg.radius_mm(s)) * 1e-3, leg.disc_length_mm * 1e-3, w
        ).scaled(p.added_mass_scale)
        for s in s_mid
    ]


AXES = ("x", "y", "z")


def _added_mass_test_model(p: BipedParams, kind: str, timestep_s: float):
    """One body of the twin's construction alone in still water, no gravity, on three slides
    and three hinges about its centre: (spec, its shape's
    :class:`~octolib.core.fluid.AddedMass`)."""
    rho = arm_twin.medium(p.medium).density
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
    leg = p.leg
    ds = leg.disc_length_mm * 1e-3
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep_s
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.density = rho
    spec.option.viscosity = arm_twin.medium(p.medium).viscosity
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    b = spec.worldbody.add_body(name="body")
    add_root_joints(b)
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
        add_point_added_mass(spec, b, "water", [0, 0, 0], am.translation_kg[0])
        return spec, am
    i = 0 if kind == "disc (base)" else leg.n_discs - 1
    r = float(leg.radius_mm((i + 0.5) * leg.disc_length_mm)) * 1e-3
    b.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, ds / 2, 0], density=leg.density_kg_m3)
    am = disc_added_mass(p)[i]
    add_axial_free_added_mass(spec, b, "water", [0, 0, 0], am)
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
