"""Walking speed against gait frequency (Wu et al. 2022, Fig. 14 and Supplementary Table S5).

The paper walks its robot ten times at each motion period T = 0.3, 0.4, ... 1.0 s, removes
outliers "by the 3-sigma law" and finds speed roughly proportional to frequency. Here each
trial is one run of the biped twin (:mod:`octolib.biped.walking`) whose conditions vary by a seeded
perturbation (:func:`trial_config`):

- servo timing: each action starts N(0, 10 ms) off its beat, clipped to +-T/3 (a hobby servo
  takes its command on its next 20 ms PWM frame; the controller's own timing adds to it);
- start pose: heading N(0, 2 deg); start position x uniform within +-1 cm (on a flat floor
  this moves nothing but where the tank's wall is);
- floor friction: multiplied by U(0.9, 1.1) (wetness, dirt; the rigid floor only: on sand
  the feet meet RFT forces, which the friction does not enter);
- cables: each cable's F/B pull off by N(0, 0.5 mm) for the whole trial (winding error).

The gait is :data:`octolib.biped.gait.DEFAULT_GAIT`, the paper's table read literally.

None of these spreads has a source in the paper (it describes no trial-to-trial variation);
they are assumed ranges, so the spread between trials is a sensitivity range of the twin, not
a model of the paper's scatter.

Trials run as a sweep (:func:`run_trials`, on the local or the Ray executor of
:mod:`octolib.core.sweep`), each saved as it finishes, and their table is cached in ``data/``.
:func:`summarize` filters each period's speeds with
:func:`octolib.core.stats.three_sigma` (classic or leave-one-out), and :func:`fit_line` fits speed
against frequency. Frequency is the motion frequency ``f = 1 / T`` (per action, as the paper
converts it); one gait cycle (four actions) takes ``4 T``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace

import numpy as np
import pandas as pd

from octolib.biped import params as biped_params
from octolib.biped import walk_metrics, walking
from octolib.core import stats, sweep

PERIODS_S = tuple(np.round(np.arange(0.3, 1.0001, 0.1), 1).tolist())
MIN_TRIALS = 3


@dataclass(frozen=True)
class Perturbation:
    """Spread of the trial-to-trial variation (see the module docstring)."""

    yaw_sd_deg: float = 2.0
    start_x_halfwidth_m: float = 0.01
    friction_range: tuple[float, float] = (0.9, 1.1)
    pull_sd_mm: float = 0.5
    timing_sd_s: float = 0.010

    def as_dict(self) -> dict:
        return asdict(self)


def trial_config(
    floor: str,
    period_s: float,
    trial: int,
    seed: int,
    cycles: int,
    base: walking.WalkConfig | None = None,
    spread: Perturbation = Perturbation(),
) -> walking.WalkConfig:
    """The walking run of one trial; the draw depends only on (seed, floor, T, trial)."""
    base = base or walking.WalkConfig()
    rng = np.random.default_rng(
        [int(seed), biped_params.FLOORS.index(floor), int(round(period_s * 1000)), int(trial)]
    )
    lo, hi = spread.friction_range
    return replace(
        base,
        floor=floor,
        period_s=float(period_s),
        cycles=int(cycles),
        start_yaw_deg=float(rng.normal(0, spread.yaw_sd_deg)),
        start_x_m=float(base.start_x_m + rng.uniform(-1, 1) * spread.start_x_halfwidth_m),
        friction_scale=float(rng.uniform(lo, hi)),
        pull_offset_mm=tuple(float(v) for v in rng.normal(0, spread.pull_sd_mm, 6)),
        seed=int(rng.integers(0, 2**31 - 1)),
        timing_jitter_sd_s=float(min(spread.timing_sd_s, 0.2 * period_s)),
        jitter_seed=int(rng.integers(0, 2**31 - 1)),
    )


def _one(floor: str, period_s: float, trial: int, cfg: walking.WalkConfig) -> dict:
    run = walking.run_walk(cfg)
    row = {
        "floor": floor,
        "period_s": period_s,
        "trial": trial,
        "stable": run.stable,
        "wall_s": run.wall_s,
    }
    try:
        m = walk_metrics.metrics(run.frame, run.cycle_s, run.stable, skip_cycles=None)
        ss = walk_metrics.steady_state(run.frame, run.cycle_s)
        c = walk_metrics.swing_clearance(run.frame, run.cycle_s)
        row.update(
            mean_speed_cm_s=m.mean_speed_cm_s,
            distance_per_cycle_cm=m.distance_per_cycle_cm,
            heading_deg_per_cycle=m.heading_deg_per_cycle,
            max_tilt_deg=m.max_tilt_deg,
            late_on_floor_share=c.late_on_floor_share,
            min_clearance_mm=c.min_clearance_mm,
            measured_cycles=walk_metrics.measured_cycles(run.frame, run.cycle_s),
            periodic=ss.periodic,
        )
    except ValueError:  # the run stopped before one whole cycle
        row.update(
            mean_speed_cm_s=np.nan,
            distance_per_cycle_cm=np.nan,
            heading_deg_per_cycle=np.nan,
            max_tilt_deg=float(run.frame["tilt_deg"].max()),
            late_on_floor_share=np.nan,
            min_clearance_mm=np.nan,
            measured_cycles=0,
            periodic=False,
        )
    row["stable"] = bool(row["stable"] and np.isfinite(row["mean_speed_cm_s"]))
    return row


def _trial_chunk(chunk: sweep.Chunk, shared: None, threads: int) -> pd.DataFrame:
    """Walk the trials of one chunk (items: floor, period_s, trial, WalkConfig)."""
    return pd.DataFrame([_one(*job) for job in chunk.items])


def run_trials(
    floors: list[str],
    periods_s: list[float] | Mapping[str, list[float]],
    trials: int,
    seed: int,
    cycles: int,
    executor: sweep.Executor | None = None,
    spread: Perturbation = Perturbation(),
    name: str = "biped_speed_trials",
    progress: bool = True,
) -> pd.DataFrame:
    """Every (floor, period, trial) run, one trial a chunk of an :mod:`octolib.core.sweep` on
    ``executor`` (default: the current one), resumable and cached as
    ``data/<name>-<hash>.parquet``. One row per trial, in (floor, period, trial) order:
    floor, period_s, trial, stable, mean_speed_cm_s, distance_per_cycle_cm,
    heading_deg_per_cycle, max_tilt_deg, late_on_floor_share, min_clearance_mm (swing
    clearance, :func:`octolib.biped.walk_metrics.swing_clearance`), measured_cycles (whole cycles
    after the first), wall_s. ``periods_s``: the same periods on every floor, or floor ->
    its periods."""
    if isinstance(periods_s, Mapping):
        missing = [f for f in floors if f not in periods_s]
        if missing:
            raise ValueError(f"periods_s names no periods for floor(s) {missing}")
        per_floor = {f: list(periods_s[f]) for f in floors}
    else:
        per_floor = {f: list(periods_s) for f in floors}
    for f in floors:
        biped_params.floor_params(f)
        if not per_floor[f]:
            raise ValueError(f"floor {f!r}: no motion period given")
        for T in per_floor[f]:
            walking.gaits.check_period(T)
    if trials < 1:
        raise ValueError(f"trials={trials}: need at least one trial")
    jobs = [
        (f, float(T), k, trial_config(f, T, k, seed, cycles, spread=spread))
        for f in floors
        for T in per_floor[f]
        for k in range(trials)
    ]
    config = {
        "jobs": [walking.cache_config(j[3]) for j in jobs],
        "spread": spread.as_dict(),
        "v": 3,
    }
    sw = sweep.Sweep(
        name,
        config,
        sweep.chunked(jobs, 1, seed),
        _trial_chunk,
        desc=f"walking trials ({len(jobs)})",
    )
    return sweep.run(sw, executor, progress=progress).drop(columns="chunk")


def summarize(trials: pd.DataFrame, rule: stats.Rule = "classic", k: float = 3.0) -> pd.DataFrame:
    """Per (floor, period): trials run, stable, kept after the ``rule``, mean and sample
    deviation of the kept speeds (cm/s), the kept trials' mean distance per cycle (cm), and a
    ``flag`` saying why a row has no mean.

    Unstable trials (tipped over, blew up) are left out before the rule. Fewer than
    :data:`MIN_TRIALS` trials at a period raises ``ValueError`` naming it; a period whose
    stable trials are fewer than that gets NaN statistics and a flag, never a mean of
    nothing.
    """
    rows = []
    for (floor, T), g in trials.groupby(["floor", "period_s"], sort=True):
        if len(g) < MIN_TRIALS:
            raise ValueError(
                f"{floor} T={T} s has {len(g)} trials; the 3-sigma rule needs at least {MIN_TRIALS}"
            )
        ok = g[g["stable"] & np.isfinite(g["mean_speed_cm_s"])]
        row = {
            "floor": floor,
            "period_s": T,
            "frequency_hz": 1.0 / T,
            "trials": len(g),
            "stable": len(ok),
            "kept": 0,
            "removed": 0,
            "mean_speed_cm_s": np.nan,
            "std_speed_cm_s": np.nan,
            "mean_distance_per_cycle_cm": np.nan,
            "flag": "",
        }
        if len(ok) == 0:
            row["flag"] = "all trials unstable"
        elif len(ok) < MIN_TRIALS:
            row["flag"] = f"only {len(ok)} stable trials"
        else:
            res = stats.three_sigma(ok["mean_speed_cm_s"].to_numpy(), rule=rule, k=k)
            kept = ok["mean_speed_cm_s"].to_numpy()[res.keep]
            dist = (
                ok["distance_per_cycle_cm"].to_numpy()[res.keep]
                if "distance_per_cycle_cm" in ok
                else np.full(int(res.keep.sum()), np.nan)
            )
            row.update(
                kept=int(res.keep.sum()),
                removed=res.removed,
                mean_speed_cm_s=float(kept.mean()),
                mean_distance_per_cycle_cm=float(dist.mean()),
                std_speed_cm_s=float(kept.std(ddof=1)) if len(kept) > 1 else np.nan,
            )
        rows.append(row)
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class LineFit:
    """``speed = slope * f + intercept`` (cm/s, f in Hz); ``r2`` = 1 - SS_res / SS_tot with
    SS_tot about the mean speed for both fits, so the two are comparable."""

    slope: float
    intercept: float
    r2: float
    through_origin: bool
    n: int


def fit_line(freq_hz: np.ndarray, speed_cm_s: np.ndarray, through_origin: bool) -> LineFit:
    """Least-squares line of speed on frequency, with or without an intercept."""
    f = np.asarray(freq_hz, float)
    v = np.asarray(speed_cm_s, float)
    ok = np.isfinite(f) & np.isfinite(v)
    f, v = f[ok], v[ok]
    if len(f) < 2:
        raise ValueError(f"a line needs at least 2 finite points, got {len(f)}")
    if through_origin:
        slope, icpt = float(f @ v / (f @ f)), 0.0
    else:
        slope, icpt = (float(c) for c in np.polyfit(f, v, 1))
    res = v - (slope * f + icpt)
    ss_tot = float(((v - v.mean()) ** 2).sum())
    r2 = 1 - float((res**2).sum()) / ss_tot if ss_tot > 0 else float("nan")
    return LineFit(slope, icpt, r2, through_origin, len(f))


@dataclass(frozen=True)
class Trend:
    """Spearman's rank correlation of speed with frequency over every stable trial of one
    floor (all periods together): ``rho`` in [-1, 1], its two-sided ``p`` value, ``n`` trials
    and ``periods`` distinct periods."""

    rho: float
    p: float
    n: int
    periods: int


def speed_trend(trials: pd.DataFrame, floor: str) -> Trend:
    """:class:`Trend` of ``mean_speed_cm_s`` against ``1 / period_s`` for ``floor``'s stable
    trials. ``ValueError`` with fewer than 3 periods or 4 trials (no test is possible)."""
    from scipy.stats import spearmanr

    g = trials[
        (trials["floor"] == floor) & trials["stable"] & np.isfinite(trials["mean_speed_cm_s"])
    ]
    periods = int(g["period_s"].nunique())
    if periods < 3 or len(g) < 4:
        raise ValueError(
            f"{floor}: {len(g)} stable trials over {periods} periods; a trend "
            "test needs at least 4 trials over 3 periods"
        )
    res = spearmanr(1.0 / g["period_s"].to_numpy(), g["mean_speed_cm_s"].to_numpy())
    return Trend(float(res.statistic), float(res.pvalue), int(len(g)), periods)
