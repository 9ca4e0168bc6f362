"""Analysis of snake grid results: lower contours (Fig. 4), power ratios, cost of transport,
and selected gaits (Fig. 8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.snake import twin

G = 9.81  # m/s^2, only for the dimensionless cost of transport


def lower_contour(speed_m_s: np.ndarray, power_w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower contour of a P-V scatter: the Pareto-optimal gaits, those for which no other
    gait is at least as fast for less power. Returns (speed, power), each (k,), sorted by
    speed; both increase along the contour. NaNs are ignored."""
    v = np.asarray(speed_m_s, float)
    p = np.asarray(power_w, float)
    ok = np.isfinite(v) & np.isfinite(p)
    v, p = v[ok], p[ok]
    order = np.lexsort((p, -v))  # fastest first, cheaper first on ties
    keep_v, keep_p, best = [], [], np.inf
    for i in order:
        if p[i] < best:
            keep_v.append(v[i])
            keep_p.append(p[i])
            best = p[i]
    return np.array(keep_v[::-1]), np.array(keep_p[::-1])


def contour_power(
    contour: tuple[np.ndarray, np.ndarray], speed_m_s: np.ndarray | float
) -> np.ndarray:
    """Power (W) of a lower contour at the given speeds, linear between its points; NaN
    outside the contour's speed range."""
    cv, cp = contour
    s = np.atleast_1d(np.asarray(speed_m_s, float))
    out = np.interp(s, cv, cp)
    out[(s < cv[0]) | (s > cv[-1])] = np.nan
    return out


def common_speeds(
    a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], n: int = 50
) -> np.ndarray:
    """``n`` speeds spanning the overlap of two contours' speed ranges (m/s)."""
    lo = max(a[0][0], b[0][0])
    hi = min(a[0][-1], b[0][-1])
    if hi <= lo:
        return np.array([])
    return np.linspace(lo, hi, n)


def stable(df: pd.DataFrame) -> pd.DataFrame:
    """Gaits not flagged unstable."""
    return df[~df["unstable"].astype(bool)]


def cost_of_transport(power_w: np.ndarray, speed_m_s: np.ndarray) -> np.ndarray:
    """Dimensionless cost of transport P / (m g V) with the robots' 7.93 g mass."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(power_w) / (twin.MASS_KG * G * np.asarray(speed_m_s))


def cheapest_near(df: pd.DataFrame, speed_m_s: float, tol_m_s: float) -> pd.Series:
    """The stable gait of least power whose speed is within ``tol_m_s`` of ``speed_m_s``
    (the widest band is doubled until one is found)."""
    s = stable(df)
    while True:
        near = s[(s["speed_m_s"] - speed_m_s).abs() <= tol_m_s]
        if len(near) or tol_m_s > 1:
            break
        tol_m_s *= 2
    return near.loc[near["power_w"].idxmin()]


def grid_contour(df: pd.DataFrame, power: str = "power_w") -> tuple[np.ndarray, np.ndarray]:
    """The lower contour of the stable gaits of one grid table (``power``: "power_w", eq. 6
    per hinge, or "power_seg_w", per segment actuator)."""
    return lower_contour(*stable(df)[["speed_m_s", power]].to_numpy().T)


def iso_speed_power(df: pd.DataFrame, v_m_s: float, power: str = "power_w") -> dict:
    """Least power (W) needed for ``v_m_s`` by iso-speed interpolation: for each (omega, phi)
    of one robot's stable gaits, V and P are interpolated linearly along the amplitude to the
    first amplitude where V reaches ``v_m_s``; the cheapest (omega, phi) wins. Returns
    ``power_w`` (NaN if no (omega, phi) reaches the speed), ``omega``, ``phi_deg``,
    ``amplitude`` (interpolated) and ``n_lines`` (how many (omega, phi) reach it)."""
    best = {
        "power_w": np.nan,
        "omega": np.nan,
        "phi_deg": np.nan,
        "amplitude": np.nan,
        "n_lines": 0,
    }
    for (w, ph), g in stable(df).groupby(["omega", "phi_deg"]):
        g = g.sort_values("amplitude")
        a, v, p = (g[c].to_numpy(float) for c in ("amplitude", "speed_m_s", power))
        for i in range(len(a) - 1):
            lo, hi = sorted((v[i], v[i + 1]))
            if lo <= v_m_s <= hi and hi > lo:
                t = (v_m_s - v[i]) / (v[i + 1] - v[i])
                pw = p[i] + t * (p[i + 1] - p[i])
                best["n_lines"] += 1
                if not pw >= best["power_w"]:
                    best.update(
                        power_w=float(pw),
                        omega=float(w),
                        phi_deg=float(ph),
                        amplitude=float(a[i] + t * (a[i + 1] - a[i])),
                    )
                break
    return best


POWER_READINGS = {"per hinge": "power_w", "per segment": "power_seg_w"}


def headline(grid: pd.DataFrame, v_m_s: float) -> pd.DataFrame:
    """P_soft / P_rigid at ``v_m_s`` for both readings of eq. 6 (per hinge, per segment
    actuator) and both methods (lower contour, iso-speed interpolation along A). Columns
    ``reading``, ``method``, ``P_soft_w``, ``P_rigid_w``, ``ratio_pct`` (NaN where a robot
    does not reach the speed), ``note``."""
    rows = []
    for reading, col in POWER_READINGS.items():
        c = {k: grid_contour(grid[grid.robot == k], col) for k in ("soft", "rigid")}
        pc = {k: float(contour_power(c[k], v_m_s)[0]) for k in c}
        iso = {k: iso_speed_power(grid[grid.robot == k], v_m_s, col) for k in c}
        for method, pk, note in (
            ("contour", pc, ""),
            (
                "iso-speed",
                {k: iso[k]["power_w"] for k in iso},
                "; ".join(
                    f"{k}: omega {iso[k]['omega']:g}, phi {iso[k]['phi_deg']:g}, "
                    f"A {iso[k]['amplitude']:.3f}"
                    for k in iso
                ),
            ),
        ):
            ratio = (
                100 * pk["soft"] / pk["rigid"]
                if np.isfinite(pk["soft"]) and np.isfinite(pk["rigid"])
                else np.nan
            )
            rows.append(
                {
                    "reading": reading,
                    "method": method,
                    "P_soft_w": pk["soft"],
                    "P_rigid_w": pk["rigid"],
                    "ratio_pct": ratio,
                    "note": note,
                }
            )
    return pd.DataFrame(rows)


def steady_speed_cv(com_vel: np.ndarray) -> float:
    """Coefficient of variation (std / mean) of the CoM speed over the run's second half
    (steady swimming, start-up excluded); ``com_vel`` (nstep, 2 or 3) in m/s."""
    sp = np.linalg.norm(com_vel, axis=1)
    steady = sp[len(sp) // 2 :]
    return float(steady.std() / steady.mean())


def ablation_contours(abl: pd.DataFrame) -> dict[tuple[str, float], tuple[np.ndarray, np.ndarray]]:
    """Lower contour of each ablated rigid grid, keyed by (ablation, value)."""
    return {
        (what, v): grid_contour(g)
        for what in ("range_deg", "torque_limit")
        for v, g in abl[abl.ablation == what].groupby("value")
    }


def powers_at(
    contours: dict[float, tuple[np.ndarray, np.ndarray]], v_m_s: float
) -> tuple[float, dict[float, float]]:
    """Contour power (W) of each contour at ``v_m_s`` if every contour reaches it, else at
    the middle of their common speed range; returns (speed used, {key: power})."""
    hi = min(c[0][-1] for c in contours.values())
    lo = max(c[0][0] for c in contours.values())
    v_ref = v_m_s if lo <= v_m_s <= hi else 0.5 * (lo + hi)
    return v_ref, {k: float(contour_power(c, v_ref)[0]) for k, c in contours.items()}


def sensitivity_table(sens: pd.DataFrame, v_m_s: float) -> pd.DataFrame:
    """The sensitivity runs (:func:`octolib.snake.grid.sensitivity_grids`) reduced to the
    headline: per (parameter, value), P_soft / P_rigid at ``v_m_s`` per hinge and per
    segment by iso-speed interpolation (%; NaN where a robot does not reach the speed), and
    the number of unstable gaits."""
    rows = []
    for (name, value), g in sens.groupby(["parameter", "value"], dropna=False, sort=False):
        row = {"parameter": name, "value": value}
        for reading, col in POWER_READINGS.items():
            p = {
                k: iso_speed_power(g[g.robot == k], v_m_s, col)["power_w"]
                for k in ("soft", "rigid")
            }
            row[f"ratio {reading}_%"] = 100 * p["soft"] / p["rigid"]
        row["unstable"] = int(g.unstable.sum())
        rows.append(row)
    return pd.DataFrame(rows)


def budget_table(budgets: dict[str, dict[str, float]]) -> pd.DataFrame:
    """Energy budgets (:func:`octolib.snake.budget.energy_budget_terms`, J) as shares of each
    robot's net actuator work (%), one row per robot."""
    rows = []
    for k, b in budgets.items():
        w = b["actuator"]
        rows.append(
            {
                "robot": k,
                "actuator_work_uJ": 1e6 * w,
                **{
                    f"{t}_%": 100 * b[t] / w
                    for t in (
                        "fluid",
                        "damping_active",
                        "damping_passive",
                        "limits",
                        "elastic",
                        "kinetic",
                        "residual",
                    )
                },
                "closure_%": 100 * b["closure"],
            }
        )
    return pd.DataFrame(rows).set_index("robot")


def binding_limits(grid: pd.DataFrame, limits: tuple[float, ...]) -> dict[float, float]:
    """Share of a grid's gaits (%) whose gait torque A exceeds each torque limit (paper
    units), i.e. where the limit clips the gait equation."""
    a = grid["amplitude"].to_numpy(float)
    return {float(lim): 100 * float(np.mean(a > lim)) for lim in limits}


def iso_speed_lines(df: pd.DataFrame, speeds_m_s: np.ndarray, power: str = "power_w") -> np.ndarray:
    """For each (omega, phi) line of one robot's stable gaits, the power (W) at each of
    ``speeds_m_s`` by interpolation along A to the first amplitude where V reaches it (as
    :func:`iso_speed_power`); NaN where the line does not reach it. (n_lines, n_speeds)"""
    speeds = np.atleast_1d(np.asarray(speeds_m_s, float))
    out = []
    for _, g in stable(df).groupby(["omega", "phi_deg"]):
        g = g.sort_values("amplitude")
        v, p = g["speed_m_s"].to_numpy(float), g[power].to_numpy(float)
        row = np.full(len(speeds), np.nan)
        for j, s in enumerate(speeds):
            for i in range(len(v) - 1):
                lo, hi = sorted((v[i], v[i + 1]))
                if lo <= s <= hi and hi > lo:
                    t = (s - v[i]) / (v[i + 1] - v[i])
                    row[j] = p[i] + t * (p[i + 1] - p[i])
                    break
        out.append(row)
    return np.array(out).reshape(-1, len(speeds))


def _nanmin0(a: np.ndarray) -> np.ndarray:
    ok = np.isfinite(a).any(axis=0)
    out = np.full(a.shape[1], np.nan)
    out[ok] = np.nanmin(a[:, ok], axis=0)
    return out


def headline_band(
    grid: pd.DataFrame,
    speeds_m_s: np.ndarray,
    n_boot: int = 200,
    seed: int = 0,
    power: str = "power_w",
) -> dict[str, np.ndarray]:
    """The headline as a band: P_soft / P_rigid (%) at each target speed, on the grid as run
    and over ``n_boot`` bootstrap resamples of the grid. ``iso``: iso-speed interpolation
    with the (omega, phi) lines of each robot resampled with replacement; ``contour``: the
    lower contour with the gaits resampled with replacement. Returns ``speeds``,
    ``iso_point`` and ``contour_point`` (n_speeds,) and ``iso_boot``, ``contour_boot``
    (n_boot, n_speeds; NaN where a resample does not reach the speed)."""
    rng = np.random.default_rng(seed)
    speeds = np.asarray(speeds_m_s, float)
    lines = {k: iso_speed_lines(grid[grid.robot == k], speeds, power) for k in ("soft", "rigid")}
    iso_point = 100 * _nanmin0(lines["soft"]) / _nanmin0(lines["rigid"])
    tables = {k: stable(grid[grid.robot == k])[["speed_m_s", power]].to_numpy() for k in lines}
    cont = {k: lower_contour(*tables[k].T) for k in tables}
    contour_point = 100 * contour_power(cont["soft"], speeds) / contour_power(cont["rigid"], speeds)
    iso_boot = np.full((n_boot, len(speeds)), np.nan)
    contour_boot = np.full((n_boot, len(speeds)), np.nan)
    for b in range(n_boot):
        pk, ck = {}, {}
        for k in lines:
            n_l = len(lines[k])
            pk[k] = _nanmin0(lines[k][rng.integers(0, n_l, n_l)]) if n_l else np.nan
            t = tables[k][rng.integers(0, len(tables[k]), len(tables[k]))]
            ck[k] = contour_power(lower_contour(*t.T), speeds)
        with np.errstate(invalid="ignore", divide="ignore"):
            iso_boot[b] = 100 * pk["soft"] / pk["rigid"]
            contour_boot[b] = 100 * ck["soft"] / ck["rigid"]
    return {
        "speeds": speeds,
        "iso_point": iso_point,
        "contour_point": contour_point,
        "iso_boot": iso_boot,
        "contour_boot": contour_boot,
    }


def band_summary(band: dict[str, np.ndarray], reading: str) -> pd.DataFrame:
    """The band pooled over target speeds and resamples, per method: ``median_pct``,
    ``lo_pct`` and ``hi_pct`` (5th and 95th percentiles), the grid-as-run range over the
    speeds (``point_min_pct``, ``point_max_pct``) and ``reached_pct`` (share of
    (resample, speed) pairs where both robots reach the speed)."""
    rows = []
    for method in ("iso", "contour"):
        boot = band[f"{method}_boot"].ravel()
        ok = boot[np.isfinite(boot)]
        pts = band[f"{method}_point"]
        q = np.percentile(ok, [5, 50, 95]) if len(ok) else [np.nan] * 3
        rows.append(
            {
                "reading": reading,
                "method": "iso-speed" if method == "iso" else "contour",
                "median_pct": q[1],
                "lo_pct": q[0],
                "hi_pct": q[2],
                "point_min_pct": float(np.nanmin(pts)) if np.isfinite(pts).any() else np.nan,
                "point_max_pct": float(np.nanmax(pts)) if np.isfinite(pts).any() else np.nan,
                "reached_pct": 100 * len(ok) / max(len(boot), 1),
            }
        )
    return pd.DataFrame(rows)


def headline_bands(
    grid: pd.DataFrame, speeds_m_s: np.ndarray, n_boot: int = 200, seed: int = 0
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], pd.DataFrame]:
    """:func:`headline_band` per hinge (``power_w``, eq. 6 as written) and per segment
    (``power_seg_w``), and both :func:`band_summary` tables in one frame."""
    hinge = headline_band(grid, speeds_m_s, n_boot, seed, "power_w")
    segment = headline_band(grid, speeds_m_s, n_boot, seed, "power_seg_w")
    table = pd.concat(
        [band_summary(hinge, "per hinge"), band_summary(segment, "per segment")],
        ignore_index=True,
    )
    return hinge, segment, table


def bending_shares(qpos: np.ndarray, model) -> dict[str, float]:
    """Time at the stops and bending carried by each hinge type, from a run's 50 Hz
    ``qpos`` (T, nq) of the soft robot (second half, steady swimming): ``time_at_stops``
    (share of active-hinge samples within 5 % of the range limit), ``active_share`` and
    ``passive_share`` (each type's share of the summed rms hinge angle), ``active_rms_deg``
    and ``passive_rms_deg`` (rms angle per hinge of each type) and ``segment_rms_deg`` (rms
    bend of one segment, the sum of its hinge angles)."""

    q = qpos[len(qpos) // 2 :]
    hinges = [int(j) for j in twin.hinge_joint_ids(model)]  # body order, head first
    act = [j for j in hinges if model.jnt_limited[j]]
    pas = [j for j in hinges if not model.jnt_limited[j]]
    qa = q[:, model.jnt_qposadr[act]]
    qp = q[:, model.jnt_qposadr[pas]] if pas else np.zeros((len(q), 0))
    top = model.jnt_range[act, 1]
    rms_a = np.sqrt((qa**2).mean(0))
    rms_p = np.sqrt((qp**2).mean(0)) if pas else np.zeros(0)
    tot = rms_a.sum() + rms_p.sum()
    n_seg = twin.N_SEGMENTS
    per = len(hinges) // n_seg
    seg = q[:, model.jnt_qposadr[hinges]].reshape(len(q), n_seg, per).sum(-1)
    return {
        "time_at_stops": float(np.mean(np.abs(qa) > 0.95 * top)),
        "active_share": float(rms_a.sum() / tot),
        "passive_share": float(rms_p.sum() / tot),
        "active_rms_deg": float(np.degrees(rms_a.mean())),
        "passive_rms_deg": float(np.degrees(rms_p.mean())) if pas else 0.0,
        "segment_rms_deg": float(np.degrees(np.sqrt((seg**2).mean()))),
    }


@dataclass(frozen=True)
class AblationPowers:
    """Fig. 7's ablations read off their contours (:func:`ablation_powers`): contour power
    (W) of each rigid joint range (deg) at ``v_range_m_s``, of each torque limit of at least 1
    (paper units) at ``v_torque_m_s``, of every limit (those that clip the gait too) at
    ``v_low_m_s``, a speed all reach, and the share of gaits (%) each limit clips."""

    v_range_m_s: float
    p_range_w: dict[float, float]
    v_torque_m_s: float
    p_torque_w: dict[float, float]
    v_low_m_s: float
    p_low_w: dict[float, float]
    binding_pct: dict[float, float]

    def table(self) -> pd.DataFrame:
        """Contour powers (mW) and the clipped share (%), one row per ablation value."""
        mw = {f"range {k:g} deg": 1e3 * p for k, p in self.p_range_w.items()}
        mw |= {f"limit {k:g}": 1e3 * p for k, p in self.p_torque_w.items()}
        mw |= {f"limit {k:g} at {self.v_low_m_s:.4f} m/s": 1e3 * p for k, p in self.p_low_w.items()}
        clipped = {f"limit {k:g}": b for k, b in self.binding_pct.items()}
        return pd.DataFrame({"contour P (mW)": mw, "gaits clipped (%)": clipped})


def ablation_powers(
    contours: dict[tuple[str, float], tuple[np.ndarray, np.ndarray]],
    gaits: pd.DataFrame,
    torque_limits: tuple[float, ...],
    v_m_s: float,
) -> AblationPowers:
    """:class:`AblationPowers` of :func:`ablation_contours` output at ``v_m_s`` (where a
    family does not all reach it, :func:`powers_at`'s common speed), with the share of
    ``gaits`` each of ``torque_limits`` clips."""

    def family(what: str) -> dict[float, tuple[np.ndarray, np.ndarray]]:
        return {v: c for (w, v), c in contours.items() if w == what}

    torque = family("torque_limit")
    v_range, p_range = powers_at(family("range_deg"), v_m_s)
    v_torque, p_torque = powers_at({k: c for k, c in torque.items() if k >= 1}, v_m_s)
    v_low, p_low = powers_at(torque, v_m_s)
    return AblationPowers(
        v_range, p_range, v_torque, p_torque, v_low, p_low, binding_limits(gaits, torque_limits)
    )
