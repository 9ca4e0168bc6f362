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
(:meth:`octolib.biped.sand_feet.SandFeet.apply`); the tank's rigid floor stays as the contact below the layer.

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

The feet's forces in a running model, solved at the end-of-step velocity, are
:class:`octolib.biped.sand_feet.SandFeet`'s.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from octolib.core.fluid import WATER

# generic coefficients of Li et al. 2013 (supplement Table S2); key (m, n): phase 2 m beta + n gamma
A = {(0, 0): 0.206, (1, 0): 0.169}
B = {(1, 1): 0.212, (0, 1): 0.358, (-1, 1): 0.055}
C = {(1, 1): -0.124, (0, 1): 0.253, (-1, 1): 0.007}
D = {(1, 0): 0.088}
ZETA_DRY_N_CM3 = 0.8  # assumed dry-sand scale (see the module docstring)
GRAIN_DENSITY_KG_M3 = 2650.0  # quartz
V0_M_S = 0.005  # speed over which the rate-free RFT force fades in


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
