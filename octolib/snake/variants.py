"""What the paper leaves open about the soft segment, the fluid and eq. 6, each alternative
measured as its own row beside the headline.

The headline is the paper's segment (the elastomer on the passive joints only,
``SnakeParams.active_elastic`` False) with eq. 6 as written: once per 50 Hz control step,
per hinge and per segment (:func:`octolib.snake.metrics.block_series`). Beside it:

- **readings of eq. 6** (:data:`READINGS`): omega at the end of the control interval (the
  headline) or its mean over the interval; the physics-step average (ours, the former metric);
  the net, signed power (ours: what |.| adds is the motors' negative work);
- **twin variants** (:data:`VARIANTS`): the elastomer on the driven hinges too (ours, the former
  headline twin); MuJoCo's fluid model with water's viscosity on every body (the paper's
  0.0009 Pa s read literally, instead of our tow-matched viscosity).

:func:`variant_grids` swims each variant on the profile's Table 1 sub-grid (cached grids, the
name of the headline's, so a variant that equals it is computed once); :func:`reading_table`
and :func:`variant_table` reduce them to the ratio at the target speed;
:func:`reactive_shares` gives the negative-work share of each robot's iso-speed gait.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core import sweep
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import twin

#: eq. 6's readings: label -> grid column (W); the first two are the headline's
READINGS = {
    "per hinge": "power_w",
    "per segment": "power_seg_w",
    "per hinge, omega's interval mean": "power_mean_w",
    "per segment, omega's interval mean": "power_mean_seg_w",
    "per hinge, physics-step average (ours)": "power_step_w",
    "net signed power (ours)": "net_power_w",
}
HEADLINE_READINGS = ("per hinge", "per segment")

#: twin variants: label -> the SnakeParams fields it changes from the headline twin's
VARIANTS: dict[str, dict[str, object]] = {
    "driven hinges elastic (ours)": {"active_elastic": True},
    "water viscosity on every body (literal fluid)": {"viscosity_literal_share": 1.0},
}


def variant_params(params: twin.SnakeParams, variant: str) -> twin.SnakeParams:
    """``params`` changed as :data:`VARIANTS` says (``ValueError`` naming an unknown one)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}: expected one of {list(VARIANTS)}")
    return params.with_(**VARIANTS[variant])


def variant_grids(
    sizes,
    params: twin.SnakeParams = twin.SnakeParams(),
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Both robots of every :data:`VARIANTS` entry on the profile's Table 1 sub-grid (cached
    and resumable, :func:`octolib.snake.grid.grid`); columns of the grid plus ``variant``."""
    gaits = snake_grid.gaits_for(sizes)
    out = []
    for name in VARIANTS:
        p = variant_params(params, name)
        for kind in ("soft", "rigid"):
            df = snake_grid.grid(
                "snake_grid",
                kind,
                p,
                gaits,
                sizes.control_steps,
                sizes.chunk_gaits,
                executor,
                progress=progress,
                label=name,
            )
            out.append(df.assign(variant=name))
    return pd.concat(out, ignore_index=True)


def _ratio(grid: pd.DataFrame, v_m_s: float, column: str) -> dict:
    iso = {k: sa.iso_speed_power(grid[grid.robot == k], v_m_s, column) for k in ("soft", "rigid")}
    c = {k: sa.grid_contour(grid[grid.robot == k], column) for k in ("soft", "rigid")}
    pc = {k: float(sa.contour_power(c[k], v_m_s)[0]) for k in c}
    with np.errstate(invalid="ignore", divide="ignore"):
        return {
            "P_soft_w": iso["soft"]["power_w"],
            "P_rigid_w": iso["rigid"]["power_w"],
            "ratio_iso_pct": 100 * iso["soft"]["power_w"] / iso["rigid"]["power_w"],
            "ratio_contour_pct": 100 * pc["soft"] / pc["rigid"],
            "soft_gait": _gait(iso["soft"]),
            "rigid_gait": _gait(iso["rigid"]),
        }


def _gait(iso: dict) -> str:
    if not np.isfinite(iso["power_w"]):
        return "does not reach the speed"
    return f"omega {iso['omega']:g}, phi {iso['phi_deg']:g}, A {iso['amplitude']:.3f}"


def reading_table(grid: pd.DataFrame, v_m_s: float) -> pd.DataFrame:
    """P_soft / P_rigid at ``v_m_s`` under every reading of :data:`READINGS` (iso-speed and
    contour), one row per reading, ``headline`` marking the paper's two. The net power is a
    signed mean; its iso-speed pick is still the cheapest gait by that column."""
    rows = []
    for label, col in READINGS.items():
        rows.append(
            {"reading": label, "column": col, "headline": label in HEADLINE_READINGS}
            | _ratio(grid, v_m_s, col)
        )
    return pd.DataFrame(rows)


def variant_table(
    headline_grid: pd.DataFrame, variants: pd.DataFrame, v_m_s: float
) -> pd.DataFrame:
    """The headline twin and every variant of ``variants`` (:func:`variant_grids`): per twin,
    P_soft / P_rigid at ``v_m_s`` per hinge and per segment (iso-speed and contour) and each
    robot's top stable speed (m/s) on the grid, and whether both reach ``v_m_s``."""
    twins = {"paper's segment (headline)": headline_grid}
    twins.update({name: g for name, g in variants.groupby("variant", sort=False)})
    rows = []
    for name, g in twins.items():
        top = sa.stable(g).groupby("robot")["speed_m_s"].max()
        for reading in HEADLINE_READINGS:
            rows.append(
                {
                    "twin": name,
                    "reading": reading,
                    "soft_top_m_s": float(top.get("soft", np.nan)),
                    "rigid_top_m_s": float(top.get("rigid", np.nan)),
                    "both_reach": bool(
                        top.get("soft", 0) >= v_m_s and top.get("rigid", 0) >= v_m_s
                    ),
                }
                | _ratio(g, v_m_s, READINGS[reading])
            )
    return pd.DataFrame(rows)


def reactive_shares(grid: pd.DataFrame, v_m_s: float) -> pd.DataFrame:
    """Per robot at its iso-speed gait (per hinge): the share of the physics-step sum
    |tau omega| that is negative work (``reactive_share``, interpolated along A like the
    power), and the net power against eq. 6 per control step (``net_over_p``)."""
    rows = []
    for kind in ("soft", "rigid"):
        g = sa.stable(grid[grid.robot == kind])
        iso = sa.iso_speed_power(g, v_m_s, "power_w")
        if not np.isfinite(iso["power_w"]):
            rows.append({"robot": kind, "reactive_share": np.nan, "net_over_p": np.nan})
            continue
        line = g[(g.omega == iso["omega"]) & (g.phi_deg == iso["phi_deg"])].sort_values("amplitude")
        a = line.amplitude.to_numpy(float)
        share, net = (
            float(np.interp(iso["amplitude"], a, line[c].to_numpy(float)))
            for c in ("reactive_share", "net_power_w")
        )
        rows.append(
            {
                "robot": kind,
                "gait": _gait(iso),
                "reactive_share": share,
                "net_power_w": net,
                "power_w": iso["power_w"],
                "net_over_p": net / iso["power_w"],
            }
        )
    return pd.DataFrame(rows)
