"""Notebook 06's tables of the twins and contours and its closing printout, as functions of
the results (no simulation here; presentation only)."""

from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd

from octolib.snake import analysis, claims_ppo, twin

#: the speeds (m/s) of :func:`contour_table`'s rows: the paper's 0.024 m/s among them
TABLE_SPEEDS_M_S = (0.005, 0.01, 0.015, 0.02, 0.024, 0.03, 0.04)


def model_row(kind: twin.Kind, params: twin.SnakeParams) -> dict:
    """One robot's size, mass (g), length (cm), hinge counts, driven range (deg), torque
    limit (N m) and actuators, read off the compiled model."""
    m = twin.build_model(kind, params)
    hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE][1:]
    active = [j for j in hinges if m.jnt_limited[j]]
    return {
        "robot": kind,
        "bodies": m.nbody - 1,
        "mass_g": 1e3 * float(m.body_mass.sum()),
        "length_cm": 200 * float(m.geom_size[m.geom_bodyid > 0, 0].sum()),
        "active hinges": len(active),
        "passive hinges": len(hinges) - len(active),
        "active range_deg": float(np.degrees(m.jnt_range[active[0], 1])),
        "torque limit_Nm": twin.torque_limit_nm(m),
        "actuators": m.nu,
    }


def models_table(params: twin.SnakeParams) -> pd.DataFrame:
    """:func:`model_row` of both robots, indexed by robot."""
    return pd.DataFrame([model_row(k, params) for k in ("soft", "rigid")]).set_index("robot")


def contour_table(
    contours: dict[str, tuple[np.ndarray, np.ndarray]],
    speeds_m_s: tuple[float, ...] = TABLE_SPEEDS_M_S,
) -> pd.DataFrame:
    """Each robot's lower-contour power (mW) and cost of transport at ``speeds_m_s``, and
    the soft robot's power as a share of the rigid one's (%); NaN beyond a contour."""
    table = pd.DataFrame({"V_m_s": list(speeds_m_s)})
    for k in ("soft", "rigid"):
        table[f"P_{k}_mW"] = 1e3 * analysis.contour_power(contours[k], table.V_m_s)
        table[f"CoT_{k}"] = analysis.cost_of_transport(table[f"P_{k}_mW"] / 1e3, table.V_m_s)
    table["P_soft / P_rigid_%"] = 100 * table.P_soft_mW / table.P_rigid_mW
    return table


def ppo_test_lines(tests: pd.DataFrame, contours: dict, label: str, v_m_s: float) -> list[str]:
    """One line per PPO test run: its forward speed against R2's target ``v_m_s``, its power
    as a multiple of the grid's contour at its speed, whether it plateaued, its throughput."""
    out = []
    for _, r in tests.iterrows():
        ratio = claims_ppo.contour_ratio(r, contours)
        out.append(
            f"PPO {label}: {r.robot} {r.reward} seed {r.seed}"
            + (f", {claims_ppo.setting_words(r.variant)} (ours)" if r.get("variant") else "")
            + f": forward {r.vel_x_m_s:.4f} m/s "
            f"(R2's target {v_m_s}), P {1e6 * r.power_w:.3g} uW = {ratio:.2f} x the grid's "
            f"contour at its speed, {'plateau' if r.converged else 'NOT converged'} after "
            f"{int(r.timesteps):,} steps, {r.env_steps_per_s:.0f} env steps/s"
        )
    return out


def tow_deviation_pct(tow: pd.DataFrame) -> float:
    """The tow test's largest deviation (%) of a robot's translational drag from one
    continuous body's (the ``box`` row is the reference)."""
    ratios = tow.drop(index="box").filter(regex="^(along|across).*_vs_box$")
    return float(100 * (ratios - 1).abs().max().max())


def closing_lines(
    head: pd.DataFrame,
    p_soft_w: np.ndarray,
    p_rigid_w: np.ndarray,
    tow: pd.DataFrame,
    band_table: pd.DataFrame,
    band_speeds_m_s: np.ndarray,
    modes_table: pd.DataFrame,
    decay_dry: dict,
    decay_wet: dict,
    verdict: dict,
    morris_idx: pd.DataFrame,
    budget: pd.DataFrame,
    paper_pct: float = 19.60,
) -> list[str]:
    """The notebook's summary before its claims table: the headline readings, the contours'
    order, the tow test, the band, the first bending mode, the resonance verdict, the Morris
    ranking and each robot's energy budget."""
    out = [
        f"P_soft / P_rigid at 0.024 m/s, {r.reading}, {r.method}: {r.ratio_pct:.1f} % "
        f"(paper {paper_pct:.2f} %)"
        for r in head.itertuples()
    ]
    out.append(
        f"soft contour below rigid at {100 * np.mean(p_soft_w < p_rigid_w):.0f} % of the common speeds"
    )
    out.append(
        "tow test, largest deviation from one continuous body (translation): "
        f"{tow_deviation_pct(tow):.2f} %"
    )
    out += [
        f"band {band_speeds_m_s[0]}-{band_speeds_m_s[-1]} m/s, {r.reading}, {r.method}: median "
        f"{r.median_pct:.1f} %, 90 % interval {r.lo_pct:.1f}-{r.hi_pct:.1f} %"
        for r in band_table.itertuples()
    ]
    beam = modes_table.body_dry[np.isclose(modes_table.E_factor, 1)].iloc[0]
    out.append(
        f"first bending mode: beam {beam:.2f} rad/s, free decay dry {decay_dry['omega_n']:.2f}, "
        f"in water {decay_wet['omega_d']:.2f} rad/s (zeta {decay_wet['zeta']:.2f})"
    )
    out.append(f"resonance test: { {k: round(v, 2) for k, v in verdict.items()} }")
    out.append(
        "Morris ranking: "
        + ", ".join(f"{d.display} {d.mu_star:.2f}" for d in morris_idx.itertuples())
    )
    out += [
        f"{k}: fluid {b['fluid_%']:.0f} %, joint damping {b['damping_active_%']:.0f} %, "
        f"elastomer damping {b['damping_passive_%']:.0f} %, limits {b['limits_%']:.0f} %, "
        f"stored {b['elastic_%'] + b['kinetic_%']:.0f} %; budget closes to {b['closure_%']:.2f} %"
        for k, b in budget.iterrows()
    ]
    return out
