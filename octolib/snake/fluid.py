"""Tow test of the snake twins' fluid forces against one continuous body.

A straight robot is towed through still water at a given speed along (x) or across (y) its
body, or spun about its centre (yaw), and the fluid's generalised force on the root's slide
(or yaw) joint is read after ``mj_forward``. The viscous and quadratic terms of MuJoCo's
inertia-based model are separated by switching density or viscosity off. The reference is
one rigid 27 x 1.5 x 0.5 cm box of the same mass in water (0.0009 Pa s, 1000 kg/m^3).
"""

from __future__ import annotations

from typing import Literal

import mujoco
import pandas as pd

from octolib.snake import twin

Direction = Literal["along", "across", "yaw"]


def continuous_body_model() -> mujoco.MjModel:
    """One 27 x 1.5 x 0.5 cm, 7.93 g box with the robots' planar root (x, y, yaw) in water."""
    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.density = twin.FLUID_DENSITY
    spec.option.viscosity = twin.FLUID_VISCOSITY
    body = spec.worldbody.add_body(name="b0", pos=[-twin.LENGTH_M / 2, 0, 0])
    body.add_joint(name="root_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    body.add_joint(name="root_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
    body.add_joint(name="root_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    m, L, T, W = twin.MASS_KG, twin.LENGTH_M, twin.THICKNESS_M, twin.WIDTH_M
    body.explicitinertial = True
    body.mass = m
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = [m / 12 * (T**2 + W**2), m / 12 * (L**2 + W**2), m / 12 * (L**2 + T**2)]
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[L / 2, T / 2, W / 2],
        mass=0.0,
        contype=0,
        conaffinity=0,
    )
    return spec.compile()


def tow_force(
    model: mujoco.MjModel,
    direction: Direction,
    speed: float,
    term: Literal["viscous", "quadratic", "both"] = "both",
) -> float:
    """Fluid drag on the straight ``model`` moving rigidly at ``speed``: m/s ``along`` its
    body (x) or ``across`` it (y), in N; or spinning about its centre of mass at ``speed``
    rad/s (``yaw``), torque in N m. Positive values oppose the motion. ``term`` keeps only
    MuJoCo's linear viscous term (density 0), only the quadratic term (viscosity 0) or both.
    """
    if term not in ("viscous", "quadratic", "both"):
        raise ValueError(f"term must be 'viscous', 'quadratic' or 'both', not {term!r}")
    if direction not in ("along", "across", "yaw"):
        raise ValueError(f"direction must be 'along', 'across' or 'yaw', not {direction!r}")
    density, viscosity = model.opt.density, model.opt.viscosity
    try:
        if term == "viscous":
            model.opt.density = 0.0
        elif term == "quadratic":
            model.opt.viscosity = 0.0
        data = mujoco.MjData(model)
        jx, jy, jyaw = (model.joint(n).dofadr[0] for n in ("root_x", "root_y", "root_yaw"))
        if direction == "along":
            data.qvel[jx] = speed
        elif direction == "across":
            data.qvel[jy] = speed
        else:  # spin about the centre c: v_root = -omega z x (c - root)
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            lever = float(data.xpos[1, 0] - data.subtree_com[1, 0])  # root x - centre x
            data.qvel[jyaw] = speed
            data.qvel[jy] = speed * lever
        mujoco.mj_forward(model, data)
        f = data.qfrc_fluid
        if direction == "along":
            return -float(f[jx])
        if direction == "across":
            return -float(f[jy])
        return -float(f[jyaw] + lever * f[jy])  # torque about the centre
    finally:
        model.opt.density, model.opt.viscosity = density, viscosity


def tow_table(speed_m_s: float = 0.024, yaw_rad_s: float = 1.0) -> pd.DataFrame:
    """Tow test of the soft robot (116 slices), a soft robot with half as many slices (56),
    the rigid robot (6 links) and the continuous box: drag along, across (N, at
    ``speed_m_s``) and yaw torque (N m, at ``yaw_rad_s``) per term, and each robot's
    ratio to the continuous box (``*_vs_box``)."""
    models = {
        "soft": twin.build_model("soft"),
        "soft_half": twin.build_model("soft", active_per_segment=twin.ACTIVE_PER_SEGMENT // 2),
        "rigid": twin.build_model("rigid"),
        "box": continuous_body_model(),
    }
    rows = []
    for name, model in models.items():
        row = {
            "model": name,
            "bodies": model.nbody - 1,
            "viscosity_pa_s": float(model.opt.viscosity),
        }
        for d, s in (("along", speed_m_s), ("across", speed_m_s), ("yaw", yaw_rad_s)):
            for term in ("viscous", "quadratic"):
                row[f"{d}_{term}"] = tow_force(model, d, s, term)
        rows.append(row)
    df = pd.DataFrame(rows).set_index("model")
    for c in [c for c in df.columns if c.endswith(("_viscous", "_quadratic"))]:
        df[f"{c}_vs_box"] = df[c] / df.loc["box", c]
    return df
