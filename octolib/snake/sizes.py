"""Run sizes of the snakes (notebook 06): one frozen dataclass per notebook part and their values
at each profile (read through :mod:`octolib.core.profiles`; named in the manifest)."""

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


SIZES = {
    "quick": {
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
