"""Identification, then prediction: the biped twin's unknowns.

The paper does not give the numbers below; each gets a documented plausible range
(:data:`UNKNOWNS`). Every leg the identification walks keeps the paper's one calibration,
25 deg at 32 mm under its reading: the leg's stiffness is moved through its silicone's modulus
(the bending stiffness E I(r) along the whole leg) with the cable stiffness re-fitted to keep
that bend (:func:`octolib.biped.legs.anchored_leg`), never through the cable alone.

- ``servo_speed_deg_s``: the JX6621's speed under load, 200-1000 deg/s, log-uniform (the
  twin's 375 deg/s is the sales figure of JX's 20 kg-class servos, 60 deg in 0.16 s).
- ``floor_friction``: wet silicone on the tank's plastic bottom, 0.5-1.1 (the twin's 0.8).
- ``bend_reading``: what "25 deg" measures, tip tangent (u < 0.5) or base-to-tip chord.
- ``young_modulus_pa``: the leg silicone's modulus, 0.5-2 MPa (platinum-cure silicones of
  Dragon Skin / Ecoflex class), log-uniform; the cable stiffness follows from the calibration.
- ``added_mass_scale``: x the potential-flow added mass of every body, 0.5-1.5 (near the floor
  the added mass grows; the real shapes are not the ideal ones).
- ``wet_weight_n``: weight minus buoyancy, 0.01-0.60 N, log-uniform (a near-neutral robot
  included); the paper's budget (0.4 kg against two 3.5 cm balloons) gives 0.41 N, the
  twin's default, and the earlier twin used 0.10 N. On the default float the balloons stay
  3.5 cm and the dry mass follows the wet weight (:mod:`octolib.biped.float`).
- ``floor_contact_time_s``: the rigid floor contact's time constant, 2-20 ms, log-uniform (a
  soft silicone tip on plastic; the twin's 5 ms).
- ``foot_radius_mm``: the foot's shape, a sphere of 5 mm (the tip) to 10 mm (a padded tip).
- ``leg_damping_time_s``: the silicone's loss, joint damping = this x joint stiffness,
  5-80 ms, log-uniform (the twin's 20 ms, :class:`octolib.arm.twin.ArmParams`).
- ``bias_pull_mm``: the front cable's pull in the original ``O`` state (legs "slightly bent
  forward"), 0-8 mm (the twin's 4 mm).
- ``pull_mm``: the gait's F/B pull, 20-32 mm (32 mm, the servo's full travel, bends a leg the
  paper's 25 deg; the paper gives no stroke for walking).
- ``o_reading``: what ``O`` means on a swinging leg's back cables, u < 0.5 the original
  setting (the literal table, :data:`octolib.biped.gait.PAPER_GAIT`), else "keep the last
  state" (``straight_keep``).
- ``balloon_lift_mm``: the balloons' centres above the platform, 35 mm (resting) to 65 mm
  (on 30 mm stalks).
- ``leg_spacing_mm``: the two leg axes apart, 30 mm (bases touching) to 60 mm.

Left out, with why: the mapping from period to cycle (the paper's 0.3-1.0 s is read as each
action's period; read as the cycle's, an action would last 75-250 ms, outside the range the
gait sequencer accepts, and is not swept) and the drag coefficients (MuJoCo's inertia-box drag
has no coefficient of its own: it follows the water's density and viscosity, which also set
the buoyancy).
- ``sand_scale``: x the sand's RFT scale (dry zeta 0.8 N/cm^3, :mod:`octolib.biped.sand`),
  0.4-1.9; sand only, so swept on the sand prediction.

:func:`morris_design` draws a Morris design (SALib 1.6.0) over :data:`FLAT_UNKNOWNS` for the
flat walk; :func:`calibrate` fits the most influential continuous unknowns on one paper
number, the flat mean speed 7.78 cm/s, under the reading whose Morris runs walk faster; the
other paper numbers are then predicted at the fitted values (:func:`prediction_configs`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from octolib.biped import gait as gaits
from octolib.biped import legs, walking
from octolib.biped import params as biped_params
from octolib.core import salib

PAPER_FLAT_SPEED_CM_S = 7.78


def _unknown(
    name: str, low: float, high: float, log: bool, default: float, unit: str, source: str
) -> salib.Unknown:
    return salib.Unknown(name, low, high, log, unit=unit, source=source, default=default)


UNKNOWNS: dict[str, salib.Unknown] = {
    u.name: u
    for u in (
        _unknown(
            "servo_speed_deg_s",
            200.0,
            1000.0,
            True,
            375.0,
            "deg/s",
            "JX 20 kg-class servos sold at 0.20-0.06 s/60 deg; slower under load",
        ),
        _unknown("floor_friction", 0.5, 1.1, False, 0.8, "", "wet silicone on plastic"),
        _unknown("bend_reading", 0.0, 1.0, False, 0.0, "", "u < 0.5 tip tangent, else chord"),
        _unknown(
            "young_modulus_pa",
            0.5e6,
            2.0e6,
            True,
            1.0e6,
            "Pa",
            "platinum-cure silicones; cable stiffness re-fitted to 25 deg at 32 mm",
        ),
        _unknown(
            "added_mass_scale",
            0.5,
            1.5,
            False,
            1.0,
            "x",
            "potential-flow added mass by shape; floor proximity",
        ),
        _unknown(
            "wet_weight_n",
            0.01,
            0.60,
            True,
            0.4074,
            "N",
            "paper's budget 0.41 N (0.4 kg g - two 3.5 cm balloons); earlier twin 0.10 N",
        ),
        _unknown(
            "leg_damping_time_s",
            0.005,
            0.08,
            True,
            0.02,
            "s",
            "silicone loss: joint damping = this x joint stiffness",
        ),
        _unknown("bias_pull_mm", 0.0, 8.0, False, 4.0, "mm", "O state: legs slightly bent forward"),
        _unknown("pull_mm", 20.0, 32.0, False, 32.0, "mm", "F/B stroke; 32 mm is full travel"),
        _unknown("o_reading", 0.0, 1.0, False, 0.0, "", "u < 0.5 literal O, else the last state"),
        _unknown("balloon_lift_mm", 35.0, 65.0, False, 35.0, "mm", "resting to 30 mm stalks"),
        _unknown("leg_spacing_mm", 30.0, 60.0, False, 40.0, "mm", "bases touching to 60 mm"),
        _unknown(
            "floor_contact_time_s",
            0.002,
            0.02,
            True,
            0.005,
            "s",
            "soft silicone tip on plastic",
        ),
        _unknown("foot_radius_mm", 5.0, 10.0, False, 5.0, "mm", "the tip (5 mm) to a padded tip"),
        _unknown(
            "sand_scale",
            0.4,
            1.9,
            False,
            1.0,
            "x",
            "dry zeta 0.3-1.5 N/cm^3 around the assumed 0.8 (sand only)",
        ),
    )
}
FLAT_UNKNOWNS = (
    "servo_speed_deg_s",
    "floor_friction",
    "bend_reading",
    "young_modulus_pa",
    "added_mass_scale",
    "wet_weight_n",
    "floor_contact_time_s",
    "foot_radius_mm",
    "leg_damping_time_s",
    "bias_pull_mm",
    "pull_mm",
    "o_reading",
    "balloon_lift_mm",
    "leg_spacing_mm",
)
DISCRETE = ("bend_reading", "o_reading")
CONTINUOUS = tuple(n for n in FLAT_UNKNOWNS if n not in DISCRETE)
OUTPUTS = ("mean_speed_cm_s", "distance_per_cycle_cm", "com_fluctuation_cm")
# the columns of the predictions notebook 04 shows
PREDICTION_COLUMNS = [
    "mean_speed_cm_s",
    "distance_per_cycle_cm",
    "com_fluctuation_cm",
    "late_on_floor_share",
    "stable",
]


def reading_of(u: float) -> str:
    """The bend reading of the unit value ``u`` of ``bend_reading``."""
    return "tangent" if float(u) < 0.5 else "chord"


def legs_walked(design: pd.DataFrame) -> set[tuple[str, float]]:
    """Every leg an identification walks, as (bend reading, Young's modulus in Pa): each
    reading of :data:`octolib.biped.legs.BEND_READINGS` at the default 1 MPa, and the legs
    of the Morris ``design`` (its ``bend_reading`` u and ``young_modulus_pa`` columns)."""
    return {(r, 1.0e6) for r in legs.BEND_READINGS} | {
        (reading_of(u), float(E))
        for u, E in zip(design.bend_reading, design.young_modulus_pa, strict=True)
    }


def _set_servo(cfg, v):
    return replace(cfg, servo_speed_deg_s=v)


def _set_friction(cfg, v):
    return replace(cfg, friction_scale=v / biped_params.floor_params("flat").friction)


def _set_o_reading(cfg, u):
    if cfg.gait not in (gaits.PAPER_GAIT, "straight_keep"):
        raise ValueError(f"o_reading applies to the straight gait, not {cfg.gait!r}")
    return replace(cfg, gait=gaits.PAPER_GAIT if float(u) < 0.5 else "straight_keep")


def _set_param(field: str):
    def setter(cfg, v):
        return replace(cfg, params=replace(cfg.params, **{field: v}))

    return setter


_SETTERS = {
    "servo_speed_deg_s": _set_servo,
    "floor_friction": _set_friction,
    "added_mass_scale": _set_param("added_mass_scale"),
    "wet_weight_n": _set_param("wet_weight_n"),
    "floor_contact_time_s": _set_param("floor_contact_time_s"),
    "foot_radius_mm": _set_param("foot_radius_mm"),
    "sand_scale": lambda cfg, v: replace(cfg, sand_scale=v),
    "bias_pull_mm": _set_param("bias_pull_mm"),
    "pull_mm": lambda cfg, v: replace(cfg, pull_mm=v),
    "o_reading": _set_o_reading,
    "balloon_lift_mm": _set_param("balloon_lift_mm"),
    "leg_spacing_mm": _set_param("leg_spacing_mm"),
}
_LEG_UNKNOWNS = ("bend_reading", "young_modulus_pa", "leg_damping_time_s")


def with_unknowns(base: walking.WalkConfig, values: dict[str, float]) -> walking.WalkConfig:
    """``base`` with the unknowns in ``values`` set (names of :data:`UNKNOWNS`); the leg is
    re-anchored to 25 deg at 32 mm whenever its reading or modulus is among them;
    ``ValueError`` naming an unknown name."""
    cfg = base
    for name, v in values.items():
        if name in _LEG_UNKNOWNS:
            continue
        if name not in _SETTERS:
            raise ValueError(f"unknown {name!r}: expected one of {', '.join(UNKNOWNS)}")
        cfg = _SETTERS[name](cfg, float(v))
    if any(n in values for n in _LEG_UNKNOWNS[:2]):
        r = values.get("bend_reading", cfg.params.reading)
        reading = r if isinstance(r, str) else reading_of(r)
        E = float(values.get("young_modulus_pa", cfg.params.leg.young_modulus_pa))
        leg = replace(legs.anchored_leg(reading, E), damping_time_s=cfg.params.leg.damping_time_s)
        cfg = replace(cfg, params=replace(cfg.params, leg=leg, reading=reading))
    if "leg_damping_time_s" in values:
        # damping does not move the static 25 deg at 32 mm: no re-anchoring
        leg = replace(cfg.params.leg, damping_time_s=float(values["leg_damping_time_s"]))
        cfg = replace(cfg, params=replace(cfg.params, leg=leg))
    return cfg


def morris_design(
    r: int, seed: int, names: tuple[str, ...] = FLAT_UNKNOWNS, levels: int = 4
) -> pd.DataFrame:
    """Morris design of ``r`` trajectories over ``names`` (:func:`octolib.core.salib.
    morris_design`): one row per point with ``point``, ``trajectory``, the unit coordinates
    ``u_<name>`` and the values ``<name>``."""
    return salib.morris_design(UNKNOWNS, r, seed, names, levels)


def morris_indices(
    design: pd.DataFrame,
    results: pd.DataFrame,
    seed: int,
    outputs: tuple[str, ...] = OUTPUTS,
    levels: int = 4,
) -> pd.DataFrame:
    """Morris elementary-effect statistics (:func:`octolib.core.salib.morris_indices`), one row
    per (output, unknown): ``mu_star`` (mean absolute effect, in the output's unit per whole
    range), ``mu``, ``sigma``, ``mu_star_conf``; ``rank`` 1 = most influential. A point whose
    run failed (NaN) raises ``ValueError`` naming the output: every walk of the design must
    give a value."""
    frames = []
    for out in outputs:
        y = results[out].to_numpy(float)
        if not np.all(np.isfinite(y)):
            raise ValueError(f"{out}: {int((~np.isfinite(y)).sum())} Morris runs gave no value")
        frames.append(salib.morris_indices(design, y, seed, levels, UNKNOWNS).assign(output=out))
    cols = ["output", "unknown", "mu_star", "mu", "sigma", "mu_star_conf", "rank"]
    return pd.concat(frames, ignore_index=True)[cols]


def most_influential(indices: pd.DataFrame, output: str = "mean_speed_cm_s") -> str:
    """The unknown with the largest mu_star on ``output``."""
    g = indices[indices["output"] == output]
    return str(g.loc[g["mu_star"].idxmax(), "unknown"])


def calibration_grid(name: str, points: int) -> np.ndarray:
    """``points`` values of unknown ``name`` spread evenly (log-evenly when ``log``) over its
    range, ends included, plus the twin's default (so a fit is never worse than the default),
    sorted."""
    if points < 2:
        raise ValueError(f"points={points}: a calibration grid needs at least 2")
    u = UNKNOWNS[name]
    grid = np.sort(np.append(u.from_unit(np.linspace(0, 1, points)), u.default))
    # a log grid's midpoint can be the default to the last bit (sqrt(0.5e6 2e6) vs 1e6)
    keep = np.r_[True, ~np.isclose(grid[1:], grid[:-1], rtol=1e-9, atol=0.0)]
    return grid[keep]


def calibrate(
    values: np.ndarray,
    speeds_cm_s: np.ndarray,
    name: str,
    target_cm_s: float = PAPER_FLAT_SPEED_CM_S,
) -> tuple[float, bool]:
    """(value, bracketed): where the speed curve over the grid ``values`` crosses
    ``target_cm_s`` (linear interpolation between the first bracketing pair, on the log
    scale for log unknowns), else the grid value whose speed is closest to it."""
    x = np.asarray(values, float)
    v = np.asarray(speeds_cm_s, float)
    ok = np.isfinite(v)
    if ok.sum() < 1:
        raise ValueError(f"{name}: no calibration run gave a speed")
    x, v = x[ok], v[ok]
    log = UNKNOWNS[name].log
    for i in range(len(x) - 1):
        a, b = v[i] - target_cm_s, v[i + 1] - target_cm_s
        if a == 0:
            return float(x[i]), True
        if a * b < 0:
            xa, xb = (np.log(x[i]), np.log(x[i + 1])) if log else (x[i], x[i + 1])
            xc = xa + (xb - xa) * a / (a - b)
            return float(np.exp(xc) if log else xc), True
    return float(x[np.argmin(np.abs(v - target_cm_s))]), False


def prediction_configs(
    base: walking.WalkConfig,
    calibrated: dict[str, float],
    periods_s: tuple[float, ...],
    sand_period_s: float = 0.3,
) -> dict[str, walking.WalkConfig]:
    """The runs that predict the other paper numbers at the calibrated unknowns: flat at each
    period of ``periods_s``; flat and sand at the paper's sand period; sand at the ends of the
    sand scale's range."""
    cal = with_unknowns(base, calibrated)
    out = {f"flat T={T:g}": replace(cal, floor="flat", period_s=float(T)) for T in periods_s}
    out[f"flat T={sand_period_s:g}"] = replace(cal, floor="flat", period_s=sand_period_s)
    out["sand"] = replace(cal, floor="sand", period_s=sand_period_s)
    s = UNKNOWNS["sand_scale"]
    out["sand lo"] = with_unknowns(out["sand"], {"sand_scale": s.low})
    out["sand hi"] = with_unknowns(out["sand"], {"sand_scale": s.high})
    return out


def ranked(indices: pd.DataFrame, output: str = "mean_speed_cm_s") -> list[str]:
    """Unknowns by decreasing mu_star on ``output``."""
    g = indices[indices["output"] == output].sort_values("mu_star", ascending=False)
    return [str(n) for n in g["unknown"]]


@dataclass
class Identification:
    """Everything :func:`run` computed: the Morris ``design`` and its ``morris_runs`` (one
    :func:`octolib.biped.walking.run_row` per point), the ``indices``; the calibrated unknowns
    in the order they were fitted (``values``: name -> fitted value, ``grids`` and
    ``grid_runs`` per name), whether the last fit brackets the paper's speed (``reached``);
    the ``predictions`` (rows by label of :func:`prediction_configs`), the prediction
    ``periods_s``, ``sand_period_s`` and the base period."""

    design: pd.DataFrame
    morris_runs: pd.DataFrame
    indices: pd.DataFrame
    values: dict
    grids: dict
    grid_runs: dict
    reached: bool
    predictions: pd.DataFrame
    periods_s: tuple[float, ...]
    sand_period_s: float = 0.3
    base_period_s: float = 0.5
    target_cm_s: float = PAPER_FLAT_SPEED_CM_S

    @property
    def name(self) -> str:
        """The most influential continuous unknown (the first one fitted)."""
        return next(iter(self.fitted))

    @property
    def reading(self) -> str:
        """The bend reading the calibration ran under."""
        return str(self.values["bend_reading"])

    @property
    def fitted(self) -> dict:
        """The fitted continuous unknowns, name -> value, in the order they were fitted."""
        return {k: v for k, v in self.values.items() if k != "bend_reading"}

    @property
    def calibrated(self) -> pd.Series:
        """The prediction run at the calibrated values and the base period (flat)."""
        return self.predictions.loc[f"flat T={self.base_period_s:g}"]


def run(
    base: walking.WalkConfig,
    r: int,
    points: int,
    periods_s: tuple[float, ...],
    seed: int,
    n_fit: int = 2,
    progress: bool = True,
) -> Identification:
    """Morris screening of :data:`FLAT_UNKNOWNS` on ``base`` (the flat walk); then, under the
    bend reading whose Morris runs walk faster on average, a coordinate search on 7.78 cm/s:
    a ``points`` grid of the continuous unknown with the largest mu_star on the mean speed
    (the others at their defaults), fitted; if the paper's speed is not
    bracketed, the same for the next unknown with the first held at its fit, up to
    ``n_fit`` unknowns; then the predictions at the fitted values. Each stage is a cached,
    resumable sweep of walking runs (:func:`octolib.biped.walking.sweep_runs`)."""
    if base.floor != "flat":
        raise ValueError(f"base.floor={base.floor!r}: the unknowns are identified on the flat walk")
    design = morris_design(r, seed)
    cfgs = {
        f"morris {i:03d}": with_unknowns(base, row[list(FLAT_UNKNOWNS)].to_dict())
        for i, row in design.iterrows()
    }
    morris_runs = walking.sweep_runs("biped_morris", cfgs, seed=seed, progress=progress)
    morris_runs["bend_reading"] = [reading_of(u) for u in design["bend_reading"]]
    morris_runs["young_modulus_pa"] = design["young_modulus_pa"].to_numpy()
    morris_runs["wet_weight_n"] = design["wet_weight_n"].to_numpy()
    indices = morris_indices(design, morris_runs, seed)
    by_reading = morris_runs.groupby("bend_reading")["mean_speed_cm_s"].mean()
    reading = str(by_reading.idxmax())
    values, grids, grid_runs, reached = {"bend_reading": reading}, {}, {}, False
    for name in [n for n in ranked(indices) if n in CONTINUOUS][:n_fit]:
        grid = calibration_grid(name, points)
        fixed = with_unknowns(base, values)
        runs = walking.sweep_runs(
            f"biped_calibration_{name}",
            {f"{name}={v:.6g}": with_unknowns(fixed, {name: v}) for v in grid},
            seed=seed,
            progress=progress,
        )
        values[name], reached = calibrate(grid, runs["mean_speed_cm_s"].to_numpy(), name)
        grids[name], grid_runs[name] = grid, runs
        if reached:
            break
    periods = tuple(sorted(set(periods_s) | {base.period_s}))
    preds = walking.sweep_runs(
        "biped_predictions", prediction_configs(base, values, periods), seed=seed, progress=progress
    ).set_index("label")
    return Identification(
        design,
        morris_runs,
        indices,
        values,
        grids,
        grid_runs,
        reached,
        preds,
        periods,
        base_period_s=base.period_s,
    )
