"""Posture-control episodes and their statistics (notebook 03): :func:`run_episodes` runs a
controller of :mod:`~octolib.arm.posture_controllers` on a plant of
:mod:`~octolib.arm.posture_plants` for fixed (start, target) pairs of a
:class:`~octolib.arm.posture_pool.TargetPool`, on the same step budget, one row per episode
(success, final error, steps, wall time); success is judged on the plant's truth
(:meth:`~octolib.arm.posture_plants.ModelPlant.truth`; for the twin the stereo measurement
itself, as in a lab). The summaries, Wilson intervals, the stuck share and the success
against the threshold are computed from those rows."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from octolib.arm.pose_metrics import posture_error_mm
from octolib.arm.posture import PULL_MAX_MM
from octolib.arm.posture_plants import Plant
from octolib.arm.posture_pool import TargetPool
from octolib.core.progress import bar as progress_bar


def run_episode(
    controller,
    plant: Plant,
    start_pulls_mm: np.ndarray,
    target_mm: np.ndarray,
    success_mm: float,
    max_steps: int,
    episode: int = 0,
    record: bool = False,
) -> dict:
    """One episode: from ``start_pulls_mm`` the controller acts until it stops, succeeds (the
    observed error under ``success_mm``) or spends ``max_steps``; returns success (on the
    plant's truth), final true and observed error (mm), steps, wall seconds."""
    t0 = time.perf_counter()
    controller.reset(episode)
    pulls = np.clip(np.asarray(start_pulls_mm, float), 0, PULL_MAX_MM)
    obs = plant.reset(pulls, episode)
    start_error = float(posture_error_mm(target_mm, plant.truth(pulls, obs))[0])
    trace = [obs.copy()]
    steps = 0
    while steps < max_steps and posture_error_mm(target_mm, obs)[0] >= success_mm:
        new = controller.act(pulls, obs, target_mm)
        if new is None:
            break
        pulls = np.clip(np.asarray(new, float), 0, PULL_MAX_MM)
        obs = plant.observe(pulls)
        steps += 1
        if record:
            trace.append(obs.copy())
    final = float(posture_error_mm(target_mm, plant.truth(pulls, obs))[0])
    row = {
        "episode": episode,
        "success": bool(final < success_mm),
        "start_error_mm": start_error,
        "final_error_mm": final,
        "observed_error_mm": float(posture_error_mm(target_mm, obs)[0]),
        "steps": steps,
        "seconds": time.perf_counter() - t0,
    }
    if record:
        row["trace"], row["target"] = np.array(trace), np.asarray(target_mm).copy()
    return row


def run_episodes(
    controller,
    plant: Plant,
    pool: TargetPool,
    episodes: np.ndarray,
    success_mm: float,
    max_steps: int,
    record: bool = False,
    progress: bool = False,
) -> pd.DataFrame:
    """:func:`run_episode` for every (start, target) pair of ``episodes`` ``(m, 2)``;
    one row each, with column ``controller``."""
    rows = []
    bar = progress_bar(len(episodes), unit="episode", desc=controller.name, disable=not progress)
    for k, (i, j) in enumerate(episodes):
        rows.append(
            run_episode(
                controller,
                plant,
                pool.pulls_mm[i],
                pool.measured_mm[j],
                success_mm,
                max_steps,
                episode=k,
                record=record,
            )
        )
        bar.update(1)
    bar.close()
    df = pd.DataFrame(rows)
    df.insert(0, "controller", controller.name)
    return df


def summary(results: pd.DataFrame) -> pd.DataFrame:
    """Per controller: success rate, median final error (mm), mean steps, median wall time
    per target (ms), episodes."""
    g = results.groupby("controller", sort=False)
    return pd.DataFrame(
        {
            "success_rate": g["success"].mean(),
            "median_final_error_mm": g["final_error_mm"].median(),
            "mean_steps": g["steps"].mean(),
            "median_ms_per_target": g["seconds"].median() * 1e3,
            "episodes": g.size(),
        }
    )


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95 % at ``z=1.96``): ``(low, high)``;
    it stays inside 0-1 and is not empty at 0 or n successes, unlike the normal one."""
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"{successes} successes of {n} episodes: need 0 <= successes <= n >= 1")
    p = successes / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def twin_summary(results: pd.DataFrame, success_mm: float) -> pd.DataFrame:
    """Per controller of a :func:`~octolib.arm.posture_compare.closed_loop` table: success
    judged on the stereo measurement (what a lab sees) and on the twin's truth (its true
    markers against the target pose's true markers, under the same ``success_mm``), each with
    its 95 % Wilson interval; median final errors (mm), mean steps, measurements with a marker
    not ``ok``, episodes."""
    out = {}
    for name, g in results.groupby("controller", sort=False):
        n = len(g)
        meas = int(g["success"].sum())
        true = int((g["true_final_error_mm"] < success_mm).sum())
        lo, hi = wilson_interval(meas, n)
        tlo, thi = wilson_interval(true, n)
        out[name] = {
            "success_rate": meas / n,
            "ci_low": lo,
            "ci_high": hi,
            "true_success_rate": true / n,
            "true_ci_low": tlo,
            "true_ci_high": thi,
            "median_final_error_mm": float(g["final_error_mm"].median()),
            "median_true_error_mm": float(g["true_final_error_mm"].median()),
            "mean_steps": float(g["steps"].mean()),
            "failed_measurements": int(g["failed_measurements"].sum()),
            "episodes": n,
        }
    return pd.DataFrame.from_dict(out, orient="index").rename_axis("controller")


def stuck_share(results: pd.DataFrame, controller: str, max_steps: int) -> float:
    """Share of ``controller``'s episodes that stopped by themselves before the budget without
    success: one-step search held at a local minimum of the posture error on the lattice."""
    g = results[results["controller"] == controller]
    return float(((~g["success"]) & (g["steps"] < max_steps)).mean())


def success_vs_threshold(final_error_mm: np.ndarray, thresholds_mm: np.ndarray) -> np.ndarray:
    """Share of episodes whose final posture error is below each threshold."""
    e = np.asarray(final_error_mm)[:, None]
    return (e < np.asarray(thresholds_mm)[None, :]).mean(axis=0)
