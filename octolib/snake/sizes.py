"""Run sizes of the snakes (notebook 06): one frozen dataclass per notebook part and their values
at each profile (read through :mod:`octolib.core.profiles` as ``profile.snake``,
``profile.snake_convergence``, ``profile.snake_resonance`` and ``profile.snake_morris``; named
in the manifest). Every run size of the snake lives here."""

from __future__ import annotations

from dataclasses import dataclass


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
class ConvergenceSizes:
    """The crossed convergence study on the headline's own gaits
    (:mod:`octolib.snake.convergence`): every robot's headline gait (the iso-speed pick at
    0.024 m/s) and ``neighbours`` Table 1 omegas on each side of it, each run at every
    (physics step, stop time constant, armature) of the three axes, all in ratio 2 so that each
    axis gives an observed order and a Richardson limit; the chosen value of each axis is its
    last. Apart, the armature-0 series (MuJoCo's default, no rotor inertia): the headline gaits
    at ``zero_armature_step_s`` over ``zero_armature_timeconsts_s``; and the diagonal series,
    the step and the stop to 0 together (stop = 2 steps, ``diagonal_steps_s``): a stop can be
    no stiffer than two steps, so the crossed design's stop axis ends at two of its coarsest
    steps, and the diagonal reaches the stiffer stops that axis cannot."""

    control_steps: int  # 50 Hz control steps per run (the grid's own at standard)
    neighbours: int  # Table 1 omegas on each side of each headline gait
    steps_s: tuple[float, ...]  # physics steps, coarsest (the chosen one) first
    limit_timeconsts_s: tuple[float, ...]  # stop time constants, largest first, chosen last
    armatures_kgm2: tuple[float, ...]  # rotor inertias, largest first, chosen last
    zero_armature_step_s: float  # the armature-0 series' step (s)
    zero_armature_timeconsts_s: tuple[float, ...]  # its stop time constants, ratio 2
    #: the diagonal series: each step with a stop of two steps (the stiffest MuJoCo allows),
    #: at the chosen armature, coarsest (the chosen step) first, ratio 2
    diagonal_steps_s: tuple[float, ...] = ()


@dataclass(frozen=True)
class ResonanceSizes:
    """Gaits and run length of the stiffness sweep (:mod:`octolib.snake.resonance`; Table 1
    values of omega, A, phi)."""

    factors: tuple[float, ...]  # factors on the elastomer's Young's modulus
    omega: tuple[float, ...]
    amplitude: tuple[float, ...]
    phi_deg: tuple[float, ...]
    control_steps: int


@dataclass(frozen=True)
class MorrisSizes:
    """The global sensitivity study (:mod:`octolib.snake.sensitivity`): Morris trajectories
    ``r``, then Saltelli's ``sobol_n`` base samples over the ``sobol_top`` most influential
    unknowns (0 skips Sobol), and the gait set every design point swims (Table 1 values around
    the cheap region at 0.024 m/s) with its run length."""

    r: int
    omega: tuple[float, ...]
    amplitude: tuple[float, ...]
    phi_deg: tuple[float, ...]
    control_steps: int
    sobol_top: int = 0
    sobol_n: int = 0


#: factors on the elastomer's Young's modulus (omega_n ~ sqrt(E): 0.25x to 8x the default's)
MODULUS_FACTORS = (1 / 16, 1 / 4, 1.0, 4.0, 16.0, 64.0)
_CROSSED = dict(
    steps_s=(0.00125, 0.000625, 0.0003125),
    limit_timeconsts_s=(0.01, 0.005, 0.0025),
    armatures_kgm2=(1.2e-7, 6.0e-8, 3.0e-8),
    zero_armature_step_s=0.0003125,
    zero_armature_timeconsts_s=(0.005, 0.0025, 0.00125),
    diagonal_steps_s=(0.00125, 0.000625, 0.0003125),
)

SIZES = {
    "quick": {
        "snake_convergence": ConvergenceSizes(150, 0, **_CROSSED),
        "snake_resonance": ResonanceSizes(
            (1 / 4, 1.0, 4.0), (1.1, 2.1, 4.1), (0.3, 0.6, 1.0, 1.5, 2.0), (72.0,), 250
        ),
        "snake_morris": MorrisSizes(2, (1.6, 3.1), (0.1, 0.5, 1.0, 2.0), (72.0,), 150, 2, 2),
        "snake": SnakeSizes(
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
    },
    "standard": {
        "snake_convergence": ConvergenceSizes(1000, 1, **_CROSSED),
        "snake_resonance": ResonanceSizes(
            MODULUS_FACTORS,
            (0.6, 1.1, 1.6, 2.1, 3.1, 4.1, 6.1, 8.6),
            (0.2, 0.4, 0.6, 0.8, 1.0, 1.3, 1.6, 2.0),
            (72.0,),
            500,
        ),
        "snake_morris": MorrisSizes(
            2, (1.6, 2.1, 3.1), (0.1, 0.3, 0.6, 1.0, 1.5, 2.0), (72.0,), 1000, 2, 4
        ),
        "snake": SnakeSizes(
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
    },
    "paper": {
        "snake_convergence": ConvergenceSizes(1000, 1, **_CROSSED),
        "snake_resonance": ResonanceSizes(
            MODULUS_FACTORS,
            (0.6, 1.1, 1.6, 2.1, 3.1, 4.1, 6.1, 8.6),
            (0.2, 0.4, 0.6, 0.8, 1.0, 1.3, 1.6, 2.0),
            (72.0,),
            500,
        ),
        "snake_morris": MorrisSizes(
            6, (1.1, 1.6, 2.1, 3.1), (0.1, 0.3, 0.6, 1.0, 1.5, 2.0), (72.0,), 1000, 3, 8
        ),
        "snake": SnakeSizes(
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
    },
}
