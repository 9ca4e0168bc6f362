"""The measurements the paper reports of a walk (Figs. 15-16), on a recorded run of
:func:`octolib.biped.walking.run_walk`. They take plain arrays so they can be checked on
crafted trajectories:

- ``t_s`` shape (n,), seconds since the gait started, uniformly sampled;
- ``com_m`` shape (n, 3), CoM in m (world: x forward, z up).

Measurement definitions (the paper gives its numbers, not its procedure):

- **mean speed**: net forward CoM displacement over whole cycles divided by their duration;
- **instantaneous velocity**: central differences of the CoM, smoothed by a centred moving
  average over ``window_s`` (0.1 s by default, about three video frames at the paper's
  camera rate, so foot-strike jitter of the simulation does not count as speed);
  **max instantaneous speed** is the largest smoothed forward velocity;
- **distance per cycle** and **vertical fluctuation**: per whole cycle, the forward
  displacement and the peak-to-peak CoM height, averaged over cycles;
- **cycles over 0.8 m**: the tank's length divided by the distance per cycle (the paper counts
  5.5 cycles in 0.8 m of tank), and, when a run really covers 0.8 m, the cycle count at which
  it does;
- **heading change per cycle**: the platform's yaw, unwrapped, end minus start over whole
  cycles, divided by their number (deg; positive = counter-clockwise seen from above = left).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

TANK_RUN_M = 0.8


def _check(t_s: np.ndarray, com_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t_s, float)
    c = np.asarray(com_m, float)
    if t.ndim != 1 or len(t) < 3:
        raise ValueError(f"t_s must be 1-D with at least 3 samples, got shape {t.shape}")
    if c.shape != (len(t), 3):
        raise ValueError(f"com_m must have shape ({len(t)}, 3), got {c.shape}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t_s must increase strictly")
    return t, c


def whole_cycles(t_s: np.ndarray, cycle_s: float) -> int:
    """Number of whole cycles covered by ``t_s`` (from its first sample)."""
    t = np.asarray(t_s, float)
    return int(np.floor((t[-1] - t[0]) / cycle_s + 1e-6))


def _at(t: np.ndarray, values: np.ndarray, when: float) -> np.ndarray:
    return (
        np.array([np.interp(when, t, values[:, k]) for k in range(values.shape[1])])
        if values.ndim == 2
        else np.interp(when, t, values)
    )


def mean_speed_cm_s(t_s: np.ndarray, com_m: np.ndarray, cycle_s: float) -> float:
    """Net forward (x) CoM displacement over whole cycles / their duration, cm/s."""
    t, c = _check(t_s, com_m)
    n = whole_cycles(t, cycle_s)
    if n < 1:
        raise ValueError(f"the run ({t[-1] - t[0]:.3g} s) is shorter than one cycle ({cycle_s} s)")
    t1 = t[0] + n * cycle_s
    return float((_at(t, c[:, 0], t1) - c[0, 0]) / (t1 - t[0]) * 100)


def smoothed_velocity_m_s(t_s: np.ndarray, com_m: np.ndarray, window_s: float = 0.1) -> np.ndarray:
    """CoM velocity (n, 3) m/s: central differences, then a centred moving average over
    ``window_s`` seconds (odd number of samples; shrinks at the ends)."""
    t, c = _check(t_s, com_m)
    v = np.gradient(c, t, axis=0)
    dt = float(np.median(np.diff(t)))
    half = max(0, int(round(window_s / dt / 2)))
    if half == 0:
        return v
    k = np.ones(2 * half + 1)
    num = np.vstack([np.convolve(v[:, j], k, mode="same") for j in range(3)]).T
    den = np.convolve(np.ones(len(t)), k, mode="same")[:, None]
    return num / den


def max_speed_cm_s(t_s: np.ndarray, com_m: np.ndarray, window_s: float = 0.1) -> float:
    """Largest smoothed forward (x) velocity, cm/s."""
    return float(np.max(smoothed_velocity_m_s(t_s, com_m, window_s)[:, 0]) * 100)


def per_cycle(t_s: np.ndarray, com_m: np.ndarray, cycle_s: float) -> pd.DataFrame:
    """One row per whole cycle: ``dx_cm`` forward displacement, ``dz_pp_cm`` peak-to-peak
    CoM height, ``t0_s`` start."""
    t, c = _check(t_s, com_m)
    rows = []
    for k in range(whole_cycles(t, cycle_s)):
        a, b = t[0] + k * cycle_s, t[0] + (k + 1) * cycle_s
        sel = (t >= a - 1e-9) & (t <= b + 1e-9)
        z = c[sel, 2]
        rows.append(
            {
                "cycle": k + 1,
                "t0_s": a,
                "dx_cm": float((_at(t, c[:, 0], b) - _at(t, c[:, 0], a)) * 100),
                "dz_pp_cm": float((z.max() - z.min()) * 100),
            }
        )
    return pd.DataFrame(rows, columns=["cycle", "t0_s", "dx_cm", "dz_pp_cm"])


def distance_per_cycle_cm(t_s, com_m, cycle_s: float) -> float:
    """Mean forward displacement per whole cycle, cm."""
    return float(per_cycle(t_s, com_m, cycle_s)["dx_cm"].mean())


def com_fluctuation_cm(t_s, com_m, cycle_s: float) -> float:
    """Mean over whole cycles of the peak-to-peak vertical CoM, cm."""
    return float(per_cycle(t_s, com_m, cycle_s)["dz_pp_cm"].mean())


def cycles_to_cross(
    t_s, com_m, cycle_s: float, distance_m: float = TANK_RUN_M
) -> tuple[float, bool]:
    """(cycles needed to cover ``distance_m`` forward, measured): measured=True when the run
    itself got that far (the cycle count at the crossing, fractional), else the estimate
    ``distance / distance per cycle`` (inf when the robot does not advance)."""
    t, c = _check(t_s, com_m)
    dx = c[:, 0] - c[0, 0]
    hit = np.nonzero(dx >= distance_m)[0]
    if len(hit):
        return float((t[hit[0]] - t[0]) / cycle_s), True
    per = distance_per_cycle_cm(t, c, cycle_s) / 100
    return (float(distance_m / per) if per > 0 else float("inf")), False


def heading_change_deg_per_cycle(t_s: np.ndarray, yaw_rad: np.ndarray, cycle_s: float) -> float:
    """(yaw at the end of the last whole cycle - yaw at the start) / cycles, deg per cycle;
    ``yaw_rad`` (n,) is unwrapped here."""
    t = np.asarray(t_s, float)
    y = np.unwrap(np.asarray(yaw_rad, float))
    n = whole_cycles(t, cycle_s)
    if n < 1:
        raise ValueError("the run is shorter than one cycle")
    return float(np.degrees(np.interp(t[0] + n * cycle_s, t, y) - y[0]) / n)


@dataclass(frozen=True)
class SteadyState:
    """When a walk's per-cycle advance has settled: ``first_cycle`` (1-based) from which
    every later cycle lies within ``tol_cm`` of the mean of the last ``window`` cycles
    (the periodic regime; 0 when none), ``cycles`` whole cycles measured from there,
    ``spread_cm`` the largest deviation from that mean there, ``advances_cm`` every cycle's."""

    first_cycle: int
    cycles: int
    spread_cm: float
    tol_cm: float
    advances_cm: tuple[float, ...]

    @property
    def periodic(self) -> bool:
        return self.first_cycle > 0

    def as_dict(self) -> dict:
        return asdict(self)


def steady_state(
    frame: pd.DataFrame, cycle_s: float, tol_cm: float = 1.0, rel_tol: float = 0.25, window: int = 3
) -> SteadyState:
    """The steady-state test on the per-cycle advance (:class:`SteadyState`): the tolerance is
    the larger of ``tol_cm`` and ``rel_tol`` x |mean of the last ``window`` cycles|; the first
    cycle is never counted (it starts from standing). ``first_cycle`` 0 when the last
    ``window`` cycles themselves disagree."""
    t = frame["t_s"].to_numpy()
    pc = per_cycle(t, frame[["x_m", "y_m", "z_m"]].to_numpy(), cycle_s)
    dx = pc["dx_cm"].to_numpy(float)
    if len(dx) < window + 1:
        return SteadyState(0, 0, float("nan"), tol_cm, tuple(dx))
    ref = float(dx[-window:].mean())
    tol = max(tol_cm, rel_tol * abs(ref))
    dev = np.abs(dx - ref)
    if np.any(dev[-window:] > tol):
        return SteadyState(0, 0, float(dev[-window:].max()), tol, tuple(dx))
    first = len(dx) - window
    while first > 1 and dev[first - 1] <= tol:
        first -= 1
    return SteadyState(
        first + 1, len(dx) - first, float(dev[first:].max()), tol, tuple(map(float, dx))
    )


def measured_cycles(frame: pd.DataFrame, cycle_s: float) -> int:
    """Whole cycles that :func:`metrics` with ``skip_cycles=None`` measures: those of the
    periodic regime (:func:`steady_state`), or, when the run has none, every whole cycle
    after the first (all of them in a one-cycle run)."""
    ss = steady_state(frame, cycle_s)
    skip = ss.first_cycle - 1 if ss.periodic else 1
    n_all = whole_cycles(frame["t_s"].to_numpy(), cycle_s)
    return n_all - skip if n_all > skip else n_all


@dataclass(frozen=True)
class WalkMetrics:
    """The paper's walking numbers for one run (cm, cm/s, deg)."""

    mean_speed_cm_s: float
    max_speed_cm_s: float
    distance_per_cycle_cm: float
    com_fluctuation_cm: float
    cycles_over_0p8m: float
    crossed_0p8m: bool
    heading_deg_per_cycle: float
    lateral_drift_cm: float
    max_tilt_deg: float
    stable: bool

    def as_dict(self) -> dict:
        return asdict(self)


def metrics(
    frame: pd.DataFrame,
    cycle_s: float,
    stable: bool = True,
    window_s: float = 0.1,
    skip_cycles: int | None = 1,
) -> WalkMetrics:
    """All measurements of a recorded run (``frame`` as in :class:`octolib.biped.walking.WalkRun`).

    The first ``skip_cycles`` cycles start from standing and are left out when the run has
    more whole cycles than that (so a one-cycle run is measured whole). ``skip_cycles=None``
    measures from the first cycle of the periodic regime (:func:`steady_state`), or after
    the first cycle when the run has none."""
    if skip_cycles is None:
        ss = steady_state(frame, cycle_s)
        skip_cycles = ss.first_cycle - 1 if ss.periodic else 1
    n_all = whole_cycles(frame["t_s"].to_numpy(), cycle_s)
    skip = skip_cycles if n_all > skip_cycles else 0
    frame = frame[frame["t_s"] >= frame["t_s"].iloc[0] + skip * cycle_s - 1e-9]
    t = frame["t_s"].to_numpy()
    com = frame[["x_m", "y_m", "z_m"]].to_numpy()
    n_cross, crossed = cycles_to_cross(t, com, cycle_s)
    return WalkMetrics(
        mean_speed_cm_s=mean_speed_cm_s(t, com, cycle_s),
        max_speed_cm_s=max_speed_cm_s(t, com, window_s),
        distance_per_cycle_cm=distance_per_cycle_cm(t, com, cycle_s),
        com_fluctuation_cm=com_fluctuation_cm(t, com, cycle_s),
        cycles_over_0p8m=n_cross,
        crossed_0p8m=crossed,
        heading_deg_per_cycle=heading_change_deg_per_cycle(t, frame["yaw_rad"].to_numpy(), cycle_s),
        lateral_drift_cm=float((com[-1, 1] - com[0, 1]) * 100),
        max_tilt_deg=float(frame["tilt_deg"].max()),
        stable=bool(stable),
    )


def foot_lift_mm(frame: pd.DataFrame, cycle_s: float, skip_cycles: int = 1) -> float:
    """How far the feet leave the floor (mm): per foot, its highest point minus its median
    height over the measured cycles (the first ``skip_cycles`` left out as in
    :func:`metrics`), averaged over the two feet."""
    n_all = whole_cycles(frame["t_s"].to_numpy(), cycle_s)
    skip = skip_cycles if n_all > skip_cycles else 0
    sel = frame[frame["t_s"] >= frame["t_s"].iloc[0] + skip * cycle_s - 1e-9]
    return float(
        np.mean([(sel[c].max() - sel[c].median()) * 1e3 for c in ("foot1_z_m", "foot2_z_m")])
    )


@dataclass(frozen=True)
class Clearance:
    """How the swing feet clear the floor over the measured cycles.

    ``on_floor_share`` the share of swing time (samples where a leg is commanded to swing)
    during which that leg touches the floor, both legs pooled; ``late_on_floor_share`` the
    same over the second half of each swing (after the leg had half a swing to lift);
    ``min_clearance_mm`` the smallest height of a swinging foot above the floor over the
    second halves; ``mean_clearance_mm`` its mean there."""

    on_floor_share: float
    late_on_floor_share: float
    min_clearance_mm: float
    mean_clearance_mm: float

    def as_dict(self) -> dict:
        return asdict(self)


def swing_clearance(frame: pd.DataFrame, cycle_s: float, skip_cycles: int = 1) -> Clearance:
    """:class:`Clearance` of a recorded run (``frame`` as in :class:`octolib.biped.walking.WalkRun`), the first
    ``skip_cycles`` cycles left out as in :func:`metrics`. Only whole swings count (a swing
    cut short by the record's end is left out).
    ``ValueError`` if no leg swings."""
    n_all = whole_cycles(frame["t_s"].to_numpy(), cycle_s)
    skip = skip_cycles if n_all > skip_cycles else 0
    f = frame[frame["t_s"] >= frame["t_s"].iloc[0] + skip * cycle_s - 1e-9]
    on, late, clear = [], [], []
    for i in (1, 2):
        sw = f[f"leg{i}_swing"].to_numpy().astype(bool)
        if not sw.any():
            continue
        # split the swing samples into runs; the second half of each run is "late"
        idx = np.nonzero(sw)[0]
        breaks = np.nonzero(np.diff(idx) > 1)[0] + 1
        segs = np.split(idx, breaks)
        # a swing cut by the end of the record is not a whole swing: its "late half" would be
        # its first samples (a run's last sample is often the next lift's first)
        longest = max(len(seg) for seg in segs)
        for seg in (
            seg for seg in segs if not (seg[-1] == len(f) - 1 and len(seg) < 0.9 * longest)
        ):
            half = seg[len(seg) // 2 :]
            on.append(f[f"leg{i}_on_floor"].to_numpy()[seg].astype(bool))
            late.append(f[f"leg{i}_on_floor"].to_numpy()[half].astype(bool))
            clear.append(f[f"foot{i}_clear_m"].to_numpy()[half])
    if not on:
        raise ValueError("no leg swings in this run (no action has a front cable in F)")
    on, late, clear = np.concatenate(on), np.concatenate(late), np.concatenate(clear)
    return Clearance(
        on_floor_share=float(on.mean()),
        late_on_floor_share=float(late.mean()),
        min_clearance_mm=float(clear.min() * 1e3),
        mean_clearance_mm=float(clear.mean() * 1e3),
    )
