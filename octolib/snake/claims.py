"""Notebook 06's claims (Li et al. 2023) as rows of :mod:`octolib.core.report`.

Each function takes computed results (tables, dicts) and returns ``list[Row]``; every
``measured`` verdict is decided here, and ``tests/test_snake_claims.py`` shows for each one
an input where it holds and one where it does not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from octolib.core.report import Row, row
from octolib.snake import analysis, modes

PAPER_RATIO_PCT = 19.60
RATIO_TOLERANCE_POINTS = 5.0


def _fmt(x: float, spec: str = ".4g", missing: str = "not reached") -> str | float:
    return float(x) if np.isfinite(x) else missing


def run_note(n_gaits: int, control_steps: int, from_record: bool = False) -> str:
    """What every grid claim was computed on; says when runs are shorter than the paper's,
    and when the sub-grid's rows were read from the full grid on record."""
    short = "" if control_steps >= 1000 else " (shorter than the paper's 1,000: profile quick)"
    where = (
        " (rows read from this twin's full grid on record in data/paper/)" if from_record else ""
    )
    return f"{n_gaits} gaits x {control_steps} control steps per robot{short}{where}"


def headline(table: pd.DataFrame, v_m_s: float, note: str) -> list[Row]:
    """P_soft / P_rigid at ``v_m_s`` from :func:`octolib.snake.analysis.headline`, one row per
    (reading, method); holds if within 5 points of the paper's 19.60 %."""
    out = []
    for r in table.itertuples():
        ok = bool(
            np.isfinite(r.ratio_pct)
            and abs(r.ratio_pct - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS
        )
        amb = (
            "eq. 6 as printed sums |tau omega| over every actuated joint (60 soft hinges)"
            if r.reading == "per hinge"
            else "one actuator per segment, |tau_n sum omega_j| "
            "(the paper's action space has 5 actuators)"
        )
        out.append(
            row(
                f"P_soft / P_rigid at V = {v_m_s} m/s ({r.reading}, {r.method})",
                PAPER_RATIO_PCT,
                _fmt(r.ratio_pct, missing="a robot does not reach the speed"),
                "%",
                kind="measured",
                holds=ok,
                note=f"holds within {RATIO_TOLERANCE_POINTS:g} points; {amb}; {note}"
                + (f"; {r.note}" if r.note else ""),
            )
        )
    return out


def contour_comparison(
    speeds: np.ndarray, p_soft: np.ndarray, p_rigid: np.ndarray, note: str
) -> list[Row]:
    """Soft contour below rigid over the common speed range (holds at >= 95 % of speeds) and
    the gap P_rigid - P_soft growing with speed (upper vs lower quartile, positive)."""
    if len(speeds) == 0:
        return [
            row(
                "soft lower contour below rigid over the common speed range",
                "100",
                "no common speed range",
                "% of speeds",
                kind="measured",
                holds=False,
                note=note,
            ),
            row(
                "gap P_rigid - P_soft grows with speed",
                "grows",
                "no common speed range",
                "",
                kind="measured",
                holds=False,
                note=note,
            ),
        ]
    below = float(np.mean(p_soft < p_rigid))
    q1, q3 = len(speeds) // 4, 3 * len(speeds) // 4
    lo, hi = p_rigid[q1] - p_soft[q1], p_rigid[q3] - p_soft[q3]
    return [
        row(
            "soft lower contour below rigid over the common speed range",
            "100",
            100 * below,
            "% of speeds",
            kind="measured",
            holds=below >= 0.95,
            note=f"common range {speeds[0]:.4f}-{speeds[-1]:.4f} m/s; holds at >= 95 %; {note}",
        ),
        row(
            "gap P_rigid - P_soft grows with speed (upper vs lower quartile of common range)",
            "grows",
            f"{1e3 * lo:.4g} -> {1e3 * hi:.4g} mW",
            "",
            kind="measured",
            holds=bool(hi > lo > 0),
            note=f"at {speeds[q1]:.4f} and {speeds[q3]:.4f} m/s; "
            "holds if the gap is positive and larger at the faster speed",
        ),
    ]


def speed_variation(cv_speed: dict[str, float]) -> list[Row]:
    """Fig. 9: the rigid robot's CoM speed varies more than the soft one's."""
    return [
        row(
            "rigid CoM speed varies more than soft (selected gaits near 0.024 m/s)",
            "rigid > soft",
            f"CV rigid {cv_speed['rigid']:.3f}, soft {cv_speed['soft']:.3f}",
            "",
            kind="measured",
            holds=bool(cv_speed["rigid"] > cv_speed["soft"]),
            note="coefficient of variation (std/mean) of the CoM speed over the run's second half",
        )
    ]


def ablations(
    p_range: dict[float, float],
    v_range: float,
    p_torque: dict[float, float],
    v_torque: float,
    binding_pct: dict[float, float],
    note: str,
    p_low: dict[float, float] | None = None,
    v_low: float | None = None,
) -> list[Row]:
    """Fig. 7: 36 deg the most efficient range; the paper's torque limits 1-12 give similar
    contours at ``v_torque`` (spread below 10 %); limits that bind (below 1, ``p_low`` at
    ``v_low``, a speed they all reach) beside them."""
    best = min(p_range, key=p_range.get)
    paper_limits = {k: v for k, v in p_torque.items() if k in (1.0, 3.0, 6.0, 9.0, 12.0)}
    spread = (max(paper_limits.values()) / min(paper_limits.values()) - 1) * 100
    above2 = {k: v for k, v in p_torque.items() if k >= 2.0}
    spread_above2 = (max(above2.values()) / min(above2.values()) - 1) * 100
    low = {k: v for k, v in (p_low or {}).items()}
    rows = [
        row(
            "original rigid range 36 deg is the most efficient of 12/24/36/48",
            36,
            best,
            "deg",
            kind="measured",
            holds=bool(best == 36.0),
            note=f"least contour power at V = {v_range:.4f} m/s; {note}",
        ),
        row(
            "torque-limit contours 1/3/6/9/12 are similar",
            "similar",
            spread,
            "% spread",
            kind="check",
            holds=bool(spread < 10.0),
            note=f"at V = {v_torque:.4f} m/s; holds below 10 %; a check, not a finding: limits >= 2 "
            f"cannot bind (A <= 2) and the contour's cheap gaits have A below 1, so only limit 1 "
            f"could differ; it clips {binding_pct.get(1.0, float('nan')):.0f} % of the gaits "
            "(the binding limits 0.25 and 0.5 are the ablation that can bind, below)",
        ),
        row(
            "torque limits >= 2 cannot bind on Table 1 (A <= 2)",
            "0",
            spread_above2,
            "% spread",
            kind="check",
            holds=bool(spread_above2 < 1e-6),
            note="gait torque A sin(.) never exceeds 2, so these grids are identical",
        ),
    ]
    if low:
        rows.append(
            row(
                "contour power with torque limits that bind (0.25, 0.5; not in the paper)",
                "not tested",
                "; ".join(f"{k:g}: {1e3 * v:.4g} mW" for k, v in sorted(low.items())),
                "",
                kind="not-comparable",
                note=f"contour power at V = {v_low:.4f} m/s, which every limit reaches; "
                "limits that clip most gaits, "
                "added to show what a binding limit does; the paper's 1-12 cannot test it",
            )
        )
    return rows


def sensitivity(table: pd.DataFrame) -> list[Row]:
    """Soft cheaper than rigid at 0.024 m/s over every one-at-a-time change of the unknowns
    (per hinge, iso-speed); and which unknown moves the ratio most (no verdict)."""
    col = "ratio per hinge_%"
    finite = table[np.isfinite(table[col])]
    worst = float(finite[col].max()) if len(finite) else float("nan")
    ok = bool(len(finite) == len(table) and worst < 100.0)
    base = table.loc[table.parameter == "default", col]
    base = float(base.iloc[0]) if len(base) else float("nan")
    moves = (
        finite[finite.parameter != "default"]
        .assign(d=lambda d: (d[col] - base).abs())
        .groupby("parameter")["d"]
        .max()
    )
    top = moves.idxmax() if len(moves) and np.isfinite(base) else "n/a"
    return [
        row(
            "soft cheaper than rigid at 0.024 m/s over the unknowns' plausible ranges",
            "soft cheaper",
            _fmt(worst, missing="no run reaches the speed"),
            "% (largest P_soft / P_rigid)",
            kind="measured",
            holds=ok,
            note=f"{len(table)} one-at-a-time runs (iso-speed, per hinge); "
            f"{len(table) - len(finite)} do not reach 0.024 m/s",
        ),
        row(
            "unknown that moves P_soft / P_rigid most",
            "not given",
            top,
            "",
            kind="not-comparable",
            note="the paper does not give stiffness, damping, torque scale or rotor inertia"
            + (f"; it moves the ratio by up to {moves.max():.0f} points" if top != "n/a" else ""),
        ),
    ]


def hinge_rule(table: pd.DataFrame) -> list[Row]:
    """P_soft / P_rigid (per hinge, iso-speed) under the three rules for the rigid joints'
    damping and armature (``rigid_hinge_scale`` 1/12, 1, 12; the sensitivity runs); holds
    if soft is cheaper under every rule. The paper gives no rule."""
    col = "ratio per hinge_%"
    base = table[table.parameter == "default"]
    rules = pd.concat([base.assign(value=1.0), table[table.parameter == "rigid_hinge_scale"]])
    if rules.empty:
        return []
    vals = {float(v): float(r) for v, r in zip(rules.value, rules[col], strict=False)}
    text = "; ".join(
        f"x{v:.3g}: " + (f"{r:.1f}" if np.isfinite(r) else "not reached")
        for v, r in sorted(vals.items())
    )
    ok = bool(all(np.isfinite(r) and r < 100.0 for r in vals.values()))
    return [
        row(
            "soft cheaper than rigid under every rule for the rigid joints' damping and armature",
            "soft cheaper",
            text,
            "% P_soft / P_rigid",
            kind="measured",
            holds=ok,
            note="rigid joint damping and rotor inertia x1/12 (series), x1 (same hinge, default), "
            "x12 (the paper's capacity rule); sensitivity sub-grid, iso-speed, per hinge",
        )
    ]


def paper_record(
    table: pd.DataFrame | None, record_text: str, current: bool, v_m_s: float
) -> list[Row]:
    """The headline from the paper-size grid on record (``data/paper/``,
    :mod:`octolib.snake.paper_grid`): one row per (reading, method), judged like
    :func:`headline` when the record is this checkout's twin, not judged when stale or missing."""
    if table is None:
        return [
            row(
                "P_soft / P_rigid at 0.024 m/s on the full 3,600-gait grid",
                PAPER_RATIO_PCT,
                "not recorded",
                "%",
                kind="not-comparable",
                note="no data/paper/ record; python -m octolib.snake.paper_grid makes it "
                "(about 1.5 core-hours)",
            )
        ]
    note = f"full Table 1 grid on record: {record_text}"
    return [
        replace(
            r,
            claim=r.claim.replace(f"at V = {v_m_s} m/s", f"at V = {v_m_s} m/s, full grid"),
            holds=r.holds if current else "n/a",
            note=r.note if current else f"not judged: the record is not this twin's; {r.note}",
        )
        for r in headline(table, v_m_s, note)
    ]


PPO_SPEED_TOL = 0.10  # the trained R2 policy's forward speed within 10 % of its target
PPO_POWER_BAND = (1 / 1.1, 2.0)  # P_ppo / P_contour: "near the grid's lower contour" (Fig. 6)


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
    out = []
    conv = tests.converged
    per_run = ", ".join(
        f"{t.robot} {t.reward} s{int(t.seed)}: {'plateau' if t.converged else 'rising'}"
        + (f" ({100 * t.rel_rise:+.0f} %)" if np.isfinite(t.rel_rise) else " (too short)")
        for t in tests.itertuples()
    )
    out.append(
        row(
            "PPO runs converge (last 20 % of iterations raise the mean episode return < 5 %)"
            + suffix,
            "converged after 500 iterations",
            f"{int(conv.sum())}/{len(conv)}",
            "runs",
            kind="measured",
            holds=bool(conv.all()),
            note=f"{per_run}; {budget}",
        )
    )
    beats, detail = [], []
    for t in tests.itertuples():
        own = getattr(t, f"return_{t.reward}")
        b = base[base.robot == t.robot][f"return_{t.reward}"]
        beats.append(bool(len(b) and own > b.max()))
        detail.append(f"{t.robot} {t.reward} s{int(t.seed)}: {own:.4g} vs {b.max():.4g}")
    out.append(
        row(
            "Trained PPO beats zero torque and a random policy on its own reward" + suffix,
            "rising curves",
            f"{sum(beats)}/{len(beats)}",
            "runs",
            kind="measured",
            holds=bool(beats and all(beats)),
            note="test return from rest, trained vs the better baseline: " + "; ".join(detail),
        )
    )
    for k in kinds:
        t = tests[(tests.robot == k) & (tests.reward == "R2")]
        if t.empty:
            continue
        ok = bool(((t.vel_x_m_s - v_target).abs() <= PPO_SPEED_TOL * v_target).all())
        conv_note = "converged" if t.converged.all() else "NOT converged"
        out.append(
            row(
                f"{k} PPO R2 swims forward at the target {v_target} m/s within 10 %" + suffix,
                v_target,
                _spread(t.vel_x_m_s),
                "m/s",
                kind="measured",
                holds=ok,
                note=f"mean forward CoM velocity of the test from rest; eq. 5 speed "
                f"{_spread(t.speed_m_s)} m/s; {conv_note}; {budget}",
            )
        )
        ratios = t.apply(lambda r: contour_ratio(r, contours), axis=1)
        gait = grid_best_gait(grid, k, v_target)
        lo, hi = PPO_POWER_BAND
        fin = np.isfinite(ratios)
        gait_note = (
            f"P_ppo {_spread(1e6 * t.power_w, '.3g')} uW; grid's best open-loop gait near "
            f"{v_target} m/s: omega {gait.omega:g}, A {gait.amplitude:g}, phi {gait.phi_deg:g} "
            f"deg at {gait.speed_m_s:.4f} m/s, {1e6 * gait.power_w:.3g} uW; {conv_note}"
        )
        out.append(
            row(
                f"{k} PPO R2 power / the grid's lower contour at its speed" + suffix,
                "near the lower contour (Fig. 6)",
                _spread(ratios[fin], ".3g") if fin.any() else "contour not reached",
                "x",
                kind="measured",
                holds=bool(fin.all() and ((ratios >= lo) & (ratios <= hi)).all()) if ok else None,
                note=(
                    f"holds within {lo:.2f}-{hi:g}x; "
                    if ok
                    else "not judged: the policy does not swim at the target speed; "
                )
                + gait_note,
            )
        )
    m = tests.groupby(["robot", "reward"])[["speed_m_s", "power_w"]]
    judged = all(
        len(tests[(tests.robot == k) & (tests.reward == rk)])
        and tests[(tests.robot == k) & (tests.reward == rk)].converged.all()
        for k in kinds
        for rk in ("R1", "R2")
    )
    for claim, col, unit, scale in (
        ("R2 finds faster gaits than R1 (both robots)", "speed_m_s", "m/s", 1.0),
        ("R1 finds cheaper gaits than R2 (both robots)", "power_w", "uW", 1e6),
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
    tests = table[table.what == "test"]
    current = bool(tests.current.all())
    steps = ", ".join(
        f"{t.robot} {t.reward} s{int(t.seed)} {int(t.timesteps):,} ({t.status})"
        for t in tests.itertuples()
    )
    rows = ppo(table, grid, contours, v_target, f"on record: {steps}", ", on record")
    if current:
        return rows
    return [
        replace(
            r,
            holds="n/a",
            note=f"not judged: the record is not this twin's/env's; {describe}; {r.note}",
        )
        if r.kind == "measured"
        else r
        for r in rows
    ]


def checks(
    tow: pd.DataFrame,
    max_dt_change_pct: float,
    budgets: dict[str, dict[str, float]],
    physics_dt_s: float = 0.0025,
) -> list[Row]:
    """Twin checks: tow drag equals one continuous body's (within 5 %, translational terms),
    halving the physics step changes V and P by < 5 %, and the energy budget closes to 5 %."""
    cols = [c for c in tow.columns if c.endswith("_vs_box") and not c.startswith("yaw")]
    dev = 100 * float((tow.drop(index="box")[cols] - 1).abs().max().max())
    worst = max(b["closure"] for b in budgets.values())
    return [
        row(
            "tow test: drag along and across equals one continuous body's (soft, soft with half "
            "the slices, rigid; viscous and quadratic)",
            "< 5 (our criterion)",
            dev,
            "% largest deviation",
            kind="check",
            holds=bool(dev < 5.0),
            note="towed straight at 0.024 m/s, mj_forward",
        ),
        row(
            f"halving the {1e3 * physics_dt_s:g} ms physics step changes V and P of reference gaits",
            "< 5 (our criterion)",
            max_dt_change_pct,
            "%",
            kind="check",
            holds=bool(max_dt_change_pct < 5.0),
            note="the reference gaits of the table above, both robots; 100 Hz (paper) is not used",
        ),
        row(
            "energy budget closes (actuator work = losses + stored energy)",
            "< 5 (our criterion)",
            100 * worst,
            "% residual",
            kind="check",
            holds=bool(worst < 0.05),
            note="selected gaits, both robots: fluid, joint damping, limit constraints, "
            "elastic and kinetic energy",
        ),
    ]


def context(
    n_gaits: int, profile: str, vmax: dict[str, float], unstable: dict[str, int]
) -> list[Row]:
    """Read-backs of the run's size and the fastest gait (no verdict on the paper)."""
    return [
        row(
            "grid size per robot",
            3600,
            n_gaits,
            "gaits",
            kind="by-construction",
            holds=(n_gaits == 3600) if profile == "paper" else None,
            note=f"profile {profile}; unstable soft {unstable.get('soft', 0)}, "
            f"rigid {unstable.get('rigid', 0)}",
        ),
        row(
            "fastest grid gait (paper plots V below 0.03 m/s)",
            "< 0.03 shown",
            f"soft {vmax['soft']:.4f}, rigid {vmax['rigid']:.4f}",
            "m/s",
            kind="not-comparable",
            note="our torque scale is a choice; the paper's plot is cut at 0.03 m/s",
        ),
    ]


# ---------------------------------------------------------------------------------------
# the elastic twin


def elastomer(params, modes_row: dict) -> list[Row]:
    """The elastomer as built: hinge stiffness from E I / l and the actuator's free stroke
    (inputs and their consequences read back)."""
    k = params.hinge_stiffness_nm_per_rad()
    stroke = float(np.degrees(params.soft_torque_limit * params.torque_scale_nm / k))
    where = (
        "every hinge, the driven ones included (our variant)"
        if params.active_elastic
        else "the 55 passive hinges, as the paper places the DEA's attributes; driven hinges free"
    )
    return [
        row(
            f"soft hinge stiffness k = E I / l ({where})",
            "not given",
            k,
            "N m/rad",
            kind="by-construction",
            note=f"assumed silicone E = {params.elastomer_modulus_pa / 1e6:g} MPa, bending layer "
            f"{1e3 * params.elastomer_layer_m:g} mm x 1.5 cm, slice pitch 2.33 mm; damping k x "
            f"{1e3 * params.elastomer_retardation_s:g} ms",
        ),
        row(
            "deflection of a hinge of stiffness k under the full torque (tau_max / k)",
            "+-3 deg range",
            stroke,
            "deg",
            kind="by-construction",
            note="ties our torque scale (3e-5 N m per paper unit) to the elastomer: the full "
            "torque bends one such hinge about the paper's +-3 deg"
            + (
                ""
                if params.active_elastic
                else "; on the paper's segment the driven hinges have no spring, so the full "
                "torque drives them onto their stops"
            ),
        ),
    ]


def natural_frequency(table, dry: dict, wet: dict, params=None) -> list[Row]:
    """The body's first bending mode at the default elastomer (row E_factor == 1 of
    :func:`octolib.snake.modes.mode_table`): beam formula vs the model's eigenproblem
    (check, 1 %), free decay without fluid vs eigenproblem (check, 5 %), and the wet mode
    of the twin (no paper value)."""
    base = table[np.isclose(table.E_factor, 1.0)].iloc[0]
    dev_eig = 100 * abs(base.discrete / base.body_dry - 1)
    dev_decay = 100 * float((table.decay_dry / table.discrete - 1).abs().max())
    return [
        row(
            "first bending mode: beam formula equals the model's eigenproblem",
            "< 1",
            dev_eig,
            "% deviation",
            kind="check",
            holds=bool(dev_eig < 1.0),
            note=f"free-free beam EI = k l: {base.body_dry:.3g} rad/s; eigenproblem K v = w^2 M v "
            f"{base.discrete:.3g} rad/s",
        ),
        row(
            "free decay without fluid finds the eigen-frequency (every stiffness)",
            "< 5",
            dev_decay,
            "% largest deviation",
            kind="check",
            holds=bool(dev_decay < 5.0),
            note=f"{len(table)} stiffnesses; default: {dry['omega_n']:.3g} rad/s, zeta "
            f"{dry['zeta']:.3f} (elastomer damping)",
        ),
        row(
            "first bending mode of the body in water (twin, free decay)",
            "not given (paper: 'near its natural frequency')",
            wet["omega_d"],
            "rad/s",
            kind="not-comparable",
            note=f"zeta {wet['zeta']:.2f} from the drag; MuJoCo's inertia-based fluid has no added "
            f"mass, with strip-theory added mass the real body's mode would be "
            f"{base.body_water:.2g} rad/s; segment alone {base.segment_free_free:.3g} (free-free), "
            f"{base.segment_clamped_free:.3g} rad/s (clamped-free); Table 1 spans 0.1-8.6 rad/s",
        ),
    ]


def stops_and_bending(shares: dict[str, dict[str, float]], note: str) -> list[Row]:
    """Time at the stops and the bending carried by active and passive hinges at the headline
    gaits (findings, no paper value)."""
    out = []
    for gait, s in shares.items():
        out.append(
            row(
                f"soft robot at {gait}: time at the +-3 deg stops; bending share passive / active",
                "not given",
                f"{100 * s['time_at_stops']:.0f} % at stops; passive {100 * s['passive_share']:.0f} %, "
                f"active {100 * s['active_share']:.0f} %",
                "",
                kind="not-comparable",
                note=f"rms per hinge: active {s['active_rms_deg']:.2f} deg, passive "
                f"{s['passive_rms_deg']:.2f} deg; rms segment bend {s['segment_rms_deg']:.1f} deg; "
                f"second half of the run; the paper reports no joint angles; {note}",
            )
        )
    return out


def resonance_test(verdict: dict, best: pd.DataFrame, v_m_s: float, note: str) -> list[Row]:
    """The paper's mechanism, as three measured rows over the stiffness sweep: (1) at every
    stiffness whose soft robot reaches ``v_m_s``, its cheapest gait lies near the body's
    natural frequency (0.5 <= omega / omega_n <= 2); (2) near resonance the soft robot is
    cheaper than the rigid one, and cheaper than at any gait far from resonance; (3) the best
    ratio over the sweep against 19.6 %."""
    near, far = verdict["best_near_pct"], verdict["best_far_pct"]
    reach = best[np.isfinite(best.ratio_pct)]
    at_mode = reach[(reach.omega_ratio >= 0.5) & (reach.omega_ratio <= 2.0)]
    per = "; ".join(
        f"E x {r.E_factor:g} (w_n {r.omega_n:.2g} rad/s): "
        + (
            f"{r.ratio_pct:.0f} % at w {r.omega:g}, w/w_n {r.omega_ratio:.2g}"
            if np.isfinite(r.ratio_pct)
            else "does not reach the speed"
        )
        for r in best.itertuples()
    )
    cheaper = bool(np.isfinite(near) and near < 100 and (not np.isfinite(far) or near < far))
    best_ratio = verdict["best_ratio_pct"]
    return [
        row(
            "at every stiffness the soft robot's cheapest gait is near the body's natural frequency",
            "yes (the paper's explanation)",
            f"{len(at_mode)}/{len(reach)}",
            "stiffnesses with 0.5 <= w/w_n <= 2",
            kind="measured",
            holds=bool(len(reach) and len(at_mode) == len(reach)),
            note=f"cheapest omega at {v_m_s} m/s per stiffness (iso-speed, per hinge): {per}; {note}",
        ),
        row(
            f"soft robot cheaper than rigid near its natural frequency (P_soft / P_rigid at {v_m_s} m/s)",
            "yes (the paper's explanation)",
            f"near resonance (0.5-2 w_n) best {near:.0f} %, far from it best {far:.0f} %",
            "",
            kind="measured",
            holds=cheaper,
            note=f"holds if the best near-resonant ratio is below 100 % and below every far one; "
            f"{verdict['n_near']} near and {verdict['n_far']} far (stiffness, omega) reach the speed; "
            f"cheapest overall at w/w_n = {verdict['best_omega_ratio']:.2g}; {note}",
        ),
        row(
            f"P_soft / P_rigid at {v_m_s} m/s at the best elastomer stiffness of the sweep",
            PAPER_RATIO_PCT,
            _fmt(best_ratio),
            "%",
            kind="measured",
            holds=bool(
                np.isfinite(best_ratio)
                and abs(best_ratio - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS
            ),
            note=f"holds within {RATIO_TOLERANCE_POINTS:g} points; iso-speed, per hinge, best over "
            f"stiffness and omega; {note}",
        ),
    ]


def _richardson_row(table: pd.DataFrame, claim: str, note: str) -> Row:
    """A ``check`` row: the chosen value's largest error against the Richardson estimate."""
    err = float(table.err_chosen_pct.abs().max())
    orders = table.order.to_numpy(float)
    orders = orders[np.isfinite(orders)]
    n_robots = table.robot.nunique()
    return row(
        claim,
        "< 2",
        err,
        "% largest error",
        kind="check",
        holds=bool(err < 2.0),
        note=(
            f"observed order {np.median(orders):.2g} (median; range {orders.min():.2g}-{orders.max():.2g}; "
            f"{len(orders)} of {len(table)} series converge monotonically, the others are "
            "judged against their finest value)"
            if len(orders)
            else "no observed order (differences do not shrink monotonically; judged against the "
            "finest value)"
        )
        + f"; {n_robots} robots x {len(table) // (3 * n_robots)} gaits; {note}",
    )


def convergence(
    step: pd.DataFrame,
    chosen_dt_s: float,
    armatures: pd.DataFrame,
    reference: dict,
    note: str,
    stop: pd.DataFrame | None = None,
    chosen_timeconst_s: float | None = None,
    stop_step_s: float | None = None,
    integrators: pd.DataFrame | None = None,
    chosen_integrator: str = "euler",
) -> list[Row]:
    """Convergence checks: V and P at the chosen step within 2 % of the Richardson estimate
    of the step -> 0 limit (observed order from the three finest steps); with ``stop`` (a
    :func:`~octolib.snake.convergence.stop_table`), V and P at the chosen stop time constant
    within 2 % of the hard-stop limit (Richardson over the time constant at
    ``stop_step_s``); with ``integrators`` (a
    :func:`~octolib.snake.convergence.integrator_table`), every other integrator at its
    finest step within 2 % of the chosen integrator's step -> 0 limit (the same limit,
    whatever its own step error at the chosen step); and for each other armature of
    ``armatures`` (a :func:`~octolib.snake.convergence.armature_table`) the chosen setting
    (``reference["armature_kgm2"]`` at the chosen step) within 2 % of that armature's own
    step -> 0 limit."""
    rows = [
        _richardson_row(
            step,
            f"V and P at the {1e3 * chosen_dt_s:g} ms step within 2 % of the Richardson estimate",
            (
                f"stop time constant {1e3 * chosen_timeconst_s:g} ms at every step; "
                if chosen_timeconst_s
                else ""
            )
            + note,
        )
    ]
    if stop is not None and len(stop):
        rows.append(
            _richardson_row(
                stop,
                f"stop softness: V and P at the chosen time constant "
                f"({1e3 * (chosen_timeconst_s or float('nan')):g} ms) within 2 % of the hard-stop "
                "limit (Richardson over the time constant)",
                (f"at the {1e3 * stop_step_s:g} ms step; " if stop_step_s else "") + note,
            )
        )
    if integrators is not None and len(integrators):
        fine = integrators[integrators.finest]
        worst = float(fine.err_pct.abs().max())
        per = (
            integrators.assign(abs_err=integrators.err_pct.abs())
            .groupby(["robot", "integrator", "step_s"])
            .abs_err.max()
        )
        text = "; ".join(
            f"{rb} {ig} at {1e3 * dt:g} ms: {e:.2g} %" for (rb, ig, dt), e in per.items()
        )
        names = "/".join(sorted(integrators.integrator.unique()))
        rows.append(
            row(
                f"integrator: {names} converges to the {chosen_integrator} step -> 0 limit "
                "(within 2 % at its finest step)",
                "< 2",
                worst,
                "% largest error",
                kind="check",
                holds=bool(worst < 2.0),
                note=f"largest error of V, P per hinge or per segment against {chosen_integrator}'s "
                f"Richardson estimate: {text}; {note}",
            )
        )
    for arm, g in armatures.groupby("armature") if len(armatures) else []:
        if np.isclose(arm, modes.slice_inertia_kgm2(), rtol=1e-6, atol=0.0):
            label = f"{arm:.3g} kg m^2, the slice's own inertia about its hinge"
        elif arm == 0:
            label = "0, MuJoCo's default (the slices' inertia alone)"
        else:
            label = f"{arm:g} kg m^2"
        unstable = int(g[g.metric == g.metric.iloc[0]].unstable.sum())  # one count per gait
        rows.append(
            _richardson_row(
                g,
                f"armature: V and P at the chosen {reference.get('armature_kgm2'):g} kg m^2 "
                f"(at the {1e3 * chosen_dt_s:g} ms step) within 2 % of the step -> 0 limit at "
                f"armature {label}",
                f"that armature at {g.steps_ms.iloc[0]} ms; unstable runs {unstable}; " + note,
            )
        )
    return rows


def headline_band(
    summary: pd.DataFrame, speeds: tuple[float, float], n_boot: int, note: str
) -> list[Row]:
    """The headline as a band (:func:`octolib.snake.analysis.band_summary`): does 19.6 % lie
    within the 90 % interval over target speeds ``speeds`` and bootstrap resamples?"""
    out = []
    for r in summary.itertuples():
        ok = bool(np.isfinite(r.lo_pct) and r.lo_pct <= PAPER_RATIO_PCT <= r.hi_pct)
        out.append(
            row(
                f"19.6 % within our band ({r.reading}, {r.method}; V {speeds[0]}-{speeds[1]} m/s)",
                PAPER_RATIO_PCT,
                f"median {r.median_pct:.1f}, 90 % interval {r.lo_pct:.1f}-{r.hi_pct:.1f}",
                "%",
                kind="measured",
                holds=ok,
                note=f"{n_boot} bootstrap resamples of the grid x target speeds; grid as run "
                f"{r.point_min_pct:.1f}-{r.point_max_pct:.1f} %; both robots reach the speed in "
                f"{r.reached_pct:.0f} % of (resample, speed); {note}",
            )
        )
    return out


def morris_rows(indices: pd.DataFrame, runs: pd.DataFrame, note: str) -> list[Row]:
    """Global sensitivity: soft cheaper at every Morris point; the unknown with the largest
    mu*; whether any point of the documented ranges comes within 5 points of 19.6 % at
    0.024 m/s (the inverse question), with its rigid hinge rule as the plausibility test."""
    col = "ratio_per_hinge_pct"
    at_v = runs[np.isclose(runs.v_used_m_s, 0.024)] if "v_used_m_s" in runs else runs
    fallback = len(runs) - len(at_v)
    r = runs[np.isfinite(runs[col])]
    cheaper = float(np.mean(r[col] < 100)) if len(r) else float("nan")
    top = indices.iloc[0] if len(indices) and np.isfinite(indices.mu_star.iloc[0]) else None
    r_v = at_v[np.isfinite(at_v[col])]
    close = r_v.loc[(np.log(r_v[col] / PAPER_RATIO_PCT)).abs().idxmin()] if len(r_v) else None
    reach = bool(close is not None and abs(close[col] - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS)
    rows = [
        row(
            "soft cheaper than rigid at 0.024 m/s over the unknowns' documented ranges (Morris points)",
            "soft cheaper",
            100 * cheaper,
            "% of points",
            kind="measured",
            holds=bool(len(r) == len(runs) and cheaper == 1.0),
            note=f"{len(runs)} Morris points ({fallback} compared at 90 % of the slower robot's top "
            f"speed: a robot does not reach 0.024 m/s there); ratio {r[col].min():.0f}-"
            f"{r[col].max():.0f} %; {note}"
            if len(r)
            else note,
        ),
        row(
            "unknown that moves P_soft / P_rigid most (Morris mu* of log2 ratio)",
            "not given",
            top.display if top is not None else "n/a",
            "",
            kind="not-comparable",
            note="the paper gives none of these unknowns"
            + (
                "; mu*: "
                + ", ".join(f"{d.display} {d.mu_star:.2f}" for d in indices.itertuples())
                + f"; {int(indices.trajectories_used.iloc[0])} trajectories"
                if top is not None
                else ""
            ),
        ),
    ]
    if close is not None:
        rows.append(
            row(
                "a region of the unknowns' ranges reproduces 19.6 % (inverse question)",
                PAPER_RATIO_PCT,
                float(close[col]),
                "% (closest point)",
                kind="measured",
                holds=reach,
                note="closest point: "
                + ", ".join(
                    f"{n} {close[n]:.3g}"
                    for n in (
                        "elastomer_modulus_pa",
                        "elastomer_retardation_s",
                        "joint_damping_nms",
                        "armature_kgm2",
                        "free_stroke_deg",
                        "rigid_hinge_scale",
                    )
                    if n in close
                )
                + f"; holds within {RATIO_TOLERANCE_POINTS:g} points; plausibility: the rigid robot's "
                f"joints there are x{close.get('rigid_hinge_scale', float('nan')):.2g} as lossy as a soft hinge",
            )
        )
    return rows
