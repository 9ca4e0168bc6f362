"""The gaits notebook 06 picks off a grid and what their runs show.

Each robot's headline gait at a speed is its iso-speed pick (:func:`analysis.iso_speed_power`:
the cheapest (omega, phi) line, its amplitude interpolated to the speed); a robot whose lines do
not reach the speed takes its cheapest grid gait near it (:func:`analysis.cheapest_near`).
The picks are run again with a plain ``mj_step`` loop (:func:`budget.simulate_gait`) for their
time series, energy budgets, time at the stops and bending shares.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.snake import analysis, budget, twin

ROBOTS: tuple[twin.Kind, ...] = ("soft", "rigid")
GAIT_KEYS = ("omega", "amplitude", "phi_deg")
#: the columns of :func:`selected_table`, in order
SELECTED_COLUMNS = (
    *GAIT_KEYS,
    "how",
    "speed_m_s",
    "power_w",
    "power_seg_w",
    "speed_cv",
    "net_power_w",
    "negative_work_fraction",
    "time_at_limit",
)


def pick_gait(grid: pd.DataFrame, kind: twin.Kind, v_m_s: float, near_m_s: float = 0.003) -> dict:
    """One robot's gait at ``v_m_s`` (m/s) off ``grid`` (rows of both robots): ``omega``
    (rad/s), ``amplitude`` (paper units), ``phi_deg`` and ``how`` ("iso-speed" or
    "cheapest near", within ``near_m_s``, widened until a gait is found)."""
    rows = grid[grid.robot == kind]
    if rows.empty:
        raise ValueError(
            f"the grid has no rows of robot {kind!r} (robots: {sorted(grid.robot.unique())})"
        )
    iso = analysis.iso_speed_power(rows, v_m_s)
    if np.isfinite(iso["power_w"]):
        return {**{c: float(iso[c]) for c in GAIT_KEYS}, "how": "iso-speed"}
    g = analysis.cheapest_near(rows, v_m_s, near_m_s)
    return {**{c: float(g[c]) for c in GAIT_KEYS}, "how": "cheapest near"}


def headline_picks(grid: pd.DataFrame, v_m_s: float) -> dict[str, dict]:
    """:func:`pick_gait` of both robots, keyed by robot."""
    return {k: pick_gait(grid, k, v_m_s) for k in ROBOTS}


def simulate_picks(
    picks: dict[str, dict], control_steps: int, params: twin.SnakeParams
) -> dict[str, dict]:
    """Each pick run for ``control_steps`` 50 Hz steps (:func:`budget.simulate_gait` output)."""
    return {
        k: budget.simulate_gait(k, g["amplitude"], g["omega"], g["phi_deg"], control_steps, params)
        for k, g in picks.items()
    }


def selected_table(picks: dict[str, dict], runs: dict[str, dict]) -> pd.DataFrame:
    """One row per robot: its pick and its run's speed (m/s), powers (W), speed CV, negative
    work share and time at the stops (:data:`SELECTED_COLUMNS`)."""
    rows = {}
    for k, g in picks.items():
        r = runs[k]
        rows[k] = {
            **g,
            **{c: float(r[c][0]) for c in ("speed_m_s", "power_w", "power_seg_w", "speed_cv")},
            "net_power_w": float(r["net_power_w"][0]),
            "negative_work_fraction": float(r["negative_work_fraction"]),
            "time_at_limit": float(r["time_at_limit"]),
        }
    out = pd.DataFrame(rows).T.reindex(columns=list(SELECTED_COLUMNS))
    numeric = [c for c in SELECTED_COLUMNS if c != "how"]
    return out.astype({c: float for c in numeric})


def speed_cvs(runs: dict[str, dict]) -> dict[str, float]:
    """Each run's steady CoM-speed coefficient of variation (second half)."""
    return {k: analysis.steady_speed_cv(r["com_vel"]) for k, r in runs.items()}


def stop_shares(
    grid: pd.DataFrame,
    soft_run: dict,
    v_m_s: float,
    band_ends_m_s: tuple[float, ...],
    control_steps: int,
    params: twin.SnakeParams,
) -> dict[str, dict[str, float]]:
    """Time at the stops and each hinge type's bending share of the soft robot
    (:func:`analysis.bending_shares`): its run at ``v_m_s`` and the iso-speed picks at the
    band's ends (speeds the soft lines do not reach are left out), keyed "<speed> m/s"."""
    model = twin.build_model("soft", params)
    shares = {f"{v_m_s} m/s": analysis.bending_shares(soft_run["qpos"], model)}
    soft = grid[grid.robot == "soft"]
    for v in band_ends_m_s:
        iso = analysis.iso_speed_power(soft, v)
        if np.isfinite(iso["power_w"]):
            r = budget.simulate_gait(
                "soft", iso["amplitude"], iso["omega"], iso["phi_deg"], control_steps, params
            )
            shares[f"{v} m/s"] = analysis.bending_shares(r["qpos"], model)
    return shares
