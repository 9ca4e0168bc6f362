"""How the biped floats: the resolutions of the paper's buoyancy statements, each measured.

The paper states (Wu et al. 2022, Sec. on the biped): a height of "0.2 m", a mass of
"0.4 kg", two balloons "with a radius of 3.5 cm" placed "in a symmetrical position on the
robot platform", the robot balanced in the vertical direction, and an original state with
the legs slightly bent forward and both of them on the tank's bottom. It gives no platform
size, no part volume and no wet weight. Its own budget (0.4 kg x g = 3.92 N against the two
balloons' 3.52 N) leaves 0.41 N but counts no other part's displaced water; the twin's legs
(the stated 150 mm and 7.63 deg, radii 15 -> 5 mm) displace 102 cm^3 and lift 1.0 N by
themselves, so 0.4 kg with two full 3.5 cm balloons floats whatever the platform is made of
(:func:`float_arithmetic`). One statement must give. The resolutions (:data:`RESOLUTIONS`):

- ``balloons shrunk`` (the twin's default until the thirteenth round): 0.4 kg, wet weight
  0.41 N, the balloons given the radius whose lift leaves it (26.9 mm), their centres where
  3.5 cm balloons resting on the platform have theirs (a stalk);
- ``balloons shrunk, resting``: the same balloons resting on the platform (centres one
  shrunk radius above it): the balloons' height;
- ``balloons shrunk, platform 1,500 kg/m^3``: the unstated platform density chosen otherwise
  (servos of plastic cases rather than the default 3,000), a thicker platform;
- ``3.5 cm balloons, mass raised``: two full 3.5 cm balloons resting on the platform, the
  wet weight 0.41 N, the dry mass raised to what that needs (0.69 kg, all in the platform;
  :attr:`BipedParams.dry_mass_kg`): the twin's default (``BipedParams.float_resolution``),
  the headline of notebooks 04 and 05;
- ``3.5 cm balloons, mass raised, balloons 30 mm higher``: the same on 30 mm stalks.

The headline (:func:`headline_resolution`) is chosen by the paper's text and by what it
observed at rest, never by a walk: balloons of 3.5 cm resting on the platform, a positive
wet weight (both feet on the bottom), and a standing twin that holds its pitch with bending
legs (it stands at rest). Masses in kg, lengths in mm, forces in N, stiffness in N m/rad.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pandas as pd

from octolib.arm import twin as arm_twin
from octolib.biped import gait as gaits
from octolib.biped import legs, stance, walk_metrics, walking
from octolib.biped import params as biped_params
from octolib.core import cache

PAPER_MASS_KG = 0.4  # "the mass of that is 0.4 kg"
PAPER_BALLOON_RADIUS_MM = 35.0  # "balloons with a radius of 3.5 cm"
RESOLUTIONS = (
    "balloons shrunk",
    "balloons shrunk, resting",
    "balloons shrunk, platform 1,500 kg/m^3",
    "3.5 cm balloons, mass raised",
    "3.5 cm balloons, mass raised, balloons 30 mm higher",
)
# the resolution :func:`headline_resolution` picks from the measured table (a test checks it)
HEADLINE = "3.5 cm balloons, mass raised"
HOLD_ANGLES_DEG = (-2.0, 2.0)  # two held angles give the slope; the stance's test uses three
BALANCE_SHARE = 0.2  # "balanced in the vertical direction": wet weight below 20 % of weight


def resolution_params(
    name: str, base: biped_params.BipedParams | None = None
) -> biped_params.BipedParams:
    """The twin under resolution ``name`` (:data:`RESOLUTIONS`) of ``base`` (default: the
    twin's default, whose wet weight is the paper's budget, 0.41 N); a resolution sets its
    float in full (radius, height, mass rule), so the same name gives the same twin from any
    default; ``ValueError`` naming an unknown one."""
    p = biped_params.BipedParams() if base is None else base
    wet = p.target_wet_weight_n()
    shrunk = replace(
        p,
        wet_weight_n=wet,
        float_resolution="balloons shrunk",
        balloon_radius_mm=PAPER_BALLOON_RADIUS_MM,
        balloon_lift_mm=PAPER_BALLOON_RADIUS_MM,
    )
    if name == "balloons shrunk":
        return shrunk
    if name == "balloons shrunk, resting":
        return replace(shrunk, balloon_lift_mm=shrunk.twin_balloon_radius_mm())
    if name == "balloons shrunk, platform 1,500 kg/m^3":
        return replace(shrunk, platform_density_kg_m3=1500.0)
    if name.startswith("3.5 cm balloons, mass raised"):
        raised = replace(
            shrunk,
            float_resolution="3.5 cm balloons, mass raised",
            balloon_radius_mm=PAPER_BALLOON_RADIUS_MM,
            balloon_lift_mm=PAPER_BALLOON_RADIUS_MM,
        )
        if name.endswith("30 mm higher"):
            return replace(raised, balloon_lift_mm=PAPER_BALLOON_RADIUS_MM + 30.0)
        if name == "3.5 cm balloons, mass raised":
            return raised
    raise ValueError(f"unknown float resolution {name!r}: expected one of {', '.join(RESOLUTIONS)}")


def headline_params(
    wet_weight_n: float | None = None, base: biped_params.BipedParams | None = None
) -> biped_params.BipedParams:
    """The twin under :data:`HEADLINE`: two 3.5 cm balloons resting on the platform, the dry
    mass raised until the wet weight is ``wet_weight_n`` (N; None: the paper's budget)."""
    p = resolution_params(HEADLINE, base)
    if wet_weight_n is None:
        return p
    if not (np.isfinite(wet_weight_n) and wet_weight_n > 0):
        raise ValueError(f"wet_weight_n={wet_weight_n} must be a positive force in N")
    return replace(p, wet_weight_n=float(wet_weight_n))


def float_arithmetic(params: biped_params.BipedParams | None = None) -> dict[str, float]:
    """The budget at the paper's 0.4 kg with two full 3.5 cm balloons (N): the wet weight
    with the twin's platform (``wet_weight_n``), and with a platform displacing no water at
    all (``wet_weight_no_platform_n``, the most any platform density allows); negative floats.
    Also the legs' lift (``legs_lift_n``) that alone exceeds the paper's 0.41 N budget."""
    p = biped_params.BipedParams() if params is None else params
    p = replace(
        p,
        total_mass_kg=PAPER_MASS_KG,
        balloon_radius_mm=PAPER_BALLOON_RADIUS_MM,
        float_resolution="balloons shrunk",
    )
    rho = arm_twin.medium(p.medium).density
    _, leg_v = legs.leg_mass_volume(p.leg)
    hx, hy, hz = (v * 1e-3 for v in p.platform_half_mm)
    legs_n = biped_params.N_LEGS * leg_v * rho * biped_params.G
    plat = 8 * hx * hy * hz * rho * biped_params.G
    budget = PAPER_MASS_KG * biped_params.G - p.paper_balloon_lift_n()
    return {
        "paper_budget_n": float(budget),
        "legs_lift_n": float(legs_n),
        "platform_lift_n": float(plat),
        "wet_weight_n": float(budget - legs_n - plat),
        "wet_weight_no_platform_n": float(budget - legs_n),
    }


def heights_mm(params: biped_params.BipedParams) -> dict[str, float]:
    """Centres of mass and of buoyancy above the feet's centres (mm) of the twin standing
    in the original pose, its wet weight (N) and its dry mass (kg)."""
    twin = stance._standing_twin(params, biped_params.DEFAULT_TIMESTEP_S, rigid_legs=True)
    m, d = twin.model, twin.data
    mujoco.mj_forward(m, d)
    dry = twin._dry_bodies
    w = m.body_mass[dry] * biped_params.G
    lift = m.body_gravcomp[dry] * m.body_mass[dry] * biped_params.G
    z = d.xipos[dry, 2] - float(d.geom_xpos[twin._feet, 2].mean())
    return {
        "mass_kg": twin.total_mass_kg(),
        "wet_weight_n": float(w.sum() - lift.sum()),
        "com_mm": float(w @ z / w.sum() * 1e3),
        "cob_mm": float(lift @ z / lift.sum() * 1e3),
        "balloon_radius_mm": params.twin_balloon_radius_mm(),
    }


def walk_config(params: biped_params.BipedParams, cycles: int, period_s: float = 0.5, **changes):
    """The paper's gait on the flat floor for ``cycles`` cycles at ``period_s``."""
    return walking.WalkConfig(
        gait=gaits.PAPER_GAIT,
        floor="flat",
        period_s=period_s,
        cycles=cycles,
        params=params,
        **changes,
    )


def resolution_table(
    cycles: int, settle_s: float = stance.SETTLE_S, names: tuple[str, ...] = RESOLUTIONS
) -> pd.DataFrame:
    """One row per resolution: dry mass, wet weight, balloon radius, CoM and CoB heights,
    rigid-body and hold-test pitch stiffness (bending legs, held ``settle_s`` at
    :data:`HOLD_ANGLES_DEG`), the one-leg bound, and the paper's gait walked ``cycles`` cycles
    at 0.5 s (mean speed, advance per cycle and largest tilt after the first cycle). Cached."""
    if cycles < 2:
        raise ValueError(f"cycles={cycles}: a walk needs 2 cycles (the first is left out)")
    for n in names:
        resolution_params(n)
    config = {
        "names": list(names),
        "params": [resolution_params(n).as_dict() for n in names],
        "cycles": cycles,
        "settle_s": settle_s,
        "angles_deg": list(HOLD_ANGLES_DEG),
        "hold": [stance.HOLD_STIFFNESS_N_M_RAD, stance.HOLD_DAMPING_N_M_S],
        "walk": walking.cache_config(walk_config(biped_params.BipedParams(), cycles)),
    }

    def compute() -> pd.DataFrame:
        rows = []
        for n in names:
            p = resolution_params(n)
            h = heights_mm(p)
            k = stance.pitch_stiffness(p, angles_deg=HOLD_ANGLES_DEG, settle_s=settle_s)
            one = stance.single_support(p)
            run = walking.run_walk(walk_config(p, cycles))
            met = walk_metrics.metrics(run.frame, run.cycle_s, run.stable)
            rows.append(
                {
                    "resolution": n,
                    **h,
                    "balloon_lift_mm": p.balloon_lift_mm,
                    "platform_density_kg_m3": p.platform_density_kg_m3,
                    "rigid_estimate_n_m_rad": stance.rigid_pitch_stiffness_n_m_rad(p),
                    "stiffness_n_m_rad": k.stiffness_n_m_rad,
                    "hold_drift_n_m": k.drift_n_m,
                    "one_leg_lean_deg": one.lean_deg,
                    "one_leg_touchdown_deg": one.touchdown_deg,
                    "walk_stable": bool(run.stable),
                    "mean_speed_cm_s": met.mean_speed_cm_s,
                    "distance_per_cycle_cm": met.distance_per_cycle_cm,
                    "max_tilt_deg": met.max_tilt_deg,
                }
            )
        return pd.DataFrame(rows)

    return cache.frame("biped_float_resolutions", config, compute)


def admissible(table: pd.DataFrame) -> pd.DataFrame:
    """Each resolution against the paper's statements (bool columns): ``balloons_3_5_cm``
    (within 0.1 mm), ``balloons_on_platform`` (centres one radius above it: resting),
    ``mass_0_4_kg`` (within 1 g), ``feet_on_floor`` (wet weight > 0), ``balanced`` (wet weight
    below :data:`BALANCE_SHARE` of the weight) and ``stands_at_rest`` (hold-test stiffness
    > 0 with bending legs: the original state is an equilibrium it returns to)."""
    t = table.copy()
    t["balloons_3_5_cm"] = (t["balloon_radius_mm"] - PAPER_BALLOON_RADIUS_MM).abs() < 0.1
    t["balloons_on_platform"] = (t["balloon_lift_mm"] - t["balloon_radius_mm"]).abs() < 0.1
    t["mass_0_4_kg"] = (t["mass_kg"] - PAPER_MASS_KG).abs() < 1e-3
    t["feet_on_floor"] = t["wet_weight_n"] > 0
    t["balanced"] = t["wet_weight_n"] < BALANCE_SHARE * t["mass_kg"] * biped_params.G
    t["stands_at_rest"] = t["stiffness_n_m_rad"] > 0
    return t


KEPT = ("balloons_3_5_cm", "balloons_on_platform", "feet_on_floor", "balanced", "stands_at_rest")


def headline_resolution(table: pd.DataFrame) -> str:
    """The resolution that keeps every statement of :data:`KEPT` (the balloons' size and
    place, the original state and the vertical balance), preferring one that also keeps
    0.4 kg; no walking number is read. ``ValueError`` when none keeps them."""
    t = admissible(table)
    ok = t[t[list(KEPT)].all(axis=1)]
    if ok.empty:
        raise ValueError("no float resolution keeps the balloons, the rest pose and the balance")
    ok = ok.sort_values("mass_0_4_kg", ascending=False, kind="stable")
    return str(ok["resolution"].iloc[0])
