"""The paper's mechanism tested in the twin: is the soft robot cheaper when
it swims near its body's natural frequency?

The elastomer's Young's modulus is scaled by :data:`octolib.snake.sizes.MODULUS_FACTORS` (1/16-64 x), which
moves the body's first bending mode omega_n (:mod:`octolib.snake.modes`, proportional to
sqrt(E)) from about 0.5 to 16 rad/s, across and beyond Table 1's gait band (0.1-8.6
rad/s). For each stiffness the soft robot swims a gait set around the cheap region
(:data:`SIZES`, per profile) and the rigid robot (which has no elastomer) the same gaits;
:func:`resonance_table` reads, for every (stiffness, omega), the least power that reaches
the target speed by iso-speed interpolation along A (over the phase lags), its ratio to
the rigid robot's best at that speed and its cost of transport, against omega / omega_n.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core import sweep
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import modes, twin
from octolib.snake.sizes import ResonanceSizes

DEFAULT_PARAMS = twin.SnakeParams()


def gaits(sizes: ResonanceSizes) -> pd.DataFrame:
    """The stiffness sweep's gait set (:func:`octolib.snake.grid.gait_grid`)."""
    return snake_grid.gait_grid(sizes.omega, sizes.amplitude, sizes.phi_deg)


def stiffness_params(params: twin.SnakeParams, factor: float) -> twin.SnakeParams:
    """``params`` with the elastomer's Young's modulus times ``factor`` (damping follows
    through the retardation time)."""
    return params.with_(elastomer_modulus_pa=params.elastomer_modulus_pa * factor)


def resonance_grids(
    sizes: ResonanceSizes,
    params: twin.SnakeParams = DEFAULT_PARAMS,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """The soft robot on :func:`gaits` at every stiffness factor and the rigid robot once
    (cached, resumable). Columns of :func:`octolib.snake.grid.grid` plus ``E_factor`` (NaN
    for the rigid robot) and ``omega_n`` (the soft body's first dry bending mode, rad/s,
    from :func:`octolib.snake.modes.discrete_modes`)."""
    g = gaits(sizes)
    out = []
    for f in sizes.factors:
        p = stiffness_params(params, f)
        df = snake_grid.grid(
            "snake_resonance",
            "soft",
            p,
            g,
            sizes.control_steps,
            16,
            executor,
            progress=progress,
            label=f"E x {f:g}",
        )
        out.append(df.assign(E_factor=f, omega_n=float(modes.discrete_modes(p, 1)[0])))
    rigid = snake_grid.grid(
        "snake_resonance", "rigid", params, g, sizes.control_steps, 16, executor, progress=progress
    )
    out.append(rigid.assign(E_factor=np.nan, omega_n=np.nan))
    return pd.concat(out, ignore_index=True)


def resonance_table(res: pd.DataFrame, v_m_s: float, power: str = "power_w") -> pd.DataFrame:
    """Per (stiffness factor, omega): the soft robot's least power reaching ``v_m_s``
    (iso-speed along A, best phase lag), ``ratio_pct`` to the rigid robot's least power at
    that speed over the whole gait set, ``cot`` (soft cost of transport), ``omega_ratio`` =
    omega / omega_n. NaN where the soft robot does not reach the speed at that omega."""
    rigid = res[res.robot == "rigid"]
    p_rigid = sa.iso_speed_power(rigid, v_m_s, power)["power_w"]
    rows = []
    for (f, w), g in res[res.robot == "soft"].groupby(["E_factor", "omega"]):
        iso = sa.iso_speed_power(g, v_m_s, power)
        wn = float(g.omega_n.iloc[0])
        rows.append(
            {
                "E_factor": f,
                "omega_n": wn,
                "omega": w,
                "omega_ratio": w / wn,
                "phi_deg": iso["phi_deg"],
                "amplitude": iso["amplitude"],
                "P_soft_w": iso["power_w"],
                "P_rigid_w": p_rigid,
                "ratio_pct": 100 * iso["power_w"] / p_rigid,
                "cot": float(sa.cost_of_transport(iso["power_w"], v_m_s)),
            }
        )
    return pd.DataFrame(rows)


def best_per_stiffness(table: pd.DataFrame) -> pd.DataFrame:
    """The cheapest omega of each stiffness factor (rows of :func:`resonance_table`); a
    factor whose soft robot reaches the speed at no omega keeps a row of NaNs."""
    rows = []
    for _f, g in table.groupby("E_factor"):
        ok = g[np.isfinite(g.ratio_pct)]
        if len(ok):
            rows.append(ok.loc[ok.ratio_pct.idxmin()])
        else:
            r = g.iloc[0].copy()
            r[["omega", "omega_ratio", "P_soft_w", "ratio_pct", "cot"]] = np.nan
            rows.append(r)
    return pd.DataFrame(rows).reset_index(drop=True)


def near_resonance_verdict(
    table: pd.DataFrame, band: tuple[float, float] = (0.5, 2.0)
) -> dict[str, float]:
    """The paper's mechanism as a test: over all (stiffness, omega) that reach the speed, is
    the cheapest ratio found with omega / omega_n inside ``band``, and how much cheaper is
    the best near-resonant gait than the best gait far from resonance? Returns
    ``best_near_pct``, ``best_far_pct`` (NaN if none), ``best_omega_ratio`` and
    ``n_near``, ``n_far`` (reaching (stiffness, omega) pairs)."""
    ok = table[np.isfinite(table.ratio_pct)]
    near = ok[(ok.omega_ratio >= band[0]) & (ok.omega_ratio <= band[1])]
    far = ok.drop(index=near.index)
    best = ok.loc[ok.ratio_pct.idxmin()] if len(ok) else None
    return {
        "best_near_pct": float(near.ratio_pct.min()) if len(near) else np.nan,
        "best_far_pct": float(far.ratio_pct.min()) if len(far) else np.nan,
        "best_omega_ratio": float(best.omega_ratio) if best is not None else np.nan,
        "best_ratio_pct": float(best.ratio_pct) if best is not None else np.nan,
        "n_near": len(near),
        "n_far": len(far),
    }
