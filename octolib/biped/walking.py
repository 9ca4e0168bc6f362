"""Walking runs of the biped twin: one run, its cache, and sweeps of many.

:func:`run_walk` plays a gait table on a :class:`octolib.biped.twin.BipedTwin` and records the
robot's centre of mass (CoM), its heading and its feet; :mod:`octolib.biped.walk_metrics`
measures a recorded run (the paper's numbers and their definitions).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from octolib.arm import servo
from octolib.biped import gait as gaits
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin
from octolib.biped import walk_metrics
from octolib.core import cache

FRAME_COLUMNS = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "yaw_rad",
    "tilt_deg",
    "action",
    "foot1_z_m",
    "foot2_z_m",
    "foot1_clear_m",
    "foot2_clear_m",
    "leg1_on_floor",
    "leg2_on_floor",
    "leg1_swing",
    "leg2_swing",
]


@dataclass(frozen=True)
class WalkConfig:
    """One walking run. Periods in s, lengths in mm (pulls) or m, rates in Hz."""

    gait: str = gaits.DEFAULT_GAIT
    floor: str = "flat"
    period_s: float = 0.5
    cycles: int = 4
    settle_s: float = 1.0  # standing in the original (O) pose before the gait
    sample_hz: float = 100.0
    pull_mm: float = 32.0  # F pull (full servo travel)
    back_pull_mm: float | None = None  # B pull; None: same as pull_mm
    servo_speed_deg_s: float = servo.SERVO_SPEED_DEG_S  # inf: ideal servos
    timestep_s: float = biped_params.DEFAULT_TIMESTEP_S  # physics step
    integrator: str = (
        biped_params.DEFAULT_INTEGRATOR
    )  # MuJoCo's (:data:`octolib.biped.params.INTEGRATORS`)
    # the servos' control period: commands are updated every control_dt_s and held between
    # (None: every physics step); a property of the robot, not of the integrator
    control_dt_s: float | None = biped_params.CONTROL_DT_S
    start_x_m: float = -0.30
    start_yaw_deg: float = 0.0
    seed: int = 0  # sand height field
    params: biped_params.BipedParams = biped_params.BipedParams()
    tilt_limit_deg: float = 60.0  # beyond this the robot counts as tipped over
    friction_scale: float = 1.0  # multiplies the floor's friction (trial variation)
    sand_scale: float = 1.0  # multiplies the sand's RFT scale zeta (an unknown)
    pull_offset_mm: tuple[float, ...] = (0.0,) * 6  # per-cable error added to F/B pulls
    timing_jitter_sd_s: float = 0.0  # sd of each action's start (servo timing jitter), s
    jitter_seed: int = 0  # draws the timing jitter

    def __post_init__(self) -> None:
        gaits.check_period(self.period_s)
        biped_params.floor_params(self.floor)
        biped_params.check_integrator(self.integrator)
        if self.control_dt_s is not None:
            n = self.control_dt_s / self.timestep_s
            if not self.control_dt_s > 0 or (n > 1 and abs(n - round(n)) > 1e-6):
                raise ValueError(
                    f"control_dt_s={self.control_dt_s}: expected a whole number of physics "
                    f"steps of timestep_s={self.timestep_s} (or at most one step)"
                )
        if self.cycles < 1:
            raise ValueError(f"cycles={self.cycles}: need at least one cycle")
        if not 0 <= self.timing_jitter_sd_s < self.period_s / 4:
            raise ValueError(
                f"timing_jitter_sd_s={self.timing_jitter_sd_s}: expected 0 <= sd < T / 4"
            )

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class WalkRun:
    """A recorded run: ``frame`` with columns :data:`FRAME_COLUMNS` (t_s, CoM x/y/z in m,
    yaw_rad, tilt_deg, action (1-based), each foot's height above z = 0 and above the floor
    under it (m), whether each leg touches the floor, whether each leg is commanded to swing);
    ``cycle_s`` the cycle length; ``stable``
    False if it tipped over or the simulation blew up; ``wall_s`` the run's wall time."""

    config: WalkConfig
    frame: pd.DataFrame
    cycle_s: float
    stable: bool
    wall_s: float
    sim_s: float


def make_sequencer(cfg: WalkConfig) -> gaits.Sequencer:
    table = gaits.gait(cfg.gait)
    pulls = gaits.pulls_mm(table, cfg.pull_mm, cfg.params.bias_pull_mm, cfg.back_pull_mm)
    active = table.to_numpy() != "O"
    pulls = np.clip(pulls + active * np.asarray(cfg.pull_offset_mm, float).reshape(1, 6), 0.0, 32.0)
    start = gaits.pulls_mm(
        table.iloc[:1].replace({"F": "O", "B": "O", "f": "O", "b": "O"}),
        cfg.pull_mm,
        cfg.params.bias_pull_mm,
    )[0]
    return gaits.Sequencer(pulls, cfg.period_s, start_mm=start)


def action_starts_s(cfg: WalkConfig, n_actions: int) -> np.ndarray:
    """Start time (s since the gait started) of each action of the run: ``k T`` shifted by
    the servo timing jitter, N(0, ``timing_jitter_sd_s``) clipped to +-T/3 and drawn from
    ``jitter_seed`` (the first action starts at 0); shape (n_actions + 1,)."""
    k = np.arange(n_actions + 1, dtype=float)
    starts = k * cfg.period_s
    if cfg.timing_jitter_sd_s > 0:
        rng = np.random.default_rng([int(cfg.jitter_seed), 17])
        off = rng.normal(0.0, cfg.timing_jitter_sd_s, len(k))
        starts = starts + np.clip(off, -cfg.period_s / 3, cfg.period_s / 3)
        starts[0] = 0.0
    return starts


def _no_prepare(twin: biped_twin.BipedTwin) -> None:
    """The default ``prepare`` hook of :func:`run_walk`: the twin as built."""


def _no_step(twin: biped_twin.BipedTwin, action: int, t_s: float) -> None:
    """The default ``before_step`` hook of :func:`run_walk`: nothing between steps."""


def run_walk(
    cfg: WalkConfig,
    frames_at_s: list[float] | None = None,
    render=None,
    prepare=_no_prepare,
    before_step=_no_step,
) -> WalkRun:
    """Simulate ``cfg``: stand ``settle_s`` in the original pose, then play the gait for
    ``cycles`` cycles. ``render(twin, t_s)`` is called at the gait times ``frames_at_s``
    (for frame strips and video). Stops early, with ``stable=False``, if the platform tilts
    past ``tilt_limit_deg`` or the state is not finite. Hooks for variants of the twin
    (:mod:`octolib.biped.envelope`): ``prepare(twin)`` once before standing,
    ``before_step(twin, action, t_s)`` before each step of the gait (``action`` 0-based, the
    one the servos were last commanded)."""
    import time

    wall0 = time.perf_counter()
    twin = biped_twin.BipedTwin(
        cfg.params,
        cfg.floor,
        cfg.timestep_s,
        cfg.start_x_m,
        cfg.seed,
        cfg.start_yaw_deg,
        cfg.friction_scale,
        cfg.sand_scale,
        cfg.integrator,
    )
    prepare(twin)  # before the model is read: it may recompile it
    m, d = twin.model, twin.data
    seq = make_sequencer(cfg)
    twin.set_pull_mm(seq.start())
    servos = servo.Servos(seq.start(), cfg.servo_speed_deg_s)
    while d.time < cfg.settle_s - 1e-12:
        twin.step()
    t_start = d.time
    every = max(1, int(round(1.0 / (cfg.sample_hz * m.opt.timestep))))
    frames = sorted(frames_at_s or [])
    rows = []
    stable = True
    swing = gaits.swing_mask(gaits.gait(cfg.gait))  # (n_actions, 2): leg's front cable F
    n_steps = int(round(cfg.cycles * seq.cycle_s / m.opt.timestep))
    starts = action_starts_s(cfg, cfg.cycles * seq.n_actions + 1)
    table = np.asarray(seq.pulls, float)
    hold = 1 if cfg.control_dt_s is None else max(1, round(cfg.control_dt_s / m.opt.timestep))
    k = 0
    for step in range(n_steps + 1):
        t = step * m.opt.timestep
        if step % every == 0:
            com = twin.com_m()
            feet = twin.foot_heights_m()
            act = int(np.searchsorted(starts, t + 1e-9, side="right") - 1) % seq.n_actions
            rows.append(
                (
                    t,
                    *com,
                    twin.yaw_rad(),
                    twin.tilt_deg(),
                    act + 1,
                    *feet,
                    *twin.foot_clearance_m(),
                    *twin.legs_on_floor(),
                    *swing[act],
                )
            )
            if not np.all(np.isfinite(d.qpos)) or twin.tilt_deg() > cfg.tilt_limit_deg:
                stable = False
                break
        while frames and frames[0] <= t + 1e-9:
            frames.pop(0)
            if render is not None:
                render(twin, t)
        if step == n_steps:
            break
        if step % hold == 0:
            k = int(np.searchsorted(starts, t + 1e-9, side="right") - 1) % seq.n_actions
            twin.set_pull_mm(servos.update(table[k], hold * m.opt.timestep))
        before_step(twin, k, t)  # the action of the last command (the control clock)
        twin.step()
    df = pd.DataFrame(rows, columns=FRAME_COLUMNS)
    if len(df):
        df["yaw_rad"] = np.unwrap(df["yaw_rad"].to_numpy())
    return WalkRun(
        cfg,
        df,
        seq.cycle_s,
        stable,
        time.perf_counter() - wall0,
        float(d.time - t_start) + cfg.settle_s,
    )


MODEL_VERSION = 4  # bump when the twin changes in a way its parameters do not show


def cache_config(cfg: WalkConfig) -> dict:
    """Everything that changes a run's result: the run, the floor's contact model, and the
    twin's code version (for the cache key)."""
    return {
        "walk": cfg.as_dict(),
        "floor": asdict(biped_params.floor_params(cfg.floor)),
        "octolib_walk": MODEL_VERSION,
    }


def cached_run(name: str, cfg: WalkConfig) -> WalkRun:
    """:func:`run_walk` through :func:`octolib.core.cache.frame`: the recorded trajectory is
    stored in ``data/<name>-<hash>.parquet`` keyed by the whole configuration. ``stable`` is
    recomputed from the trajectory (it covers every cycle, stays finite and below the tilt
    limit); ``wall_s`` is nan when the run came from the cache."""
    computed: dict = {}

    def compute() -> pd.DataFrame:
        run = run_walk(cfg)
        computed["run"] = run
        return run.frame

    df = cache.frame(name, cache_config(cfg), compute)
    if "run" in computed:
        return computed["run"]
    return _recorded_run(cfg, df)


def _recorded_run(cfg: WalkConfig, df: pd.DataFrame) -> WalkRun:
    """The :class:`WalkRun` of a stored trajectory ``df`` of ``cfg`` (``wall_s`` nan)."""
    import math

    cycle_s = make_sequencer(cfg).cycle_s
    full = len(df) and df["t_s"].iloc[-1] >= cfg.cycles * cycle_s - 1.5 / cfg.sample_hz
    stable = bool(
        full
        and np.all(np.isfinite(df[["x_m", "y_m", "z_m"]].to_numpy()))
        and df["tilt_deg"].max() <= cfg.tilt_limit_deg
    )
    return WalkRun(cfg, df, cycle_s, stable, math.nan, cfg.settle_s + cfg.cycles * cycle_s)


def run_row(label: str, cfg: WalkConfig) -> dict:
    """Walk ``cfg`` and return one row: its label, servo speed, period, reading-free metrics
    (:class:`octolib.biped.walk_metrics.WalkMetrics`) and swing clearance
    (:class:`octolib.biped.walk_metrics.Clearance`); NaN where the run stopped before a
    whole cycle."""
    run = run_walk(cfg)
    row = {
        "label": label,
        "period_s": cfg.period_s,
        "servo_speed_deg_s": cfg.servo_speed_deg_s,
        "cable_stiffness_n_m": cfg.params.leg.cable_stiffness_n_m,
        "stable": run.stable,
    }
    try:
        row.update(walk_metrics.metrics(run.frame, run.cycle_s, run.stable).as_dict())
        row.update(walk_metrics.swing_clearance(run.frame, run.cycle_s).as_dict())
    except ValueError:
        row.update(
            {k: np.nan for k in walk_metrics.WalkMetrics.__dataclass_fields__ if k != "stable"}
        )
        row.update({k: np.nan for k in walk_metrics.Clearance.__dataclass_fields__})
        row.update(crossed_0p8m=False, stable=False)
    return row


def _runs_chunk(chunk, shared: None, threads: int) -> pd.DataFrame:
    """Walk the (label, WalkConfig) items of one sweep chunk."""
    return pd.DataFrame([run_row(label, cfg) for label, cfg in chunk.items])


def sweep_runs(
    name: str, configs: dict[str, WalkConfig], executor=None, seed: int = 0, progress: bool = True
) -> pd.DataFrame:
    """Walk every labelled config as one chunk of an :mod:`octolib.core.sweep` (resumable,
    cached as ``data/<name>-<hash>.parquet``); one :func:`run_row` per config, in order."""
    from octolib.core import sweep

    if not configs:
        raise ValueError("sweep_runs needs at least one config")
    items = list(configs.items())
    config = {"runs": {k: cache_config(c) for k, c in items}, "v": 1}
    sw = sweep.Sweep(
        name,
        config,
        sweep.chunked(items, 1, seed),
        _runs_chunk,
        desc=f"walking runs ({len(items)})",
    )
    out = sweep.run(sw, executor, progress=progress)
    out = out.drop(columns="chunk").set_index("label").loc[[k for k, _ in items]]
    return out.reset_index()


def _walks_chunk(chunk, shared: None, threads: int) -> pd.DataFrame:
    """Walk the (index, WalkConfig) items of one sweep chunk: their trajectories, one after
    another, with the item's index in a column ``walk``."""
    return pd.concat(
        [run_walk(cfg).frame.assign(walk=i) for i, cfg in chunk.items], ignore_index=True
    )


def sweep_walks(
    name: str,
    configs: list[WalkConfig],
    executor=None,
    seed: int = 0,
    progress: bool = True,
) -> list[WalkRun]:
    """:func:`run_walk` of every config, in order, as the chunks of one
    :mod:`octolib.core.sweep` (one walk a chunk, on ``executor``, default the current one;
    resumable: each walk's trajectory is saved as it finishes; cached as
    ``data/<name>-<hash>.parquet``). The runs are those :func:`cached_run` gives from its
    cache (``stable`` from the trajectory, ``wall_s`` nan)."""
    from octolib.core import sweep

    if not configs:
        raise ValueError("sweep_walks needs at least one config")
    items = list(enumerate(configs))
    config = {"walks": [cache_config(c) for c in configs], "v": 1}
    sw = sweep.Sweep(
        name, config, sweep.chunked(items, 1, seed), _walks_chunk, desc=f"walks ({len(items)})"
    )
    out = sweep.run(sw, executor, progress=progress)
    by_walk = dict(iter(out.drop(columns="chunk").groupby("walk", sort=False)))
    empty = pd.DataFrame(columns=FRAME_COLUMNS)
    return [
        _recorded_run(
            cfg, by_walk.get(i, empty).drop(columns="walk", errors="ignore").reset_index(drop=True)
        )
        for i, cfg in items
    ]


def step_check_configs(
    cases: dict[str, WalkConfig], steps_s: tuple[float, ...], pull_draws_mm: np.ndarray
) -> dict[tuple[str, float, int], WalkConfig]:
    """The walks of a timestep check: every case at every step, as configured (``k = 0``)
    and with every cable's pull moved by each row of ``pull_draws_mm`` (shape (draws, 6), mm;
    ``k`` = the row + 1). Keys ``(case, step_s, k)``, in that order."""
    from dataclasses import replace

    raw = np.asarray(pull_draws_mm, float)
    draws = raw.reshape(0, 6) if raw.size == 0 and raw.ndim < 2 else np.atleast_2d(raw)
    if draws.ndim != 2 or draws.shape[1] != 6:  # an empty (0, 5) is refused too
        raise ValueError(
            f"pull_draws_mm has shape {draws.shape}, expected (draws, 6): one per cable"
        )
    out = {}
    for key, cfg in cases.items():
        for dt in steps_s:
            out[key, dt, 0] = replace(cfg, timestep_s=dt)
            for k, d in enumerate(draws, 1):
                out[key, dt, k] = replace(cfg, timestep_s=dt, pull_offset_mm=tuple(map(float, d)))
    return out
