"""The biped's leg: its parameters, its one calibration (25 deg at 32 mm) and its stroke.

A leg is an arm of :mod:`octolib.arm.twin` (150 mm, radii 15 -> 5 mm, ten discs, no pins);
its one fitted number is the cable stiffness, chosen so that one 32 mm pull bends it 25 deg
in air (Wu et al. 2022, Fig. 12) under either reading of that angle (:data:`BEND_READINGS`).
Here a leg is settled alone, clamped at its base and hanging: its bend, the stiffness that
gives 25 deg, and what its three states (O, F, B) do to its foot. Pulls in mm, angles in deg.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from octolib.arm import twin as arm_twin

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


def check_reading(reading: str) -> str:
    """``reading`` if it is one of :data:`BEND_READINGS`, else ``ValueError`` naming it."""
    if reading not in BEND_READINGS:
        raise ValueError(f"bend reading {reading!r}: expected one of {', '.join(BEND_READINGS)}")
    return reading


def leg_params(reading: str = DEFAULT_BEND_READING, **changes) -> arm_twin.ArmParams:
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
    return arm_twin.ArmParams(**base)


def leg_mass_volume(leg: arm_twin.ArmParams) -> tuple[float, float]:
    """Mass (kg) and volume (m^3) of one leg's discs, as the builder makes them."""
    ds = leg.disc_length_mm * 1e-3
    s_mid = (np.arange(leg.n_discs) + 0.5) * leg.disc_length_mm
    vol = float(np.sum(np.pi * (leg.radius_mm(s_mid) * 1e-3) ** 2 * ds))
    return vol * leg.density_kg_m3, vol


def _settle_leg(pull_mm: ArrayLike, leg: arm_twin.ArmParams, medium: str) -> arm_twin.SettleResult:
    twin = arm_twin.ArmTwin(leg, medium=medium)
    return twin.settle_pull(
        np.asarray(pull_mm, float), arm_twin.SettleOptions(max_time_s=4.0, tol_mm=0.01)
    )


def chord_deg(tip_mm: ArrayLike) -> float:
    """Angle (deg) between the base axis (-z, hanging) and the base-to-tip line of a leg whose
    tip is at ``tip_mm`` (3,) in the base frame."""
    x, y, z = np.asarray(tip_mm, float)
    return float(np.degrees(np.arctan2(np.hypot(x, y), -z)))


def leg_bend_deg(
    pull_mm: ArrayLike,
    leg: arm_twin.ArmParams | None = None,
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
    leg: arm_twin.ArmParams | None = None,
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


def strokes_by_reading(bias_mm: float) -> dict[str, LegStroke]:
    """:func:`leg_stroke` of the leg calibrated under each reading of :data:`BEND_READINGS`,
    with the original pose's ``bias_mm`` (mm) on cable 1, by reading."""
    return {r: leg_stroke(leg_params(r), bias_mm=bias_mm, reading=r) for r in BEND_READINGS}


def stroke_table(strokes: dict[str, LegStroke]) -> pd.DataFrame:
    """The fields of each stroke of ``strokes`` (but its reading), one column a key."""
    return pd.DataFrame({r: s.as_dict() for r, s in strokes.items()}).drop(["reading"])


CALIBRATION_TOL_DEG = 1.0  # every walked leg bends 25 deg at 32 mm within this


@functools.lru_cache(maxsize=64)
def anchored_leg(
    reading: str = DEFAULT_BEND_READING, young_modulus_pa: float = 1.0e6
) -> arm_twin.ArmParams:
    """The leg of modulus ``young_modulus_pa`` (the bending stiffness along it, E I(r)) with
    its cable stiffness re-fitted so that one 32 mm pull still bends it 25 deg under
    ``reading``: the quantities an identification may vary while keeping the paper's one
    calibration. The default modulus returns the committed fit (:data:`LEG_CABLE_STIFFNESS_N_M`)."""
    check_reading(reading)
    if np.isclose(young_modulus_pa, arm_twin.ArmParams().young_modulus_pa, rtol=1e-9, atol=0.0):
        return leg_params(reading)
    k = calibrate_cable_stiffness(reading=reading, young_modulus_pa=young_modulus_pa, iters=16)
    return leg_params(reading, young_modulus_pa=young_modulus_pa, cable_stiffness_n_m=k)


def leg_calibration_deg(leg: arm_twin.ArmParams, reading: str) -> float:
    """The bend (deg) of ``leg`` under one 32 mm pull in air, read as ``reading``."""
    return leg_bend_deg([32.0, 0, 0], leg, "air", reading)[0]


def calibration_table(walked: Iterable[tuple[str, float]]) -> pd.DataFrame:
    """One row a leg of ``walked`` (pairs of reading and Young's modulus in Pa), sorted: its
    ``reading``, ``young_modulus_pa``, the ``cable_stiffness_n_m`` of :func:`anchored_leg`
    and that leg's ``bend_deg`` under one 32 mm pull (:func:`leg_calibration_deg`), which
    the anchoring keeps at 25 deg."""
    return pd.DataFrame(
        [
            {
                "reading": r,
                "young_modulus_pa": E,
                "cable_stiffness_n_m": anchored_leg(r, E).cable_stiffness_n_m,
                "bend_deg": leg_calibration_deg(anchored_leg(r, E), r),
            }
            for r, E in sorted(walked)
        ]
    )
