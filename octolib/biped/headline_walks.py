"""The headline walks of notebook 04: six runs, two of them filmed, and their measures.

:func:`configs` names the six (:data:`NAMES`): the paper's gait read literally on the flat
floor at T = 0.5 s and 0.3 s and on sand at 0.3 s, the left and right turns at 0.5 s, and our
extension gait (:data:`octolib.biped.gait.EXTENSION_GAIT`) on the flat floor at 0.5 s.
:func:`walk` walks them through the cache (the flat and sand runs filmed from
:data:`octolib.biped.filming.ROBOT_SIDE` at their phase times, the flat one at its video's
times too) and measures them (:func:`metrics_frame`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.biped import filming, gait, walk_metrics, walking
from octolib.biped.sizes import BipedSizes

NAMES = ("flat", "flat_T0.3", "sand", "left", "right", "flat_ours")
FILMED = ("flat", "sand")  # the runs filmed for the frame strips (the flat one for the video)


def configs(sizes: BipedSizes, seed: int) -> dict[str, walking.WalkConfig]:
    """The six headline walks, by name (:data:`NAMES`, in that order): straight runs of
    ``sizes.straight_cycles`` cycles, turns of ``sizes.turn_cycles``; periods in s."""
    paper, straight, turn = gait.PAPER_GAIT, sizes.straight_cycles, sizes.turn_cycles
    return {
        "flat": walking.WalkConfig(
            gait=paper, floor="flat", period_s=0.5, cycles=straight, seed=seed
        ),
        "flat_T0.3": walking.WalkConfig(
            gait=paper, floor="flat", period_s=0.3, cycles=straight, seed=seed
        ),
        "sand": walking.WalkConfig(
            gait=paper, floor="sand", period_s=0.3, cycles=straight, seed=seed
        ),
        "left": walking.WalkConfig(gait="left", period_s=0.5, cycles=turn, seed=seed),
        "right": walking.WalkConfig(gait="right", period_s=0.5, cycles=turn, seed=seed),
        "flat_ours": walking.WalkConfig(
            gait=gait.EXTENSION_GAIT, floor="flat", period_s=0.5, cycles=straight, seed=seed
        ),
    }


@dataclass
class HeadlineWalks:
    """What :func:`walk` gives, each by run name: the ``configs``, the recorded ``runs``,
    the filmed runs' ``frames`` (gait time in s, rounded to 1e-6 -> uint8 RGB image of shape
    (height, width, 3)), each run's ``steady`` state and the ``metrics`` frame
    (:func:`metrics_frame`, one row a run)."""

    configs: dict[str, walking.WalkConfig]
    runs: dict[str, walking.WalkRun]
    frames: dict[str, dict[float, np.ndarray]]
    steady: dict[str, walk_metrics.SteadyState]
    metrics: pd.DataFrame


def metrics_frame(
    runs: dict[str, walking.WalkRun], steady: dict[str, walk_metrics.SteadyState]
) -> pd.DataFrame:
    """One row a run (index: its name): :func:`octolib.biped.walk_metrics.metrics` measured on
    the periodic regime (``skip_cycles=None``), then ``periodic_from_cycle`` (the steady
    state's first cycle, 0 when not periodic) and ``cycles_measured``."""
    out = pd.DataFrame(
        {
            k: walk_metrics.metrics(r.frame, r.cycle_s, r.stable, skip_cycles=None).as_dict()
            for k, r in runs.items()
        }
    ).T
    out["periodic_from_cycle"] = [steady[k].first_cycle for k in out.index]
    out["cycles_measured"] = [
        walk_metrics.measured_cycles(r.frame, r.cycle_s) for r in runs.values()
    ]
    return out


def walk(sizes: BipedSizes, seed: int) -> HeadlineWalks:
    """Walk :func:`configs` through the cache (``data/biped_<name>-<hash>.parquet``, the
    name without its dot): the :data:`FILMED` runs with their frames at their phase times
    (:func:`octolib.biped.filming.phase_times`; the flat run at its video's times too,
    ``sizes.video_cycles`` at ``sizes.video_fps``), rendered ``sizes.render_width`` x
    ``sizes.render_height``; then their steady states and metrics."""
    cfgs = configs(sizes, seed)
    runs: dict[str, walking.WalkRun] = {}
    frames: dict[str, dict[float, np.ndarray]] = {}
    for key in FILMED:
        cfg = cfgs[key]
        times = set(filming.phase_times(cfg)[0])
        if key == "flat":
            times |= set(filming.video_times(cfg, sizes.video_cycles, sizes.video_fps))
        runs[key], imgs = filming.cached_filmed_run(
            f"biped_{key}",
            cfg,
            sorted(times),
            filming.ROBOT_SIDE,
            sizes.render_width,
            sizes.render_height,
        )
        frames[key] = dict(zip(np.round(sorted(times), 6), imgs, strict=False))
    for key in (k for k in NAMES if k not in FILMED):
        runs[key] = walking.cached_run(f"biped_{key.replace('.', '')}", cfgs[key])
    steady = {k: walk_metrics.steady_state(r.frame, r.cycle_s) for k, r in runs.items()}
    return HeadlineWalks(cfgs, runs, frames, steady, metrics_frame(runs, steady))
