"""Why a PPO run did not learn to swim: exploration noise, the reward's signal and the
observation normaliser, each as a measured row on the paper-budget runs on record
(:mod:`octolib.snake.ppo_record`).

* **Exploration noise** (:func:`noise_cost`): the energy term per 50 Hz control step that
  zero-mean Gaussian action noise of standard deviation ``std`` costs on the twin (actions
  clipped to [-1, 1] as the env clips them, R1's beta, which R2 shares), started as training
  starts (reset noise 0.1), against the speed term a gait at the target earns (1 per step on
  both rewards at 0.024 m/s). PPO's exploration is this noise around its mean action, so when
  the noise alone costs more than swimming can earn, shedding noise is the policy's steepest
  ascent. The record's first iteration measures the same thing inside training.
* **The reward's signal** (R2): R2's speed term is a Gaussian of width
  :data:`~octolib.snake.rl.SIGMA_R2` (1.4 mm/s) about 0.024 m/s; from rest it is
  exp(-(0.024 / 0.0014)^2 / 2), about 1e-64, so a policy gets no pull toward the target
  until some episode comes within a few sigma of it. The row asks whether any training
  iteration's mean forward velocity came within :data:`R2_REACH_SIGMAS` sigma.
* **Observation normaliser**: ``VecNormalize`` divides each observation by the running std
  of what the policy saw and clips at 10. A policy that has stopped moving learns a tiny
  std, and a swimming gait's forward velocity, 0.024 m/s, then lies beyond the clip: the
  row reads the normalised value of 0.024 m/s under each run's saved statistics.

:func:`rows` turns these into ``list[Row]``; ``tests/test_snake_ppo_diagnosis.py`` flips
each verdict on crafted records.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from octolib.core import cache
from octolib.core.report import Row, row
from octolib.snake import rl, twin

NOISE_STDS = (0.005, 0.01, 0.02, 0.04, 0.082, 0.16, 0.32)  # action-noise stds measured
NOISE_STEPS = 500  # control steps (10 s) of each noise rollout
TARGET_SPEED_TERM = 1.0  # the speed term per step at the target on both rewards (rl.default_reward)
KEEP_EXPLORING = 0.5  # final / initial action std below which exploration "collapsed" (ours)
R2_REACH_SIGMAS = 3.0
OBS_CLIP = 10.0  # VecNormalize's default clip_obs, the training's


def noise_cost_rollout(kind: twin.Kind, std: float, n_steps: int, seed: int = 0) -> dict:
    """Mean energy term, power and forward velocity of ``n_steps`` control steps of Gaussian
    action noise of ``std`` (clipped to [-1, 1]) from a training start (reset noise 0.1)."""
    env = rl.SnakeSwimEnv(kind, "R1", episode_steps=n_steps)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    e, p, v = [], [], []
    for _ in range(n_steps):
        a = np.clip(rng.normal(0.0, std, twin.N_SEGMENTS), -1.0, 1.0).astype(np.float32)
        _, _, term, _, info = env.step(a)
        e.append(info["energy_term"])
        p.append(info["power_w"])
        v.append(info["vel_x_m_s"])
        if term:
            break
    env.close()
    return {
        "robot": kind,
        "std": float(std),
        "energy_term": float(np.mean(e)),
        "power_w": float(np.mean(p)),
        "vel_x_m_s": float(np.mean(v)),
        "steps": len(e),
    }


def noise_cost(
    stds: tuple[float, ...] = NOISE_STDS, n_steps: int = NOISE_STEPS, seed: int = 0
) -> pd.DataFrame:
    """:func:`noise_cost_rollout` of both robots at each std (cached in ``data/``): columns
    robot, std, energy_term (reward units per control step), power_w, vel_x_m_s, steps."""
    if not stds or any(not (np.isfinite(s) and s > 0) for s in stds):
        raise ValueError(f"noise stds must be positive and finite, not {stds!r}")
    if n_steps < 1:
        raise ValueError(f"n_steps={n_steps!r}: must be >= 1")
    cfg = {
        "stds": [float(s) for s in stds],
        "steps": int(n_steps),
        "seed": int(seed),
        "reward": rl.default_reward("R1").as_dict(),
        "params": twin.SnakeParams().as_dict(),
        "env": rl.ENV_ID,
    }
    return cache.frame(
        "snake_ppo_noise_cost",
        cfg,
        lambda: pd.DataFrame(
            [noise_cost_rollout(k, s, n_steps, seed) for k in ("soft", "rigid") for s in stds]
        ),
    )


def break_even_std(costs: pd.DataFrame, kind: str, energy_term: float) -> float:
    """The action-noise std at which the noise's energy term equals ``energy_term`` on
    ``kind`` (log-log interpolation of :func:`noise_cost`; NaN outside the measured stds)."""
    c = costs[costs.robot == kind].sort_values("std")
    x, y = np.log(c["std"].to_numpy()), np.log(c.energy_term.to_numpy())
    if len(c) < 2 or not (y.min() <= np.log(energy_term) <= y.max()) or np.any(np.diff(y) <= 0):
        return float("nan")
    return float(np.exp(np.interp(np.log(energy_term), y, x)))


def run_stats(records, variants: bool = False) -> pd.DataFrame:
    """One row per recorded run with the default settings (:class:`octolib.snake.ppo_record.RecordedRun`;
    variants only with ``variants=True``): the energy
    term of its first iteration, the initial and final mean action std, the fastest
    iteration's mean forward velocity, the largest per-iteration mean speed term and the
    normalised value of 0.024 m/s on each segment's x velocity under its saved statistics."""
    import torch

    out = []
    for r in records or []:
        if r.variant and not variants:  # a changed PPO setting (ours) is not diagnosed
            continue
        run, c = r.meta["run"], r.curve.sort_values("iteration")
        blob = torch.load(r.folder / "policy.pt", map_location="cpu", weights_only=True)
        mean, var = blob["obs_mean"].numpy(), blob["obs_var"].numpy()
        eps = float(blob["obs_epsilon"])
        z = (rl.V_REF_M_S - mean[:5]) / np.sqrt(var[:5] + eps)
        log_std0 = float(r.meta.get("hyper", {}).get("log_std_init", np.nan))
        out.append(
            {
                "robot": run["robot"],
                "reward": run["reward"],
                "seed": int(run["seed"]),
                "status": r.meta["status"],
                "first_energy_term": float(c.mean_energy_term.iloc[0]),
                "first_speed_term": float(c.mean_speed_term.iloc[0]),
                "std_initial": float(np.exp(log_std0)),
                "std_final": float(np.exp(blob["policy.log_std"].numpy()).mean()),
                "max_vel_x_m_s": float(c.mean_vel_x_m_s.max()),
                "max_speed_term": float(c.mean_speed_term.max()),
                "z_target_min": float(np.min(np.abs(z))),
                "current": bool(r.current),
            }
        )
    return pd.DataFrame(out)


def _runs(t: pd.DataFrame) -> str:
    return ", ".join(f"{x.robot} {x.reward} s{x.seed}" for x in t.itertuples())


def rows(stats: pd.DataFrame, costs: pd.DataFrame, suffix: str = ", on record") -> list[Row]:
    """The diagnosis rows of the module docstring from :func:`run_stats` and
    :func:`noise_cost`."""
    if stats is None or stats.empty:
        return []
    out = []
    for k in ("soft", "rigid"):
        t = stats[stats.robot == k]
        if t.empty:
            continue
        first = float(t.first_energy_term.mean())
        std0 = float(t.std_initial.iloc[0])
        sub = costs[(costs.robot == k)]
        at = sub.iloc[(np.log(sub["std"]) - np.log(std0)).abs().argmin()] if len(sub) else None
        be = break_even_std(costs, k, TARGET_SPEED_TERM)
        out.append(
            row(
                f"{k}: PPO's initial exploration costs less energy than swimming at 0.024 m/s "
                f"earns (first iteration's energy term < the target's speed term){suffix}",
                f"< {TARGET_SPEED_TERM:g} per step",
                f"{first:.3g}",
                "per step",
                kind="measured",
                holds=bool(first < TARGET_SPEED_TERM),
                note=(
                    f"mean over {_runs(t)} at initial action std {std0:.3g}; pure noise of that "
                    f"std on the twin: {at.energy_term:.3g} per step at std {at['std']:.3g} "
                    f"(ppo_diagnosis.noise_cost); noise costs the target's speed term at std "
                    f"{be:.3g}"
                    if at is not None
                    else f"mean over {_runs(t)} at initial action std {std0:.3g}"
                ),
            )
        )
    kept = stats.std_final / stats.std_initial
    per = ", ".join(
        f"{x.robot} {x.reward} s{x.seed}: {x.std_final:.2g}" for x in stats.itertuples()
    )
    out.append(
        row(
            f"PPO keeps exploring: final action std at least {KEEP_EXPLORING:g} x the initial "
            f"{float(stats.std_initial.iloc[0]):.3g}{suffix}",
            f">= {KEEP_EXPLORING:g} x initial",
            f"{int((kept >= KEEP_EXPLORING).sum())}/{len(kept)}",
            "runs",
            kind="measured",
            holds=bool((kept >= KEEP_EXPLORING).all()),
            note=f"final mean std {per} (threshold ours)",
        )
    )
    r2 = stats[stats.reward == "R2"]
    if not r2.empty:
        reach = rl.V_REF_M_S - R2_REACH_SIGMAS * rl.SIGMA_R2
        at_rest = float(np.exp(-0.5 * (rl.V_REF_M_S / rl.SIGMA_R2) ** 2))
        per = ", ".join(
            f"{x.robot} {x.max_vel_x_m_s:.2g} m/s (speed term {x.max_speed_term:.1e})"
            for x in r2.itertuples()
        )
        out.append(
            row(
                f"R2 runs come within {R2_REACH_SIGMAS:g} sigma of the target in some training "
                f"iteration (mean forward velocity >= {reach:.4f} m/s){suffix}",
                f">= {reach:.4f} m/s",
                f"{int((r2.max_vel_x_m_s >= reach).sum())}/{len(r2)}",
                "runs",
                kind="measured",
                holds=bool((r2.max_vel_x_m_s >= reach).all()),
                note=(
                    f"fastest iteration {per}; R2's speed term from rest is {at_rest:.1e} "
                    f"(sigma {1000 * rl.SIGMA_R2:.2f} mm/s), no gradient toward the target"
                ),
            )
        )
    per = ", ".join(
        f"{x.robot} {x.reward} s{x.seed}: {x.z_target_min:.3g}" for x in stats.itertuples()
    )
    out.append(
        row(
            f"the observation normaliser keeps a swimming gait's forward velocity (0.024 m/s) "
            f"inside its clip (|normalised| < {OBS_CLIP:g} on some segment){suffix}",
            f"< {OBS_CLIP:g}",
            f"{int((stats.z_target_min < OBS_CLIP).sum())}/{len(stats)}",
            "runs",
            kind="measured",
            holds=bool((stats.z_target_min < OBS_CLIP).all()),
            note=f"smallest |normalised 0.024 m/s| over the five x velocities: {per}",
        )
    )
    if not bool(stats.current.all()):
        out = [
            replace(r, holds="n/a", note=f"not judged: stale record; {r.note}")
            if r.kind == "measured"
            else r
            for r in out
        ]
    return out
