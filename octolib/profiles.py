"""Run-size profiles: the one table that says how big every experiment is.

``quick`` runs the whole workbook in under 10 minutes on 2 cores (tests, CI); ``standard``
(the default of ``make reproduce``) in under 45 minutes with every claim testable; ``paper``
uses the papers' full sizes. Notebooks take a profile name as a papermill parameter and read
their sizes from here, never from ``if quick:`` literals.

To give a new notebook its sizes: add a frozen dataclass for it below, a field of that type
on :class:`Profile`, and a value in each of the three entries of :data:`PROFILES`.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class ServoSizes:
    """Notebook 01, servo-to-cable part."""

    curve_points: int  # samples of the pulse axis (0.5-2.5 ms) for the Fig. 2 curve


@dataclass(frozen=True)
class ArmSizes:
    """Notebook 01, soft-arm twin, stereo calibration and the arm dataset."""

    calibration_views: int        # chessboard view pairs rendered for calibration
    image_width: int              # px, both cameras
    image_height: int             # px
    grid_points_per_servo: int    # equal pulse intervals over 0.5-2.5 ms per servo (n^3 poses)
    primitive_points: int         # poses per single-cable motion primitive (x3 cables)
    medium_poses: int             # single-cable poses settled in air and in water for the comparison


@dataclass(frozen=True)
class Profile:
    name: str
    description: str
    servo: ServoSizes
    arm: ArmSizes

    def as_dict(self) -> dict:
        return asdict(self)


PROFILES: dict[str, Profile] = {
    "quick": Profile(
        name="quick",
        description="tests and CI: whole workbook in under 10 minutes on 2 cores",
        servo=ServoSizes(curve_points=201),
        arm=ArmSizes(calibration_views=10, image_width=640, image_height=480,
                     grid_points_per_servo=5, primitive_points=8, medium_poses=3),
    ),
    "standard": Profile(
        name="standard",
        description="default of `make reproduce`: under 45 minutes on 2 cores, every claim testable",
        servo=ServoSizes(curve_points=2001),
        arm=ArmSizes(calibration_views=20, image_width=640, image_height=480,
                     grid_points_per_servo=10, primitive_points=16, medium_poses=6),
    ),
    "paper": Profile(
        name="paper",
        description="the papers' full sizes (hours; meant for a cluster)",
        servo=ServoSizes(curve_points=2001),
        # paper: the traverse in 0.1 ms steps of every servo (21^3 poses)
        arm=ArmSizes(calibration_views=30, image_width=640, image_height=480,
                     grid_points_per_servo=21, primitive_points=21, medium_poses=11),
    ),
}


def get(name: str) -> Profile:
    """The profile called ``name``; ``ValueError`` naming the known ones otherwise."""
    try:
        return PROFILES[name]
    except KeyError:
        raise ValueError(
            f"unknown profile {name!r}: expected one of {', '.join(PROFILES)}"
        ) from None
