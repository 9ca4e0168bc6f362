"""Notebook 04's checks of its own runs: the timestep (convergence, repeatability, the step's
bias against the run-to-run spread), stability, and the straight walk across servo speeds.

One row, one function (as in :mod:`octolib.biped.claims`, whose tolerance and helpers these
share); the group functions list them in the claims table's order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from octolib.biped.claims import _num, reading_label
from octolib.biped.params import CHECK_STEPS_S
from octolib.core.report import Row, row


# -- the timestep ------------------------------------------------------------------------------
def step_converged(
    case: str, speeds: tuple[float, float, float], steps_s: tuple[float, float, float]
) -> Row:
    """Check: the mean speeds ``speeds`` at the three ``steps_s`` (coarse to fine, each half
    the last) converge. Monotone: the observed order ``p = log2(|v1 - v2| / |v2 - v3|)`` and
    the Richardson estimate ``v3 + (v3 - v2) / (2^p - 1)``; it holds if the chosen (coarsest)
    step lies within 2 % of it. Oscillatory (the differences change sign): no order exists,
    and it holds only if all three speeds lie within 2 % of the finest (the spread bounds the
    error)."""
    v1, v2, v3 = speeds
    d12, d23 = v1 - v2, v2 - v3
    monotone = d12 * d23 > 0
    p = float(np.log2(abs(d12) / abs(d23))) if monotone else float("nan")
    v_star = v3 + (v3 - v2) / (2**p - 1) if monotone and p > 0 else float("nan")
    ref = max(abs(v3), 1e-9)
    if np.isfinite(v_star):
        err = abs(v1 - v_star) / max(abs(v_star), 1e-9) * 100
        how = f"observed order {p:.2f}, Richardson {v_star:.3f} cm/s"
    elif monotone:  # monotone but not converging (order <= 0)
        err, how = float("nan"), f"observed order {p:.2f}: not converging"
    else:
        err = max(abs(v1 - v3), abs(v2 - v3)) / ref * 100
        how = "not monotone (oscillatory): no order; error bounded by the spread"
    return row(
        f"timestep converged ({reading_label(case)}): chosen {steps_s[0] * 1e3:g} ms within 2 %",
        "< 2",
        _num(err, "not converging over the three steps"),
        "%",
        kind="check",
        holds=bool(np.isfinite(err) and err < 2),
        note=f"{', '.join(f'{s * 1e3:g}' for s in steps_s)} ms: "
        f"{v1:.3f}, {v2:.3f}, {v3:.3f} cm/s; {how}",
    )


def convergence(
    speeds: Mapping[str, tuple[float, float, float]], steps_s: tuple[float, float, float]
) -> list[Row]:
    """Timestep convergence per case (``speeds[case]`` = mean speeds at the three
    ``steps_s``, coarse to fine, each half the last), as a check (:func:`step_converged`)."""
    return [step_converged(case, v, steps_s) for case, v in speeds.items()]


def repeatable(
    case: str, by_step: Mapping[float, Sequence[float]], eps_mm: float, chosen_s: float
) -> Row:
    """Check: is the walk the robot's or the integrator's? ``by_step[step_s]`` = mean speeds
    of the same walk, as configured and with every cable's pull moved by a normal draw of sd
    ``eps_mm`` (a micrometre: far below anything a servo resolves). At the chosen step the
    spread (max - min) stays below 2 % of the mean |speed|, the step check's own tolerance;
    otherwise a single run's speed is one draw of a chaotic trajectory and no step
    convergence of it can be read. The note gives the spread and mean at every step, so a
    spread that shrinks with the step says the chaos is the integrator's."""
    parts, chosen = [], float("nan")
    for step_s in sorted(by_step, reverse=True):
        v = np.asarray(by_step[step_s], float)
        spread = (v.max() - v.min()) / max(abs(v.mean()), 1e-9) * 100
        if np.isclose(step_s, chosen_s):
            chosen = spread
        parts.append(
            f"{step_s * 1e3:g} ms: {v.min():.3f} to {v.max():.3f} cm/s "
            f"(mean {v.mean():.3f}, spread {spread:.1f} %)"
        )
    n = min(len(v) for v in by_step.values())
    return row(
        f"walk repeatable at the chosen {chosen_s * 1e3:g} ms ({reading_label(case)}): "
        f"{eps_mm * 1e3:g} um of cable moves the speed by < 2 %",
        "< 2",
        _num(chosen, "no run at the chosen step"),
        "% spread",
        kind="check",
        holds=bool(np.isfinite(chosen) and chosen < 2),
        note=f"{n} runs per step (as configured and {n - 1} perturbed); " + "; ".join(parts),
    )


def repeatability(
    speeds: Mapping[str, Mapping[float, Sequence[float]]], eps_mm: float, chosen_s: float
) -> list[Row]:
    """Per case of ``speeds[case][step_s]``, :func:`repeatable`."""
    return [repeatable(case, by_step, eps_mm, chosen_s) for case, by_step in speeds.items()]


def _se(v: np.ndarray) -> float:
    """Standard error of the mean of ``v`` (nan for one value)."""
    return v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")


def unbiased_step(case: str, by_step: Mapping[float, Sequence[float]], chosen_s: float) -> Row:
    """Check: is the chosen step's error smaller than the walk's own run-to-run spread? For a
    walk whose speed a micrometre of cable moves, a single run cannot converge in the step;
    its distribution can. ``by_step`` as in :func:`repeatable`. The change of the mean speed
    from the chosen step to half of it is below the larger of 2 % of the mean (the step
    checks' tolerance, for a repeatable walk) and the standard deviation of the runs at the
    chosen step (for a chaotic one: a run at the chosen step is then as likely as one at half
    the step). The note gives the means with their standard errors."""
    steps = sorted(by_step, reverse=True)
    i = next((k for k, st in enumerate(steps) if np.isclose(st, chosen_s)), None)
    if i is None or i + 1 >= len(steps):
        bias, sd, floor = float("nan"), float("nan"), float("nan")
        note = "no runs at the chosen and half step"
    else:
        vc = np.asarray(by_step[steps[i]], float)
        vf = np.asarray(by_step[steps[i + 1]], float)
        bias = abs(vc.mean() - vf.mean())
        sd = float(vc.std(ddof=1)) if len(vc) > 1 else float("nan")
        floor = max(sd, 0.02 * abs(vc.mean()))
        note = (
            f"{len(vc)} runs per step; mean {vc.mean():.3f} +- {_se(vc):.3f} cm/s at "
            f"{steps[i] * 1e3:g} ms, {vf.mean():.3f} +- {_se(vf):.3f} at "
            f"{steps[i + 1] * 1e3:g} ms (+- one standard error); run sd {sd:.3f}"
        )
    return row(
        f"step error within 2 % or the run-to-run spread ({reading_label(case)}): change of the "
        f"mean speed from {chosen_s * 1e3:g} ms to half of it",
        "< max(2 %, run sd)",
        f"{bias:.3f} vs {floor:.3f} ("
        + (f"2 % of the mean; run sd {sd:.3f})" if floor > sd else "one run's sd)")
        if np.isfinite(bias) and np.isfinite(sd)
        else "not measured (needs two runs at the chosen step and its half)",
        "cm/s",
        kind="check",
        holds=bool(np.isfinite(bias) and np.isfinite(sd) and bias < floor),
        note=note,
    )


def step_bias(speeds: Mapping[str, Mapping[float, Sequence[float]]], chosen_s: float) -> list[Row]:
    """Per case of ``speeds[case][step_s]``, :func:`unbiased_step`."""
    return [unbiased_step(case, by_step, chosen_s) for case, by_step in speeds.items()]


def step_checks(
    speeds: Mapping[str, Mapping[float, Sequence[float]]],
    steps_s: tuple[float, float, float],
    eps_mm: float,
) -> list[Row]:
    """Every timestep row of notebook 04 from one table: ``speeds[case][step_s]`` = mean
    speeds at each of the three ``steps_s`` (the chosen step first), the run as configured
    first, then its runs with the pulls moved by ``eps_mm``. The rows: :func:`convergence` of
    the configured run, :func:`repeatability`, :func:`convergence` of the runs' mean, and
    :func:`step_bias`."""
    single = {k: tuple(float(by[s][0]) for s in steps_s) for k, by in speeds.items()}
    n = min(len(v) for by in speeds.values() for v in by.values())
    means = {
        f"{k}, mean of {n} runs": tuple(float(np.mean(by[s])) for s in steps_s)
        for k, by in speeds.items()
    }
    return (
        convergence(single, steps_s)
        + repeatability(speeds, eps_mm, steps_s[0])
        + convergence(means, steps_s)
        + step_bias(speeds, steps_s[0])
    )


# -- stability ---------------------------------------------------------------------------------
def stable(max_tilt_deg: float, all_stable: bool) -> Row:
    """Check: no run tipped over or blew up; the value is the largest tilt of any run."""
    return row(
        "no run tips over or blows up",
        "stable",
        f"max tilt {max_tilt_deg:.1f} deg",
        "deg",
        kind="check",
        holds=bool(all_stable),
    )


def halved_step(
    case: str, v_coarse: float, v_fine: float, cycles: int, steps_s: tuple[float, float]
) -> Row:
    """Check: halving the timestep (``steps_s``: the chosen step, then half of it) changes
    the case's mean speed by < 5 %."""
    change = abs(v_fine - v_coarse) / max(abs(v_coarse), 1e-9) * 100
    at = " and ".join(f"{s * 1e3:g}" for s in steps_s)
    return row(
        f"halving the timestep changes mean speed by < 5 % ({reading_label(case)})",
        "< 5",
        _num(change),
        "%",
        kind="check",
        holds=bool(change < 5),
        note=f"{cycles} cycles at {at} ms: {v_coarse:.3f} vs {v_fine:.3f} cm/s",
    )


def physics(
    max_tilt_deg: float,
    all_stable: bool,
    timestep: Mapping[str, tuple[float, float]],
    cycles: int,
    steps_s: tuple[float, float] = CHECK_STEPS_S[:2],
) -> list[Row]:
    """No run tips over; per bend reading (flat floor) and per extra case (a key that is not a
    reading, e.g. ``"sand floor"``), halving the timestep (``steps_s``: the chosen step, then
    half of it) changes the mean speed by < 5 % (checks). ``timestep[key] = (speed at the
    chosen step, speed at half of it)``."""
    return [stable(max_tilt_deg, all_stable)] + [
        halved_step(case, v_coarse, v_fine, cycles, steps_s)
        for case, (v_coarse, v_fine) in timestep.items()
    ]


# -- servo speed -------------------------------------------------------------------------------
def _by_servo(g: pd.DataFrame) -> pd.DataFrame:
    """One period's runs averaged per servo speed: mean and sd of the speed, the number of
    runs, the mean late and whole on-floor shares of the swing, the lowest clearance (mm)."""
    by = g.groupby("servo_speed_deg_s", sort=True)
    return pd.DataFrame(
        {
            "mean": by["mean_speed_cm_s"].mean(),
            "sd": by["mean_speed_cm_s"].std(ddof=1),
            "n": by["mean_speed_cm_s"].size(),
            "late": by["late_on_floor_share"].mean(),
            "on": by["on_floor_share"].mean(),
            "clear": by["min_clearance_mm"].min(),
        }
    )


def forward_every_servo(agg: pd.DataFrame, period_s: float, which: str) -> Row:
    """Measured: at motion period ``period_s`` the straight walk goes forward at every servo
    speed of ``agg`` (:func:`_by_servo`) and its slowest mean keeps half the fastest."""
    v = agg["mean"].to_numpy(float)
    speeds = ", ".join(
        f"{'ideal' if not np.isfinite(s) else f'{s:.0f}'}: {r['mean']:.2f}"
        + (f" +- {r['sd']:.2f}" if r["n"] > 1 else "")
        for s, r in agg.iterrows()
    )
    runs_each = ", ".join(str(n) for n in sorted(set(agg["n"].astype(int))))
    ok = bool(len(v) > 1 and np.all(np.isfinite(v)) and np.all(v > 0) and v.min() >= 0.5 * v.max())
    return row(
        f"straight walk{which} forward for every servo speed, datasheet to ideal "
        f"(T = {period_s:g} s)",
        "walks forward",
        f"{np.nanmin(v):.2f} to {np.nanmax(v):.2f}",
        "cm/s",
        kind="measured",
        holds=ok,
        note=f"deg/s: cm/s (mean +- sd over {runs_each} runs each) = {speeds}; holds "
        "if every mean > 0 and the slowest >= half the fastest",
    )


def swing_clears(d: pd.Series, period_s: float, which: str) -> Row:
    """Measured: at the datasheet servo speed (``d``: its row of :func:`_by_servo`) the swing
    foot is on the floor for at most 10 % of the second half of its swings on average, and
    above it at its lowest in every run."""
    return row(
        f"swing foot leaves the ground{which} (T = {period_s:g} s, datasheet servo)",
        "leaves the ground",
        f"{d['late'] * 100:.0f} % on floor, min {d['clear']:.1f} mm",
        "",
        kind="measured",
        holds=bool(d["late"] <= 0.1 and d["clear"] > 0),
        note=f"whole swing on the floor {d['on'] * 100:.0f} %; over {int(d['n'])} "
        "runs, holds if <= 10 % of the late swing on the floor (mean) and min "
        "clearance > 0 (lowest)",
    )


def servo_robustness(runs: pd.DataFrame, datasheet_deg_s: float, gait: str = "") -> list[Row]:
    """Per motion period of ``runs`` (one row per run: period_s, servo_speed_deg_s,
    mean_speed_cm_s, late_on_floor_share, on_floor_share, min_clearance_mm; several runs of
    one servo speed are its trials, as configured and with the pulls moved by a micrometre):
    :func:`forward_every_servo` from ``datasheet_deg_s`` to ideal, and
    :func:`swing_clears` at the datasheet speed. ``gait`` (a gait table's name) goes into the
    claims' wording."""
    rows = []
    which = f" ({gait})" if gait else ""
    for T, g in runs.groupby("period_s", sort=True):
        agg = _by_servo(g[g["servo_speed_deg_s"] >= datasheet_deg_s - 1e-9])
        rows.append(forward_every_servo(agg, T, which))
        d = agg[np.isclose(agg.index.to_numpy(float), datasheet_deg_s)]
        if len(d):
            rows.append(swing_clears(d.iloc[0], T, which))
    return rows
