"""Convergence of the twin in its numerical knobs, on the headline's own gaits.

:func:`headline_gaits` takes the gaits the claims pick (each robot's iso-speed gait at the
target speed, with Table 1 omegas beside it); :func:`crossed_study` runs them at every
(physics step, stop time constant, armature) of a crossed design whose three axes are each in
ratio 2 (:class:`~octolib.snake.sizes.ConvergenceSizes`); :func:`crossed_limits` extrapolates
each axis in turn (:func:`richardson`: the observed order and the Richardson estimate from
three values in ratio 2), step first, then the stop time constant, then the armature, and says
whether the chosen setting lies within 2 % of that limit, metric by metric.
:func:`zero_armature_study` runs the armature-0 series apart (MuJoCo's default: no rotor
inertia), where the rectified eq. 6 may have no limit.

The older one-knob-at-a-time tables (:func:`knob_study`, :func:`richardson_table`,
:func:`armature_table`, :func:`integrator_table`, :func:`stop_table`) stay for studies on
reference gaits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.core import cache
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import modes, twin
from octolib.snake.sizes import ConvergenceSizes

METRICS = ("speed_m_s", "power_w", "power_seg_w")
#: the crossed study's metrics: speed, eq. 6 per control step (omega at the interval's end,
#: per hinge and per segment; omega's interval mean), the physics-step average (ours) and the
#: net (signed) power
CROSSED_METRICS = (
    "speed_m_s",
    "power_w",
    "power_seg_w",
    "power_mean_w",
    "power_step_w",
    "net_power_w",
)
#: the chosen setting must lie within this much of the crossed limit (%)
TOLERANCE_PCT = 2.0


def knob_study(
    kind: twin.Kind,
    params: twin.SnakeParams,
    gaits: pd.DataFrame,
    knob: str,
    values: tuple,
    n_control_steps: int,
    nthread: int | None = None,
) -> pd.DataFrame:
    """V and P (:data:`METRICS`) of ``gaits`` with the field ``knob`` of ``params`` at each
    of ``values`` (others fixed). Columns ``robot``, ``knob``, ``value``, gait columns,
    the metrics and ``unstable``."""
    out = []
    for v in values:
        p = params.with_(**{knob: v})
        with snake_grid.Engine(kind, p, nthread) as e:
            df = e.run(gaits, n_control_steps)
        df["knob"], df["value"] = knob, v
        out.append(df)
    cols = ["robot", "knob", "value", *snake_grid.GAIT_COLUMNS, *METRICS, "unstable"]
    return pd.concat(out, ignore_index=True)[cols]


def richardson(f_h: float, f_h2: float, f_h4: float) -> tuple[float, float]:
    """Observed order p = log2((f_h - f_h2) / (f_h2 - f_h4)) and the Richardson estimate
    f_h4 + (f_h4 - f_h2) / (2^p - 1) from three steps h, h/2, h/4. When the differences do
    not shrink (p not positive, or of changing sign) the order is NaN and the estimate is
    the finest value; below order 0.5 (differences at round-off or run-to-run level, where
    the extrapolation 1 / (2^p - 1) would amplify them) the order is returned and the
    estimate is the finest value too."""
    d1, d2 = f_h - f_h2, f_h2 - f_h4
    if d2 == 0 or d1 == 0 or np.sign(d1) != np.sign(d2) or abs(d1) <= abs(d2):
        return float("nan"), float(f_h4)
    p = float(np.log2(d1 / d2))
    if p < 0.5:
        return p, float(f_h4)
    return p, float(f_h4 + (f_h4 - f_h2) / (2**p - 1))


def richardson_table(study: pd.DataFrame, knob: str, chosen: float) -> pd.DataFrame:
    """Per robot, gait and metric from a ``knob`` :func:`knob_study` (values in ratio 2,
    e.g. ``physics_dt_s`` or ``limit_timeconst_s``): the observed order and Richardson
    estimate of the knob -> 0 limit from the three smallest values, and the error of the
    ``chosen`` run against that estimate (``err_chosen_pct``) and of each value
    (``err_<value in ms>ms_pct``)."""
    rows = []
    st = study[study.knob == knob]
    for (robot, w, a, ph), g in st.groupby(["robot", *snake_grid.GAIT_COLUMNS]):
        g = g.sort_values("value", ascending=False)
        vals = g.value.to_numpy(float)
        for m in METRICS:
            f = g[m].to_numpy(float)
            p, est = richardson(*f[-3:])
            row = {
                "robot": robot,
                "omega": w,
                "amplitude": a,
                "phi_deg": ph,
                "metric": m,
                "order": p,
                "richardson": est,
            }
            for v, fv in zip(vals, f, strict=True):
                row[f"err_{1e3 * v:g}ms_pct"] = 100 * (fv / est - 1)
            row["err_chosen_pct"] = 100 * (float(f[np.isclose(vals, chosen)][0]) / est - 1)
            rows.append(row)
    return pd.DataFrame(rows)


def step_table(study: pd.DataFrame, chosen_dt_s: float) -> pd.DataFrame:
    """:func:`richardson_table` of a ``physics_dt_s`` study."""
    return richardson_table(study, "physics_dt_s", chosen_dt_s)


def stable_step_s(params: twin.SnakeParams, steps_s: tuple[float, ...]) -> tuple[float, ...]:
    """The steps of ``steps_s`` that resolve the soft robot's local hinge mode
    (omega_local dt < 1.5; semi-implicit Euler on an explicit spring is stable below 2)."""
    w = modes.analytic_modes(params)["hinge_local"]
    return tuple(d for d in steps_s if w * d < 1.5)


def armature_table(df: pd.DataFrame, params: twin.SnakeParams) -> pd.DataFrame:
    """Per robot, gait, metric and other armature: that armature's step -> 0 limit
    (:func:`richardson` over its three finest steps; ``order`` NaN where the differences do
    not shrink, and the estimate is then its finest value) and the error of the chosen
    setting (chosen armature at the chosen step) against it (``err_chosen_pct``);
    ``steps_ms`` lists the steps it was run at."""
    st = df[df.knob == "physics_dt_s"].assign(dt=lambda d: d.value.astype(float))
    keys = ["robot", *snake_grid.GAIT_COLUMNS]
    chosen = st[
        (st.armature == params.armature_kgm2) & np.isclose(st.dt, params.physics_dt_s)
    ].set_index(keys)
    rows = []
    for (arm, *key), g in st[st.armature != params.armature_kgm2].groupby(["armature", *keys]):
        key = tuple(key)
        if key not in chosen.index or len(g) < 3:
            continue
        g = g.sort_values("dt", ascending=False)
        for m in METRICS:
            p, est = richardson(*g[m].to_numpy(float)[-3:])
            rows.append(
                {
                    "armature": arm,
                    **dict(zip(keys, key, strict=True)),
                    "metric": m,
                    "steps_ms": ", ".join(f"{1e3 * d:g}" for d in g.dt),
                    "order": p,
                    "richardson": est,
                    "err_chosen_pct": 100 * (float(chosen.loc[key, m]) / est - 1),
                    "unstable": int(g.unstable.sum()),
                }
            )
    return pd.DataFrame(rows)


def integrator_table(df: pd.DataFrame, step: pd.DataFrame) -> pd.DataFrame:
    """Each other integrator's V and P, at each step it was run at, against the chosen
    integrator's step -> 0 limit (``step``: :func:`chosen_step_table`). Columns ``robot``,
    ``integrator``, ``step_s``, gait columns, ``metric``, ``err_pct``; ``finest`` marks
    each robot's finest step."""
    st = df[df.knob == "integrator"]
    keys = ["robot", *snake_grid.GAIT_COLUMNS, "metric"]
    est = step.set_index(keys)["richardson"]
    rows = []
    for r in st.itertuples():
        for m in METRICS:
            k = (r.robot, r.omega, r.amplitude, r.phi_deg, m)
            if k not in est.index:
                continue
            rows.append(
                {
                    "robot": r.robot,
                    "integrator": r.value,
                    "step_s": float(r.base_step_s),
                    "omega": r.omega,
                    "amplitude": r.amplitude,
                    "phi_deg": r.phi_deg,
                    "metric": m,
                    "err_pct": 100 * (getattr(r, m) / est.loc[k] - 1),
                }
            )
    out = pd.DataFrame(rows)
    if len(out):
        out["finest"] = out.step_s == out.groupby("robot").step_s.transform("min")
    return out


def chosen_step_table(df: pd.DataFrame, params: twin.SnakeParams) -> pd.DataFrame:
    """:func:`step_table` of the step study at the chosen armature."""
    st = df[(df.knob == "physics_dt_s") & (df.armature == params.armature_kgm2)].copy()
    st["value"] = st.value.astype(float)
    return step_table(st, params.physics_dt_s)


def stop_table(df: pd.DataFrame, params: twin.SnakeParams) -> pd.DataFrame:
    """:func:`richardson_table` of the stop time constant study: the chosen time constant
    against the hard-stop limit (time constant -> 0) at the study's fine step."""
    st = df[df.knob == "limit_timeconst_s"].copy()
    st["value"] = st.value.astype(float)
    return richardson_table(st, "limit_timeconst_s", params.limit_timeconst_s)


def headline_gaits(
    grid: pd.DataFrame, v_m_s: float, neighbours: int, power: str = "power_w"
) -> pd.DataFrame:
    """The gaits the headline picks: per robot of ``grid``, the iso-speed gait at ``v_m_s``
    (:func:`octolib.snake.analysis.iso_speed_power`: its omega and phi and the interpolated
    amplitude), ``role`` "headline", and ``neighbours`` Table 1 omegas on each side of it at the
    same phi and amplitude (``role`` "omega -1", "omega +1", ...; omegas outside Table 1 are
    left out). Columns ``robot``, ``role``, gait columns. ``ValueError`` naming the robot when it
    does not reach ``v_m_s`` on ``grid``."""
    rows = []
    for kind in ("soft", "rigid"):
        iso = sa.iso_speed_power(grid[grid.robot == kind], v_m_s, power)
        if not np.isfinite(iso["power_w"]):
            raise ValueError(f"the {kind} robot reaches no {v_m_s} m/s on this grid")
        axis = twin.TABLE1_OMEGA
        i = int(np.argmin(np.abs(axis - iso["omega"])))
        for d in range(-neighbours, neighbours + 1):
            if 0 <= i + d < len(axis):
                rows.append(
                    {
                        "robot": kind,
                        "role": "headline" if d == 0 else f"omega {d:+d}",
                        "omega": float(axis[i + d]) if d else float(iso["omega"]),
                        "amplitude": round(float(iso["amplitude"]), 6),
                        "phi_deg": float(iso["phi_deg"]),
                    }
                )
    return pd.DataFrame(rows)


def _run(kind: str, p: twin.SnakeParams, gaits: pd.DataFrame, steps: int, nthread) -> pd.DataFrame:
    with snake_grid.Engine(kind, p, nthread) as e:
        df = e.run(gaits[snake_grid.GAIT_COLUMNS], steps)
    df.insert(0, "role", gaits["role"].to_numpy())
    return df


def crossed_study(
    gaits: pd.DataFrame,
    sizes: ConvergenceSizes,
    params: twin.SnakeParams,
    nthread: int | None = None,
) -> pd.DataFrame:
    """Every gait of ``gaits`` (:func:`headline_gaits`) at every (physics step, stop time
    constant, armature) of ``sizes``, all other parameters those of ``params``. Columns
    ``robot``, ``role``, gait columns, ``step_s``, ``timeconst_s``, ``armature_kgm2``,
    :data:`CROSSED_METRICS`, ``unstable``."""
    out = []
    for kind, g in gaits.groupby("robot", sort=False):
        for dt in sizes.steps_s:
            for tc in sizes.limit_timeconsts_s:
                for arm in sizes.armatures_kgm2:
                    p = params.with_(physics_dt_s=dt, limit_timeconst_s=tc, armature_kgm2=arm)
                    df = _run(str(kind), p, g, sizes.control_steps, nthread)
                    out.append(df.assign(step_s=dt, timeconst_s=tc, armature_kgm2=arm))
    cols = [
        "robot",
        "role",
        *snake_grid.GAIT_COLUMNS,
        "step_s",
        "timeconst_s",
        "armature_kgm2",
        *CROSSED_METRICS,
        "unstable",
    ]
    return pd.concat(out, ignore_index=True)[cols]


def zero_armature_study(
    gaits: pd.DataFrame,
    sizes: ConvergenceSizes,
    params: twin.SnakeParams,
    nthread: int | None = None,
) -> pd.DataFrame:
    """The headline gaits (``role`` "headline") without rotor inertia (armature 0), at
    ``sizes.zero_armature_step_s`` and each of ``sizes.zero_armature_timeconsts_s``. Columns of
    :func:`crossed_study`."""
    g = gaits[gaits.role == "headline"]
    out = []
    for kind, gk in g.groupby("robot", sort=False):
        for tc in sizes.zero_armature_timeconsts_s:
            p = params.with_(
                physics_dt_s=sizes.zero_armature_step_s, limit_timeconst_s=tc, armature_kgm2=0.0
            )
            df = _run(str(kind), p, gk, sizes.control_steps, nthread)
            out.append(df.assign(step_s=p.physics_dt_s, timeconst_s=tc, armature_kgm2=0.0))
    return pd.concat(out, ignore_index=True)


def diagonal_study(
    gaits: pd.DataFrame,
    sizes: ConvergenceSizes,
    params: twin.SnakeParams,
    nthread: int | None = None,
) -> pd.DataFrame:
    """Every gait of ``gaits`` at each step of ``sizes.diagonal_steps_s`` with a stop time
    constant of two steps (the stiffest MuJoCo allows) and the chosen armature. Columns of
    :func:`crossed_study`."""
    out = []
    for kind, g in gaits.groupby("robot", sort=False):
        for dt in sizes.diagonal_steps_s:
            p = params.with_(physics_dt_s=dt, limit_timeconst_s=2 * dt)
            df = _run(str(kind), p, g, sizes.control_steps, nthread)
            out.append(df.assign(step_s=dt, timeconst_s=2 * dt, armature_kgm2=p.armature_kgm2))
    return pd.concat(out, ignore_index=True)


def diagonal_limits(
    study: pd.DataFrame, params: twin.SnakeParams, metrics: tuple[str, ...] = CROSSED_METRICS
) -> pd.DataFrame:
    """Per robot, gait and metric of a :func:`diagonal_study`: the observed order and
    Richardson limit (:func:`richardson`, the three finest steps) of the step and the stop
    going to 0 together, the chosen setting's value and its error against that limit
    (``err_chosen_pct``, ``within``). The chosen setting must lie on the diagonal (its stop two
    steps) and in the series."""
    if not np.isclose(params.limit_timeconst_s, 2 * params.physics_dt_s):
        raise ValueError(
            f"the chosen stop {params.limit_timeconst_s:g} s is not two steps of "
            f"{params.physics_dt_s:g} s: the chosen setting is not on the diagonal"
        )
    keys = ["robot", "role", *snake_grid.GAIT_COLUMNS]
    rows = []
    for key, g in study.groupby(keys, sort=False):
        g = g.sort_values("step_s", ascending=False)
        at = np.isclose(g.step_s, params.physics_dt_s)
        if not at.any():
            raise ValueError(
                f"the diagonal study has no run at the chosen {params.physics_dt_s:g} s step"
            )
        for m in metrics:
            f = g[m].to_numpy(float)
            p, limit = richardson(*f[-3:])
            chosen = float(g.loc[at, m].iloc[0])
            err = 100 * (chosen / limit - 1) if limit else np.nan
            rows.append(
                {
                    **dict(zip(keys, key, strict=True)),
                    "metric": m,
                    "steps_ms": ", ".join(f"{1e3 * d:g}" for d in g.step_s),
                    "values": ", ".join(f"{v:.4g}" for v in f),
                    "order": p,
                    "limit": limit,
                    "chosen": chosen,
                    "err_chosen_pct": err,
                    "within": bool(abs(err) <= TOLERANCE_PCT),
                    "unstable": int(g.unstable.sum()),
                }
            )
    return pd.DataFrame(rows)


def crossed_limits(
    study: pd.DataFrame, params: twin.SnakeParams, metrics: tuple[str, ...] = CROSSED_METRICS
) -> pd.DataFrame:
    """Per robot, gait and metric of a :func:`crossed_study`: the limit of the three knobs
    extrapolated in turn (:func:`richardson` over the steps at every (time constant,
    armature); over the time constants of those step limits at every armature; over the
    armatures of those), the observed orders ``order_step`` (at the chosen time constant and
    armature), ``order_timeconst`` (at the chosen armature) and ``order_armature`` (NaN where
    the three values do not converge monotonically; the estimate is then the finest value),
    ``limit``, ``chosen`` (the value at the chosen step, time constant and armature of
    ``params``), ``err_chosen_pct`` and ``within`` (|err| <= :data:`TOLERANCE_PCT`); ``spread_pct``
    is the range of the metric over the whole design relative to the limit."""
    keys = ["robot", "role", *snake_grid.GAIT_COLUMNS]
    rows = []
    for key, g in study.groupby(keys, sort=False):
        for m in metrics:
            by = g.set_index(["step_s", "timeconst_s", "armature_kgm2"])[m]
            steps = sorted(g.step_s.unique(), reverse=True)
            tcs = sorted(g.timeconst_s.unique(), reverse=True)
            arms = sorted(g.armature_kgm2.unique(), reverse=True)
            l1, p_step = {}, {}
            for tc in tcs:
                for arm in arms:
                    p, est = richardson(*[float(by.loc[(d, tc, arm)]) for d in steps[-3:]])
                    l1[tc, arm], p_step[tc, arm] = est, p
            l2, p_tc = {}, {}
            for arm in arms:
                p, est = richardson(*[l1[tc, arm] for tc in tcs[-3:]])
                l2[arm], p_tc[arm] = est, p
            p_arm, limit = richardson(*[l2[arm] for arm in arms[-3:]])
            chosen = float(
                by.loc[(params.physics_dt_s, params.limit_timeconst_s, params.armature_kgm2)]
            )
            err = 100 * (chosen / limit - 1) if limit else np.nan
            rows.append(
                {
                    **dict(zip(keys, key, strict=True)),
                    "metric": m,
                    "order_step": p_step[params.limit_timeconst_s, params.armature_kgm2],
                    "order_timeconst": p_tc[params.armature_kgm2],
                    "order_armature": p_arm,
                    "limit": limit,
                    "chosen": chosen,
                    "err_chosen_pct": err,
                    "within": bool(abs(err) <= TOLERANCE_PCT),
                    "spread_pct": 100 * (g[m].max() - g[m].min()) / abs(limit) if limit else np.nan,
                    "unstable": int(g.unstable.sum()),
                }
            )
    return pd.DataFrame(rows)


def series_convergence(
    study: pd.DataFrame, metrics: tuple[str, ...] = CROSSED_METRICS
) -> pd.DataFrame:
    """Per robot and metric of a :func:`zero_armature_study`: the values over the time
    constants (largest first), the observed order and Richardson estimate of the time constant
    -> 0 limit (:func:`richardson`), and ``converges``: the last change under
    :data:`TOLERANCE_PCT` of the finest value and no larger than the one before it (a series
    flat to round-off converges without an order; one whose changes grow does not)."""
    rows = []
    for kind, g in study.groupby("robot", sort=False):
        g = g.sort_values("timeconst_s", ascending=False)
        for m in metrics:
            f = g[m].to_numpy(float)
            p, est = richardson(*f[-3:])
            last = 100 * abs(f[-1] - f[-2]) / abs(f[-1]) if f[-1] else np.nan
            before = 100 * abs(f[-2] - f[-3]) / abs(f[-1]) if f[-1] else np.nan
            rows.append(
                {
                    "robot": kind,
                    "metric": m,
                    "values": ", ".join(f"{v:.4g}" for v in f),
                    "timeconsts_ms": ", ".join(f"{1e3 * t:g}" for t in g.timeconst_s),
                    "order": p,
                    "richardson": est,
                    "last_change_pct": last,
                    "converges": bool(last <= TOLERANCE_PCT and last <= max(before, 1e-9)),
                }
            )
    return pd.DataFrame(rows)


def halving_change_pct(study: pd.DataFrame, params: twin.SnakeParams) -> float:
    """The largest change (%) of V or eq. 6 per control step over the headline gaits of a
    :func:`crossed_study` when the chosen physics step is halved (chosen stop time constant and
    armature)."""
    at = study[
        np.isclose(study.timeconst_s, params.limit_timeconst_s)
        & np.isclose(study.armature_kgm2, params.armature_kgm2)
    ]
    keys = ["robot", "role"]
    a = at[np.isclose(at.step_s, params.physics_dt_s)].set_index(keys)
    b = at[np.isclose(at.step_s, params.physics_dt_s / 2)].set_index(keys)
    if a.empty or b.empty:
        raise ValueError("the study has no runs at the chosen step and its half")
    return float(max((100 * (b[m] / a[m] - 1)).abs().max() for m in ("speed_m_s", "power_w")))


@dataclass(frozen=True)
class HeadlineConvergence:
    """Notebook 06's convergence section: the headline gaits (:func:`headline_gaits`), the
    crossed study on them and its armature-0 series (both cached), the crossed limits, the
    armature-0 series' verdicts, the largest change (%) when the chosen step is halved, and the
    diagonal series (step and stop to 0 together, cached) with its limits (both empty when the
    chosen setting is not on the diagonal: its stop not two of its steps, or not in the series)."""

    gaits: pd.DataFrame
    study: pd.DataFrame
    zero: pd.DataFrame
    limits: pd.DataFrame
    zero_series: pd.DataFrame
    max_change_pct: float
    diagonal: pd.DataFrame
    diagonal_limits: pd.DataFrame


def headline_convergence(
    grid: pd.DataFrame, v_m_s: float, sizes: ConvergenceSizes, params: twin.SnakeParams
) -> HeadlineConvergence:
    """The :class:`HeadlineConvergence` of the gaits that ``grid`` picks at ``v_m_s``; the two
    studies come from ``data/`` when this code ran them on these gaits and sizes before."""
    gaits = headline_gaits(grid, v_m_s, sizes.neighbours)
    key = {"params": params.as_dict(), "sizes": sizes.__dict__, "gaits": gaits.to_dict("list")}
    study = cache.frame(
        "snake_crossed_convergence",
        key,
        lambda: crossed_study(gaits, sizes, params),
        system="snake",
    )
    zero = cache.frame(
        "snake_zero_armature",
        key,
        lambda: zero_armature_study(gaits, sizes, params),
        system="snake",
    )
    on_diagonal = np.isclose(params.limit_timeconst_s, 2 * params.physics_dt_s) and any(
        np.isclose(d, params.physics_dt_s) for d in sizes.diagonal_steps_s
    )
    diagonal = (
        cache.frame(
            "snake_diagonal_convergence",
            key,
            lambda: diagonal_study(gaits, sizes, params),
            system="snake",
        )
        if on_diagonal
        else pd.DataFrame()
    )
    return HeadlineConvergence(
        gaits,
        study,
        zero,
        crossed_limits(study, params),
        series_convergence(zero),
        halving_change_pct(study, params),
        diagonal,
        diagonal_limits(diagonal, params) if on_diagonal else pd.DataFrame(),
    )
