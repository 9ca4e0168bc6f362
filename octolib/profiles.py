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
class SnakeSizes:
    """Notebook 06, soft vs rigid snake (Li et al. 2023).

    The gait grid is Table 1 (18 omega x 20 A x 10 phi) keeping every k-th value of each
    axis (the last value always kept); ``paper`` keeps all 3,600 gaits.
    """

    omega_every: int  # keep every k-th of the 18 temporal frequencies
    amplitude_every: int  # ... of the 20 amplitudes
    phi_every: int  # ... of the 10 phase lags
    control_steps: int  # 50 Hz control steps per test (paper: 1000 = 20 s)
    chunk_gaits: int  # gaits per cached parquet chunk (resumable grid)
    convergence_steps: int  # control steps of the physics-timestep check
    ablation_ranges_deg: tuple[float, ...]  # rigid joint ranges of Fig. 7A
    ablation_torques: tuple[float, ...]  # rigid torque limits (paper units) of Fig. 7B
    ppo_timesteps: int  # PPO environment steps per (robot, reward, seed); 0 skips PPO
    ppo_seeds: int  # random seeds per (robot, reward)
    ppo_episode_steps: int  # control steps per PPO episode (paper: 1000)
    stiffness_values: tuple[float, ...]  # passive-hinge stiffnesses (N m/rad) of the soft sensitivity run
    stiffness_every: tuple[int, int, int]  # its Table 1 sub-sampling (omega, A, phi)
    stiffness_control_steps: int  # its control steps per test


@dataclass(frozen=True)
class Profile:
    name: str
    description: str
    servo: ServoSizes
    snake: SnakeSizes

    def as_dict(self) -> dict:
        return asdict(self)


PROFILES: dict[str, Profile] = {
    "quick": Profile(
        name="quick",
        description="tests and CI: whole workbook in under 10 minutes on 2 cores",
        servo=ServoSizes(curve_points=201),
        snake=SnakeSizes(omega_every=4, amplitude_every=4, phi_every=5, control_steps=250,
                         chunk_gaits=16, convergence_steps=150,
                         ablation_ranges_deg=(12, 24, 36, 48), ablation_torques=(1, 3, 6, 9, 12),
                         ppo_timesteps=1024, ppo_seeds=1, ppo_episode_steps=250,
                         stiffness_values=(5e-4,), stiffness_every=(9, 10, 10),
                         stiffness_control_steps=100),
    ),
    "standard": Profile(
        name="standard",
        description="default of `make reproduce`: under 45 minutes on 2 cores, every claim testable",
        servo=ServoSizes(curve_points=2001),
        snake=SnakeSizes(omega_every=2, amplitude_every=3, phi_every=3, control_steps=1000,
                         chunk_gaits=16, convergence_steps=500,
                         ablation_ranges_deg=(12, 24, 36, 48), ablation_torques=(1, 3, 6, 9, 12),
                         ppo_timesteps=20480, ppo_seeds=1, ppo_episode_steps=1000,
                         stiffness_values=(1e-4, 5e-4, 2e-3, 8e-3), stiffness_every=(4, 4, 5),
                         stiffness_control_steps=250),
    ),
    "paper": Profile(
        name="paper",
        description="the papers' full sizes (hours; meant for a cluster)",
        servo=ServoSizes(curve_points=2001),
        snake=SnakeSizes(omega_every=1, amplitude_every=1, phi_every=1, control_steps=1000,
                         chunk_gaits=32, convergence_steps=1000,
                         ablation_ranges_deg=(12, 24, 36, 48), ablation_torques=(1, 3, 6, 9, 12),
                         ppo_timesteps=2_000_000, ppo_seeds=3, ppo_episode_steps=1000,
                         stiffness_values=(3e-5, 1e-4, 3e-4, 1e-3, 2e-3, 5e-3, 1e-2),
                         stiffness_every=(2, 3, 3), stiffness_control_steps=1000),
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
