"""Does the biped fly? Flight phases of a recorded walk and the levers that could make one.

The paper's numbers point to a flight phase: its distance per cycle is the tank's length over
the count of CoM bumps (80 cm / 5.5 = 14.5 cm), and in each cycle "the maximum instantaneous
speed of the robot in the x-axis is generated at the highest point of the motion
trajectory". A robot that pushes off and glides has both feet off the floor while its CoM is
high and its forward speed peaks there.

Definitions (on a frame of :func:`octolib.biped.walking.run_walk`, whole cycles after the
first):

- **airborne**: both legs out of contact with the floor and both feet's lowest points more
  than :data:`CLEAR_MM` above it;
- **flight share**: the airborne fraction of the measured time;
- **glide**: the forward CoM travel while airborne, per cycle (cm);
- **peak height**: in each cycle, where the CoM is at the peak of the smoothed forward speed,
  as a fraction of that cycle's height range (0 lowest, 1 highest), averaged over cycles.

The levers (:func:`flight_table`) are swept, not tuned: the servo speed (x the datasheet's)
at the headline wet weight, and the wet weight (3.5 cm balloons, the dry mass set by it) at
the datasheet servo.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from octolib.arm import servo
from octolib.biped import float as floats
from octolib.biped import walk_metrics, walking
from octolib.core import cache

CLEAR_MM = 0.5  # a foot counts as off the floor above this clearance (mm)


@dataclass(frozen=True)
class Flight:
    """Flight phases of one walk (shares of time, cm, s; see the module docstring)."""

    flight_share: float
    glide_cm_per_cycle: float
    longest_flight_s: float
    peak_height_fraction: float  # CoM height at the forward-speed peak, 0 low .. 1 high
    peak_airborne_share: float  # share of cycles whose speed peak falls in a flight
    cycles: int

    def as_dict(self) -> dict:
        return asdict(self)


def airborne(frame: pd.DataFrame, clear_mm: float = CLEAR_MM) -> np.ndarray:
    """Both feet off the floor at each sample of ``frame``, shape (n,) bool."""
    off_contact = ~frame["leg1_on_floor"].to_numpy(bool) & ~frame["leg2_on_floor"].to_numpy(bool)
    clear = (frame[["foot1_clear_m", "foot2_clear_m"]].to_numpy() > clear_mm * 1e-3).all(axis=1)
    return off_contact & clear


def flight(
    frame: pd.DataFrame, cycle_s: float, skip_cycles: int = 1, window_s: float = 0.1
) -> Flight:
    """The flight phases of ``frame`` over its whole cycles after ``skip_cycles``."""
    t_all = frame["t_s"].to_numpy()
    n_all = walk_metrics.whole_cycles(t_all, cycle_s)
    skip = skip_cycles if n_all > skip_cycles else 0
    n = n_all - skip
    if n < 1:
        raise ValueError(f"the walk has {n_all} whole cycles: none left after {skip}")
    t0 = t_all[0] + skip * cycle_s
    sel = (t_all >= t0 - 1e-9) & (t_all <= t0 + n * cycle_s + 1e-9)
    f = frame[sel]
    t = f["t_s"].to_numpy()
    com = f[["x_m", "y_m", "z_m"]].to_numpy()
    air = airborne(f)
    dt = float(np.median(np.diff(t)))
    dx = np.diff(com[:, 0], prepend=com[0, 0])
    glide_m = float(dx[air].sum())
    longest, run = 0, 0
    for a in air:
        run = run + 1 if a else 0
        longest = max(longest, run)
    vx = walk_metrics.smoothed_velocity_m_s(t, com, window_s)[:, 0]
    fracs, in_air = [], []
    for k in range(n):
        c = (t >= t0 + k * cycle_s - 1e-9) & (t < t0 + (k + 1) * cycle_s - 1e-9)
        z, i = com[c, 2], int(np.argmax(vx[c]))
        span = z.max() - z.min()
        fracs.append((z[i] - z.min()) / span if span > 0 else np.nan)
        in_air.append(bool(air[c][i]))
    return Flight(
        flight_share=float(air.mean()),
        glide_cm_per_cycle=glide_m * 100 / n,
        longest_flight_s=longest * dt,
        peak_height_fraction=float(np.nanmean(fracs)),
        peak_airborne_share=float(np.mean(in_air)),
        cycles=n,
    )


def flight_table(
    cycles: int,
    servo_factors: tuple[float, ...],
    wet_weights_n: tuple[float, ...],
    period_s: float = 0.5,
) -> pd.DataFrame:
    """The paper's gait on the headline float (:func:`octolib.biped.float.headline_params`)
    walked ``cycles`` cycles at ``period_s``: once per servo speed factor (x the datasheet's;
    inf: ideal) at the paper's wet weight, once per wet weight (N) at the datasheet servo.
    One row per walk: the lever, its value, :class:`Flight` and the walk's speed (cached)."""
    if cycles < 2:
        raise ValueError(f"cycles={cycles}: a walk needs 2 cycles (the first is left out)")
    if any(not f > 0 for f in servo_factors):
        raise ValueError(f"servo_factors={servo_factors} must be positive")
    if any(not np.isfinite(w) or w <= 0 for w in wet_weights_n):
        raise ValueError(f"wet_weights_n={wet_weights_n} must be positive forces in N")
    base = floats.headline_params()
    runs = [
        ("servo speed factor", float(f), base, servo.SERVO_SPEED_DEG_S * f) for f in servo_factors
    ]
    runs += [
        ("wet weight (N)", float(w), floats.headline_params(w), servo.SERVO_SPEED_DEG_S)
        for w in wet_weights_n
    ]
    cfgs = [floats.walk_config(p, cycles, period_s, servo_speed_deg_s=s) for _, _, p, s in runs]
    config = {"runs": [walking.cache_config(c) for c in cfgs], "clear_mm": CLEAR_MM}

    def compute() -> pd.DataFrame:
        rows = []
        for (lever, value, _, _), cfg in zip(runs, cfgs, strict=True):
            run = walking.run_walk(cfg)
            met = walk_metrics.metrics(run.frame, run.cycle_s, run.stable)
            rows.append(
                {
                    "lever": lever,
                    "value": value,
                    **flight(run.frame, run.cycle_s).as_dict(),
                    "mean_speed_cm_s": met.mean_speed_cm_s,
                    "distance_per_cycle_cm": met.distance_per_cycle_cm,
                    "max_speed_cm_s": met.max_speed_cm_s,
                    "stable": bool(run.stable),
                }
            )
        return pd.DataFrame(rows)

    return cache.frame("biped_flight", config, compute)
