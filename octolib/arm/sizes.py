"""Run sizes of the soft arm (notebooks 01-03): one frozen dataclass per notebook part and
their values at each profile (read through :mod:`octolib.core.profiles`; named in the
manifest)."""

from __future__ import annotations

from dataclasses import dataclass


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
    headroom_dqn_timesteps: int = 8_000  # DQN steps per seed on the tight-threshold variant
    headroom_seeds: int = 2  # DQN seeds trained on that variant


SIZES = {
    "quick": {
        "servo": ServoSizes(curve_points=201),
        "arm": ArmSizes(
            calibration_views=10,
            image_width=640,
            image_height=480,
            grid_points_per_servo=5,
            primitive_points=8,
            medium_poses=3,
        ),
        "model": ModelSizes(
            epochs=150, sweep_depths=(1, 3, 7), sweep_widths=(16, 64), sweep_epochs=60
        ),
        "posture": PostureSizes(
            dqn_timesteps=8_000, eval_episodes=100, twin_episodes=1, fresh_targets=16
        ),
    },
    "standard": {
        "servo": ServoSizes(curve_points=2001),
        "arm": ArmSizes(
            calibration_views=20,
            image_width=640,
            image_height=480,
            grid_points_per_servo=10,
            primitive_points=16,
            medium_poses=6,
        ),
        "model": ModelSizes(
            epochs=400,
            sweep_depths=(1, 3, 5, 7, 9),
            sweep_widths=(16, 32, 64, 128),
            sweep_epochs=150,
        ),
        "posture": PostureSizes(
            dqn_timesteps=100_000,
            eval_episodes=500,
            twin_episodes=20,
            fresh_targets=100,
            headroom_dqn_timesteps=50_000,
            headroom_seeds=3,
        ),
    },
    "paper": {
        "servo": ServoSizes(curve_points=2001),
        # paper: the traverse in 0.1 ms steps of every servo (21^3 poses)
        "arm": ArmSizes(
            calibration_views=30,
            image_width=640,
            image_height=480,
            grid_points_per_servo=21,
            primitive_points=21,
            medium_poses=11,
        ),
        "model": ModelSizes(
            epochs=1000,
            sweep_depths=tuple(range(1, 10)),
            sweep_widths=(16, 32, 64, 128),
            sweep_epochs=400,
        ),
        "posture": PostureSizes(
            dqn_timesteps=500_000,
            eval_episodes=1000,
            twin_episodes=40,
            fresh_targets=400,
            headroom_dqn_timesteps=200_000,
            headroom_seeds=5,
        ),
    },
}
