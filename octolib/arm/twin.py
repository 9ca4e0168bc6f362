"""The tapered three-cable soft arm as a MuJoCo twin (Wu et al. 2022, "Design of the soft arm").

The arm is a chain of rigid discs joined by a bending joint (two hinges, x and y) and an
axial joint (a slide along the arm) at each disc boundary. Each joint's stiffness follows the
local cross-section of radius ``r`` at that boundary: bending ``k = E I / ds`` with
``I = pi r^4 / 4``, axial ``k = E A / ds`` with ``A = pi r^2``. The axial joints matter: a
pulled cable compresses the silicone, which slackens the other two cables, as in a real
cable-driven arm (without them, the unpulled cables would fight every bend).

Three spatial tendons (the cables) run through two sites on every disc at 120 deg around the
axis and are anchored at the tip. Each is driven by a pull-only spring actuator: the servo
sets the cable's free length ``L_rest - pull`` and the cable pulls with
``k_cable * (length - free length)`` when taut and never pushes. Inputs are the servo pulse
widths x1..x3 in ms, converted to pulls through :mod:`octolib.arm.servo` (eqs. 1-3).

Frames and units: the arm hangs from its base along -z; the base frame has its origin at the
centre of the base face, x towards cable 1, z up. Public functions take and return mm
(positions in the base frame) and ms (pulses); MuJoCo itself runs in SI units.

The paper calls the 15 mm end "distal" and the 5 mm end "proximal", the reverse of the usual
meaning; the thick end is the base (the end fixed to the servo platform) here.

(One module of about 630 lines on purpose: the arm's parameters, its MjSpec builder, which the
biped's legs reuse, and the settling twin share ``ArmParams`` and ``ArmHandle``, and about 80
call sites in the arm, the biped, the notebooks and the tests name them through the one
alias ``arm_twin``; split, they would need three.)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from octolib.arm import servo
from octolib.core import mjlog
from octolib.core.fluid import AIR, WATER, Fluid

N_CABLES = 3
N_MARKERS = 5
# marker pin colours (RGBA), one per feature point, base to tip; saturated so that colour
# segmentation finds them against the grey arm
MARKER_RGBA = np.array(
    [
        [1.00, 0.05, 0.05, 1.0],  # 1 red
        [0.05, 0.85, 0.05, 1.0],  # 2 green
        [0.10, 0.20, 1.00, 1.0],  # 3 blue
        [1.00, 0.85, 0.00, 1.0],  # 4 yellow
        [1.00, 0.05, 1.00, 1.0],  # 5 magenta
    ]
)


Medium = Fluid  # a fluid around the arm (octolib.core.fluid): density, viscosity
#: the media the arm works in, from :mod:`octolib.core.fluid`
MEDIA: dict[str, Fluid] = {"air": AIR, "water": WATER}


def medium(name: str) -> Fluid:
    """The medium called ``name`` (``air`` or ``water``, :mod:`octolib.core.fluid`);
    ``ValueError`` otherwise."""
    try:
        return MEDIA[name]
    except KeyError:
        raise ValueError(f"unknown medium {name!r}: expected one of {', '.join(MEDIA)}") from None


@dataclass(frozen=True)
class ArmParams:
    """Geometry and material of one arm. Lengths in mm, SI elsewhere.

    Defaults are the paper's arm: 200 mm, radius 15 mm at the base and 5 mm at the tip (taper
    2 atan(10/200) = 5.72 deg, the paper's 5.71 deg). The paper gives no material data for its
    silicone ("silica gel"): density 1070 kg/m^3 and Young's modulus 1.0 MPa are typical of a
    platinum-cure silicone of Dragon Skin / Smooth-Sil class. The cable's series stiffness
    (70 N/m) lumps the cable, the servo horn, the channel play and friction; it is the one
    fitted number: chosen so that a single 32 mm pull bends the tip by about 25 deg in air, the
    only bend-per-pull figure the paper gives (Fig. 12, measured on the biped's leg).
    """

    length_mm: float = 200.0
    base_radius_mm: float = 15.0
    tip_radius_mm: float = 5.0
    n_discs: int = 20
    density_kg_m3: float = 1070.0
    young_modulus_pa: float = 1.0e6
    cable_offset_ratio: float = 0.6  # cable distance from the axis / local radius
    cable_stiffness_n_m: float = 70.0  # series stiffness of a taut cable (see docstring)
    cable_max_force_n: float = 60.0
    first_cable_deg: float = 0.0  # angle of cable 1 about the axis, from +x
    damping_time_s: float = 0.02  # joint damping = this x joint stiffness (silicone loss)
    marker_pin_radius_mm: float = 2.5
    marker_side_deg: float = -90.0  # pins on the side facing -y (towards the cameras)

    def __post_init__(self) -> None:
        if self.n_discs < 2:
            raise ValueError(f"n_discs={self.n_discs}: need at least 2 discs")
        if not (self.length_mm > 0 and self.base_radius_mm > 0 and self.tip_radius_mm > 0):
            raise ValueError(
                "length_mm, base_radius_mm and tip_radius_mm must be positive, got "
                f"{self.length_mm}, {self.base_radius_mm}, {self.tip_radius_mm}"
            )
        if not 0 < self.cable_offset_ratio < 1:
            raise ValueError(f"cable_offset_ratio={self.cable_offset_ratio} must be in (0, 1)")

    @property
    def disc_length_mm(self) -> float:
        return self.length_mm / self.n_discs

    @property
    def taper_deg(self) -> float:
        """Full cone angle in degrees (the paper's "taper angle")."""
        return float(
            np.degrees(2 * np.arctan((self.base_radius_mm - self.tip_radius_mm) / self.length_mm))
        )

    def radius_mm(self, s_mm: ArrayLike) -> np.ndarray:
        """Radius in mm at arc length ``s_mm`` from the base (linear taper)."""
        s = np.asarray(s_mm, dtype=float)
        return self.base_radius_mm + (self.tip_radius_mm - self.base_radius_mm) * s / self.length_mm

    def joint_arc_mm(self) -> np.ndarray:
        """Arc length in mm of each joint (disc boundary), base first, shape ``(n_discs,)``."""
        return np.arange(self.n_discs) * self.disc_length_mm

    def bending_stiffness_nm_rad(self) -> np.ndarray:
        """Bending stiffness of each joint, ``E I(r) / ds`` in N m/rad, shape ``(n_discs,)``."""
        r = self.radius_mm(self.joint_arc_mm()) * 1e-3
        return self.young_modulus_pa * np.pi * r**4 / 4 / (self.disc_length_mm * 1e-3)

    def axial_stiffness_n_m(self) -> np.ndarray:
        """Axial stiffness of each joint, ``E A(r) / ds`` in N/m, shape ``(n_discs,)``."""
        r = self.radius_mm(self.joint_arc_mm()) * 1e-3
        return self.young_modulus_pa * np.pi * r**2 / (self.disc_length_mm * 1e-3)

    def marker_arc_mm(self) -> np.ndarray:
        """Arc length of the five feature points: equally spaced, the last at the tip."""
        return self.length_mm * np.arange(1, N_MARKERS + 1) / N_MARKERS

    def cable_angles_rad(self) -> np.ndarray:
        """Angle of cables 1..3 about the axis, measured from +x, 120 deg apart."""
        return np.radians(self.first_cable_deg + 120.0 * np.arange(N_CABLES))

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class ArmHandle:
    """Names of what :func:`add_arm` created, for looking them up in the compiled model."""

    prefix: str
    params: ArmParams
    base_body: str
    disc_bodies: list[str] = field(default_factory=list)
    tendons: list[str] = field(default_factory=list)
    actuators: list[str] = field(default_factory=list)
    marker_sites: list[str] = field(default_factory=list)  # pin heads (what a camera sees)
    axis_sites: list[str] = field(default_factory=list)  # feature points on the centre line
    centerline_sites: list[str] = field(default_factory=list)  # every disc boundary + tip


def _hinge_axes() -> tuple[np.ndarray, np.ndarray]:
    return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


def add_arm(
    parent: mujoco.MjsBody,
    params: ArmParams = ArmParams(),
    prefix: str = "arm",
    pos_m: ArrayLike = (0.0, 0.0, 0.0),
    spec: mujoco.MjSpec | None = None,
    rgba: ArrayLike = (0.78, 0.78, 0.74, 1.0),
    material: str | None = None,
    pins: bool = True,
) -> ArmHandle:
    """Add a tapered three-cable arm under ``parent`` (hanging along the parent's -z).

    ``spec`` is the :class:`mujoco.MjSpec` that owns ``parent`` (needed for the tendons and
    actuators). The arm's base body sits at ``pos_m`` (metres) in the parent frame; every name
    starts with ``prefix`` so that several arms (the biped's two legs) can share a model.
    Returns an :class:`ArmHandle` with the names created.
    """
    if spec is None:
        raise ValueError("add_arm needs the MjSpec that owns `parent` (spec=...)")
    p = params
    ds = p.disc_length_mm * 1e-3
    k_bend = p.bending_stiffness_nm_rad()
    k_axial = p.axial_stiffness_n_m()
    cable_angles = p.cable_angles_rad()
    marker_arc = p.marker_arc_mm()
    pin_dir = np.array(
        [np.cos(np.radians(p.marker_side_deg)), np.sin(np.radians(p.marker_side_deg)), 0.0]
    )

    h = ArmHandle(prefix=prefix, params=p, base_body=f"{prefix}_base")
    base = parent.add_body(name=h.base_body, pos=list(np.asarray(pos_m, float)))
    base.add_site(name=f"{prefix}_c0", pos=[0, 0, 0], size=[0.001, 0, 0], group=4)
    h.centerline_sites.append(f"{prefix}_c0")
    # cable exits on the base face (fixed): the tendons start here
    r0 = p.base_radius_mm * 1e-3
    for c, ang in enumerate(cable_angles):
        base.add_site(
            name=f"{prefix}_cable{c + 1}_s0",
            size=[0.0008, 0, 0],
            group=4,
            pos=[
                p.cable_offset_ratio * r0 * np.cos(ang),
                p.cable_offset_ratio * r0 * np.sin(ang),
                0.0,
            ],
        )
    cable_sites: list[list[str]] = [[f"{prefix}_cable{c + 1}_s0"] for c in range(N_CABLES)]

    ax_x, ax_y = _hinge_axes()
    body = base
    for i in range(p.n_discs):
        s_top, s_bot = i * p.disc_length_mm, (i + 1) * p.disc_length_mm
        r_mid = float(p.radius_mm((s_top + s_bot) / 2)) * 1e-3
        name = f"{prefix}_disc{i:02d}"
        body = body.add_body(name=name, pos=[0, 0, 0 if i == 0 else -ds])
        h.disc_bodies.append(name)
        damp_b = p.damping_time_s * k_bend[i]
        damp_a = p.damping_time_s * k_axial[i]
        for axis, tag in ((ax_x, "bx"), (ax_y, "by")):
            body.add_joint(
                name=f"{name}_{tag}",
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=list(axis),
                stiffness=[k_bend[i], 0, 0],
                damping=damp_b,
                armature=1e-7,
            )
        body.add_joint(
            name=f"{name}_ax",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, 0, 1],
            stiffness=[k_axial[i], 0, 0],
            damping=damp_a,
            armature=1e-5,
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            range=[-0.5 * ds, 0.2 * ds],
        )
        geom = body.add_geom(
            name=f"{name}_geom",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[r_mid, ds / 2, 0],
            pos=[0, 0, -ds / 2],
            density=p.density_kg_m3,
            rgba=list(rgba),
            contype=0,
            conaffinity=0,
        )
        if material:
            geom.material = material
        # cable holes near both faces of the disc
        for c, ang in enumerate(cable_angles):
            for k, frac in enumerate((0.1, 0.9)):
                s = s_top + frac * p.disc_length_mm
                rad = p.cable_offset_ratio * float(p.radius_mm(s)) * 1e-3
                sname = f"{prefix}_cable{c + 1}_d{i:02d}_{k}"
                body.add_site(
                    name=sname,
                    size=[0.0008, 0, 0],
                    group=4,
                    pos=[rad * np.cos(ang), rad * np.sin(ang), -frac * ds],
                )
                cable_sites[c].append(sname)
        cname = f"{prefix}_c{i + 1}"
        body.add_site(name=cname, pos=[0, 0, -ds], size=[0.001, 0, 0], group=4)
        h.centerline_sites.append(cname)
        _add_disc_markers(body, h, (s_top, s_bot), marker_arc, pin_dir, pins)
    order = np.argsort([int(n[-1]) for n in h.marker_sites])
    h.marker_sites = [h.marker_sites[i] for i in order]
    h.axis_sites = [h.axis_sites[i] for i in order]
    _add_cables(spec, h, cable_sites)
    return h


def _add_disc_markers(
    body: mujoco.MjsBody,
    h: ArmHandle,
    span_mm: tuple[float, float],
    marker_arc: np.ndarray,
    pin_dir: np.ndarray,
    pins: bool,
) -> None:
    """The feature points whose arc length falls in this disc (``span_mm``, from its top to
    its bottom face; the tip one on the last disc): a site on the axis, a marker site at the
    pin's head and, with ``pins``, the coloured pin itself."""
    p, prefix = h.params, h.prefix
    s_top, s_bot = span_mm
    for m, s_m in enumerate(marker_arc):
        if not s_top < s_m <= s_bot + 1e-9:
            continue
        z = -(s_m - s_top) * 1e-3
        r_here = float(p.radius_mm(s_m)) * 1e-3
        pin_r = p.marker_pin_radius_mm * 1e-3
        head = pin_dir * (r_here + 0.4 * pin_r) + np.array([0, 0, z])
        if m == N_MARKERS - 1:  # the tip pin sits on the tip face, seen from the side
            head = pin_dir * (r_here + 0.4 * pin_r) + np.array([0, 0, z + pin_r])
        body.add_site(name=f"{prefix}_feature{m + 1}", pos=[0, 0, z], size=[0.001, 0, 0], group=4)
        body.add_site(name=f"{prefix}_marker{m + 1}", pos=list(head), size=[pin_r, 0, 0], group=4)
        h.axis_sites.append(f"{prefix}_feature{m + 1}")
        h.marker_sites.append(f"{prefix}_marker{m + 1}")
        if pins:
            body.add_geom(
                name=f"{prefix}_pin{m + 1}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[pin_r, 0, 0],
                pos=list(head),
                rgba=list(MARKER_RGBA[m]),
                contype=0,
                conaffinity=0,
                density=0,
                group=1,
            )


def _add_cables(spec: mujoco.MjSpec, h: ArmHandle, cable_sites: list[list[str]]) -> None:
    """The three cables as tendons through ``cable_sites``, each pulled by a servo actuator."""
    p, prefix = h.params, h.prefix
    for c in range(N_CABLES):
        tname = f"{prefix}_cable{c + 1}"
        t = spec.add_tendon(name=tname, width=0.0006, rgba=list(np.r_[np.eye(3)[c] * 0.8, 1]))
        for sname in cable_sites[c]:
            t.wrap_site(sname)
        h.tendons.append(tname)
        # pull-only cable: force = k (free_length - length) clipped to [-F_max, 0]; ctrl is the
        # free length in m (see cable_rest_lengths_m / set_cable_pulls)
        act = spec.add_actuator(
            name=f"{tname}_servo", target=tname, trntype=mujoco.mjtTrn.mjTRN_TENDON
        )
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        k = p.cable_stiffness_n_m
        act.gainprm[0] = k  # force += k * ctrl, ctrl = free length (m)
        act.biasprm[0] = 0.0
        act.biasprm[1] = -k  # force -= k * length
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-p.cable_max_force_n, 0.0]
        h.actuators.append(act.name)


def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: list[str]) -> np.ndarray:
    return np.array([mujoco.mj_name2id(model, kind, n) for n in names])


def cable_rest_lengths_m(model: mujoco.MjModel, handle: ArmHandle) -> np.ndarray:
    """Length in m of each cable of ``handle``'s arm in the model's reference (straight) pose."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return data.ten_length[_ids(model, mujoco.mjtObj.mjOBJ_TENDON, handle.tendons)].copy()


def set_cable_pulls(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    handle: ArmHandle,
    pull_mm: ArrayLike,
    rest_length_m: np.ndarray,
) -> None:
    """Shorten the free length of each cable of one arm by ``pull_mm`` (3 values, >= 0), in a
    model that may hold several arms (the biped): sets the arm's three ``ctrl`` entries."""
    pull = np.asarray(pull_mm, dtype=float).reshape(N_CABLES)
    if np.any(~np.isfinite(pull)) or np.any(pull < 0):
        raise ValueError(f"pull_mm {pull.tolist()} must be finite and >= 0 (cables only pull)")
    acts = _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, handle.actuators)
    data.ctrl[acts] = np.asarray(rest_length_m) - pull * 1e-3


def set_medium(spec: mujoco.MjSpec, handle: ArmHandle, medium_name: str) -> None:
    """Fluid density/viscosity in ``spec.option`` and buoyancy (as gravity compensation
    ``rho_fluid / rho_silicone`` on every disc: the arm is fully immersed)."""
    med = medium(medium_name)
    spec.option.density = med.density
    spec.option.viscosity = med.viscosity
    for name in handle.disc_bodies:
        spec.body(name).gravcomp = med.density / handle.params.density_kg_m3


@dataclass(frozen=True)
class SettleOptions:
    """Convergence test of :meth:`ArmTwin.settle`.

    The pose counts as settled when, over the last ``window_s``, no tracked point (centre line
    and markers) moved more than ``tol_mm`` and the largest joint speed is below
    ``tol_speed``; it is given up as not settled after ``max_time_s``.
    """

    max_time_s: float = 6.0
    window_s: float = 0.1
    tol_mm: float = 0.02
    tol_speed: float = 0.02  # rad/s (hinges) and m/s (slides)
    final_band_mm: float = 0.2  # settle time: the tip stays within this of its final position
    ramp_s: float = 0.0  # 0: pulls applied as a step; else a linear ramp


@dataclass
class SettleResult:
    """Static pose reached by :meth:`ArmTwin.settle` (positions in mm, base frame)."""

    pulses_ms: np.ndarray  # (3,)
    pull_mm: np.ndarray  # (3,)
    markers_mm: np.ndarray  # (5, 3) pin heads: what the cameras see
    features_mm: np.ndarray  # (5, 3) feature points on the centre line
    centerline_mm: np.ndarray  # (n_discs + 1, 3)
    settled: bool
    sim_time_s: float  # simulated time until the convergence test passed
    settle_time_s: float  # first time after which the tip stayed in the final band
    rise_time_s: float  # first time the tip covered 90 % of its final displacement
    cable_force_n: np.ndarray  # (3,), >= 0 means pulling
    tip_bend_deg: float  # angle between the base axis and the tip's axis
    bend_azimuth_deg: float  # direction of the tip's displacement about z, from +x
    tip_trace_mm: np.ndarray | None = None  # (n, 4): t_s, x, y, z, if recorded


class ArmTwin:
    """One arm in a model of its own, ready to settle poses.

    ``ArmTwin(params, medium="air")``; :meth:`settle` takes servo pulses in ms.
    ``model``/``data`` are exposed so a camera rig can render them (see
    :mod:`octolib.arm.stereo_rig`). For more bodies, build the spec with :func:`build_spec`, add
    to it, and pass ``spec`` and ``handle`` here; it is compiled once.
    """

    def __init__(
        self,
        params: ArmParams = ArmParams(),
        medium: str = "air",
        timestep_s: float = 1e-3,
        spec: mujoco.MjSpec | None = None,
        handle: ArmHandle | None = None,
    ):
        if spec is None:
            spec, handle = build_spec(params, medium, timestep_s)
        elif handle is None:
            raise ValueError("pass the ArmHandle returned by add_arm together with spec")
        self.params = handle.params
        self.medium = medium
        self.spec, self.handle = spec, handle
        mjlog.route_mujoco_log()  # MUJOCO_LOG.TXT into build/, not the current folder
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._act = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in handle.actuators]
        )
        self._ten = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, n) for n in handle.tendons]
        )

        def site(n):
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n)

        self._marker_sites = np.array([site(n) for n in handle.marker_sites])
        self._axis_sites = np.array([site(n) for n in handle.axis_sites])
        self._center_sites = np.array([site(n) for n in handle.centerline_sites])
        self._base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, handle.base_body)
        self._tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, handle.disc_bodies[-1])
        mujoco.mj_forward(m, self.data)
        self.rest_length_m = self.data.ten_length[self._ten].copy()
        self.reset()

    # -- state ---------------------------------------------------------------------------
    def reset(self) -> None:
        """Straight arm at rest, cables at their rest length."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.ctrl[self._act] = self.rest_length_m
        mujoco.mj_forward(self.model, self.data)

    def set_pull_mm(self, pull_mm: ArrayLike) -> None:
        """Set the free length of cables 1..3 to ``rest - pull`` (pull in mm, 0..32)."""
        set_cable_pulls(self.model, self.data, self.handle, pull_mm, self.rest_length_m)

    # -- read-out in the base frame --------------------------------------------------------
    def _to_base_mm(self, xyz_world: np.ndarray) -> np.ndarray:
        R = self.data.xmat[self._base].reshape(3, 3)
        o = self.data.xpos[self._base]
        return (xyz_world - o) @ R * 1e3

    def markers_mm(self) -> np.ndarray:
        """Pin-head positions, shape (5, 3), mm in the base frame."""
        return self._to_base_mm(self.data.site_xpos[self._marker_sites])

    def features_mm(self) -> np.ndarray:
        """Feature points on the centre line, shape (5, 3), mm in the base frame."""
        return self._to_base_mm(self.data.site_xpos[self._axis_sites])

    def centerline_mm(self) -> np.ndarray:
        """Centre line at every disc boundary and the tip, shape (n_discs + 1, 3), mm."""
        return self._to_base_mm(self.data.site_xpos[self._center_sites])

    def cable_force_n(self) -> np.ndarray:
        """Tension of each cable in N (>= 0; 0 when slack)."""
        return -self.data.actuator_force[self._act].copy()

    def tip_bend_deg(self) -> tuple[float, float]:
        """Bend angle of the tip axis from the base axis, and the bend direction (deg)."""
        Rb = self.data.xmat[self._base].reshape(3, 3)
        Rt = self.data.xmat[self._tip].reshape(3, 3)
        axis = Rb.T @ Rt[:, 2]
        bend = float(np.degrees(np.arccos(np.clip(axis[2], -1, 1))))
        tip = self.centerline_mm()[-1]
        return bend, float(np.degrees(np.arctan2(tip[1], tip[0])))

    # -- settle ----------------------------------------------------------------------------
    def settle(
        self,
        pulses_ms: ArrayLike,
        options: SettleOptions = SettleOptions(),
        from_rest: bool = True,
        record: bool = False,
    ) -> SettleResult:
        """Apply servo pulses (ms, one per cable) and run to static equilibrium.

        Raises ``ValueError`` naming the servo for a pulse outside 0.5-2.5 ms. The result's
        ``settled`` is False when the convergence test did not pass within ``max_time_s``; its
        positions are then the last state, not an equilibrium.
        """
        x = np.asarray(pulses_ms, dtype=float).reshape(-1)
        if x.size != N_CABLES:
            raise ValueError(f"expected {N_CABLES} pulses (x1..x3), got {x.size}")
        for c in range(N_CABLES):
            servo.check_pulse(x[c], name=f"servo {c + 1} pulse")
        pull = servo.pulse_to_pull(x)
        return self.settle_pull(pull, options, from_rest, record, pulses_ms=x)

    def settle_pull(
        self,
        pull_mm: ArrayLike,
        options: SettleOptions = SettleOptions(),
        from_rest: bool = True,
        record: bool = False,
        pulses_ms: np.ndarray | None = None,
    ) -> SettleResult:
        """As :meth:`settle`, with cable pulls in mm instead of pulses."""
        m, d = self.model, self.data
        pull = np.asarray(pull_mm, dtype=float).reshape(N_CABLES)
        if np.any(~np.isfinite(pull)) or np.any(pull < 0):
            raise ValueError(f"pull_mm {pull.tolist()} must be finite and >= 0 (cables only pull)")
        if pulses_ms is None:
            pulses_ms = servo.pull_to_pulse(np.clip(pull, 0, 2 * servo.TURNTABLE_RADIUS_MM))
        if from_rest:
            self.reset()
        start_ctrl = d.ctrl[self._act].copy()
        target_ctrl = self.rest_length_m - pull * 1e-3
        dt = m.opt.timestep
        n_window = max(1, int(round(options.window_s / dt)))
        n_max = int(round(options.max_time_s / dt))
        t0 = d.time
        trace_t, trace_tip = [], []
        window_ref = np.vstack([self.centerline_mm(), self.markers_mm()])
        settled = False
        step = 0
        while step < n_max:
            for _ in range(n_window):
                if options.ramp_s > 0:
                    a = min(1.0, (d.time - t0) / options.ramp_s)
                    d.ctrl[self._act] = start_ctrl + a * (target_ctrl - start_ctrl)
                else:
                    d.ctrl[self._act] = target_ctrl
                mujoco.mj_step(m, d)
                step += 1
                if step % 5 == 0:
                    trace_t.append(d.time - t0)
                    trace_tip.append(d.site_xpos[self._center_sites[-1]].copy())
            if not np.all(np.isfinite(d.qpos)):
                break
            now = np.vstack([self.centerline_mm(), self.markers_mm()])
            moved = float(np.max(np.linalg.norm(now - window_ref, axis=1)))
            speed = float(np.max(np.abs(d.qvel))) if m.nv else 0.0
            window_ref = now
            ramp_done = options.ramp_s <= 0 or d.time - t0 >= options.ramp_s
            if ramp_done and moved < options.tol_mm and speed < options.tol_speed:
                settled = True
                break
        tip_world = np.array(trace_tip) if trace_tip else np.zeros((0, 3))
        tip_mm = self._to_base_mm(tip_world) if len(tip_world) else tip_world
        t_arr = np.array(trace_t)
        settle_time, rise_time = _step_times(t_arr, tip_mm, options.final_band_mm, settled)
        bend, azim = self.tip_bend_deg()
        return SettleResult(
            pulses_ms=np.asarray(pulses_ms, float),
            pull_mm=pull,
            markers_mm=self.markers_mm(),
            features_mm=self.features_mm(),
            centerline_mm=self.centerline_mm(),
            settled=settled,
            sim_time_s=float(d.time - t0),
            settle_time_s=settle_time,
            rise_time_s=rise_time,
            cable_force_n=self.cable_force_n(),
            tip_bend_deg=bend,
            bend_azimuth_deg=azim,
            tip_trace_mm=np.column_stack([t_arr, tip_mm]) if record and len(t_arr) else None,
        )


def _step_times(
    t_s: np.ndarray, tip_mm: np.ndarray, final_band_mm: float, settled: bool
) -> tuple[float, float]:
    """(settle time, rise time) in s of a recorded tip trace: the last time the tip was
    outside ``final_band_mm`` of its final position, and the first time it covered 90 % of
    its displacement (0 when it moved under 0.5 mm); NaN unless it ``settled``."""
    if not (settled and len(tip_mm)):
        return float("nan"), float("nan")
    dist = np.linalg.norm(tip_mm - tip_mm[-1], axis=1)
    outside = np.nonzero(dist > final_band_mm)[0]
    settle_time = 0.0 if not len(outside) else float(t_s[min(outside[-1] + 1, len(t_s) - 1)])
    disp = np.linalg.norm(tip_mm - tip_mm[0], axis=1)
    rise_time = float(t_s[np.argmax(disp >= 0.9 * disp[-1])]) if disp[-1] > 0.5 else 0.0
    return settle_time, rise_time


def build_spec(
    params: ArmParams = ArmParams(),
    medium_name: str = "air",
    timestep_s: float = 1e-3,
    base_pos_m: ArrayLike = (0.0, 0.0, 0.0),
    material: str | None = None,
) -> tuple[mujoco.MjSpec, ArmHandle]:
    """A fresh spec with one arm hanging from a fixed base at ``base_pos_m`` (m, world)."""
    spec = mujoco.MjSpec()
    spec.modelname = "soft_arm"
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.gravity = [0.0, 0.0, -9.81]
    handle = add_arm(
        spec.worldbody, params, prefix="arm", pos_m=base_pos_m, spec=spec, material=material
    )
    set_medium(spec, handle, medium_name)
    return spec, handle
