"""Granular resistive force theory (RFT) for the biped's feet in a layer of submerged sand.

Li, Zhang & Goldman (Science 339, 1408, 2013) found that a small plate element moving slowly
through dry granular media meets a stress proportional to its depth ``|z|`` below the free
surface and independent of its speed:

    sigma_x = alpha_x(beta, gamma) |z|,   sigma_z = alpha_z(beta, gamma) |z|

with ``beta`` the plate's angle from the horizontal (counter-clockwise, seen with the motion
towards +x) and ``gamma`` the angle of its velocity below the horizontal (``pi/2``: straight
down). Their fitting function is a discrete Fourier series whose "generic" coefficients
(Table S2 of their supplement; the values used by the public RFT implementations,
e.g. github.com/andrew-boyle2962/RFT-Calculation and qishuny/3D-RFT-wheel) describe every
medium they tested up to one material scale ``zeta``:

    alpha = zeta * alpha_generic,   alpha_z_generic(0, pi/2) = 1,

so ``zeta`` is the vertical-penetration slope of a horizontal plate (N/cm^3). Conventions here:
``alpha_z > 0`` pushes up; ``alpha_x > 0`` opposes the horizontal motion.

**The medium and its scale.** The per-medium values of ``zeta`` in Li et al.'s supplement
could not be looked up here, so ``zeta`` is a stated assumption and an unknown of the
identification (notebook 04): dry quartz sand, ``ZETA_DRY_N_CM3`` = 0.8 N/cm^3 (between
loosely and closely packed dry media; a bearing-capacity estimate of about 50 x the sand's
bulk unit weight, 1.6 t/m^3 x g, gives the same order), swept over 0.3-1.5 N/cm^3.
RFT stress is frictional, proportional to the granular hydrostatic pressure
``phi rho_grain g |z|``; under water the grains' weight is reduced by buoyancy, so

    zeta_submerged = zeta_dry * (rho_grain - rho_water) / rho_grain

(quartz 2650 kg/m^3 in water 998 kg/m^3: x 0.62).

**Applying it to a foot.** A foot is a sphere; its surface is cut into ``n`` equal elements
(a Fibonacci lattice). An element contributes when it is below the sand surface and on the
leading side (outward normal with a positive component along its velocity). Each element is
taken as a plate in the vertical plane that holds its velocity (the component of its normal
out of that plane is dropped, its area weighted by the in-plane share of the normal, a
simplification of 3-D RFT). RFT has no rate dependence, so at rest its force is undefined; the
force is faded in with ``tanh(|v| / v0)`` (``V0_M_S`` = 5 mm/s), which makes a loaded foot
creep slowly downwards (the sand yields) instead of jumping between the signs of a
discontinuous law. The forces are applied as external forces on the feet each physics step
(:meth:`SandFeet.apply`); the tank's rigid floor stays as the contact below the layer.

**Leading side, continuous in direction.** With a sharp leading-side switch an element's
whole stress appears or vanishes when its normal crosses the plane perpendicular to the
velocity, so the foot's net force jumps (by about 1/20 of it for 48 elements) as the
velocity turns. The continuous sphere has no such jumps (the leading hemisphere turns with
the velocity), so on a sphere each element counts by its leading share: the element taken as
a flat disc of its area (a cap of angular radius ``asin`` :func:`element_cap_sin`, 17 deg for
48 elements), the fraction of the disc on the leading side (:func:`leading_share`; 1 for an
element whose centre is more than its radius ahead, 0 behind, 1/2 on the dividing circle).
Stress law, coefficients, ``zeta``, buoyancy and elements are unchanged; the plate function
:func:`element_forces` keeps the sharp switch by default (``cap_sin=0``).

**Time stepping: backward Euler in the foot's velocity.** The fade makes the force stiff in
the velocity: below ``v0`` it is a damper ``c ~ G / v0`` (``G`` the unfaded force; 0.17 N
for a standing foot 7 mm deep, so ``c ~ 33`` N s/m, and several times more under the walking
load), acting on a foot whose effective mass across the leg is about 3 g (25-45 g along it,
where the leg's axial damping is taken implicitly by the integrator). ``c dt / m ~ 11`` at
1 ms (an explicit damper reverses the velocity above 1 and grows above 2), so a force from
the velocity at the start of the step reversed the foot's velocity every step; bounded only
by the tanh, the
chatter made the sand walk's speed change by 7-16 % between dt = 1 ms and 0.5 ms.
:meth:`SandFeet.apply` therefore evaluates RFT at the velocity at the *end* of the step (the
positions stay those at its start). After ``mj_step1`` it asks MuJoCo for the step without
sand forces (actuation, smooth acceleration and the constraint forces), giving the feet
centres' free end velocities ``v_free = J (qvel + dt H^-1 (qfrc_smooth + qfrc_constraint))``
and their response to an impulse, ``A = dt J H^-1 J^T`` with ``H = M + dt D`` (``D`` the dofs'
damping, as the implicitfast and Euler integrators take it; fluid-force derivatives are
left out), and solves

    u = V(F_rft(u))       (both feet together when both are in the sand)

for the end velocities ``u``, where ``V(F)`` is the step MuJoCo will take with the sand's
forces and torques in ``xfrc_applied``: its acceleration and constraint stages are run for
each trial force (:meth:`SandFeet._end_velocity`), so the floor's contact force responds to
the sand's force as it will in ``mj_step2``. (The first version held the constraint forces
at their sand-free value, ``V(F) = v_free + A F``. Once a foot had sunk through the layer
onto the tank bottom, that solved for a velocity of about 1 mm/s which the contact then
stopped, so the force was that of a velocity the foot never had, an error that did not
shrink with the step: the sand walk lost 0.04-0.07 cm/s (11-28 %) of its speed per halving
of the step down to 0.0156 ms. ``SandFeet(constraint_aware=False)`` keeps that solve to show it.) The Newton
Jacobian is ``I - A_c C`` with ``A_c`` the feet's mobility with the active constraint rows
responding as quadratic ones (:meth:`SandFeet._constrained_mobility`); the solve is damped
Newton (finite-difference Jacobian with a step
relative to ``min(|u|, v0)``, halving the step until the residual drops; the first guess is a
Newton step from the last step's solution with its force and Jacobian, which alone meets the
tolerance in about 2 of 3 walking steps). The tolerance, ``NEWTON_TOL`` v0 = 50 um/s on the
velocity, bounds the force's error by about 1 % of the unfaded force. Where the force is
still not smooth in ``u`` (presumably a velocity turning through the vertical, where the
elements' planes turn with it) Newton stops at its cap or when halving no longer helps, with
the best iterate (in a 2-cycle walk at 1 ms: residual below 0.01 v0 in 90 % of the steps,
below 0.04 v0 in 99 %, at most 0.2 v0). ``H^-1`` comes from MuJoCo's sparse factorisation of
``M`` with ``dt D`` added to its diagonal (``A`` and ``J H^-1 q`` from its half solve), ``M``
and mj_step1's factor put back before ``mj_step2``. Each force evaluation takes every element
of the wet feet, at ``u`` and at its three probes, in one vectorised call
(:func:`_rft_grid`: the law of :func:`element_forces` with the smooth leading share, in
fewer numpy calls; tests hold it to the per-element path within 1e-12). The force and torque
applied are those of the elements at ``u`` (the torque is the elements' own, not rescaled;
the foot's spin is taken at the start of the step). As
dt -> 0, ``A -> 0`` and this is the explicit force (first order in dt); at any dt a foot
the sand can stop within the step ends it at a small velocity of its own sign instead of
reversing (tests: a 3 g ball at dt = 5 ms .. 1 s). ``SandFeet(implicit=False)`` keeps the
explicit force for comparison.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import mujoco
import numpy as np
from scipy.linalg import lapack

from octolib.core.fluid import WATER

# generic coefficients of Li et al. 2013 (supplement Table S2); key (m, n): phase 2 m beta + n gamma
A = {(0, 0): 0.206, (1, 0): 0.169}
B = {(1, 1): 0.212, (0, 1): 0.358, (-1, 1): 0.055}
C = {(1, 1): -0.124, (0, 1): 0.253, (-1, 1): 0.007}
D = {(1, 0): 0.088}
ZETA_DRY_N_CM3 = 0.8  # assumed dry-sand scale (see the module docstring)
GRAIN_DENSITY_KG_M3 = 2650.0  # quartz
V0_M_S = 0.005  # speed over which the rate-free RFT force fades in
FD_STEP = 0.02  # finite-difference step of the Newton Jacobian, in units of v0
NEWTON_TOL = 1e-2  # velocity residual of the implicit solve, in units of v0
NEWTON_MAX_ITER = 16
NEWTON_HALVINGS = 6


def alpha_generic(beta: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(alpha_x, alpha_z) of the generic fit (dimensionless; x zeta gives N/cm^3) at plate
    angle ``beta`` and intrusion angle ``gamma`` (rad, each in [-pi/2, pi/2]): the series
    sum over (m, n) of the coefficients at phase 2 m beta + n gamma."""
    beta, gamma = np.asarray(beta, float), np.asarray(gamma, float)
    az = 0.0
    ax = 0.0
    for (m, n), a in A.items():
        az = az + a * np.cos(2 * m * beta + n * gamma)
    for (m, n), b in B.items():
        az = az + b * np.sin(2 * m * beta + n * gamma)
    for (m, n), c in C.items():
        ax = ax + c * np.cos(2 * m * beta + n * gamma)
    for (m, n), d in D.items():
        ax = ax + d * np.sin(2 * m * beta + n * gamma)
    shape = np.broadcast(beta, gamma).shape
    return np.broadcast_to(ax, shape).copy(), np.broadcast_to(az, shape).copy()


def _series(c2b, s2b, cg, sg):
    """:func:`alpha_generic` from cos/sin of 2 beta and of gamma (no trigonometric calls)."""
    cp, sp = c2b * cg - s2b * sg, s2b * cg + c2b * sg  # 2 beta + gamma
    cm, sm = c2b * cg + s2b * sg, c2b * sg - s2b * cg  # -2 beta + gamma
    az = A[(0, 0)] + A[(1, 0)] * c2b + B[(1, 1)] * sp + B[(0, 1)] * sg + B[(-1, 1)] * sm
    ax = C[(1, 1)] * cp + C[(0, 1)] * cg + C[(-1, 1)] * cm + D[(1, 0)] * s2b
    return ax, az


@dataclass(frozen=True)
class SandMedium:
    """A submerged granular medium for RFT: ``zeta_dry_n_cm3`` the dry vertical-penetration
    slope (N/cm^3), ``scale`` a factor on it (the identification's unknown), grain and water
    densities (kg/m^3), ``v0_m_s`` the fade-in speed."""

    zeta_dry_n_cm3: float = ZETA_DRY_N_CM3
    scale: float = 1.0
    grain_density_kg_m3: float = GRAIN_DENSITY_KG_M3
    water_density_kg_m3: float = WATER.density_kg_m3
    v0_m_s: float = V0_M_S

    def __post_init__(self) -> None:
        if not (self.zeta_dry_n_cm3 > 0 and self.scale >= 0 and self.v0_m_s > 0):
            raise ValueError(f"sand medium {self}: zeta and v0 must be > 0, scale >= 0")
        if not self.grain_density_kg_m3 > self.water_density_kg_m3:
            raise ValueError(
                f"grain density {self.grain_density_kg_m3} kg/m^3 must exceed the "
                f"water's {self.water_density_kg_m3} (the sand would float)"
            )

    @property
    def buoyancy_factor(self) -> float:
        """(rho_grain - rho_water) / rho_grain: how much of the dry stress stays under water."""
        return (self.grain_density_kg_m3 - self.water_density_kg_m3) / self.grain_density_kg_m3

    @property
    def zeta_n_m3(self) -> float:
        """Submerged vertical-penetration slope, N per m^2 of plate per m of depth (N/m^3)."""
        return self.zeta_dry_n_cm3 * 1e6 * self.scale * self.buoyancy_factor

    def as_dict(self) -> dict:
        return asdict(self)


def leading_share(cos_nv: np.ndarray, cap_sin: float) -> np.ndarray:
    """Share of a small element's area on the leading side of a sphere: the element taken as
    a flat disc of angular radius ``asin(cap_sin)`` centred at ``cos_nv`` = normal . v_hat
    (the sine of its centre's elevation over the great circle that splits leading from
    trailing); the disc-segment area fraction, 0 .. 1, continuous in the velocity's
    direction. ``cap_sin`` = 0 is the sharp switch (1 where ``cos_nv`` > 0, else 0)."""
    c = np.asarray(cos_nv, float)
    if cap_sin <= 0:
        return (c > 0).astype(float)
    x = np.minimum(np.maximum(c / cap_sin, -1.0), 1.0)
    return 0.5 + (np.arcsin(x) + x * np.sqrt(1 - x * x)) / np.pi


def element_forces(
    normal: np.ndarray,
    velocity: np.ndarray,
    depth_m: np.ndarray,
    area_m2: np.ndarray,
    medium: SandMedium,
    fade: bool = True,
    cap_sin: float = 0.0,
) -> np.ndarray:
    """RFT force (N) on plate elements, shape (n, 3) world (z up).

    ``normal`` (n, 3) outward unit normals; ``velocity`` (n, 3) m/s; ``depth_m`` (n,) below
    the surface (<= 0: out of the sand, no force); ``area_m2`` (n,). Only leading elements
    (normal . velocity > 0) feel a force; with ``cap_sin`` > 0 each element's area counts by
    its :func:`leading_share` instead. ``fade`` multiplies by tanh(|v| / v0)."""
    n = np.atleast_2d(np.asarray(normal, float))
    v = np.atleast_2d(np.asarray(velocity, float))
    depth = np.atleast_1d(np.asarray(depth_m, float))
    area = np.broadcast_to(np.asarray(area_m2, float), depth.shape)
    scale = medium.zeta_n_m3 * np.where(depth > 0, depth, 0.0) * area
    return _rft_rows(n, v, scale, medium.v0_m_s if fade else 0.0, cap_sin)


def _rft_rows(
    n: np.ndarray, v: np.ndarray, scale_n: np.ndarray, v0_m_s: float, cap_sin: float
) -> np.ndarray:
    """:func:`element_forces` on prepared rows: ``scale_n`` (n,) = zeta depth area (N; 0 out
    of the sand), ``v0_m_s`` the fade speed (0: no fade). No masking: trailing, resting and
    dry rows get exactly zero."""
    vx, vy, vz = v[:, 0], v[:, 1], v[:, 2]
    vh = np.hypot(vx, vy)
    speed = np.hypot(vh, vz)
    moving = speed > 0
    inv_speed = np.where(moving, 1.0 / np.where(moving, speed, 1.0), 0.0)
    nv = n[:, 0] * vx + n[:, 1] * vy + n[:, 2] * vz
    share = leading_share(nv * inv_speed, cap_sin) * moving
    vertical = vh <= 1e-9 * speed
    if vertical.any():  # straight up or down: the normal's horizontal part sets the plane
        nh_len = np.hypot(n[:, 0], n[:, 1])
        flat = nh_len <= 1e-12
        vx = np.where(vertical, np.where(flat, 1.0, n[:, 0]), vx)
        vy = np.where(vertical, np.where(flat, 0.0, n[:, 1]), vy)
        vh_dir = np.hypot(vx, vy)
    else:
        vh_dir = vh
    inv_vh = 1.0 / np.where(vh_dir > 0, vh_dir, 1.0)
    ex, ey = vx * inv_vh, vy * inv_vh
    n_h = n[:, 0] * ex + n[:, 1] * ey
    n_z = n[:, 2]
    inplane2 = n_h**2 + n_z**2
    inv_in2 = 1.0 / np.maximum(inplane2, 1e-300)
    # beta = atan2(n_h, -n_z) folded into [-pi/2, pi/2] and gamma = atan2(-v_z, v_h); the
    # series needs only cos/sin of 2 beta (blind to the fold) and of gamma
    c2b = (n_z**2 - n_h**2) * inv_in2
    s2b = -2 * n_h * n_z * inv_in2
    cg, sg = vh * inv_speed, -v[:, 2] * inv_speed
    ax, az = _series(c2b, s2b, cg, sg)
    mag = scale_n * share * np.sqrt(inplane2)
    if v0_m_s > 0:
        mag = mag * np.tanh(speed / v0_m_s)
    fh = -ax * mag
    out = np.empty_like(v)
    out[:, 0], out[:, 1], out[:, 2] = fh * ex, fh * ey, az * mag
    return out


_ELEMENTS: dict[int, np.ndarray] = {}


def sphere_elements(n: int = 48) -> tuple[np.ndarray, float]:
    """Unit outward normals of ``n`` near-equal-area elements of a sphere (Fibonacci lattice),
    shape (n, 3), and each one's share of the surface (1/n)."""
    if n < 4:
        raise ValueError(f"n={n}: a sphere needs at least 4 elements")
    if n not in _ELEMENTS:
        k = np.arange(n) + 0.5
        z = 1 - 2 * k / n
        r = np.sqrt(1 - z**2)
        phi = np.pi * (1 + 5**0.5) * k
        _ELEMENTS[n] = np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
        _ELEMENTS[n].flags.writeable = False
    return _ELEMENTS[n], 1.0 / n


def element_cap_sin(n: int) -> float:
    """Sine of the angular radius of a spherical cap with 1/n of the sphere's area
    (1 - cos = 2 / n): the size of one of :func:`sphere_elements`' elements."""
    c = 1 - 2 / n
    return float(np.sqrt(1 - c * c))


def sphere_force(
    center_m: np.ndarray,
    radius_m: float,
    lin_vel: np.ndarray,
    ang_vel: np.ndarray,
    surface_z_m: float,
    medium: SandMedium,
    n: int = 48,
    fade: bool = True,
    smooth_lead: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(force (3,) N, torque (3,) N m about ``center_m``) of RFT on a sphere foot.
    ``smooth_lead`` counts each element by its :func:`leading_share` (continuous in the
    velocity's direction); ``False`` is the sharp leading-side switch."""
    normals, share = sphere_elements(n)
    rel = radius_m * normals
    depth = surface_z_m - (float(center_m[2]) + rel[:, 2])
    sub = depth > 0
    if not sub.any():
        return np.zeros(3), np.zeros(3)
    rel, depth, nrm = rel[sub], depth[sub], normals[sub]
    w = np.asarray(ang_vel, float)
    vel = np.asarray(lin_vel, float) + np.column_stack(
        [
            w[1] * rel[:, 2] - w[2] * rel[:, 1],
            w[2] * rel[:, 0] - w[0] * rel[:, 2],
            w[0] * rel[:, 1] - w[1] * rel[:, 0],
        ]
    )
    f = element_forces(
        nrm,
        vel,
        depth,
        4 * np.pi * radius_m**2 * share,
        medium,
        fade,
        element_cap_sin(n) if smooth_lead else 0.0,
    )
    tau = np.array(
        [
            (rel[:, 1] * f[:, 2] - rel[:, 2] * f[:, 1]).sum(),
            (rel[:, 2] * f[:, 0] - rel[:, 0] * f[:, 2]).sum(),
            (rel[:, 0] * f[:, 1] - rel[:, 1] * f[:, 0]).sum(),
        ]
    )
    return f.sum(axis=0), tau


_ROLL1, _ROLL2 = np.array([1, 2, 0]), np.array([2, 0, 1])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (shape (..., 3)); ``np.cross`` costs more for small arrays."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a[..., _ROLL1] * b[..., _ROLL2] - a[..., _ROLL2] * b[..., _ROLL1]


# the generic series regrouped for :func:`_rft_grid`: -alpha_x = cg (X1 c2b + X0) + s2b (X2 sg + X3)
# and alpha_z = Z0 + Z1 c2b + Z2 s2b cg + sg (Z3 c2b + Z4) (the phases 2 beta +- gamma expanded)
_X1, _X0 = -(C[(1, 1)] + C[(-1, 1)]), -C[(0, 1)]
_X2, _X3 = -(C[(-1, 1)] - C[(1, 1)]), -D[(1, 0)]
_Z0, _Z1 = A[(0, 0)], A[(1, 0)]
_Z2, _Z3, _Z4 = B[(1, 1)] - B[(-1, 1)], B[(1, 1)] + B[(-1, 1)], B[(0, 1)]


def _rft_grid(
    normal: tuple[np.ndarray, ...], vel: np.ndarray, scale_pi: np.ndarray, v0_m_s: float
) -> np.ndarray:
    """:func:`_rft_rows` with the smooth leading share and the fade, laid out for
    :class:`SandFeet`: ``vel`` (3, P, M) m/s holds P velocity probes of the same M elements;
    ``normal`` = (normals (3, 1, M), n_z, n_z^2, -2 n_z (each (M,)), 1 / cap) with ``cap``
    the :func:`element_cap_sin`; ``scale_pi`` (M,) = zeta depth area / pi (N). Returns the
    forces (3, P, M), N. The same law and arithmetic in about 60 numpy calls instead of
    100 (at these sizes a call's overhead costs more than its arithmetic); resting rows get
    zero through the fade (``v0_m_s`` > 0)."""
    nrm, nz, nz2, nzm2, inv_cap = normal
    vx, vy, vz = vel
    sq = vel * vel
    vh2 = sq[0] + sq[1]
    vh = np.sqrt(vh2)
    speed = np.sqrt(vh2 + sq[2])
    inv_s = 1.0 / np.maximum(speed, 1e-300)
    cg = vh * inv_s  # cos gamma; below 1e-9: moving straight up or down
    nvp = nrm * vel
    nv_h = nvp[0] + nvp[1]
    x = (nv_h + nvp[2]) * (inv_s * inv_cap)  # normal . v_hat / cap
    np.maximum(x, -1.0, out=x)
    np.minimum(x, 1.0, out=x)
    lead = np.arcsin(x) + x * np.sqrt(1.0 - x * x)  # pi (leading share - 1/2)
    if cg.min() <= 1e-9:  # straight up or down: the normal's horizontal part sets the plane
        vertical = cg <= 1e-9
        nx, ny = nrm[0, 0], nrm[1, 0]
        flat = np.hypot(nx, ny) <= 1e-12
        hx = np.where(vertical, np.where(flat, 1.0, nx), vx)
        hy = np.where(vertical, np.where(flat, 0.0, ny), vy)
        inv_h = 1.0 / np.hypot(hx, hy)
        ex, ey = hx * inv_h, hy * inv_h
        nh = nx * ex + ny * ey
    else:
        inv_h = 1.0 / vh
        ex, ey = vx * inv_h, vy * inv_h
        nh = nv_h * inv_h
    nh2 = nh * nh
    q = nh2 + nz2
    inv_q = 1.0 / np.maximum(q, 1e-300)
    c2b = (nz2 - nh2) * inv_q
    s2b = nh * nzm2 * inv_q
    sg = vz * -inv_s
    mag = scale_pi * (lead + np.pi / 2) * np.sqrt(q) * np.tanh(speed * (1 / v0_m_s))
    out = np.empty_like(vel)
    fh = (cg * (_X1 * c2b + _X0) + s2b * (_X2 * sg + _X3)) * mag  # -alpha_x |F|
    np.multiply(fh, ex, out=out[0])
    np.multiply(fh, ey, out=out[1])
    np.multiply(_Z0 + _Z1 * c2b + _Z2 * s2b * cg + sg * (_Z3 * c2b + _Z4), mag, out=out[2])
    return out


@dataclass(frozen=True)
class _WetSet:
    """Constants of one set of wet feet for :meth:`SandFeet._solve` (k feet, n elements each,
    M = k n): ``rel`` (3, k, n) the elements' centres from the feet's, ``rel_a`` / ``rel_b``
    its components rolled by 1 / 2 (for cross products), ``normal`` the element normals
    for :func:`_rft_grid`, ``zeta_area`` (k, 1) zeta times an element's area / pi (N/m),
    ``eye`` (3 k, 3 k) the identity of the Newton matrix ``I - A C``, ``blocks``
    (k, 1, k, 1) the identity that lays the feet's Jacobians on the diagonal,
    ``radii`` (k,) m, ``spin`` (3 n, 3) the cross-product matrices w -> w x normal."""

    feet: list[int]
    geoms: np.ndarray
    bodies: np.ndarray
    rel: np.ndarray
    rel_a: np.ndarray
    rel_b: np.ndarray
    normal: tuple[np.ndarray, ...]
    zeta_area: np.ndarray
    eye: np.ndarray
    blocks: np.ndarray
    radii: np.ndarray
    spin: np.ndarray


def _gesv(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with M x = b by LAPACK's gesv (as ``np.linalg.solve``, without its overhead)."""
    lu, piv, x, info = lapack.dgesv(M, b)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular Newton matrix in the sand force (gesv info {info})")
    return x


# probe p of the finite-difference Jacobian adds h e_(p-1) to the velocity: _PROBE[c, p]
_PROBE = np.vstack([np.zeros(3), np.eye(3)]).T.copy()


class SandFeet:
    """Applies RFT to sphere feet of a compiled model: :meth:`apply` writes each foot's force
    and torque into ``data.xfrc_applied`` of its body (at the body's centre of mass).

    ``implicit`` (default) solves for the force at the end-of-step velocity (backward Euler,
    see the module docstring); ``implicit=False`` is the explicit force from the velocity at
    the start of the step (kept to show the difference; it does not converge in ``dt``).
    ``constraint_aware`` (default) solves with the floor's contact force responding to the
    sand's; ``False`` holds it at its sand-free value (the first version, kept to show the
    error it makes once a foot rests on the tank bottom)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        foot_geoms: list[int],
        surface_z_m: float,
        medium: SandMedium,
        n: int = 48,
        implicit: bool = True,
        constraint_aware: bool = True,
    ):
        self.model, self.geoms = model, [int(g) for g in foot_geoms]
        self.bodies = [int(model.geom_bodyid[g]) for g in self.geoms]
        self.radii = [float(model.geom_size[g, 0]) for g in self.geoms]
        self.surface_z_m, self.medium, self.n = float(surface_z_m), medium, n
        self.implicit = bool(implicit)
        self.constraint_aware = bool(constraint_aware)
        if self.implicit and model.opt.integrator not in (
            mujoco.mjtIntegrator.mjINT_EULER,
            mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        ):
            raise ValueError(
                f"integrator {model.opt.integrator}: the implicit sand force "
                "models Euler or implicitfast (damping implicit, M + dt D)"
            )
        self._diag = model.M_rowadr + model.M_rownnz - 1  # diagonal of the sparse M (CSR)
        if self.implicit:  # the layout :meth:`mobility` relies on (rows end at the diagonal)
            d = mujoco.MjData(model)
            mujoco.mj_forward(model, d)
            full = np.zeros((model.nv, model.nv))
            mujoco.mj_fullM(model, d, full)
            if not np.array_equal(d.M[self._diag], np.diag(full)):
                raise RuntimeError(
                    "MuJoCo's sparse inertia layout is not the one expected "
                    "(row ends at the diagonal); the implicit sand force needs it"
                )
        nf = len(self.geoms)
        self._geom_ids, self._body_ids = np.array(self.geoms, int), np.array(self.bodies, int)
        # the lowest element's height above its foot's centre
        self._reach = [r * float(sphere_elements(n)[0][:, 2].min()) for r in self.radii]
        self._vel = np.zeros((nf, 6))  # mj_objectVelocity's rows: (angular, linear)
        self._rhs = np.empty((1 + 3 * nf, model.nv))  # mobility's right-hand sides
        self._X = np.empty_like(self._rhs)
        self._dt_damping = model.opt.timestep * model.dof_damping
        self._wet_sets: dict[tuple[int, ...], _WetSet] = {}
        self.last_force_n = np.zeros((nf, 3))
        self.last_iterations = 0  # Newton iterations of the last implicit solve
        self.last_residual_m_s = 0.0  # its velocity residual (max norm)
        self._last_u = None  # (time, feet, u, C, F) of the last solve: a warm start

    def apply(self, data: mujoco.MjData) -> None:
        """Set the feet's external forces (call after ``mj_step1``, before ``mj_step2``).

        Explicit: from the positions and velocities at the start of the step. Implicit: from
        the positions at the start and the velocities at the end of the step."""
        xfrc = data.xfrc_applied
        xfrc[self._body_ids] = 0.0
        self.last_force_n[:] = 0.0
        self.last_iterations, self.last_residual_m_s = 0, 0.0
        z = data.geom_xpos[:, 2]
        wet = [i for i, g in enumerate(self.geoms) if z[g] + self._reach[i] < self.surface_z_m]
        if not wet:  # no element under the surface
            return
        for j, i in enumerate(wet):
            mujoco.mj_objectVelocity(
                self.model, data, mujoco.mjtObj.mjOBJ_GEOM, self.geoms[i], self._vel[j], 0
            )
        vel = self._vel[: len(wet)]
        if self.implicit:
            force, torque = self._solve(data, wet, vel[:, :3])
        else:
            ft = [
                sphere_force(
                    data.geom_xpos[self.geoms[i]],
                    self.radii[i],
                    vel[j, 3:],
                    vel[j, :3],
                    self.surface_z_m,
                    self.medium,
                    self.n,
                )
                for j, i in enumerate(wet)
            ]
            force, torque = np.array([f for f, _ in ft]), np.array([t for _, t in ft])
        bodies = self._body_ids[wet]
        # about the bodies' centres of mass, where xfrc_applied acts
        arm_m = data.geom_xpos[self._geom_ids[wet]] - data.xipos[bodies]
        xfrc[bodies, :3] = force
        xfrc[bodies, 3:] = torque + _cross(arm_m, force)
        self.last_force_n[wet] = force

    def mobility(self, data: mujoco.MjData, wet: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(v_free (3k,) m/s, A (3k, 3k) m/s per N) of the ``k`` feet ``wet``: the centres'
        velocities at the end of this step without sand forces, and their change per force
        held on the centres over the step, ``A = dt J (M + dt D)^-1 J^T`` (``D`` the dofs'
        damping, which the Euler and implicitfast integrators take implicitly). ``data`` must
        be after ``mj_step1`` with the feet's ``xfrc_applied`` zero; this runs the actuation,
        acceleration and constraint stages (``mj_step2`` runs them again with the forces)."""
        m, dt = self.model, self.model.opt.timestep
        mujoco.mj_fwdActuation(m, data)
        mujoco.mj_fwdAcceleration(m, data)
        mujoco.mj_fwdConstraint(m, data)
        rhs, X = self._rhs[: 1 + 3 * len(wet)], self._X[: 1 + 3 * len(wet)]
        np.add(data.qfrc_smooth, data.qfrc_constraint, out=rhs[0])
        for k, i in enumerate(wet):
            mujoco.mj_jacGeom(m, data, rhs[1 + 3 * k : 4 + 3 * k], None, self.geoms[i])
        # H = L' D L by MuJoCo's sparse factorisation (dt D added to the diagonal of M),
        # then M and its factor (mj_step1's, copied) put back as mj_step2 expects them.
        # With Z = D^-1/2 L'^-1 [q; J^T], J H^-1 J^T = Z_J Z_J^T and J H^-1 q = Z_J Z_q.
        diag = self._diag
        saved = data.M[diag]
        factor = data.qLD.copy(), data.qLDiagInv.copy()
        data.M[diag] = saved + self._dt_damping
        mujoco.mj_factorM(m, data)
        mujoco.mj_solveM2(m, data, X, rhs, np.sqrt(data.qLDiagInv))
        Z = X[1:]
        v_free, A = rhs[1:] @ data.qvel + dt * (Z @ X[0]), dt * (Z @ Z.T)
        if self.constraint_aware:  # J H^-1 for :meth:`_constrained_mobility`
            mujoco.mj_solveM(m, data, Z, rhs[1:])
        data.M[diag] = saved
        data.qLD[:], data.qLDiagInv[:] = factor
        return v_free, A

    def _wet_set(self, wet: list[int]) -> _WetSet:
        """The constants of the wet feet ``wet`` (made once per set)."""
        key = tuple(wet)
        if key not in self._wet_sets:
            normals, share = sphere_elements(self.n)
            radii = np.array([self.radii[i] for i in wet])
            rel = np.ascontiguousarray((radii[:, None, None] * normals[None]).transpose(2, 0, 1))
            k = len(wet)
            # (w x n)_c = sum_d spin[c, e, d] w_d for element e's unit normal n
            nx, ny, nz = normals.T
            zero = np.zeros_like(nx)
            spin = (
                np.array([[zero, nz, -ny], [-nz, zero, nx], [ny, -nx, zero]])
                .transpose(0, 2, 1)
                .reshape(3 * self.n, 3)
            )
            nrm = np.ascontiguousarray(np.tile(normals, (k, 1)).T)  # (3, k n)
            normal = (nrm[:, None], nrm[2], nrm[2] ** 2, -2 * nrm[2], 1 / element_cap_sin(self.n))
            self._wet_sets[key] = _WetSet(
                feet=list(wet),
                geoms=self._geom_ids[wet],
                bodies=self._body_ids[wet],
                rel=rel,
                rel_a=rel[_ROLL1].copy(),
                rel_b=rel[_ROLL2].copy(),
                normal=normal,
                zeta_area=(self.medium.zeta_n_m3 * 4 * np.pi * radii**2 * share / np.pi)[:, None],
                eye=np.eye(3 * k),
                blocks=np.eye(k)[:, None, :, None],
                radii=radii,
                spin=spin,
            )
        return self._wet_sets[key]

    def _start(
        self,
        data: mujoco.MjData,
        wet: list[int],
        v_free: np.ndarray,
        A: np.ndarray,
        eye: np.ndarray,
    ) -> np.ndarray:
        """The Newton start of :meth:`_solve`: a Newton step off the last step's solution
        where the same feet were wet, else the last end velocity of the feet that were, else
        ``v_free``."""
        u = v_free.copy()
        prev = self._last_u
        if (
            prev is not None
            and abs(prev[0] + self.model.opt.timestep - data.time) < 1e-3 * self.model.opt.timestep
        ):
            if prev[1] == tuple(wet):  # predictor: a Newton step with the last step's F, C
                u_p, C_p, F_p = prev[2:]
                u = u_p + _gesv(eye - A @ C_p, v_free + A @ F_p - u_p)
            else:  # the last end velocity of the feet that were wet
                for j, i in enumerate(wet):
                    if i in prev[1]:
                        jp = prev[1].index(i)
                        u[3 * j : 3 * j + 3] = prev[2][3 * jp : 3 * jp + 3]
        return u

    def _elements(
        self, data: mujoco.MjData, wet: list[int], ang: np.ndarray
    ) -> tuple[_WetSet, np.ndarray, np.ndarray]:
        """(constants, ``scale_pi`` (k n,) N, element spin velocities (3, 1, k, n) m/s) of
        the feet ``wet`` at this state (angular velocities ``ang`` (k, 3), rad/s)."""
        ws = self._wet_set(wet)
        k, n = len(wet), self.n
        depth = self.surface_z_m - data.geom_xpos[ws.geoms, 2][:, None] - ws.rel[2]
        scale_pi = (ws.zeta_area * np.maximum(depth, 0.0)).ravel()  # zeta depth area / pi
        # w x rel for every element: the unit normals' cross-product matrices times r w
        spin = (ws.spin @ (ang.T * ws.radii)).reshape(3, 1, n, k).transpose(0, 1, 3, 2)
        return ws, scale_pi, spin

    def _force_jacobian(
        self, ws: _WetSet, scale_pi: np.ndarray, spin: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F (3k,) N, C = dF/du (3k, 3k) N s/m, element forces at u (3, k n) N) at the
        feet's centre velocities ``u`` (3k,): one :func:`_rft_grid` call for u and its three
        forward finite-difference probes u + h e_a (h = ``FD_STEP`` min(|u|, v0) per foot;
        the force is about homogeneous of degree 1 in u below v0)."""
        k, n, v0 = len(ws.feet), self.n, self.medium.v0_m_s
        uk = u.reshape(k, 3)
        lo = 1e-6 * v0
        h = np.array(
            [
                FD_STEP * min(max(math.sqrt(a * a + b * b + c * c), lo), v0)
                for a, b, c in uk.tolist()
            ]
        )
        probe = uk.T[:, None, :, None] + _PROBE[:, :, None, None] * h[:, None]
        vel = (probe + spin).reshape(3, 4, k * n)  # (component, probe, element)
        rows = _rft_grid(ws.normal, vel, scale_pi, v0)
        f = rows.reshape(3, 4, k, n).sum(axis=3)  # (component, probe, foot)
        dfdu = (f[:, 1:] - f[:, :1]) * (1.0 / h)  # (component b, probe a, foot)
        if k == 1:
            C = dfdu[:, :, 0]
        else:  # block diagonal: a foot's force depends on its own velocity
            C = (dfdu.transpose(2, 0, 1)[:, :, None, :] * ws.blocks).reshape(3 * k, 3 * k)
        return f[:, 0].T.ravel(), C, rows[:, 0]

    def _solve(
        self, data: mujoco.MjData, wet: list[int], ang: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(force (k, 3) N, torque (k, 3) N m about the centres) on the feet ``wet`` (angular
        velocities ``ang`` (k, 3), rad/s) at the end-of-step centre velocities u with
        ``u = V(F_rft(u))`` (MuJoCo's own step with the constraint forces responding,
        :meth:`_end_velocity`; ``constraint_aware=False``: ``V(F) = v_free + A F``): damped
        Newton with a finite-difference Jacobian of the force (:meth:`_force_jacobian`),
        started from a Newton step off the last step's solution (its force and Jacobian)
        where the same feet were wet, else from the last solution's or ``v_free``. The
        torque is that of the same element forces. Every foot's ``n`` elements are
        evaluated together (dry ones with zero depth give zero)."""
        v_free, A = self.mobility(data, wet)
        ws, scale_pi, spin = self._elements(data, wet, ang)
        if self.constraint_aware:
            J, P = self._feet_jacobians(wet)
            A = self._constrained_mobility(data, J, P, A)
            j_qvel = J @ data.qvel

        def evaluate(u):
            F, C, rows = self._force_jacobian(ws, scale_pi, spin, u)
            if self.constraint_aware:
                v_end = self._end_velocity(data, ws, P, j_qvel, F, rows)
                res = u - v_end
            else:
                res = u - v_free - A @ F
            return res, C, float(np.abs(res).max()), rows, F

        tol = NEWTON_TOL * self.medium.v0_m_s
        u = self._start(data, wet, v_free, A, ws.eye)
        res, C, err, rows, F = evaluate(u)
        it = 0
        while err > tol and it < NEWTON_MAX_ITER:
            it += 1
            du = _gesv(ws.eye - A @ C, -res)
            for _ in range(NEWTON_HALVINGS + 1):  # backtrack until the residual drops
                trial = evaluate(u + du)
                if trial[2] < err:
                    break
                du = 0.5 * du
            else:
                break
            u = u + du
            res, C, err, rows, F = trial
        self.last_iterations, self.last_residual_m_s = it, err
        self._last_u = (float(data.time), tuple(wet), u.copy(), C, F)
        return F.reshape(len(wet), 3), self._element_torque(ws, rows)

    def _element_torque(self, ws: _WetSet, rows: np.ndarray) -> np.ndarray:
        """Torque (k, 3) N m about the feet's centres of the element forces ``rows`` (3, k n)."""
        fr = rows.reshape(3, len(ws.feet), self.n)
        return (ws.rel_a * fr[_ROLL2] - ws.rel_b * fr[_ROLL1]).sum(axis=2).T

    def _feet_jacobians(self, wet: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """``J`` and ``P = J H^-1`` (3k, nv each) of the feet ``wet``: views of the rows
        :meth:`mobility` solved for this step (valid until its next call)."""
        k3 = 3 * len(wet)
        return self._rhs[1 : 1 + k3], self._X[1 : 1 + k3]

    def _constrained_mobility(
        self, data: mujoco.MjData, J: np.ndarray, P: np.ndarray, A: np.ndarray
    ) -> np.ndarray:
        """A_c (3k, 3k) m/s per N for a step with constraint rows, from the feet Jacobians
        ``J``, ``P = J H^-1`` and free mobility ``A`` of :meth:`mobility`: the
        feet's response to a force on their centres with the constraint force responding
        too, the rows not satisfied taken as quadratic with MuJoCo's ``efc_D`` (exact for
        sticking contacts, an approximation for sliding ones), so the accelerations are
        ``K^-1 (...)`` with ``K = M + J_c^T D_c J_c`` and

            A_c = dt J H^-1 M K^-1 J^T = A - dt (J H^-1 J_c^T) S^-1 (J_c M^-1 J^T),
            S = D_c^-1 + J_c M^-1 J_c^T   (Woodbury; M^-1 from MuJoCo's sparse factor).

        It serves as the Newton Jacobian only; the residual is MuJoCo's own step."""
        m, dt = self.model, self.model.opt.timestep
        active = data.efc_state[: data.nefc] != 0  # mjCNSTRSTATE_SATISFIED: no force
        if not active.any():
            return A
        Jc = np.zeros((data.nefc, m.nv))
        if mujoco.mj_isSparse(m):
            mujoco.mju_sparse2dense(
                Jc, data.efc_J, data.efc_J_rownnz, data.efc_J_rowadr, data.efc_J_colind
            )
        else:
            Jc[:] = data.efc_J.reshape(data.nefc, m.nv)
        Jc = np.ascontiguousarray(Jc[active])
        Y, W = np.empty_like(J), np.empty_like(Jc)
        mujoco.mj_solveM(m, data, Y, J)  # M^-1 J^T, as rows
        mujoco.mj_solveM(m, data, W, Jc)
        S = Jc @ W.T
        S[np.diag_indices(len(Jc))] += 1.0 / data.efc_D[active]
        return A - dt * (P @ Jc.T) @ _gesv(S, Jc @ Y.T)

    def _end_velocity(
        self,
        data: mujoco.MjData,
        ws: _WetSet,
        P: np.ndarray,
        j_qvel: np.ndarray,
        F: np.ndarray,
        rows: np.ndarray,
    ) -> np.ndarray:
        """The feet centres' end-of-step velocities (3k,) m/s when the sand's force ``F``
        (3k,) and its element torques act: MuJoCo's acceleration and constraint stages run
        with them in ``xfrc_applied``, then ``J (qvel + dt H^-1 (qfrc_smooth +
        qfrc_constraint))``: what ``mj_step2`` integrates under the Euler integrator (the
        twin's); under ``implicitfast`` the step also takes the derivatives of the fluid and
        actuator forces, which ``H = M + dt D`` leaves out (module docstring)."""
        m, dt = self.model, self.model.opt.timestep
        k = len(ws.feet)
        Fk = F.reshape(k, 3)
        arm_m = data.geom_xpos[ws.geoms] - data.xipos[ws.bodies]
        xfrc = data.xfrc_applied
        xfrc[ws.bodies, :3] = Fk
        xfrc[ws.bodies, 3:] = self._element_torque(ws, rows) + _cross(arm_m, Fk)
        mujoco.mj_fwdAcceleration(m, data)
        mujoco.mj_fwdConstraint(m, data)
        return j_qvel + dt * (P @ (data.qfrc_smooth + data.qfrc_constraint))
