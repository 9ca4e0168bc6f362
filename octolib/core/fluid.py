"""The fluids the robots move in, with one set of constants, and the shared fluid helpers.

Each medium is a :class:`Fluid` (density in kg/m^3, dynamic viscosity in Pa s). The octopus arm
and biped (Wu et al. 2022) work in fresh water at about 20 C; the snake twin (Li et al. 2023)
keeps the values its MuJoCo model was built with, which are a separate, named medium so that the
difference is visible rather than hidden in two modules.

Drag and added-mass helpers shared by the arm, the biped and the snake live here too; a module of
a robot imports its medium from here instead of defining its own.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fluid:
    """A fluid: ``density_kg_m3`` (kg/m^3) and dynamic ``viscosity_pa_s`` (Pa s)."""

    name: str
    density_kg_m3: float
    viscosity_pa_s: float

    @property
    def density(self) -> float:  # MuJoCo's name (``spec.option.density``)
        return self.density_kg_m3

    @property
    def viscosity(self) -> float:  # MuJoCo's name (``spec.option.viscosity``)
        return self.viscosity_pa_s


AIR = Fluid("air", density_kg_m3=1.204, viscosity_pa_s=1.81e-5)  # 20 C, 1 atm
WATER = Fluid("water", density_kg_m3=998.0, viscosity_pa_s=1.0e-3)  # fresh water, 20 C
# The snake twin's water (its model's original values, kept so its results do not move).
SNAKE_WATER = Fluid("snake_water", density_kg_m3=1000.0, viscosity_pa_s=0.0009)

FLUIDS: dict[str, Fluid] = {f.name: f for f in (AIR, WATER, SNAKE_WATER)}


def fluid(name: str) -> Fluid:
    """The fluid called ``name``; ``ValueError`` naming the choices otherwise."""
    try:
        return FLUIDS[name]
    except KeyError:
        raise ValueError(f"unknown fluid {name!r}: expected one of {', '.join(FLUIDS)}") from None


# -- added mass by shape (potential flow), per body axis ------------------------------------
# A body accelerated through still fluid drags fluid with it: F = (m + m_a) a per axis, and a
# rotation needs extra inertia I_a. MuJoCo's fluid models give drag and lift but neither term
# (tests/test_fluid.py), so the twins enter them as inertia. Axes are the body's own.


@dataclass(frozen=True)
class AddedMass:
    """Added mass of one body in its own axes: ``translation_kg`` (3,) along x, y, z and
    ``rotation_kg_m2`` (3,) about x, y, z (about its centre)."""

    translation_kg: tuple[float, float, float]
    rotation_kg_m2: tuple[float, float, float]

    def scaled(self, k: float) -> AddedMass:
        tx, ty, tz = (k * v for v in self.translation_kg)
        rx, ry, rz = (k * v for v in self.rotation_kg_m2)
        return AddedMass((tx, ty, tz), (rx, ry, rz))


def _check_positive(what: str, *values: float) -> None:
    if not all(v > 0 for v in values):
        raise ValueError(f"{what} must be positive, got {values}")


def _ellipsoid_alphas(a: float, b: float, c: float) -> tuple[float, float, float]:
    """Lamb's (1932, art. 114) integrals alpha_0, beta_0, gamma_0 of an ellipsoid with
    semi-axes a, b, c: abc times the integral over lambda of 1 / ((a_i^2 + l) Delta(l))."""
    import numpy as np
    from scipy.integrate import quad

    lo = 1e-6 * min(a, b, c) ** 2
    hi = 1e6 * max(a, b, c) ** 2

    def one(ai):
        def f(u):  # lambda = exp(u): the integrand spans many decades for a flat body
            lam = np.exp(u)
            delta = np.sqrt((a * a + lam) * (b * b + lam) * (c * c + lam))
            return a * b * c / ((ai * ai + lam) * delta) * lam

        mid = float(quad(f, np.log(lo), np.log(hi), limit=400)[0])
        head = a * b * c / (ai * ai * a * b * c) * lo  # integrand ~ constant below lo
        tail = a * b * c * 2 / 3 * hi**-1.5  # integrand ~ abc lambda^(-5/2) above hi
        return mid + head + tail

    return one(a), one(b), one(c)


def added_mass_ellipsoid(semi_axes_m: tuple[float, float, float], fluid: Fluid) -> AddedMass:
    """Potential-flow added mass of an ellipsoid with semi-axes (a, b, c) along its x, y, z
    (Lamb 1932, arts. 114-115, 373): along x ``alpha_0 / (2 - alpha_0) rho V``; about x
    ``rho V (b^2 - c^2)^2 (gamma_0 - beta_0) / (5 (2 (b^2 - c^2) + (b^2 + c^2) (beta_0 -
    gamma_0)))``, and cyclically. A sphere gets 1/2 rho V on each axis and no rotation term."""
    import numpy as np

    a, b, c = (float(v) for v in semi_axes_m)
    _check_positive("ellipsoid semi-axes", a, b, c)
    al = _ellipsoid_alphas(a, b, c)
    rho = fluid.density_kg_m3
    vol = 4 / 3 * np.pi * a * b * c
    tx, ty, tz = (rho * vol * x / (2 - x) for x in al)
    ax = (a, b, c)
    rot = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        d2 = ax[j] ** 2 - ax[k] ** 2
        den = 2 * d2 + (ax[j] ** 2 + ax[k] ** 2) * (al[j] - al[k])
        rot.append(
            0.0 if abs(d2) < 1e-12 * ax[j] ** 2 else rho * vol / 5 * d2**2 * (al[k] - al[j]) / den
        )
    rx, ry, rz = (float(r) for r in rot)
    return AddedMass((tx, ty, tz), (rx, ry, rz))


def added_mass_sphere(radius_m: float, fluid: Fluid) -> AddedMass:
    """A sphere: 1/2 rho V on every translation axis, none on rotation (potential flow)."""
    import numpy as np

    _check_positive("sphere radius", radius_m)
    m = 0.5 * fluid.density_kg_m3 * 4 / 3 * np.pi * radius_m**3
    return AddedMass((m, m, m), (0.0, 0.0, 0.0))


def added_mass_slender_segment(radius_m: float, length_m: float, fluid: Fluid) -> AddedMass:
    """A segment of length ``length_m`` of a slender circular body along its z axis (strip
    theory): across the axis rho pi r^2 L (a 2-D circle's added mass, coefficient 1), along it
    none (a slender body's axial added mass vanishes with its thickness ratio), about the
    transverse axes rho pi r^2 L^3 / 12 (its strips, about the segment's centre), none about
    its own axis (a circle spinning moves no ideal fluid)."""
    import numpy as np

    _check_positive("segment radius and length", radius_m, length_m)
    m = fluid.density_kg_m3 * np.pi * radius_m**2 * length_m
    i = m * length_m**2 / 12
    return AddedMass((m, m, 0.0), (i, i, 0.0))


def added_mass_box(half_sizes_m: tuple[float, float, float], fluid: Fluid) -> AddedMass:
    """A box, as the ellipsoid of its proportions and its volume (semi-axes = half sizes x
    (6 / pi)^(1/3)): a flat box gets a large added mass broadside and a small one edgewise."""
    import numpy as np

    s = (6 / np.pi) ** (1 / 3)
    return added_mass_ellipsoid(tuple(float(h) * s for h in half_sizes_m), fluid)
