"""Run sizes of the biped (notebooks 04-05): one frozen dataclass per notebook part and
their values at each profile (read through :mod:`octolib.core.profiles`; named in the
manifest)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BipedSizes:
    """Notebook 04, biped walking twin and gait design."""

    straight_cycles: int  # gait cycles of the straight runs (flat T=0.5 s, T=0.3 s, sand);
    # at most 9: the 0.8 m tank leaves the robot about 0.6 m to walk
    turn_cycles: int  # gait cycles of each turning run
    dt_check_cycles: int  # cycles of the run repeated at half the physics timestep
    video_cycles: int  # cycles in the mp4
    video_fps: int
    render_width: int  # pixels of rendered frames
    render_height: int
    sweep_cycles: int = 3  # cycles of each servo-speed / bend-reading run; each row is measured
    # after the first cycle (walking.run_row), so 9 cycles give 8 measured
    sweep_gaits: tuple[str, ...] = (
        "straight",
        "straight_lift",
        "straight_keep",
    )  # gait tables of that sweep (the paper's first)
    sweep_readings: tuple[str, ...] = ("chord", "tangent")  # bend readings of that sweep
    sweep_servo_factors: tuple[float, ...] = (0.5, 1.0, 2.0, float("inf"))  # x the assumed speed
    morris_r: int = 6  # Morris trajectories of the identification (r (k + 1) runs)
    calib_points: int = 5  # grid points of the one-unknown calibration
    id_cycles: int = 4  # cycles of each identification run (the first is left out)
    predict_periods: tuple[float, ...] = (0.3, 0.5, 0.7, 1.0)  # flat predictions over T (s)
    wet_weights_n: tuple[float, ...] = (0.05, 0.10, 0.20, 0.30, 0.41, 0.60)  # wet-weight sweep (N)
    perturbations: int = 2  # runs of each timestep-check walk with its pulls moved by 1 um
    dt_check_held_sand: bool = True  # also check the step on a sand firm enough to carry the
    # feet (identify's largest sand scale), where the sand model alone sets the feet's motion
    float_cycles: int = 5  # cycles of each float resolution's walk (octolib.biped.float)
    float_settle_s: float = 8.0  # hold-test settling time of each resolution (s)
    flight_cycles: int = 5  # cycles of each flight walk (octolib.biped.flight)
    flight_wet_weights_n: tuple[float, ...] = (0.05, 0.10, 0.20)  # wet weights (N) of that
    # sweep besides the paper's budget (its servo-speed runs are at the budget)
    envelope_cycles: int = 9  # cycles of each envelope walk (octolib.biped.envelope)
    envelope_periods_s: tuple[float, ...] = (0.3, 0.466, 0.5, 0.7, 1.0)  # its periods T (s)


@dataclass(frozen=True)
class SpeedSizes:
    """Notebook 05, walking speed against gait frequency (trials per motion period).

    The paper's speed-frequency study is on the flat floor (ten trials at each period from
    0.3 to 1.0 s); on sand it reports one period, 0.3 s. ``sand_periods_s`` (None: the flat
    periods) sets the sand walks; sand at more than two periods is our extension."""

    periods_s: tuple[float, ...]  # motion periods T (s) on the flat floor, within 0.3-1.0
    trials: int  # trials per period and floor (>= 3 for the 3-sigma rule)
    cycles: int  # gait cycles per trial (>= 6: the first is left out)
    sand_periods_s: tuple[float, ...] | None = None  # motion periods on sand (None: periods_s)

    def floor_periods(self) -> dict[str, list[float]]:
        """Floor -> its motion periods (s), flat first."""
        sand = self.periods_s if self.sand_periods_s is None else self.sand_periods_s
        return {"flat": list(self.periods_s), "sand": list(sand)}


SIZES = {
    "quick": {
        "biped": BipedSizes(
            straight_cycles=2,
            turn_cycles=2,
            dt_check_cycles=2,
            video_cycles=1,
            video_fps=15,
            render_width=320,
            render_height=240,
            sweep_cycles=2,
            sweep_gaits=("straight",),
            sweep_readings=("tangent",),
            sweep_servo_factors=(1.0, 2.0, float("inf")),
            morris_r=2,
            calib_points=3,
            id_cycles=2,
            predict_periods=(0.3, 0.5, 1.0),
            wet_weights_n=(0.10, 0.41),
            perturbations=1,
            dt_check_held_sand=False,
            float_cycles=2,
            float_settle_s=4.0,
            flight_cycles=2,
            flight_wet_weights_n=(0.10,),
            envelope_cycles=2,
            envelope_periods_s=(0.3, 0.466, 1.0),
        ),
        # sand at the paper's 0.3 s only, as at standard (the sand trend of the paper profile
        # is tested on crafted trials, tests/test_biped_claims.py): three sand periods were
        # 85 % of this notebook's walking CPU time at quick (459 of 542 CPU-s)
        "speed": SpeedSizes(periods_s=(0.3, 0.5, 0.7), trials=3, cycles=6, sand_periods_s=(0.3,)),
    },
    "standard": {
        "biped": BipedSizes(
            straight_cycles=9,
            turn_cycles=4,
            dt_check_cycles=5,
            video_cycles=2,
            video_fps=20,
            render_width=480,
            render_height=320,
            sweep_cycles=9,
            sweep_gaits=("straight", "straight_lift"),
        ),
        # sand at the paper's 0.3 s only: all eight periods on sand took 3x flat's time
        "speed": SpeedSizes(
            periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
            trials=10,
            cycles=9,
            sand_periods_s=(0.3,),
        ),
    },
    "paper": {
        "biped": BipedSizes(
            straight_cycles=9,
            turn_cycles=8,
            dt_check_cycles=8,
            video_cycles=4,
            video_fps=25,
            render_width=640,
            render_height=480,
            sweep_cycles=9,
            morris_r=10,
            calib_points=7,
            id_cycles=6,
            perturbations=4,
        ),
        "speed": SpeedSizes(
            periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), trials=10, cycles=8
        ),
    },
}
