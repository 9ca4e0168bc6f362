"""Notebook 06's PPO rows (Li et al. 2023, Figs 5-6): convergence, the baselines, the R2
policies' speed and power against the grid's contour, R1 against R2, and the paper-budget
runs on record.

Each function takes the runs' tables and returns ``list[Row]`` of :mod:`octolib.core.report`;
``tests/test_snake_rl.py`` flips each measured verdict.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from octolib.core.report import Row, row
from octolib.snake import analysis

PPO_SPEED_TOL = 0.10  # the trained R2 policy's forward speed within 10 % of its target
PPO_POWER_BAND = (1 / 1.1, 2.0)  # P_ppo / P_contour: "near the grid's lower contour" (Fig. 6)


#: words for a hyperparameter in figures and rows (a field name is for code, not for readers)
DISPLAY_NAMES = {"log_std_init": "initial log action std"}


def setting_words(variant: str) -> str:
    """A record's PPO-settings variant (:func:`octolib.snake.ppo_record.variant`, such as
    ``"_log_std_init-4"``) in words (``"initial log action std -4"``); "" stays ""."""
    from octolib.snake.ppo_train import Hyper

    names = sorted(Hyper().as_dict(), key=len, reverse=True)
    out, rest = [], str(variant)
    while rest.startswith("_"):
        k = next((n for n in names if rest.startswith(f"_{n}")), None)
        if k is None:
            return str(variant).lstrip("_")
        rest = rest[len(k) + 1 :]
        nxt = [rest.find(f"_{n}") for n in names if rest.find(f"_{n}") > 0]
        cut = min(nxt) if nxt else len(rest)
        out.append(f"{DISPLAY_NAMES.get(k, k.replace('_', ' '))} {rest[:cut]}")
        rest = rest[cut:]
    return ", ".join(out)


def _spread(x: pd.Series, spec: str = ".4g") -> str:
    """Mean over seeds and, with several, their range."""
    x = pd.Series(x, dtype=float)
    if len(x) == 1:
        return f"{x.iloc[0]:{spec}} (1 seed)"
    return f"{x.mean():{spec}} (seeds {x.min():{spec}}-{x.max():{spec}}, n={len(x)})"


def grid_best_gait(grid: pd.DataFrame, robot: str, v_m_s: float, tol: float = PPO_SPEED_TOL):
    """The grid's cheapest stable open-loop gait within ``tol`` x ``v_m_s`` of ``v_m_s``
    (widened by :func:`octolib.snake.analysis.cheapest_near` if none is)."""
    return analysis.cheapest_near(grid[grid.robot == robot], v_m_s, tol * v_m_s)


def contour_ratio(test: pd.Series, contours: dict) -> float:
    """P_ppo / P_contour(V_ppo): the policy's eq. 6 power over the grid's lower contour at the
    policy's eq. 5 speed (NaN where the contour does not reach that speed)."""
    p = analysis.contour_power(contours[test.robot], float(test.speed_m_s))[0]
    return float(test.power_w / p) if np.isfinite(p) and p > 0 else float("nan")


def _converge_row(tests: pd.DataFrame, budget: str, suffix: str) -> Row:
    """Every run plateaus: over the last 20 % of iterations the mean episode return changes by
    less than 5 % either way."""
    conv = tests.converged
    per_run = ", ".join(
        f"{t.robot} {t.reward} s{int(t.seed)}: "
        + ("plateau" if t.converged else ("falling" if t.rel_rise < 0 else "rising"))
        + (f" ({100 * t.rel_rise:+.0f} %)" if np.isfinite(t.rel_rise) else " (too short)")
        for t in tests.itertuples()
    )
    return row(
        "PPO runs converge (over the last 20 % of iterations the mean episode return changes "
        "< 5 %)" + suffix,
        "converged after 500 iterations",
        f"{int(conv.sum())}/{len(conv)}",
        "runs",
        kind="measured",
        holds=bool(conv.all()),
        note=f"{per_run}; {budget}",
    )


def _baselines_row(tests: pd.DataFrame, base: pd.DataFrame, suffix: str) -> Row:
    """Every trained policy's test return on its own reward above the better baseline's."""
    beats, detail = [], []
    for t in tests.itertuples():
        own = getattr(t, f"return_{t.reward}")
        b = base[base.robot == t.robot][f"return_{t.reward}"]
        beats.append(bool(len(b) and own > b.max()))
        detail.append(f"{t.robot} {t.reward} s{int(t.seed)}: {own:.4g} vs {b.max():.4g}")
    return row(
        "Trained PPO beats zero torque and a random policy on its own reward" + suffix,
        "rising curves",
        f"{sum(beats)}/{len(beats)}",
        "runs",
        kind="measured",
        holds=bool(beats and all(beats)),
        note="test return from rest, trained vs the better baseline: " + "; ".join(detail),
    )


def _speed_row(t: pd.DataFrame, k: str, v_target: float, budget: str, suffix: str) -> Row:
    """Robot ``k``'s R2 runs ``t``: every forward CoM speed within 10 % of ``v_target``."""
    ok = bool(((t.vel_x_m_s - v_target).abs() <= PPO_SPEED_TOL * v_target).all())
    conv_note = "converged" if t.converged.all() else "NOT converged"
    return row(
        f"{k} PPO R2 swims forward at the target {v_target} m/s within 10 %" + suffix,
        v_target,
        _spread(t.vel_x_m_s),
        "m/s",
        kind="measured",
        holds=ok,
        note=f"mean forward CoM velocity of the test from rest; eq. 5 speed "
        f"{_spread(t.speed_m_s)} m/s; {conv_note}; {budget}",
    )


def _power_row(
    t: pd.DataFrame,
    k: str,
    grid: pd.DataFrame,
    contours: dict,
    v_target: float,
    speed_ok: bool,
    suffix: str,
) -> Row:
    """Robot ``k``'s R2 runs ``t``: power over the contour's at their speed in
    :data:`PPO_POWER_BAND`; judged only where the speed row ``speed_ok`` holds."""
    conv_note = "converged" if t.converged.all() else "NOT converged"
    ratios = t.apply(lambda r: contour_ratio(r, contours), axis=1)
    gait = grid_best_gait(grid, k, v_target)
    lo, hi = PPO_POWER_BAND
    fin = np.isfinite(ratios)
    gait_note = (
        f"P_ppo {_spread(1e6 * t.power_w, '.3g')} uW; grid's best open-loop gait near "
        f"{v_target} m/s: omega {gait.omega:g}, A {gait.amplitude:g}, phi {gait.phi_deg:g} "
        f"deg at {gait.speed_m_s:.4f} m/s, {1e6 * gait.power_w:.3g} uW; {conv_note}"
    )
    return row(
        f"{k} PPO R2 power / the grid's lower contour at its speed" + suffix,
        "near the lower contour (Fig. 6)",
        _spread(ratios[fin], ".3g") if fin.any() else "contour not reached",
        "x",
        kind="measured",
        holds=bool(fin.all() and ((ratios >= lo) & (ratios <= hi)).all()) if speed_ok else None,
        note=(
            f"holds within {lo:.2f}-{hi:g}x; "
            if speed_ok
            else "not judged: the policy does not swim at the target speed; "
        )
        + gait_note,
    )


def _reward_rows(tests: pd.DataFrame, kinds: list[str], budget: str, suffix: str) -> list[Row]:
    """ "R2 faster than R1" and "R1 cheaper than R2" on the seeds' mean, for every robot in
    ``kinds``; judged only when every run they compare converged, absent when a pair lacks
    runs."""
    m = tests.groupby(["robot", "reward"])[["speed_m_s", "power_w"]]
    judged = all(
        len(tests[(tests.robot == k) & (tests.reward == rk)])
        and tests[(tests.robot == k) & (tests.reward == rk)].converged.all()
        for k in kinds
        for rk in ("R1", "R2")
    )
    out = []
    who = "both robots" if len(kinds) == 2 else ", ".join(f"the {k} robot" for k in kinds)
    for claim, col, unit, scale in (
        (f"R2 finds faster gaits than R1 ({who})", "speed_m_s", "m/s", 1.0),
        (f"R1 finds cheaper gaits than R2 ({who})", "power_w", "uW", 1e6),
    ):
        if not kinds or not all((k, rk) in m.groups for k in kinds for rk in ("R1", "R2")):
            continue
        mean = m.mean()[col]
        if col == "speed_m_s":
            ok = all(mean[(k, "R2")] > mean[(k, "R1")] for k in kinds)
        else:
            ok = all(mean[(k, "R1")] < mean[(k, "R2")] for k in kinds)
        ours = "; ".join(
            f"{k}: R1 {_spread(scale * m.get_group((k, 'R1'))[col], '.3g')}, "
            f"R2 {_spread(scale * m.get_group((k, 'R2'))[col], '.3g')}"
            for k in kinds
        )
        what = "speed (eq. 5)" if col == "speed_m_s" else "power (eq. 6)"
        out.append(
            row(
                claim + suffix,
                "yes",
                ours,
                unit,
                kind="measured",
                holds=ok if judged else None,
                note=f"mean test {what} over seeds; {budget}"
                if judged
                else f"not judged: not every run converged; {budget}",
            )
        )
    return out


def ppo(
    results: pd.DataFrame,
    grid: pd.DataFrame,
    contours: dict,
    v_target: float,
    budget: str,
    suffix: str = "",
) -> list[Row]:
    """PPO (Figs 5-6): ``results`` rows ``what`` = "test" (one per robot, reward, seed, with
    ``converged``, ``return_R1``/``return_R2``) and the baselines "zero torque" and "random"
    (per robot). Rows: convergence; beating both baselines on the policy's own reward; the
    R2 policies' forward speed within 10 % of ``v_target``; their power against the grid's
    contour; "R2 faster than R1" and "R1 cheaper than R2", judged only when every run they
    compare converged. ``budget`` says how long the runs trained; ``suffix`` is appended
    to every claim (the record's rows)."""
    tests = results[results.what == "test"].copy()
    base = results[results.what.isin(["zero torque", "random"])]
    tests["converged"] = tests["converged"].astype(bool)
    kinds = [k for k in ("soft", "rigid") if k in set(tests.robot)]
    out = [_converge_row(tests, budget, suffix), _baselines_row(tests, base, suffix)]
    for k in kinds:
        t = tests[(tests.robot == k) & (tests.reward == "R2")]
        if t.empty:
            continue
        speed = _speed_row(t, k, v_target, budget, suffix)
        out += [speed, _power_row(t, k, grid, contours, v_target, bool(speed.held), suffix)]
    return out + _reward_rows(tests, kinds, budget, suffix)


def ppo_record(
    table: pd.DataFrame | None,
    grid: pd.DataFrame,
    contours: dict,
    v_target: float,
    describe: str,
) -> list[Row]:
    """:func:`ppo` on the paper-budget runs on record (:mod:`octolib.snake.ppo_record`);
    rows of a stale record (another twin or env) are shown, not judged."""
    if table is None or table.empty:
        return [
            row(
                "PPO at the paper's budget (500 iterations), on record",
                "converged after 500 iterations",
                "not recorded",
                "",
                kind="not-comparable",
                note="no data/paper/snake_ppo/ record; python -m octolib.snake.ppo_record makes it",
            )
        ]
    # a partial run has not trained "after 500 iterations": its plateau is not convergence
    partial = (table.what == "test") & (table.status != "finished")
    table = table.assign(converged=table.converged.where(~partial, False))
    if "variant" not in table:
        table = table.assign(variant="")
    table = table.assign(variant=table.variant.fillna(""))
    base = table[table.what != "test"]
    variants = sorted(set(table.variant[table.what == "test"]), key=lambda v: (v != "", v))
    rows: list[Row] = []
    for v in variants:
        tests = table[(table.what == "test") & (table.variant == v)]
        steps = ", ".join(
            f"{t.robot} {t.reward} s{int(t.seed)} {int(t.timesteps):,} ({t.status})"
            for t in tests.itertuples()
        )
        suffix = ", on record" + (f", PPO setting {setting_words(v)} (ours)" if v else "")
        group = ppo(
            pd.concat([tests, base], ignore_index=True),
            grid,
            contours,
            v_target,
            f"on record: {steps}",
            suffix,
        )
        if not bool(tests.current.all()):
            group = [
                replace(
                    r,
                    holds="n/a",
                    note=f"not judged: the record is not this twin's/env's; {describe}; {r.note}",
                )
                if r.kind == "measured"
                else r
                for r in group
            ]
        rows += group
    return rows
