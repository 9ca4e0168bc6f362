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
class BipedSizes:
    """Notebook 04, biped walking twin and gait design."""

    straight_cycles: int        # gait cycles of the straight runs (flat T=0.5 s, T=0.3 s, sand);
                                # at most 9: the 0.8 m tank leaves the robot about 0.6 m to walk
    turn_cycles: int            # gait cycles of each turning run
    dt_check_cycles: int        # cycles of the run repeated at half the physics timestep
    strip_frames: int           # frames in each side-camera strip (one cycle)
    video_cycles: int           # cycles in the mp4
    video_fps: int
    render_width: int           # pixels of rendered frames
    render_height: int


@dataclass(frozen=True)
class SpeedSizes:
    """Notebook 05, walking speed against gait frequency (trials per motion period)."""

    periods_s: tuple[float, ...]   # motion periods T (s), within 0.3-1.0
    trials: int                    # trials per period and floor (>= 3 for the 3-sigma rule)
    cycles: int                    # gait cycles per trial (the first is left out if > 1)


@dataclass(frozen=True)
class Profile:
    name: str
    description: str
    servo: ServoSizes
    biped: BipedSizes
    speed: SpeedSizes

    def as_dict(self) -> dict:
        return asdict(self)


PROFILES: dict[str, Profile] = {
    "quick": Profile(
        name="quick",
        description="tests and CI: whole workbook in under 10 minutes on 2 cores",
        servo=ServoSizes(curve_points=201),
        biped=BipedSizes(straight_cycles=2, turn_cycles=2, dt_check_cycles=2, strip_frames=6,
                         video_cycles=1, video_fps=15, render_width=320, render_height=240),
        speed=SpeedSizes(periods_s=(0.3, 0.6, 1.0), trials=3, cycles=1),
    ),
    "standard": Profile(
        name="standard",
        description="default of `make reproduce`: under 45 minutes on 2 cores, every claim testable",
        servo=ServoSizes(curve_points=2001),
        biped=BipedSizes(straight_cycles=6, turn_cycles=4, dt_check_cycles=4, strip_frames=8,
                         video_cycles=2, video_fps=20, render_width=480, render_height=320),
        speed=SpeedSizes(periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), trials=10, cycles=2),
    ),
    "paper": Profile(
        name="paper",
        description="the papers' full sizes (hours; meant for a cluster)",
        servo=ServoSizes(curve_points=2001),
        biped=BipedSizes(straight_cycles=9, turn_cycles=8, dt_check_cycles=8, strip_frames=8,
                         video_cycles=4, video_fps=25, render_width=640, render_height=480),
        speed=SpeedSizes(periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), trials=10, cycles=5),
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
