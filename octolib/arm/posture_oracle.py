"""The lattice oracle (notebook 03): the ceiling of any posture controller with the 27 moves,
the best pull setting reachable within the step budget scored through the model
(:func:`lattice_oracle`), and the reachable settings themselves (:func:`reachable_pulls`)."""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
import pandas as pd

from octolib.arm.pose_metrics import posture_error_mm
from octolib.arm.posture import PULL_MAX_MM, PostureTask, pulls_to_pulses
from octolib.arm.posture_controllers import inverse_solve
from octolib.arm.posture_pool import TargetPool

ORACLE_RADIUS_MM = 3.0  # the lattice oracle scores settings within this of its two centres
FULL_SEARCH_MAX = 20_000  # ... unless the budget reaches no more settings than this: all of them


def _cable_reach(
    start_pulls_mm: np.ndarray, step_mm: float, max_steps: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per cable: the values (mm) it reaches in at most ``max_steps`` steps and the fewest
    steps to each (breadth-first, clipped to 0-32 mm)."""
    per_cable = []
    for p0 in np.clip(np.asarray(start_pulls_mm, float).reshape(3), 0, PULL_MAX_MM):
        dist = {round(float(p0), 9): 0}
        frontier = [float(p0)]
        for t in range(1, max_steps + 1):
            new = []
            for v in frontier:
                for w in (v - step_mm, v + step_mm):
                    w = round(min(max(w, 0.0), PULL_MAX_MM), 9)
                    if w not in dist:
                        dist[w] = t
                        new.append(w)
            if not new:
                break
            frontier = new
        per_cable.append((np.array(list(dist)), np.array(list(dist.values()))))
    return per_cable


def reachable_pulls(
    start_pulls_mm: np.ndarray,
    step_mm: float,
    max_steps: int,
    near_mm: np.ndarray | None = None,
    radius_mm: float = 3.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Every pull setting ``(m, 3)`` mm that the 27 moves of ``step_mm`` reach from
    ``start_pulls_mm`` in at most ``max_steps`` steps (pulls clipped to 0-32 mm, as the
    environment does), and the fewest steps each needs ``(m,)``.

    A move changes each cable by -1, 0 or +1 step independently, so the reachable set is the
    product of each cable's own reachable values (found breadth-first; clipping at 0 or 32 mm
    shifts a cable onto a second lattice, which this includes) and a setting needs as many
    steps as its slowest cable. With ``near_mm`` ``(c, 3)``, only the settings within
    ``radius_mm`` (per cable) of the start, of one of those centres or of its nearest point
    inside the budget's reach are returned."""
    per_cable = _cable_reach(start_pulls_mm, step_mm, max_steps)
    p0 = np.clip(np.asarray(start_pulls_mm, float).reshape(3), 0, PULL_MAX_MM)
    centres: list = [None]
    if near_mm is not None:  # each centre, its nearest point of the reachable box, the start
        near = np.atleast_2d(np.asarray(near_mm, float))
        reach = max_steps * step_mm
        centres = [*near, *np.clip(near, p0 - reach, p0 + reach), p0]
    pulls, steps = [], []
    for c in centres:
        keep = [
            np.ones(len(v), bool) if c is None else np.abs(v - c[i]) <= radius_mm
            for i, (v, _) in enumerate(per_cable)
        ]
        grids = np.meshgrid(
            *[v[k] for (v, _), k in zip(per_cable, keep, strict=True)], indexing="ij"
        )
        dists = np.meshgrid(
            *[d[k] for (_, d), k in zip(per_cable, keep, strict=True)], indexing="ij"
        )
        pulls.append(np.stack([g.ravel() for g in grids], axis=1))
        steps.append(np.max(np.stack([d.ravel() for d in dists], axis=1), axis=1))
    pulls, idx = np.unique(np.vstack(pulls), axis=0, return_index=True)
    return pulls, np.concatenate(steps)[idx]


def lattice_oracle(
    predict: Callable[[np.ndarray], np.ndarray],
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    max_steps: int | None = None,
    radius_mm: float | None = ORACLE_RADIUS_MM,
) -> pd.DataFrame:
    """The best any controller with the 27 moves can do, episode by episode: the pull settings
    reachable within the budget (:func:`reachable_pulls`) scored through the model against the
    measured target; rows as :func:`~octolib.arm.posture_episodes.run_episodes` for controller
    ``oracle`` (success if the best setting's model error is under ``task.success_mm``;
    ``final_error_mm`` that error, whatever the threshold; ``steps`` the fewest steps to it).
    The model is the world here, as in :func:`~octolib.arm.posture_compare.compare_on_model`
    without noise.

    ``radius_mm=None``, or a budget that reaches at most :data:`FULL_SEARCH_MAX` settings
    (17^3 at 8 steps of 1 mm), scores every reachable setting. A longer budget reaches about
    275k (60 steps of 1 mm: seconds per episode); then only those within ``radius_mm`` of two
    centres are scored: the pulls at which the target was measured and the model's least-squares optimum from the start
    (:func:`inverse_solve`), each also moved to its nearest point within the budget's reach,
    and the start: a few thousand settings. The best reachable setting lies there unless the
    model has another, distant minimum as good, so this is a lower bound of the ceiling,
    checked against the full search in ``tests/test_posture_control.py``."""
    budget = max_steps or task.max_steps
    rows: list[dict] = []
    for k, (i, j) in enumerate(np.asarray(episodes, int)):
        t0 = time.perf_counter()
        target = pool.measured_mm[j]
        near = None
        n_full = np.prod([len(v) for v, _ in _cable_reach(pool.pulls_mm[i], task.step_mm, budget)])
        if radius_mm is not None and n_full > FULL_SEARCH_MAX:
            near = np.vstack(
                [pool.pulls_mm[j], inverse_solve(predict, target, pool.pulls_mm[i])[0]]
            )
        pulls, steps = reachable_pulls(
            pool.pulls_mm[i], task.step_mm, budget, near, radius_mm or 0.0
        )
        pred = np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(-1, 15)
        err = posture_error_mm(target, pred)
        best = int(np.argmin(err))
        start = np.asarray(predict(pulls_to_pulses(pool.pulls_mm[i])), float)
        rows.append(
            {
                "episode": k,
                "success": bool(err[best] < task.success_mm),
                "start_error_mm": float(posture_error_mm(target, start)[0]),
                "final_error_mm": float(err[best]),
                "observed_error_mm": float(err[best]),
                "steps": int(steps[best]),
                "seconds": time.perf_counter() - t0,
            }
        )
    df = pd.DataFrame(rows)
    df.insert(0, "controller", "oracle")
    return df
