"""Convergence of the twin in its numerical knobs.

V and P of reference gaits as one knob of :class:`~octolib.snake.twin.SnakeParams` moves:
the physics step (halved three or more times, at the chosen stop time constant), the stop
softness (solref time constant halved towards the hard stop, at a fine step), the rotor
inertia (armature) down to the slice's own inertia and to zero (each with its own step -> 0
limit), and the integrator. :func:`knob_study` runs the gaits at
each value; :func:`richardson` gives the observed order and the extrapolated value from
three values in ratio 2 (:func:`richardson_table`: for the step and the time constant).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.snake import grid as snake_grid
from octolib.snake import modes
from octolib.snake import twin as snake

METRICS = ("speed_m_s", "power_w", "power_seg_w")


def knob_study(
    kind: snake.Kind,
    params: snake.SnakeParams,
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


@dataclass(frozen=True)
class ConvergenceSizes:
    """Reference gaits (omega rad/s, A paper units, phi deg), run length and knob values."""

    gaits: tuple[tuple[float, float, float], ...]
    control_steps: int
    steps_s: tuple[float, ...]  # physics steps, in ratio 2, coarsest first (the chosen one)
    #: kg m^2, each run at ``armature_steps_s`` (its own step -> 0 limit): the slice's own
    #: inertia about its hinge (:func:`octolib.snake.modes.slice_inertia_kgm2`, the most a
    #: DEA's own inertia can add) and 0 (MuJoCo's default: the slices alone)
    armatures: tuple[float, ...]
    limit_timeconsts_s: tuple[float, ...]  # in ratio 2 below the chosen one, at solref_step_s
    solref_step_s: float  # fine enough that the smallest time constant is >= 4 steps
    integrators: tuple[str, ...]  # besides the chosen one, each at integrator_steps_s
    #: per robot, the steps the other integrators run at (the chosen step first): their
    #: V and P are judged against the chosen integrator's step -> 0 limit at the finest
    #: (implicitfast costs 20-40 times Euler per soft step, so the soft robot's stay short)
    integrator_steps_s: tuple[tuple[str, tuple[float, ...]], ...] = ()
    #: physics steps (ratio 2, coarsest first) of every armature of ``armatures``: fine
    #: enough for the local hinge mode sqrt(k / J) at J = the slice's inertia alone
    armature_steps_s: tuple[float, ...] = ()


SIZES = {
    "quick": ConvergenceSizes(
        ((1.6, 1.0, 72.0),),
        150,
        (0.0025, 0.00125, 0.000625),
        (modes.slice_inertia_kgm2(), 0.0),
        (0.0025, 0.00125),
        0.0003125,
        ("implicitfast",),
        (("soft", (0.0025,)), ("rigid", (0.0025, 0.000625))),
        (0.000625, 0.0003125, 0.00015625),
    ),
    "standard": ConvergenceSizes(
        ((1.6, 0.6, 72.0), (1.6, 1.0, 72.0), (3.1, 0.8, 72.0)),
        500,
        (0.0025, 0.00125, 0.000625, 0.0003125),
        (modes.slice_inertia_kgm2(), 0.0),
        (0.0025, 0.00125),
        0.0003125,
        ("implicitfast",),
        (("soft", (0.0025,)), ("rigid", (0.0025, 0.0003125))),
        (0.0003125, 0.00015625, 0.000078125),
    ),
}
SIZES["paper"] = SIZES["standard"]


def sizes_for(profile: str) -> ConvergenceSizes:
    if profile not in SIZES:
        raise ValueError(f"unknown profile {profile!r}: expected one of {list(SIZES)}")
    return SIZES[profile]


def stable_step_s(params: snake.SnakeParams, steps_s: tuple[float, ...]) -> tuple[float, ...]:
    """The steps of ``steps_s`` that resolve the soft robot's local hinge mode
    (omega_local dt < 1.5; semi-implicit Euler on an explicit spring is stable below 2)."""
    w = modes.analytic_modes(params)["hinge_local"]
    return tuple(d for d in steps_s if w * d < 1.5)


def study(sizes: ConvergenceSizes, params: snake.SnakeParams, nthread: int | None = None):
    """Every knob of :class:`ConvergenceSizes` on both robots: the physics step at the
    chosen armature and stop time constant, and at each other armature (at
    ``armature_steps_s``, those that resolve its local hinge mode), the stop time constant
    halved towards the hard stop (at ``solref_step_s``) and the other integrators (at
    ``integrator_steps_s``). Columns of :func:`knob_study` plus
    ``armature`` and ``base_step_s`` (the step the knob was varied at); integrator values
    are strings."""
    g = pd.DataFrame(sizes.gaits, columns=snake_grid.GAIT_COLUMNS)
    n = sizes.control_steps
    out = []
    for kind in ("soft", "rigid"):
        for arm in (params.armature_kgm2, *sizes.armatures):
            p = params.with_(armature_kgm2=arm)
            steps = sizes.steps_s if arm == params.armature_kgm2 else sizes.armature_steps_s
            if kind == "soft":
                steps = stable_step_s(p, steps)
            if steps:
                r = knob_study(kind, p, g, "physics_dt_s", steps, n, nthread)
                out.append(r.assign(armature=arm, base_step_s=np.nan))
        ps = params.with_(physics_dt_s=sizes.solref_step_s)
        vals = (params.limit_timeconst_s, *sizes.limit_timeconsts_s)
        r = knob_study(kind, ps, g, "limit_timeconst_s", vals, n, nthread)
        out.append(r.assign(armature=params.armature_kgm2, base_step_s=sizes.solref_step_s))
        for dt in dict(sizes.integrator_steps_s).get(kind, (params.physics_dt_s,)):
            pi = params.with_(physics_dt_s=dt)
            r = knob_study(kind, pi, g, "integrator", sizes.integrators, n, nthread)
            out.append(r.assign(armature=params.armature_kgm2, base_step_s=dt))
    df = pd.concat(out, ignore_index=True)
    df["value"] = df["value"].astype(str)
    return df


def armature_table(df: pd.DataFrame, params: snake.SnakeParams) -> pd.DataFrame:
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


def chosen_step_table(df: pd.DataFrame, params: snake.SnakeParams) -> pd.DataFrame:
    """:func:`step_table` of the step study at the chosen armature."""
    st = df[(df.knob == "physics_dt_s") & (df.armature == params.armature_kgm2)].copy()
    st["value"] = st.value.astype(float)
    return step_table(st, params.physics_dt_s)


def stop_table(df: pd.DataFrame, params: snake.SnakeParams) -> pd.DataFrame:
    """:func:`richardson_table` of the stop time constant study: the chosen time constant
    against the hard-stop limit (time constant -> 0) at the study's fine step."""
    st = df[df.knob == "limit_timeconst_s"].copy()
    st["value"] = st.value.astype(float)
    return richardson_table(st, "limit_timeconst_s", params.limit_timeconst_s)
