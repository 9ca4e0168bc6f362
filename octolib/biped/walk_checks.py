"""The checks of notebook 04 on its headline walk: the physics step and repeatability, the
servo-speed sweep, the modelling choices one at a time, and the wet weight.

- :func:`step_check`: the flat walk under each bend reading and on sand (and, where the
  profile asks, on a sand firm enough to carry the feet) at each step of
  :data:`octolib.biped.params.CHECK_STEPS_S`, as configured and with every cable's pull moved
  by normal draws of sd :data:`PULL_SD_MM` (:class:`StepCheck`).
- :func:`servo_sweep`: gait x bend reading x period x servo speed, with the default reading's
  runs repeated with the step check's draws (:func:`by_speed`: their means by speed).
- :func:`sensitivity`: the flat walk with one modelling choice or unknown moved at a time
  (:func:`sensitivity_variants`); :func:`wet_weight`: the flat walk over wet weights at
  T = 0.3 and 0.5 s.

Each is a cached, resumable sweep of walks (:mod:`octolib.biped.walking`) on the current
executor.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from octolib.arm import servo
from octolib.biped import gait, identify, legs, walk_metrics, walking
from octolib.biped import params as biped_params
from octolib.biped.sizes import BipedSizes

PULL_SD_MM = 1e-3  # sd of the pull offsets of the repeatability check (mm)
# the columns notebook 04 shows of the servo sweep (means by speed) and of the sensitivity
SERVO_COLUMNS = [
    "mean_speed_cm_s",
    "distance_per_cycle_cm",
    "on_floor_share",
    "late_on_floor_share",
    "min_clearance_mm",
    "max_tilt_deg",
]
SENSITIVITY_COLUMNS = [
    "mean_speed_cm_s",
    "distance_per_cycle_cm",
    "com_fluctuation_cm",
    "late_on_floor_share",
    "max_tilt_deg",
    "heading_deg_per_cycle",
]


def step_check_cases(sizes: BipedSizes, seed: int) -> dict[str, walking.WalkConfig]:
    """The walks of the step check, by name: the paper's gait on the flat floor at T = 0.5 s
    under each bend reading (:data:`octolib.biped.legs.BEND_READINGS`), on sand ("sand
    floor") and, when ``sizes.dt_check_held_sand``, on sand at identify's largest sand scale;
    ``sizes.dt_check_cycles`` cycles each."""
    cycles = sizes.dt_check_cycles
    cases = {
        r: walking.WalkConfig(
            gait=gait.PAPER_GAIT,
            floor="flat",
            period_s=0.5,
            cycles=cycles,
            seed=seed,
            params=biped_params.params_for_reading(r),
        )
        for r in legs.BEND_READINGS
    }
    cases["sand floor"] = walking.WalkConfig(
        gait=gait.PAPER_GAIT, floor="sand", period_s=0.5, cycles=cycles, seed=seed
    )
    if sizes.dt_check_held_sand:  # a sand firm enough to carry the feet: its own step check
        held = identify.UNKNOWNS["sand_scale"].high
        cases[f"sand floor, sand scale x{held:g}"] = replace(cases["sand floor"], sand_scale=held)
    return cases


def pull_draws_mm(seed: int, n: int, sd_mm: float = PULL_SD_MM) -> np.ndarray:
    """``n`` draws of the six cables' pull offsets, normal with sd ``sd_mm`` from ``seed``;
    shape (n, 6), mm."""
    return np.random.default_rng(seed).standard_normal((n, 6)) * sd_mm


@dataclass
class StepCheck:
    """What :func:`step_check` walked: the ``cases`` (name -> config), the ``steps_s``, the
    pull ``draws_mm`` (shape (draws, 6)), every walk by ``(case, step_s, k)`` (``k`` = 0 as
    configured, else the draw's row + 1) in ``walks`` and its mean speed (cm/s, on the
    periodic regime) in ``speeds``."""

    cases: dict[str, walking.WalkConfig]
    steps_s: tuple[float, ...]
    draws_mm: np.ndarray
    walks: dict[tuple[str, float, int], walking.WalkRun]
    speeds: dict[tuple[str, float, int], float]

    @property
    def runs(self) -> dict[tuple[str, float], walking.WalkRun]:
        """The walks as configured, by ``(case, step_s)``."""
        return {(key, dt): self.walks[key, dt, 0] for key in self.cases for dt in self.steps_s}

    @property
    def v_dt(self) -> dict[tuple[str, float], float]:
        """The mean speeds (cm/s) of :attr:`runs`, by ``(case, step_s)``."""
        return {(key, dt): self.speeds[key, dt, 0] for key, dt in self.runs}

    @property
    def stable(self) -> bool:
        """Whether every walk of the check stayed upright and finite."""
        return all(r.stable for r in self.walks.values())

    @property
    def pert_speeds(self) -> dict[str, dict[float, list[float]]]:
        """Case -> step -> mean speeds (cm/s): as configured, then under each draw."""
        n = len(self.draws_mm) + 1
        return {
            key: {dt: [self.speeds[key, dt, k] for k in range(n)] for dt in self.steps_s}
            for key in self.cases
        }

    def perturbation_table(self) -> pd.DataFrame:
        """:attr:`pert_speeds` as a table: one row a (case, "<step> ms"), one column a run
        ("as configured", "perturbed 1", ...), cm/s rounded to 1e-3."""
        return pd.DataFrame(
            {
                (key, f"{1e3 * dt:g} ms"): v
                for key, by_dt in self.pert_speeds.items()
                for dt, v in by_dt.items()
            },
            index=["as configured"] + [f"perturbed {i + 1}" for i in range(len(self.draws_mm))],
        ).T.round(3)

    def summary_lines(self) -> list[str]:
        """The check in words: each case's mean speed at every step, then, for the sand
        cases, the lowest foot over the steps (mm above the tank bottom; <= 0: through the
        layer)."""
        steps = " / ".join(f"{dt * 1e3:g}" for dt in self.steps_s)
        v_dt, runs = self.v_dt, self.runs
        out = [
            f"{key}: mean speed at {steps} ms: "
            + " / ".join(f"{v_dt[key, dt]:.3f}" for dt in self.steps_s)
            + " cm/s"
            for key in self.cases
        ]
        for key in (k for k in self.cases if self.cases[k].floor == "sand"):
            low_m = min(
                runs[key, dt].frame[["foot1_z_m", "foot2_z_m"]].min().min() for dt in self.steps_s
            )
            out.append(f"{key}: lowest foot {1e3 * low_m:.1f} mm above the tank bottom")
        return out


def step_check(
    sizes: BipedSizes, seed: int, steps_s: tuple[float, ...] = biped_params.CHECK_STEPS_S
) -> StepCheck:
    """Walk :func:`step_check_cases` at every step of ``steps_s`` as configured and under
    ``sizes.perturbations`` pull draws (:func:`pull_draws_mm`), as one sweep ``biped_dt``."""
    cases = step_check_cases(sizes, seed)
    draws = pull_draws_mm(seed, sizes.perturbations)
    grid = walking.step_check_configs(cases, steps_s, draws)
    walks = dict(
        zip(grid, walking.sweep_walks("biped_dt", list(grid.values()), seed=seed), strict=True)
    )
    speeds = {
        g: walk_metrics.metrics(r.frame, r.cycle_s, r.stable, skip_cycles=None).mean_speed_cm_s
        for g, r in walks.items()
    }
    return StepCheck(cases, steps_s, draws, walks, speeds)


def servo_grid(sizes: BipedSizes, seed: int) -> dict[str, walking.WalkConfig]:
    """The servo sweep's walks, labelled ``"<gait> <reading> T=<T> v=<speed>"``: every gait of
    ``sizes.sweep_gaits`` x reading of ``sizes.sweep_readings`` x T = 0.5, 1.0 s x servo speed
    ``sizes.sweep_servo_factors`` x the assumed one (deg/s), ``sizes.sweep_cycles`` cycles."""
    speeds = tuple(f * servo.SERVO_SPEED_DEG_S for f in sizes.sweep_servo_factors)
    return {
        f"{g} {r} T={T} v={v:g}": walking.WalkConfig(
            gait=g,
            period_s=T,
            cycles=sizes.sweep_cycles,
            servo_speed_deg_s=v,
            params=biped_params.params_for_reading(r),
            seed=seed,
        )
        for g in sizes.sweep_gaits
        for r in sizes.sweep_readings
        for T in (0.5, 1.0)
        for v in speeds
    }


def servo_trials(
    grid: dict[str, walking.WalkConfig], reading: str, draws_mm: np.ndarray
) -> dict[str, walking.WalkConfig]:
    """The walks of ``grid`` under ``reading`` again, each with every pull moved by each row
    of ``draws_mm`` (shape (draws, 6), mm), labelled ``"<label> draw<i>"`` (i from 1)."""
    return {
        f"{k} draw{i}": replace(cfg, pull_offset_mm=tuple(map(float, d)))
        for k, cfg in grid.items()
        if cfg.params.reading == reading
        for i, d in enumerate(draws_mm, 1)
    }


def servo_sweep(sizes: BipedSizes, seed: int, reading: str, draws_mm: np.ndarray) -> pd.DataFrame:
    """One :func:`octolib.biped.walking.run_row` a walk of :func:`servo_grid` (sweep
    ``biped_servo_sweep``), then of its :func:`servo_trials` (a separate sweep,
    ``biped_servo_trials``, so the first keeps its cache), with columns ``gait`` and
    ``reading`` after the label."""
    grid = servo_grid(sizes, seed)
    trials = servo_trials(grid, reading, draws_mm)
    runs = walking.sweep_runs("biped_servo_sweep", grid, seed=seed)
    if trials:
        runs = pd.concat(
            [runs, walking.sweep_runs("biped_servo_trials", trials, seed=seed)], ignore_index=True
        )
    runs.insert(1, "gait", [k.split()[0] for k in runs.label])
    runs.insert(2, "reading", [k.split()[1] for k in runs.label])
    return runs


def by_speed(runs: pd.DataFrame) -> pd.DataFrame:
    """The :data:`SERVO_COLUMNS` of :func:`servo_sweep`'s ``runs`` averaged over each gait,
    reading, period and servo speed (one run as configured; with trials, their mean), rounded
    to 0.01, and the count of runs (``runs``)."""
    groups = runs.groupby(["gait", "reading", "period_s", "servo_speed_deg_s"])
    return groups[SERVO_COLUMNS].mean().round(2).assign(runs=groups.size())


def sensitivity_variants(
    base: walking.WalkConfig, params: biped_params.BipedParams
) -> dict[str, walking.WalkConfig]:
    """``base`` (the twin as configured, ``params`` its parameters) and ``base`` with one
    modelling choice or unknown moved at a time, by label."""
    return {
        "twin (paper's gait, tangent, 0.41 N, 40 mm, torsion 1 cm, friction 0.8, 375 deg/s)": base,
        "chord reading": replace(base, params=biped_params.params_for_reading("chord")),
        "wet weight 0.10 N (the earlier twin)": replace(
            base, params=replace(params, wet_weight_n=0.10)
        ),
        "legs 70 mm apart": replace(base, params=replace(params, leg_spacing_mm=70.0)),
        "no torsional foot friction": replace(
            base, params=replace(params, foot_friction_torsional=0.0)
        ),
        "floor friction 0.6": replace(base, friction_scale=0.75),
        "floor friction 1.0": replace(base, friction_scale=1.25),
        "ideal servos": replace(base, servo_speed_deg_s=np.inf),
    }


def sensitivity(
    base: walking.WalkConfig, params: biped_params.BipedParams, seed: int
) -> pd.DataFrame:
    """One :func:`octolib.biped.walking.run_row` a :func:`sensitivity_variants` walk (sweep
    ``biped_sensitivity``), indexed by label."""
    variants = sensitivity_variants(base, params)
    return walking.sweep_runs("biped_sensitivity", variants, seed=seed).set_index("label")


def wet_weight(
    base: walking.WalkConfig,
    params: biped_params.BipedParams,
    wet_weights_n: tuple[float, ...],
    seed: int,
) -> pd.DataFrame:
    """``base`` at T = 0.3 and 0.5 s under every wet weight of ``wet_weights_n`` (N), the
    other parameters ``params``: one :func:`octolib.biped.walking.run_row` a walk (sweep
    ``biped_wet_weight``, labels ``"T=<T> W=<w>"``) with a column ``wet_weight_n``."""
    wet = {
        f"T={T:g} W={w:g}": replace(base, period_s=T, params=replace(params, wet_weight_n=w))
        for T in (0.3, 0.5)
        for w in wet_weights_n
    }
    runs = walking.sweep_runs("biped_wet_weight", wet, seed=seed)
    runs["wet_weight_n"] = [float(k.split("W=")[1]) for k in runs.label]
    return runs


def wet_weight_table(runs: pd.DataFrame) -> pd.DataFrame:
    """:func:`wet_weight`'s mean speed (cm/s) and largest tilt (deg), by wet weight (rows)
    and period (columns), rounded to 0.01."""
    return runs.pivot(
        index="wet_weight_n", columns="period_s", values=["mean_speed_cm_s", "max_tilt_deg"]
    ).round(2)
