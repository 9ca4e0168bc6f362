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

    calibration_views: int  # chessboard view pairs rendered for calibration
    image_width: int  # px, both cameras
    image_height: int  # px
    grid_points_per_servo: int  # equal pulse intervals over 0.5-2.5 ms per servo (n^3 poses)
    primitive_points: int  # poses per single-cable motion primitive (x3 cables)
    medium_poses: int  # single-cable poses settled in air and in water for the comparison


@dataclass(frozen=True)
class ModelSizes:
    """Notebook 02, data-driven forward model."""

    epochs: int  # training epochs of the 7 x 64 network
    sweep_depths: tuple[int, ...]  # architecture sweep: hidden layers
    sweep_widths: tuple[int, ...]  # architecture sweep: units per layer
    sweep_epochs: int  # epochs per network in the sweep


@dataclass(frozen=True)
class PostureSizes:
    """Notebook 03, DQN posture control."""

    dqn_timesteps: int  # environment steps of DQN training
    eval_episodes: int  # (start, target) episodes on the learned model, per controller
    twin_episodes: int  # of those, episodes run closed-loop on the twin + stereo chain
    fresh_targets: int  # fresh random servo settings measured as extra targets


@dataclass(frozen=True)
class SnakeSizes:
    """Notebook 06, soft vs rigid snake (Li et al. 2023).

    The gait grid is Table 1 (18 omega x 20 A x 10 phi) keeping every k-th value of each
    axis (the last value always kept); ``paper`` keeps all 3,600 gaits. Every grid, ablation
    and sensitivity run uses ``control_steps`` (the paper's 1,000 except at ``quick``).
    """

    omega_every: int  # keep every k-th of the 18 temporal frequencies
    amplitude_every: int  # ... of the 20 amplitudes
    phi_every: int  # ... of the 10 phase lags
    control_steps: int  # 50 Hz control steps per test (paper: 1000 = 20 s)
    chunk_gaits: int  # gaits per cached parquet chunk (resumable grid)
    convergence_steps: int  # control steps of the physics-timestep check
    ablation_ranges_deg: tuple[float, ...]  # rigid joint ranges of Fig. 7A
    ablation_torques: tuple[
        float, ...
    ]  # rigid torque limits (paper units): Fig. 7B's 1/3/6/9/12 and limits that bind
    ppo_timesteps: int  # PPO environment steps per (robot, reward, seed); 0 skips PPO
    ppo_seeds: int  # random seeds per (robot, reward)
    ppo_episode_steps: int  # control steps per PPO episode (paper: 1000)
    sensitivity_omega: tuple[float, ...]  # gaits of the one-at-a-time sensitivity runs (rad/s),
    sensitivity_amplitude: tuple[float, ...]  # ... amplitudes (paper units)
    sensitivity_phi_deg: tuple[float, ...]  # ... phase lags (deg), all Table 1 values


@dataclass(frozen=True)
class BipedSizes:
    """Notebook 04, biped walking twin and gait design."""

    straight_cycles: int  # gait cycles of the straight runs (flat T=0.5 s, T=0.3 s, sand);
    # at most 9: the 0.8 m tank leaves the robot about 0.6 m to walk
    turn_cycles: int  # gait cycles of each turning run
    dt_check_cycles: int  # cycles of the run repeated at half the physics timestep
    strip_frames: int  # frames in each side-camera strip (one cycle)
    video_cycles: int  # cycles in the mp4
    video_fps: int
    render_width: int  # pixels of rendered frames
    render_height: int
    sweep_cycles: int = 3  # cycles of each servo-speed / bend-reading run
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


@dataclass(frozen=True)
class SpeedSizes:
    """Notebook 05, walking speed against gait frequency (trials per motion period)."""

    periods_s: tuple[float, ...]  # motion periods T (s), within 0.3-1.0
    trials: int  # trials per period and floor (>= 3 for the 3-sigma rule)
    cycles: int  # gait cycles per trial (>= 6: the first is left out, the
    # speed is measured over the >= 4 whole cycles after it)


@dataclass(frozen=True)
class Profile:
    name: str
    description: str
    servo: ServoSizes
    arm: ArmSizes
    model: ModelSizes
    posture: PostureSizes
    snake: SnakeSizes
    biped: BipedSizes
    speed: SpeedSizes

    def as_dict(self) -> dict:
        return asdict(self)


PROFILES: dict[str, Profile] = {
    "quick": Profile(
        name="quick",
        description="tests and CI: whole workbook in under 10 minutes on 2 cores",
        servo=ServoSizes(curve_points=201),
        arm=ArmSizes(
            calibration_views=10,
            image_width=640,
            image_height=480,
            grid_points_per_servo=5,
            primitive_points=8,
            medium_poses=3,
        ),
        model=ModelSizes(
            epochs=150, sweep_depths=(1, 3, 7), sweep_widths=(16, 64), sweep_epochs=60
        ),
        posture=PostureSizes(
            dqn_timesteps=8_000, eval_episodes=100, twin_episodes=1, fresh_targets=16
        ),
        snake=SnakeSizes(
            omega_every=4,
            amplitude_every=4,
            phi_every=5,
            control_steps=250,
            chunk_gaits=16,
            convergence_steps=150,
            ablation_ranges_deg=(12, 24, 36, 48),
            ablation_torques=(0.25, 0.5, 1, 2, 3, 6, 9, 12),
            ppo_timesteps=2048,
            ppo_seeds=1,
            ppo_episode_steps=250,
            sensitivity_omega=(1.1, 2.1),
            sensitivity_amplitude=(0.2, 0.5, 1.0),
            sensitivity_phi_deg=(72.0,),
        ),
        biped=BipedSizes(
            straight_cycles=2,
            turn_cycles=2,
            dt_check_cycles=2,
            strip_frames=6,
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
        ),
        speed=SpeedSizes(periods_s=(0.3, 0.5, 0.7), trials=3, cycles=6),
    ),
    "standard": Profile(
        name="standard",
        description="default of `make reproduce`: under 45 minutes on 2 cores, every claim testable",
        servo=ServoSizes(curve_points=2001),
        arm=ArmSizes(
            calibration_views=20,
            image_width=640,
            image_height=480,
            grid_points_per_servo=10,
            primitive_points=16,
            medium_poses=6,
        ),
        model=ModelSizes(
            epochs=400,
            sweep_depths=(1, 3, 5, 7, 9),
            sweep_widths=(16, 32, 64, 128),
            sweep_epochs=150,
        ),
        posture=PostureSizes(
            dqn_timesteps=100_000, eval_episodes=500, twin_episodes=4, fresh_targets=100
        ),
        snake=SnakeSizes(
            omega_every=3,
            amplitude_every=3,
            phi_every=2,
            control_steps=1000,
            chunk_gaits=16,
            convergence_steps=500,
            ablation_ranges_deg=(12, 24, 36, 48),
            ablation_torques=(0.25, 0.5, 1, 2, 3, 6, 9, 12),
            ppo_timesteps=40960,
            ppo_seeds=1,
            ppo_episode_steps=1000,
            sensitivity_omega=(1.1, 1.6, 2.1, 3.1),
            sensitivity_amplitude=(0.2, 0.4, 0.7, 1.0),
            sensitivity_phi_deg=(54.0, 90.0),
        ),
        biped=BipedSizes(
            straight_cycles=9,
            turn_cycles=4,
            dt_check_cycles=5,
            strip_frames=8,
            video_cycles=2,
            video_fps=20,
            render_width=480,
            render_height=320,
            sweep_cycles=6,
            sweep_gaits=("straight", "straight_lift"),
        ),
        speed=SpeedSizes(periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), trials=10, cycles=9),
    ),
    "paper": Profile(
        name="paper",
        description="the papers' full sizes (hours; meant for a cluster)",
        servo=ServoSizes(curve_points=2001),
        # paper: the traverse in 0.1 ms steps of every servo (21^3 poses)
        arm=ArmSizes(
            calibration_views=30,
            image_width=640,
            image_height=480,
            grid_points_per_servo=21,
            primitive_points=21,
            medium_poses=11,
        ),
        model=ModelSizes(
            epochs=1000,
            sweep_depths=tuple(range(1, 10)),
            sweep_widths=(16, 32, 64, 128),
            sweep_epochs=400,
        ),
        posture=PostureSizes(
            dqn_timesteps=500_000, eval_episodes=1000, twin_episodes=40, fresh_targets=400
        ),
        snake=SnakeSizes(
            omega_every=1,
            amplitude_every=1,
            phi_every=1,
            control_steps=1000,
            chunk_gaits=32,
            convergence_steps=1000,
            ablation_ranges_deg=(12, 24, 36, 48),
            ablation_torques=(0.25, 0.5, 1, 2, 3, 6, 9, 12),
            ppo_timesteps=2_000_000,
            ppo_seeds=3,
            ppo_episode_steps=1000,
            sensitivity_omega=(0.6, 1.1, 1.6, 2.1, 2.6, 3.1, 4.1),
            sensitivity_amplitude=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.3),
            sensitivity_phi_deg=(36.0, 54.0, 72.0, 90.0, 108.0),
        ),
        biped=BipedSizes(
            straight_cycles=9,
            turn_cycles=8,
            dt_check_cycles=8,
            strip_frames=8,
            video_cycles=4,
            video_fps=25,
            render_width=640,
            render_height=480,
            sweep_cycles=6,
            morris_r=10,
            calib_points=7,
            id_cycles=6,
        ),
        speed=SpeedSizes(periods_s=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0), trials=10, cycles=8),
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
