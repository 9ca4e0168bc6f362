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

from octolib.core import sweep
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import twin as snake

DEFAULT_PARAMS = snake.SnakeParams()


@dataclass(frozen=True)
class Unknown:
    """One unknown: the :class:`~octolib.snake.twin.SnakeParams` field it sets, its range and
    whether it is sampled on a log scale; ``why`` documents the range."""

    field: str
    low: float
    high: float
    log: bool
    display: str
    why: str

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, float)
        if self.log:
            return self.low * (self.high / self.low) ** u
        return self.low + (self.high - self.low) * u


#: documented ranges (defaults of SnakeParams inside each)
UNKNOWNS: dict[str, Unknown] = {
    "elastomer_modulus_pa": Unknown(
        "elastomer_modulus_pa",
        0.25e6,
        4.0e6,
        True,
        "elastomer Young's modulus (Pa)",
        "soft silicones (Ecoflex-like, 0.1 MPa) to stiff ones (Sylgard 184, 2-3 MPa), with "
        "our 1 mm layer; omega_n moves 0.5x-2x",
    ),
    "elastomer_retardation_s": Unknown(
        "elastomer_retardation_s",
        0.002,
        0.05,
        True,
        "elastomer retardation time (s)",
        "loss tangent 0.004-0.1 at 2 rad/s: low-loss silicone to lossy acrylic",
    ),
    "limit_timeconst_s": Unknown(
        "limit_timeconst_s",
        0.005,
        0.02,
        False,
        "stop softness, solref time constant (s)",
        "stiffest the 2.5 ms step allows (2 steps) to 4x softer",
    ),
    "joint_damping_nms": Unknown(
        "joint_damping_nms",
        0.0,
        4.0e-6,
        False,
        "joint damping on actuated hinges (N m s/rad)",
        "none to 4x our default",
    ),
    "armature_kgm2": Unknown(
        "armature_kgm2",
        1.0e-8,
        1.0e-7,
        True,
        "rotor inertia per hinge (kg m^2)",
        "1e-8, the least the 2.5 ms step resolves (within 1 % of 0.625 ms), to 10x our "
        "default; 0 does not converge (convergence section)",
    ),
    "free_stroke_deg": Unknown(
        "free_stroke_deg",
        2.0,
        6.0,
        False,
        "active hinge's free stroke at full torque (deg)",
        "sets the torque scale, tau_max = k x stroke (ours 3.2 deg, 3e-5 N m per unit); below "
        "about 2 deg the soft robot cannot reach 0.024 m/s on Table 1's amplitudes",
    ),
    "rigid_hinge_scale": Unknown(
        "rigid_hinge_scale",
        1.0 / snake.ACTIVE_PER_SEGMENT,
        float(snake.ACTIVE_PER_SEGMENT),
        True,
        "rigid joints' damping and armature / a soft hinge's",
        "series rule (1/12) to capacity rule (x12)",
    ),
}


def problem(names: tuple[str, ...] = tuple(UNKNOWNS)) -> dict:
    return {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}


def morris_design(
    r: int, seed: int, names: tuple[str, ...] = tuple(UNKNOWNS), levels: int = 4
) -> pd.DataFrame:
    """Morris design, one row per point: unit coordinates ``u_<name>``, values ``<name>``
    and ``point`` (0 ..), ``trajectory``."""
    from SALib.sample import morris

    if r < 2:
        raise ValueError(f"r={r}: Morris needs at least 2 trajectories")
    X = morris.sample(problem(names), N=r, num_levels=levels, seed=seed)
    df = pd.DataFrame({f"u_{n}": X[:, i] for i, n in enumerate(names)})
    for i, n in enumerate(names):
        df[n] = UNKNOWNS[n].from_unit(X[:, i])
    df.insert(0, "point", np.arange(len(df)))
    df.insert(1, "trajectory", np.arange(len(df)) // (len(names) + 1))
    return df


def point_params(base: snake.SnakeParams, point: pd.Series) -> snake.SnakeParams:
    """``base`` with the point's unknowns; the free stroke sets the torque scale through the
    point's hinge stiffness (tau_max = k x stroke, both robots keep the 12x ratio)."""
    fields = {n: float(point[n]) for n in UNKNOWNS if n in point and n != "free_stroke_deg"}
    p = base.with_(**fields)
    if "free_stroke_deg" in point:
        k = p.hinge_stiffness_nm_per_rad()
        scale = np.radians(float(point["free_stroke_deg"])) * k / p.soft_torque_limit
        p = p.with_(torque_scale_nm=float(scale))
    return p


@dataclass(frozen=True)
class MorrisSizes:
    """Morris trajectories ``r`` and the gait set every design point swims (Table 1 values
    around the cheap region at 0.024 m/s), with its run length."""

    r: int
    omega: tuple[float, ...]
    amplitude: tuple[float, ...]
    phi_deg: tuple[float, ...]
    control_steps: int


SIZES = {
    "quick": MorrisSizes(2, (1.6, 3.1), (0.1, 0.5, 1.0, 2.0), (72.0,), 150),
    "standard": MorrisSizes(2, (1.6, 2.1, 3.1), (0.1, 0.3, 0.6, 1.0, 1.5, 2.0), (72.0,), 1000),
    "paper": MorrisSizes(6, (1.1, 1.6, 2.1, 3.1), (0.1, 0.3, 0.6, 1.0, 1.5, 2.0), (72.0,), 1000),
}


def sizes_for(profile: str) -> MorrisSizes:
    if profile not in SIZES:
        raise ValueError(f"unknown profile {profile!r}: expected one of {list(SIZES)}")
    return SIZES[profile]


def sensitivity_gaits(sizes: MorrisSizes) -> pd.DataFrame:
    """The gait set of every Morris point (all combinations of the sizes' values)."""
    W, A, P = np.meshgrid(sizes.omega, sizes.amplitude, sizes.phi_deg, indexing="ij")
    return pd.DataFrame({"omega": W.ravel(), "amplitude": A.ravel(), "phi_deg": P.ravel()})


def morris_runs(
    design: pd.DataFrame,
    sizes: MorrisSizes,
    params: snake.SnakeParams = DEFAULT_PARAMS,
    v_m_s: float = 0.024,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Both robots at every design point (cached grids, name ``snake_morris``); one row per
    point with P_soft, P_rigid (W) and ``ratio_pct`` per hinge and per segment, at
    ``v_used_m_s`` (:func:`point_ratio`)."""
    gaits = sensitivity_gaits(sizes)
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
                24,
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
    """Morris statistics of log2(``column``) per unknown (``mu_star``, ``mu``, ``sigma``,
    ``mu_star_conf``, ``display``), most influential first; trajectories with a point that
    reaches no ratio (NaN) are left out and counted in ``trajectories_used``."""
    from SALib.analyze import morris

    names = [n for n in UNKNOWNS if f"u_{n}" in runs]
    k1 = len(names) + 1
    y = np.log2(runs[column].to_numpy(float))
    keep = np.zeros(len(runs), bool)
    for t in range(len(runs) // k1):
        sl = slice(t * k1, (t + 1) * k1)
        keep[sl] = np.isfinite(y[sl]).all()
    used = int(keep.sum() // k1)
    if used < 2:
        return pd.DataFrame(
            {"unknown": names, "mu_star": np.nan, "trajectories_used": used}
        ).assign(display=[UNKNOWNS[n].display for n in names])
    X = runs.loc[keep, [f"u_{n}" for n in names]].to_numpy()
    Si = morris.analyze(
        problem(tuple(names)), X, y[keep], num_levels=levels, seed=seed, print_to_console=False
    )
    df = pd.DataFrame(
        {
            "unknown": names,
            "display": [UNKNOWNS[n].display for n in names],
            "mu_star": Si["mu_star"],
            "mu": Si["mu"],
            "sigma": Si["sigma"],
            "mu_star_conf": Si["mu_star_conf"],
        }
    )
    df["trajectories_used"] = used
    return df.sort_values("mu_star", ascending=False).reset_index(drop=True)


def inverse_region(
    runs: pd.DataFrame,
    target_pct: float,
    column: str = "ratio_per_hinge_pct",
    target_speed_m_s: float = 0.024,
):
    """The design points (at ``target_speed_m_s`` only) nearest the paper's ratio: those
    within a factor 1.5 of ``target_pct`` (empty if none) and the single closest point (log
    distance)."""
    r = runs[np.isfinite(runs[column]) & np.isclose(runs.v_used_m_s, target_speed_m_s)]
    near = r[(r[column] <= 1.5 * target_pct) & (r[column] >= target_pct / 1.5)]
    closest = (
        r.loc[(np.log(r[column] / target_pct)).abs().idxmin()] if len(r) else pd.Series(dtype=float)
    )
    return near, closest
