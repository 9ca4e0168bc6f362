"""Global sensitivity of the headline to the unknowns, Morris method (SALib).

Each unknown the paper does not give has a documented range (:data:`UNKNOWNS`); a Morris
design of ``r`` trajectories (``r (k + 1)`` points) sets all of them at once, both robots
swim a small gait set around the cheap region at each point, and P_soft / P_rigid at the
target speed is read by iso-speed interpolation (per hinge and per segment). The Morris
statistic mu* of log2(ratio) says which unknowns move the headline most over their whole
ranges; the points whose ratio comes near the paper's 19.6 % answer the inverse question
(which region of the unknowns reproduces it), with the rigid robot's joint-damping factor
there as the plausibility test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.core import salib, sweep
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import twin
from octolib.snake.sizes import MorrisSizes

DEFAULT_PARAMS = twin.SnakeParams()


def _unknown(name: str, low: float, high: float, log: bool, display: str, why: str):
    default = getattr(DEFAULT_PARAMS, name, None)
    return salib.Unknown(name, low, high, log, source=why, display=display, default=default)


#: documented ranges (defaults of SnakeParams inside each)
UNKNOWNS: dict[str, salib.Unknown] = {
    "elastomer_modulus_pa": _unknown(
        "elastomer_modulus_pa",
        0.25e6,
        4.0e6,
        True,
        "elastomer Young's modulus (Pa)",
        "soft silicones (Ecoflex-like, 0.1 MPa) to stiff ones (Sylgard 184, 2-3 MPa), with "
        "our 1 mm layer; omega_n moves 0.5x-2x",
    ),
    "elastomer_retardation_s": _unknown(
        "elastomer_retardation_s",
        0.002,
        0.05,
        True,
        "elastomer retardation time (s)",
        "loss tangent 0.004-0.1 at 2 rad/s: low-loss silicone to lossy acrylic",
    ),
    "limit_timeconst_s": _unknown(
        "limit_timeconst_s",
        0.0025,
        0.01,
        False,
        "stop softness, solref time constant (s)",
        "stiffest the 1.25 ms step allows (2 steps) to 4x softer",
    ),
    "joint_damping_nms": _unknown(
        "joint_damping_nms",
        0.0,
        4.0e-6,
        False,
        "joint damping on actuated hinges (N m s/rad)",
        "none to 4x our default",
    ),
    "armature_kgm2": _unknown(
        "armature_kgm2",
        1.0e-8,
        1.0e-7,
        True,
        "rotor inertia per hinge (kg m^2)",
        "1e-8, the least a 2.5 ms step resolved (within 1 % of 0.625 ms), to 10x our "
        "default; 0 does not converge (convergence section)",
    ),
    "free_stroke_deg": _unknown(
        "free_stroke_deg",
        2.0,
        6.0,
        False,
        "active hinge's free stroke at full torque (deg)",
        "sets the torque scale, tau_max = k x stroke (ours 3.2 deg, 3e-5 N m per unit); below "
        "about 2 deg the soft robot cannot reach 0.024 m/s on Table 1's amplitudes",
    ),
    "rigid_hinge_scale": _unknown(
        "rigid_hinge_scale",
        1.0 / twin.ACTIVE_PER_SEGMENT,
        float(twin.ACTIVE_PER_SEGMENT),
        True,
        "rigid joints' damping and armature / a soft hinge's",
        "series rule (1/12) to capacity rule (x12)",
    ),
    "viscosity_literal_share": _unknown(
        "viscosity_literal_share",
        0.0,
        1.0,
        False,
        "viscosity treatment, 0 tow-matched (ours) to 1 water on every body",
        "our tow-matched model viscosity to MuJoCo's fluid model read literally with the "
        "paper's 0.0009 Pa s on every slice (geometric in between)",
    ),
}


def morris_design(
    r: int, seed: int, names: tuple[str, ...] = tuple(UNKNOWNS), levels: int = 4
) -> pd.DataFrame:
    """Morris design over the snake's unknowns (:func:`octolib.core.salib.morris_design`)."""
    return salib.morris_design(UNKNOWNS, r, seed, names, levels)


def sobol_design(sizes: MorrisSizes, seed: int, names: tuple[str, ...]) -> pd.DataFrame:
    """Saltelli's design over ``names`` (the most influential unknowns of the Morris study),
    ``sizes.sobol_n`` base samples, the other unknowns at the twin's values
    (:func:`octolib.core.salib.sobol_design`)."""
    return salib.sobol_design(UNKNOWNS, sizes.sobol_n, seed, names)


def sobol_indices(
    runs: pd.DataFrame, seed: int, column: str = "ratio_per_hinge_pct"
) -> pd.DataFrame:
    """First-order and total Sobol indices of log2(``column``) over a :func:`sobol_design`'s
    runs (:func:`octolib.core.salib.sobol_indices`); empty when a point has no ratio (Sobol
    needs every point), which the claims row then says."""
    cols = ["point", *[c for c in runs.columns if c.startswith("u_")]]
    y = np.log2(runs[column].to_numpy(float))
    if not np.isfinite(y).all():
        return pd.DataFrame()
    return salib.sobol_indices(runs[cols], y, seed, UNKNOWNS)


def point_params(base: twin.SnakeParams, point: pd.Series) -> twin.SnakeParams:
    """``base`` with the point's unknowns; the free stroke sets the torque scale through the
    point's hinge stiffness (tau_max = k x stroke, both robots keep the 12x ratio)."""
    fields = {n: float(point[n]) for n in UNKNOWNS if n in point and n != "free_stroke_deg"}
    p = base.with_(**fields)
    if "free_stroke_deg" in point:
        k = p.hinge_stiffness_nm_per_rad()
        scale = np.radians(float(point["free_stroke_deg"])) * k / p.soft_torque_limit
        p = p.with_(torque_scale_nm=float(scale))
    return p


def sensitivity_gaits(sizes: MorrisSizes) -> pd.DataFrame:
    """The gait set of every design point (:func:`octolib.snake.grid.gait_grid`)."""
    return snake_grid.gait_grid(sizes.omega, sizes.amplitude, sizes.phi_deg)


def morris_runs(
    design: pd.DataFrame,
    sizes: MorrisSizes,
    params: twin.SnakeParams = DEFAULT_PARAMS,
    v_m_s: float = 0.024,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Both robots at every design point (cached grids, name ``snake_morris``); one row per
    point with P_soft, P_rigid (W) and ``ratio_pct`` per hinge and per segment, at
    ``v_used_m_s`` (:func:`point_ratio`)."""
    gaits = sensitivity_gaits(sizes)
    # a point's few gaits split over every worker (one chunk of 18 gaits kept one of two
    # cores idle for most of notebook 06's Morris and Sobol stages)
    workers = (executor or sweep.current()).workers
    chunk_gaits = max(1, -(-len(gaits) // max(1, workers)))
    rows = []
    for _, pt in design.iterrows():
        p = point_params(params, pt)
        res = {}
        for kind in ("soft", "rigid"):
            res[kind] = snake_grid.grid(
                "snake_morris",
                kind,
                p,
                gaits,
                sizes.control_steps,
                chunk_gaits,
                executor,
                progress=progress,
                label=f"Morris point {int(pt.point)}",
            )
        row = {"point": int(pt.point), **point_ratio(res, v_m_s)}
        rows.append(row)
    return design.merge(pd.DataFrame(rows), on="point")


def point_ratio(res: dict[str, pd.DataFrame], v_m_s: float) -> dict:
    """P_soft / P_rigid of one design point at ``v_m_s`` or, where a robot does not reach it
    on the gait set, at 90 % of the slower robot's top stable speed (``v_used_m_s``; the
    inverse question uses only points at ``v_m_s``)."""
    top = min(float(sa.stable(res[k]).speed_m_s.max()) for k in res)
    v_used = v_m_s if top >= v_m_s else 0.9 * top
    row = {"v_used_m_s": v_used}
    for reading, col in sa.POWER_READINGS.items():
        pw = {k: sa.iso_speed_power(res[k], v_used, col)["power_w"] for k in res}
        key = reading.replace(" ", "_")
        row[f"P_soft_{key}_w"] = pw["soft"]
        row[f"P_rigid_{key}_w"] = pw["rigid"]
        row[f"ratio_{key}_pct"] = 100 * pw["soft"] / pw["rigid"]
    return row


def morris_indices(
    runs: pd.DataFrame, seed: int, column: str = "ratio_per_hinge_pct", levels: int = 4
) -> pd.DataFrame:
    """Morris statistics of log2(``column``) per unknown (:func:`octolib.core.salib.
    morris_indices`), most influential first; trajectories with a point that reaches no ratio
    (NaN) are left out and counted in ``trajectories_used``."""
    cols = ["point", "trajectory", *[c for c in runs.columns if c.startswith("u_")]]
    y = np.log2(runs[column].to_numpy(float))
    return salib.morris_indices(runs[cols], y, seed, levels, UNKNOWNS)


def inverse_region(
    runs: pd.DataFrame,
    target_pct: float,
    column: str = "ratio_per_hinge_pct",
    target_speed_m_s: float = 0.024,
):
    """The design points (at ``target_speed_m_s`` only) nearest the paper's ratio: those
    within a factor 1.5 of ``target_pct`` (empty if none) and the single closest point (log
    distance), :func:`octolib.core.salib.region`."""
    r = runs[np.isclose(runs.v_used_m_s, target_speed_m_s)]
    return salib.region(r, column, target_pct, factor=1.5)


def sobol_stage(
    morris_idx: pd.DataFrame,
    morris: pd.DataFrame,
    sizes: MorrisSizes,
    params=DEFAULT_PARAMS,
    v_m_s: float = 0.024,
    seed: int = 0,
) -> tuple[tuple[str, ...], pd.DataFrame, pd.DataFrame]:
    """Sobol on the Morris study's ``sizes.sobol_top`` most influential unknowns (the rest at
    the twin's values): (the unknowns, the design points' runs as :func:`morris_runs`, their
    :func:`sobol_indices`). Skipped, with an empty result, when ``sobol_top`` is 0 or a
    Morris index is NaN (a point that failed leaves the ranking undecided)."""
    if not sizes.sobol_top or not morris_idx.mu_star.notna().all():
        return (), morris.iloc[:0], pd.DataFrame()
    top = tuple(morris_idx.unknown[: sizes.sobol_top])
    runs = morris_runs(sobol_design(sizes, seed, top), sizes, params, v_m_s)
    return top, runs, sobol_indices(runs, seed)


@dataclass(frozen=True)
class SensitivityStudy:
    """Notebook 06's sensitivity section: the Morris runs and indices, the points near the
    paper's ratio (:func:`inverse_region`) and the Sobol stage on the top unknowns
    (:func:`sobol_stage`)."""

    runs: pd.DataFrame
    indices: pd.DataFrame
    near_target: pd.DataFrame
    closest: pd.DataFrame
    top: tuple[str, ...]
    sobol_runs: pd.DataFrame
    sobol_indices: pd.DataFrame

    def title(self, sizes: MorrisSizes) -> str:
        """The Morris figure's title: trajectories, points per trajectory, control steps."""
        return (
            f"Morris, {sizes.r} trajectories x {len(UNKNOWNS) + 1} points, "
            f"{sizes.control_steps} control steps"
        )


def study(
    sizes: MorrisSizes,
    params=DEFAULT_PARAMS,
    v_m_s: float = 0.024,
    seed: int = 0,
    target_pct: float = 19.60,
) -> SensitivityStudy:
    """Morris over :data:`UNKNOWNS` (``sizes.r`` trajectories), the design points near
    ``target_pct``, then Sobol on its top unknowns: the whole :class:`SensitivityStudy`."""
    runs = morris_runs(morris_design(sizes.r, seed), sizes, params, v_m_s)
    indices = morris_indices(runs, seed)
    near, closest = inverse_region(runs, target_pct)
    top, sobol_runs, sobol_idx = sobol_stage(indices, runs, sizes, params, v_m_s, seed)
    return SensitivityStudy(runs, indices, near, closest, top, sobol_runs, sobol_idx)
