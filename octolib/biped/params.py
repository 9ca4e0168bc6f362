"""The biped's parameters: the robot (:class:`BipedParams`), its floors, its integration.

Masses in kg, lengths in mm unless a name says m, forces in N; the modelling choices behind
the numbers are in :mod:`octolib.biped.twin`'s docstring.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import mujoco
import numpy as np

from octolib.arm import twin as arm_twin
from octolib.biped.legs import DEFAULT_BEND_READING, check_reading, leg_mass_volume, leg_params

G = 9.81
N_LEGS = 2
N_CABLES = 6
TANK_M = (0.80, 0.45, 0.45)  # inner length, width, depth of the paper's tank
FLOORS = ("flat", "sand")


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
# The default is the one notebook 04 chooses by the paper's text (float.headline_resolution):
# two full 3.5 cm balloons resting on the platform, both feet on the bottom, a standing twin
# that holds its pitch at rest; the mass is the statement that gives (0.695 kg, not 0.4).
DEFAULT_FLOAT_RESOLUTION = "3.5 cm balloons, mass raised"
FLOAT_RESOLUTIONS = ("balloons shrunk", "3.5 cm balloons, mass raised")


@dataclass(frozen=True)
class BipedParams:
    """The whole robot. Masses in kg, lengths in mm unless named _m, forces in N.

    Paper values: total mass 0.4 kg, height about 0.2 m, legs 150 mm at 7.63 deg, two
    balloons of radius 3.5 cm. They cannot all hold (:mod:`octolib.biped.float`): by default
    the balloons keep their 3.5 cm and the dry mass gives (:attr:`dry_mass_kg`, 0.695 kg at
    the paper's 0.41 N budget); ``float_resolution="balloons shrunk"`` keeps 0.4 kg instead.
    The platform's size and the leg spacing are not given in the text; they are chosen to fit
    two 15 mm legs side by side under a box holding six servos (see the module docstring for
    the stance, buoyancy and wet-weight choices).
    """

    leg: arm_twin.ArmParams = field(default_factory=leg_params)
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
    float_resolution: str = DEFAULT_FLOAT_RESOLUTION  # one of FLOAT_RESOLUTIONS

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
        rho = arm_twin.medium(self.medium).density
        rho_p = self.platform_density_kg_m3
        if not rho_p > rho:
            raise ValueError(f"platform_density_kg_m3={rho_p} must exceed the water's {rho}")
        leg_m, leg_v = leg_mass_volume(self.leg)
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
        leg_m, _ = leg_mass_volume(self.leg)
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
        rho = arm_twin.medium(self.medium).density if density is None else density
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
        rho = arm_twin.medium(self.medium).density
        _, leg_v = leg_mass_volume(self.leg)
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


def params_for_reading(reading: str, **changes) -> BipedParams:
    """The biped with legs calibrated under ``reading``; ``changes`` go to :class:`BipedParams`."""
    return BipedParams(leg=leg_params(reading), reading=check_reading(reading), **changes)


def with_params(params: BipedParams, **changes) -> BipedParams:
    return replace(params, **changes)
