"""The biped's "paper vs this run" rows for notebooks 04 (gait design) and 05 (speed trials).

Each function takes results the notebooks computed (tables, dicts, small dataclasses) and
returns :class:`octolib.core.report.Row` objects; a notebook's claims cell only collects them.
Kinds: read-backs of inputs and fitted values are ``by-construction``; the leg's stroke bound,
the buoyancy arithmetic and Samuelson's bound are ``check``; what a walk gives is ``measured``.
A number counts as reproduced within +-20 % of the paper's value (:func:`within`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from octolib.biped.buoyancy import BuoyancyBudget
from octolib.biped.legs import LegStroke
from octolib.biped.params import CHECK_STEPS_S, BipedParams
from octolib.core.report import Row, row

TOLERANCE = 0.2
PAPER_DISTANCE_PER_CYCLE_CM = 14.5


def within(ours: float, paper: float, tol: float = TOLERANCE) -> bool:
    """``ours`` is finite and within ``tol`` (relative) of ``paper``."""
    return bool(np.isfinite(ours) and abs(ours - paper) <= tol * abs(paper))


def _num(v: float, why: str = "not measured (run stopped before a whole cycle)") -> float | str:
    """``v``, or why it is missing: ``why`` for nan, "never" for +inf (a count of cycles to
    cover a distance when the walk does not advance)."""
    if np.isfinite(v):
        return float(v)
    return "never (the walk does not advance)" if v == np.inf else why


def sand_slower(sand_cm_s: float, flat_cm_s: float, period_s: float, prefix: str = "") -> Row:
    """The one definition notebooks 04 and 05 share: mean sand speed below mean flat speed at
    the same motion period (``prefix`` starts the claim's name)."""
    ok = bool(np.isfinite(sand_cm_s) and np.isfinite(flat_cm_s) and sand_cm_s < flat_cm_s)
    return row(
        f"{prefix}sand is slower than flat (same T = {period_s:g} s)",
        "slower",
        f"{sand_cm_s:.2f} vs {flat_cm_s:.2f}",
        "cm/s",
        kind="measured",
        holds=ok,
    )


def design(
    total_mass_kg: float,
    height_m: float,
    budget: BuoyancyBudget,
    bend_deg: float,
    reading: str,
    mirror_deg: float,
    bend23_deg: float,
    strokes: Mapping[str, LegStroke],
) -> list[Row]:
    """Rows of the twin itself: mass and bend (read back), height, buoyancy arithmetic, the
    2+3 mirror, and per bend reading the leg's stroke and its no-slip bound (checks)."""
    rows = [
        row(
            "total mass of the robot",
            0.4,
            total_mass_kg,
            "kg",
            kind="by-construction",
            holds=abs(total_mass_kg - 0.4) < 1e-6,
            note="input",
        ),
        row(
            "height of the robot",
            0.2,
            height_m,
            "m",
            kind="by-construction",
            holds=within(height_m, 0.2, 0.15),
            note="highest point above the floor; follows from the chosen leg and platform sizes",
        ),
        row(
            "two 3.5 cm balloons balance the 0.4 kg robot (wet weight >= 0)",
            "balanced",
            f"{budget.paper_wet_weight_n:+.2f} N with full balloons",
            "N",
            kind="check",
            holds=bool(budget.paper_wet_weight_n >= 0),
            note=f"the legs and platform displace water too; the twin's balloons, of one "
            f"radius {budget.effective_balloon_radius_mm:.1f} mm for lift, collision, drag and "
            f"added mass, lift {budget.balloon_lift_n:.2f} N",
        ),
        row(
            "wet weight (paper's budget: 0.4 kg g - two 3.5 cm balloons)",
            round(0.4 * 9.81 - budget.paper_balloon_lift_n, 3),
            budget.wet_weight_n,
            "N",
            kind="by-construction",
            holds=abs(budget.wet_weight_n - (0.4 * 9.81 - budget.paper_balloon_lift_n)) < 0.01,
            note="input: the twin's default; an unknown of the identification (0.05-0.60 N)",
        ),
        row(
            f"one cable pulled 32 mm bends a leg ({reading} reading)",
            25,
            bend_deg,
            "deg",
            kind="by-construction",
            holds=abs(bend_deg - 25) <= 1,
            note="cable stiffness fitted to this (within 1 deg)",
        ),
        row(
            "cables 2+3 pulled 32 mm mirror cable 1 (direction difference)",
            180,
            mirror_deg,
            "deg",
            kind="check",
            holds=abs(mirror_deg - 180) < 5,
            note=f"bend {bend23_deg:.1f} deg vs {bend_deg:.1f} deg",
        ),
    ]
    for name, s in strokes.items():
        rows.append(
            row(
                f"leg stroke, {name} reading: F-to-B tip travel",
                "not stated",
                s.travel_mm,
                "mm",
                kind="check",
                note=f"stiffness {s.cable_stiffness_n_m:.0f} N/m; F tip lifts "
                f"{s.lift_f_mm:.1f} mm, B tip {s.lift_b_mm:.1f} mm; tangent "
                f"{s.tangent_f_deg:.1f} deg, chord {s.chord_f_deg:.1f} deg",
            )
        )
        rows.append(
            row(
                f"paper's 14.5 cm per cycle fits the no-slip bound ({name} reading)",
                PAPER_DISTANCE_PER_CYCLE_CM,
                s.bound_cm_per_cycle,
                "cm",
                kind="check",
                holds=bool(s.bound_cm_per_cycle >= PAPER_DISTANCE_PER_CYCLE_CM),
                note="bound = 2 x F-to-B tip travel of the twin's own leg; O-to-B "
                f"push alone gives {s.push_bound_cm_per_cycle:.1f} cm, the default "
                f"gait's F-to-O push {(s.tip_f_mm[0] - s.tip_o_mm[0]) / 5:.1f} cm",
            )
        )
    return rows


def walking(
    M: pd.DataFrame,
    flat_period_s: float,
    sand_period_s: float,
    gait: str = "straight",
    servo_deg_s: float = 375.0,
    measured_cycles: Mapping[str, int] | None = None,
) -> list[Row]:
    """Rows of notebook 04's runs; ``M`` is indexed by run (flat, flat_T0.3, sand, left,
    right) with the columns of :class:`octolib.biped.walking.WalkMetrics`. ``gait`` names the
    straight runs' gait table (the paper's, ``straight``, for the headline) and goes into
    every note, with the servo speed and the cycles measured (``measured_cycles[run]``)."""
    fl, sd, f03 = M.loc["flat"], M.loc["sand"], M.loc["flat_T0.3"]
    left, right = M.loc["left", "heading_deg_per_cycle"], M.loc["right", "heading_deg_per_cycle"]
    mc = measured_cycles or {}

    def how(run: str) -> str:
        n = mc.get(run)
        return f"gait {gait}, servo {servo_deg_s:.0f} deg/s" + (
            f", {n} cycles measured" if n is not None else ""
        )

    r = []
    for label, paper, key, unit, note in (
        (
            "mean speed",
            7.78,
            "mean_speed_cm_s",
            "cm/s",
            f"T = {flat_period_s:g} s; the summary says 7.86",
        ),
        (
            "max instantaneous speed",
            12.8,
            "max_speed_cm_s",
            "cm/s",
            "0.1 s moving average; the summary says 8.5",
        ),
        ("distance per cycle", 14.5, "distance_per_cycle_cm", "cm", ""),
        ("CoM peak-to-peak fluctuation", 0.65, "com_fluctuation_cm", "cm", ""),
        (
            "cycles to cover 0.8 m",
            5.5,
            "cycles_over_0p8m",
            "cycles",
            "measured" if fl.crossed_0p8m else "0.8 m / distance per cycle",
        ),
    ):
        r.append(
            row(
                f"flat floor: {label}",
                paper,
                _num(fl[key]),
                unit,
                kind="measured",
                holds=within(fl[key], paper),
                note="; ".join(x for x in (how("flat"), note) if x),
            )
        )
    for label, paper, key, unit, note in (
        (f"mean speed (T = {sand_period_s:g} s)", 5.3, "mean_speed_cm_s", "cm/s", ""),
        (
            "distance per cycle",
            10,
            "distance_per_cycle_cm",
            "cm",
            "paper's 10 cm and 5.3 cm/s imply a 1.9 s cycle, not 4 x 0.3 s",
        ),
        ("CoM peak-to-peak fluctuation", 0.95, "com_fluctuation_cm", "cm", ""),
        ("cycles to cover 0.8 m", 8, "cycles_over_0p8m", "cycles", ""),
    ):
        r.append(
            row(
                f"sand: {label}",
                paper,
                _num(sd[key]),
                unit,
                kind="measured",
                holds=within(sd[key], paper),
                note="; ".join(x for x in (how("sand"), note) if x),
            )
        )
    r.append(sand_slower(sd.mean_speed_cm_s, f03.mean_speed_cm_s, sand_period_s))
    r.append(
        row(
            "sand fluctuates more than flat",
            "0.95 > 0.65",
            f"{sd.com_fluctuation_cm:.2f} vs {fl.com_fluctuation_cm:.2f}",
            "cm",
            kind="measured",
            holds=bool(sd.com_fluctuation_cm > 1.1 * f03.com_fluctuation_cm),
            note=f"both at T = {sand_period_s:g} s (flat at its own T: "
            f"{fl.com_fluctuation_cm:.2f}); holds if at least 10 % larger (the paper's is 46 % "
            f"larger); {how('sand')}",
        )
    )
    r.append(
        row(
            "left turn turns left",
            "left (not quantified)",
            _num(left),
            "deg/cycle",
            kind="measured",
            holds=bool(left > 0),
            note="our gait design (from straight_lift); + = counter-clockwise",
        )
    )
    r.append(
        row(
            "right turn turns right",
            "right (not quantified)",
            _num(right),
            "deg/cycle",
            kind="measured",
            holds=bool(right < 0),
            note="our gait design",
        )
    )
    r.append(
        row(
            "straight gait keeps its heading",
            "straight",
            _num(fl.heading_deg_per_cycle),
            "deg/cycle",
            kind="measured",
            holds=bool(abs(fl.heading_deg_per_cycle) < min(abs(left), abs(right))),
            note=f"holds if smaller than either turn's rate; {how('flat')}",
        )
    )
    return r


def extension(M: pd.DataFrame, gait: str, flat_period_s: float) -> list[Row]:
    """Rows of our extension gait (``gait``, not the paper's), labelled as ours: its flat
    walk at ``flat_period_s`` against the paper's numbers (``M`` indexed by run, ``flat``)."""
    fl = M.loc["flat"]
    return [
        row(
            f"ours ({gait}, not the paper's gait): flat {label}",
            paper,
            _num(fl[key]),
            unit,
            kind="measured",
            holds=within(fl[key], paper),
            note=f"our extension gait, T = {flat_period_s:g} s; the paper's number is for its "
            "own gait",
        )
        for label, paper, key, unit in (
            ("mean speed", 7.78, "mean_speed_cm_s", "cm/s"),
            ("distance per cycle", 14.5, "distance_per_cycle_cm", "cm"),
            ("CoM peak-to-peak fluctuation", 0.65, "com_fluctuation_cm", "cm"),
        )
    ]


def periodic(steady: Mapping[str, object], min_cycles: int) -> list[Row]:
    """Per headline run (``steady[run]``: :class:`octolib.biped.walking.SteadyState`): does
    its per-cycle advance reach a periodic regime (measured), and are at least
    ``min_cycles`` whole cycles measured inside it (check of the run length)."""
    rows = []
    for run, ss in steady.items():
        adv = ", ".join(f"{x:.1f}" for x in ss.advances_cm)
        rows.append(
            row(
                f"{run}: the walk reaches a periodic regime (per-cycle advance)",
                "periodic",
                f"from cycle {ss.first_cycle}" if ss.periodic else "not periodic",
                "",
                kind="measured",
                holds=bool(ss.periodic),
                note=f"advance per cycle (cm): {adv}; periodic from the first cycle after which "
                f"every cycle lies within {ss.tol_cm:.2f} cm of the last three's mean",
            )
        )
        rows.append(
            row(
                f"{run}: whole cycles measured in the periodic regime",
                f">= {min_cycles}",
                int(ss.cycles),
                "cycles",
                kind="check",
                holds=bool(ss.periodic and ss.cycles >= min_cycles),
                note="our criterion: at least 8 whole periodic cycles (profiles standard and paper)",
            )
        )
    return rows


def anchored_legs(bends: pd.DataFrame, tol_deg: float = 1.0) -> Row:
    """Check: every leg walked (``bends``: one row per distinct leg, columns ``reading``,
    ``young_modulus_pa``, ``cable_stiffness_n_m``, ``bend_deg``) bends 25 deg at 32 mm under
    its reading within ``tol_deg``."""
    err = (bends["bend_deg"] - 25).abs()
    return row(
        "every leg walked bends 25 deg at 32 mm under its reading",
        f"25 +- {tol_deg:g}",
        f"{bends['bend_deg'].min():.2f} to {bends['bend_deg'].max():.2f}",
        "deg",
        kind="check",
        holds=bool(len(bends) and err.max() <= tol_deg),
        note=f"{len(bends)} distinct legs (readings {', '.join(sorted(set(bends['reading'])))}; "
        f"cable stiffness {bends['cable_stiffness_n_m'].min():.0f}-"
        f"{bends['cable_stiffness_n_m'].max():.0f} N/m re-fitted with the modulus)",
    )


def convergence(
    speeds: Mapping[str, tuple[float, float, float]], steps_s: tuple[float, float, float]
) -> list[Row]:
    """Timestep convergence per case (``speeds[case]`` = mean speeds at the three
    ``steps_s``, coarse to fine, each half the last), as a check. Monotone: the observed order
    ``p = log2(|v1 - v2| / |v2 - v3|)`` and the Richardson estimate
    ``v3 + (v3 - v2) / (2^p - 1)``; it holds if the chosen (coarsest) step lies within 2 % of
    it. Oscillatory (the differences change sign): no order exists, and it holds only if all
    three speeds lie within 2 % of the finest (the spread bounds the error)."""
    rows = []
    for case, (v1, v2, v3) in speeds.items():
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
        what = f"{case} reading" if case in ("tangent", "chord") else case
        rows.append(
            row(
                f"timestep converged ({what}): chosen {steps_s[0] * 1e3:g} ms within 2 %",
                "< 2",
                _num(err, "not converging over the three steps"),
                "%",
                kind="check",
                holds=bool(np.isfinite(err) and err < 2),
                note=f"{', '.join(f'{s * 1e3:g}' for s in steps_s)} ms: "
                f"{v1:.3f}, {v2:.3f}, {v3:.3f} cm/s; {how}",
            )
        )
    return rows


def repeatability(
    speeds: Mapping[str, Mapping[float, Sequence[float]]], eps_mm: float, chosen_s: float
) -> list[Row]:
    """Is the walk the robot's or the integrator's? ``speeds[case][step_s]`` = mean speeds of
    the same walk, as configured and with every cable's pull moved by a normal draw of sd
    ``eps_mm`` (a micrometre: far below anything a servo resolves). A check per case: at the
    chosen step the spread (max - min) stays below 2 % of the mean |speed|, the step check's
    own tolerance; otherwise a single run's speed is one draw of a chaotic trajectory and no
    step convergence of it can be read. The note gives the spread and mean at every step, so
    a spread that shrinks with the step says the chaos is the integrator's."""
    rows = []
    for case, by_step in speeds.items():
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
        what = f"{case} reading" if case in ("tangent", "chord") else case
        n = min(len(v) for v in by_step.values())
        rows.append(
            row(
                f"walk repeatable at the chosen {chosen_s * 1e3:g} ms ({what}): "
                f"{eps_mm * 1e3:g} um of cable moves the speed by < 2 %",
                "< 2",
                _num(chosen, "no run at the chosen step"),
                "% spread",
                kind="check",
                holds=bool(np.isfinite(chosen) and chosen < 2),
                note=f"{n} runs per step (as configured and {n - 1} perturbed); "
                + "; ".join(parts),
            )
        )
    return rows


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
    rows = [
        row(
            "no run tips over or blows up",
            "stable",
            f"max tilt {max_tilt_deg:.1f} deg",
            "deg",
            kind="check",
            holds=bool(all_stable),
        )
    ]
    at = " and ".join(f"{s * 1e3:g}" for s in steps_s)
    for reading, (v_coarse, v_fine) in timestep.items():
        change = abs(v_fine - v_coarse) / max(abs(v_coarse), 1e-9) * 100
        what = f"{reading} reading" if reading in ("tangent", "chord") else reading
        rows.append(
            row(
                f"halving the timestep changes mean speed by < 5 % ({what})",
                "< 5",
                _num(change),
                "%",
                kind="check",
                holds=bool(change < 5),
                note=f"{cycles} cycles at {at} ms: {v_coarse:.3f} vs {v_fine:.3f} cm/s",
            )
        )
    return rows


def step_bias(speeds: Mapping[str, Mapping[float, Sequence[float]]], chosen_s: float) -> list[Row]:
    """Is the chosen step's error smaller than the walk's own run-to-run spread? For a walk
    whose speed a micrometre of cable moves, a single run cannot converge in the step; its
    distribution can. ``speeds[case][step_s]`` as in :func:`repeatability`. A check per case:
    the change of the mean speed from the chosen step to half of it is below the larger of
    2 % of the mean (the step checks' tolerance, for a repeatable walk) and the standard
    deviation of the runs at the chosen step (for a chaotic one: a run at the chosen step is
    then as likely as one at half the step). The note gives the means with their standard
    errors."""
    rows = []
    for case, by_step in speeds.items():
        steps = sorted(by_step, reverse=True)
        i = next((k for k, st in enumerate(steps) if np.isclose(st, chosen_s)), None)
        what = f"{case} reading" if case in ("tangent", "chord") else case
        if i is None or i + 1 >= len(steps):
            bias, sd, floor = float("nan"), float("nan"), float("nan")
            note = "no runs at the chosen and half step"
        else:
            vc = np.asarray(by_step[steps[i]], float)
            vf = np.asarray(by_step[steps[i + 1]], float)
            bias = abs(vc.mean() - vf.mean())
            sd = float(vc.std(ddof=1)) if len(vc) > 1 else float("nan")
            floor = max(sd, 0.02 * abs(vc.mean()))

            def se(v):
                return v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan")

            note = (
                f"{len(vc)} runs per step; mean {vc.mean():.3f} +- {se(vc):.3f} cm/s at "
                f"{steps[i] * 1e3:g} ms, {vf.mean():.3f} +- {se(vf):.3f} at "
                f"{steps[i + 1] * 1e3:g} ms (+- one standard error); run sd {sd:.3f}"
            )
        rows.append(
            row(
                f"step error within 2 % or the run-to-run spread ({what}): change of the "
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
        )
    return rows


def servo_robustness(runs: pd.DataFrame, datasheet_deg_s: float, gait: str = "") -> list[Row]:
    """Per motion period of ``runs`` (one row per run: period_s, servo_speed_deg_s,
    mean_speed_cm_s, late_on_floor_share, on_floor_share, min_clearance_mm; several runs of
    one servo speed are its trials, as configured and with the pulls moved by a micrometre):
    does the straight walk go forward for every servo speed from ``datasheet_deg_s`` to ideal
    and keep at least half its fastest speed, judged on each speed's mean over its runs; and
    at the datasheet speed, does the swing foot clear the floor (on the floor for at most
    10 % of the second half of its swings on average, and above it at its lowest in every
    run). ``gait`` (a gait table's name) goes into the claims' wording."""
    rows = []
    which = f" ({gait})" if gait else ""
    for T, g in runs.groupby("period_s", sort=True):
        g = g[g["servo_speed_deg_s"] >= datasheet_deg_s - 1e-9]
        by = g.groupby("servo_speed_deg_s", sort=True)
        agg = pd.DataFrame(
            {
                "mean": by["mean_speed_cm_s"].mean(),
                "sd": by["mean_speed_cm_s"].std(ddof=1),
                "n": by["mean_speed_cm_s"].size(),
                "late": by["late_on_floor_share"].mean(),
                "on": by["on_floor_share"].mean(),
                "clear": by["min_clearance_mm"].min(),
            }
        )
        v = agg["mean"].to_numpy(float)
        speeds = ", ".join(
            f"{'ideal' if not np.isfinite(s) else f'{s:.0f}'}: {r['mean']:.2f}"
            + (f" +- {r['sd']:.2f}" if r["n"] > 1 else "")
            for s, r in agg.iterrows()
        )
        runs_each = ", ".join(str(n) for n in sorted(set(agg["n"].astype(int))))
        ok = bool(
            len(v) > 1 and np.all(np.isfinite(v)) and np.all(v > 0) and v.min() >= 0.5 * v.max()
        )
        rows.append(
            row(
                f"straight walk{which} forward for every servo speed, datasheet to ideal "
                f"(T = {T:g} s)",
                "walks forward",
                f"{np.nanmin(v):.2f} to {np.nanmax(v):.2f}",
                "cm/s",
                kind="measured",
                holds=ok,
                note=f"deg/s: cm/s (mean +- sd over {runs_each} runs each) = {speeds}; holds "
                "if every mean > 0 and the slowest >= half the fastest",
            )
        )
        d = agg[np.isclose(agg.index.to_numpy(float), datasheet_deg_s)]
        if len(d):
            d = d.iloc[0]
            clear = bool(d["late"] <= 0.1 and d["clear"] > 0)
            rows.append(
                row(
                    f"swing foot leaves the ground{which} (T = {T:g} s, datasheet servo)",
                    "leaves the ground",
                    f"{d['late'] * 100:.0f} % on floor, min {d['clear']:.1f} mm",
                    "",
                    kind="measured",
                    holds=clear,
                    note=f"whole swing on the floor {d['on'] * 100:.0f} %; over {int(d['n'])} "
                    "runs, holds if <= 10 % of the late swing on the floor (mean) and min "
                    "clearance > 0 (lowest)",
                )
            )
    return rows


def speed_frequency(
    summ: pd.DataFrame,
    trends: Mapping,
    fits: Mapping,
    removed: Mapping[str, int],
    stable_trials: int,
    unstable_trials: int,
    trials_per_period: int,
    samuelson_z10: float,
    measured_cycles: int,
    periodic_trials: int | None = None,
) -> list[Row]:
    """Rows of notebook 05. ``summ``: :func:`octolib.biped.speed_trials.summarize` (the rule
    the notebook judges by); ``trends[floor]``: :class:`~octolib.biped.speed_trials.Trend`;
    ``fits[floor]``: (line through 0, line with intercept); ``removed[rule]``: trials each
    3-sigma rule removed; ``measured_cycles``: whole cycles each trial is measured over."""
    rows = []
    fast = float(summ["period_s"].min())
    for floor in sorted(trends):
        tr = trends[floor]
        rows.append(
            row(
                f"{floor}: speed rises with frequency (Spearman, all periods)",
                "rises",
                f"rho {tr.rho:+.2f}, p {tr.p:.2g}",
                "",
                kind="measured",
                holds=bool(tr.rho > 0 and tr.p < 0.05),
                note=(
                    f"{tr.n} stable trials over {tr.periods} periods; holds if rho > 0 at p < 0.05"
                ),
            )
        )
        f0, f1 = fits[floor]
        rows.append(
            row(
                f"{floor}: speed approximately proportional to frequency "
                "(slope > 0, R² through 0 >= 0.9)",
                "approximately positively proportional",
                _num(f0.r2),
                "R²",
                kind="measured",
                holds=bool(f0.slope > 0 and f0.r2 >= 0.9),
                note=f"slope {f0.slope:.2f} cm/s per Hz; with intercept R² {f1.r2:.2f}, "
                f"intercept {f1.intercept:.2f} cm/s",
            )
        )

    def at(floor, col):
        return float(summ[(summ.floor == floor) & np.isclose(summ.period_s, fast)][col].iloc[0])

    v_flat, v_sand = at("flat", "mean_speed_cm_s"), at("sand", "mean_speed_cm_s")
    rows.append(
        row(
            f"sand: mean speed at T = {fast:g} s",
            5.3,
            _num(v_sand),
            "cm/s",
            kind="measured",
            holds=within(v_sand, 5.3),
        )
    )
    rows.append(
        row(
            f"flat: mean speed at T = {fast:g} s",
            7.78,
            _num(v_flat),
            "cm/s",
            kind="not-comparable",
            note=(
                "the paper gives no period for its flat 7.78 cm/s "
                "(notebook 04 compares at T = 0.5 s)"
            ),
        )
    )
    rows.append(sand_slower(v_sand, v_flat, fast))
    bound = (trials_per_period - 1) / np.sqrt(trials_per_period)
    rows.append(
        row(
            "trials removed by the classic 3-sigma rule",
            "not stated",
            removed["classic"],
            "trials",
            kind="check",
            holds=bool(removed["classic"] == 0) if bound < 3 else None,
            note=f"of {stable_trials} stable; {trials_per_period} trials per period: at n = "
            f"{trials_per_period} no trial can lie past {bound:.2f} sample deviations "
            "(Samuelson), so the rule removes none whatever the trials",
        )
    )
    rows.append(
        row(
            "trials per motion period",
            10,
            trials_per_period,
            "trials",
            kind="by-construction",
            holds=bool(trials_per_period == 10),
            note="profile setting (the paper's ten)",
        )
    )
    rows.append(
        row(
            "trials removed by the leave-one-out 3-sigma rule",
            "not stated",
            removed["loo"],
            "trials",
            kind="measured",
            note=f"of {stable_trials} stable",
        )
    )
    rows.append(
        row(
            "classic rule cannot remove a single outlier from ten trials",
            "(paper applies it to ten)",
            f"bound {samuelson_z10:.2f} < 3",
            "sigma",
            kind="check",
            holds=bool(samuelson_z10 < 3),
            note="Samuelson's inequality",
        )
    )
    rows.append(
        row(
            "unstable trials",
            0,
            unstable_trials,
            "trials",
            kind="measured",
            holds=bool(unstable_trials == 0),
        )
    )
    rows.append(
        row(
            "whole cycles measured per trial, in its periodic regime (fewest)",
            ">= 8",
            measured_cycles,
            "cycles",
            kind="check",
            holds=bool(measured_cycles >= 8),
            note="after the steady-state test on the per-cycle advance; "
            + (
                f"{periodic_trials} of {stable_trials} stable trials periodic"
                if periodic_trials is not None
                else ""
            ),
        )
    )
    return rows


def added_mass(check: pd.DataFrame, tol: float = 0.01) -> Row:
    """Check: each body kind of the twin, pushed from rest in still water along and about each
    of its axes (:func:`octolib.biped.buoyancy.added_mass_check`), feels its shape's
    potential-flow added mass within ``tol`` (relative)."""
    worst = check.loc[check["rel_error"].idxmax()]
    t = check[check["kind"] == "translation"].set_index(["body", "axis"])["measured"] * 1e3
    note = "; ".join(
        f"{b}: {', '.join(f'{t[b, a]:.1f}' for a in ('x', 'y', 'z'))} g"
        for b in dict.fromkeys(check["body"])
    )
    return row(
        "added mass by shape: F/a per axis in the twin matches potential flow",
        "potential flow",
        f"worst {worst['rel_error'] * 100:.2f} % "
        f"({worst['body']}, {worst['kind']} {worst['axis']})",
        "%",
        kind="check",
        holds=bool(check["rel_error"].max() <= tol),
        note="translational added mass measured (x, y, z): "
        + note
        + "; MuJoCo's fluid models add none, the twin enters it as armature and point bodies",
    )


def morris_forward(runs: pd.DataFrame) -> list[Row]:
    """Does the flat walk go forward in every Morris run, that is across the unknowns' whole
    ranges (measured)? The note says the wet weights and readings of the backward runs.
    No row for an empty table."""
    if not len(runs):
        return []
    v = runs["mean_speed_cm_s"].to_numpy(float)
    back = runs[~(v > 0)]
    note = f"{len(back)} of {len(runs)} runs at or below 0 cm/s"
    if len(back) and "wet_weight_n" in runs:
        w = runs["wet_weight_n"].to_numpy(float)
        lightest = float(back["wet_weight_n"].min())
        note += (
            f"; backward runs' wet weight {lightest:.2f}-{back['wet_weight_n'].max():.2f} N"
            f" (readings {', '.join(sorted(set(back['bend_reading'])))}); the "
            f"{int((w < lightest).sum())} runs lighter than {lightest:.2f} N all walk forward"
        )
    return [
        row(
            "flat walk forward across the unknowns' ranges (every Morris run)",
            "not stated",
            f"{np.nanmin(v):.2f} to {np.nanmax(v):.2f}",
            "cm/s",
            kind="measured",
            holds=bool(np.all(v > 0)),
            note=note + "; holds if every run goes forward",
        )
    ]


def reach(ident) -> list[Row]:
    """Can any corner of the unknowns reach the paper's flat 7.78 cm/s (measured): the fastest
    Morris run, with its bend reading and unknowns, and the fastest per reading."""
    runs = ident.morris_runs
    if not len(runs) or "bend_reading" not in runs:
        return []
    v = runs["mean_speed_cm_s"].to_numpy(float)
    best = runs.iloc[int(np.nanargmax(v))]
    design = ident.design.iloc[int(np.nanargmax(v))]
    per = runs.groupby("bend_reading")["mean_speed_cm_s"].max()
    from octolib.biped import identify

    at = ", ".join(f"{n} {design[n]:.3g}" for n in identify.FLAT_UNKNOWNS if n != "bend_reading")
    return [
        row(
            "fastest flat walk anywhere in the unknowns' ranges (Morris runs) reaches 7.78 cm/s",
            ident.target_cm_s,
            float(np.nanmax(v)),
            "cm/s",
            kind="measured",
            holds=within(float(np.nanmax(v)), ident.target_cm_s),
            note=f"{best['bend_reading']} reading, {at}; fastest per reading: "
            + ", ".join(f"{r} {x:.2f}" for r, x in per.items())
            + f" cm/s; calibration under the {ident.reading} reading "
            + ("brackets" if ident.reached else "does not reach")
            + " 7.78 cm/s",
        )
    ]


def identification(ident) -> list[Row]:
    """Rows of the identification (:class:`octolib.biped.identify.Identification`): the Morris
    ranking (not-comparable: the paper runs no sensitivity analysis), the calibrated value and
    speed (by-construction: fitted on the paper's 7.78 cm/s), the flat distance per cycle
    (by-construction: the fitted speed times the cycle), and the out-of-sample predictions at
    the calibrated value (measured)."""
    P = ident.predictions
    T0, Ts = ident.base_period_s, ident.sand_period_s
    cal, flat_s, sand = ident.calibrated, P.loc[f"flat T={Ts:g}"], P.loc["sand"]
    top = ident.indices[ident.indices["output"] == "mean_speed_cm_s"].sort_values("rank")
    ranking = ", ".join(f"{r.unknown} {r.mu_star:.2f}" for r in top.itertuples())
    v_cal = float(cal["mean_speed_cm_s"])
    rows = [
        row(
            "most influential unknown on the flat speed (Morris mu*)",
            "not stated",
            ident.name,
            "",
            kind="not-comparable",
            note=f"the paper runs no sensitivity analysis; mu* in cm/s over each range: {ranking}",
        )
    ]
    rows += morris_forward(ident.morris_runs)
    rows += reach(ident)
    last = list(ident.fitted)[-1]
    for name, value in ident.fitted.items():
        g = ident.grid_runs[name]["mean_speed_cm_s"].to_numpy(float)
        hit = ident.reached and name == last
        rows.append(
            row(
                f"calibrated {name} (fit on the flat 7.78 cm/s)",
                "not stated",
                float(value),
                "",
                kind="by-construction",
                note=(
                    "the range brackets 7.78 cm/s"
                    if hit
                    else "7.78 cm/s not reached in the range: closest grid value"
                )
                + f"; grid speeds {np.nanmin(g):.2f} to {np.nanmax(g):.2f} cm/s",
            )
        )
    rows += [
        row(
            f"flat mean speed at the calibrated value (T = {T0:g} s)",
            ident.target_cm_s,
            _num(v_cal),
            "cm/s",
            kind="by-construction",
            holds=within(v_cal, ident.target_cm_s),
            note="the calibration target"
            + (
                f"; fastest of the {len(ident.morris_runs)} Morris runs (all unknowns moved) "
                f"{ident.morris_runs['mean_speed_cm_s'].max():.2f} cm/s"
                if len(ident.morris_runs)
                else ""
            ),
        ),
        row(
            "flat distance per cycle at the calibrated value",
            PAPER_DISTANCE_PER_CYCLE_CM,
            _num(cal["distance_per_cycle_cm"]),
            "cm",
            kind="by-construction",
            holds=within(cal["distance_per_cycle_cm"], PAPER_DISTANCE_PER_CYCLE_CM),
            note=f"follows from the fitted speed x the 4 x {T0:g} s cycle",
        ),
    ]
    lo, hi = P.loc["sand lo", "mean_speed_cm_s"], P.loc["sand hi", "mean_speed_cm_s"]
    for label, paper, val, unit, note in (
        (
            f"predicted sand mean speed (T = {Ts:g} s)",
            5.3,
            sand["mean_speed_cm_s"],
            "cm/s",
            f"sand scale at the ends of its range: {lo:.2f} to {hi:.2f} cm/s",
        ),
        ("predicted sand distance per cycle", 10, sand["distance_per_cycle_cm"], "cm", ""),
        ("predicted sand CoM peak-to-peak fluctuation", 0.95, sand["com_fluctuation_cm"], "cm", ""),
        (
            f"predicted flat CoM peak-to-peak fluctuation (T = {T0:g} s)",
            0.65,
            cal["com_fluctuation_cm"],
            "cm",
            "",
        ),
    ):
        rows.append(
            row(
                label,
                paper,
                _num(val),
                unit,
                kind="measured",
                holds=within(val, paper),
                note="at the calibrated value; " + note,
            )
        )
    rows.append(sand_slower(sand["mean_speed_cm_s"], flat_s["mean_speed_cm_s"], Ts, "predicted: "))
    rows.append(
        row(
            f"predicted: sand fluctuates more than flat (same T = {Ts:g} s)",
            "0.95 > 0.65",
            f"{sand['com_fluctuation_cm']:.2f} vs {flat_s['com_fluctuation_cm']:.2f}",
            "cm",
            kind="measured",
            holds=bool(sand["com_fluctuation_cm"] > 1.1 * flat_s["com_fluctuation_cm"]),
            note="at the calibrated value; holds if at least 10 % larger",
        )
    )
    from scipy.stats import spearmanr

    per = sorted(ident.periods_s)
    v = np.array([P.loc[f"flat T={T:g}", "mean_speed_cm_s"] for T in per], float)
    rho = float(spearmanr(1 / np.array(per), v).statistic) if np.all(np.isfinite(v)) else np.nan
    rows.append(
        row(
            "predicted: flat speed rises with frequency (Spearman over periods)",
            "rises",
            _num(rho, "a run gave no speed"),
            "rho",
            kind="measured",
            # rank correlations are exact fractions (one swap in four: 0.8) that
            # floating point can leave a hair below; compare at 1e-9
            holds=bool(np.isfinite(rho) and rho >= 0.8 - 1e-9),
            note="at the calibrated value; T (s): cm/s = "
            + ", ".join(f"{T:g}: {x:.2f}" for T, x in zip(per, v, strict=False))
            + "; holds if rho >= 0.8 (one run per period)",
        )
    )
    return rows


def stance(
    table: pd.DataFrame,
    params: BipedParams,
    alternatives: Mapping[str, object] | None = None,
    tol: float = 0.1,
) -> list[Row]:
    """The standing twin's pitch stiffness (:func:`octolib.biped.stance.stiffness_table`):
    the hold test checked on frozen legs against the rigid-body formula (``check``, within
    ``tol`` relative at every wet weight), the stance at the wet weight nearest the paper's
    budget (``params``; measured: it holds its pitch when the stiffness is > 0, as a robot
    that stands and walks upright must), and the wet weight where the stiffness changes sign
    (measured, not stated), with the balloon radius that moves the paper's budget as far;
    then the rigid-body bound on one leg (:func:`octolib.biped.stance.single_support`,
    by-construction): can the swing foot leave the floor at the paper's budget, and up to
    which wet weight can it; with ``alternatives`` (label -> one-leg bound), last the row of
    :func:`one_leg_alternatives`."""
    from octolib.biped.stance import zero_crossing_n

    paper_wet_weight_n = params.target_wet_weight_n()
    # d(lift)/d(radius) of the paper's two balloons, N per mm: 3 L / r
    lift_per_mm = 3 * params.paper_balloon_lift_n() / params.balloon_radius_mm

    t = table.sort_values("wet_weight_n")
    rel = (t["rigid_legs_n_m_rad"] - t["rigid_estimate_n_m_rad"]).abs() / t[
        "rigid_estimate_n_m_rad"
    ].abs()
    worst = t.loc[rel.idxmax()]
    at = t.iloc[int(np.argmin(np.abs(t["wet_weight_n"].to_numpy() - paper_wet_weight_n)))]
    k = float(at["stiffness_n_m_rad"])
    w0 = zero_crossing_n(t)
    w0_rigid = zero_crossing_n(t, "rigid_estimate_n_m_rad")
    per_w = ", ".join(
        f"{w:g} N: {v:+.4f}" for w, v in zip(t["wet_weight_n"], t["stiffness_n_m_rad"], strict=True)
    )
    # k theta_touchdown - W_net d: linear in the wet weight (the lift changes at fixed
    # heights), so the interpolated zero is where the lean meets the touchdown angle
    t = t.assign(
        one_leg_margin_n_m=t["rigid_estimate_n_m_rad"] * np.radians(t["one_leg_touchdown_deg"])
        - t["wet_weight_n"] * t["one_leg_offset_mm"] * 1e-3
    )
    w1 = zero_crossing_n(t, "one_leg_margin_n_m")
    lean, touch = float(at["one_leg_lean_deg"]), float(at["one_leg_touchdown_deg"])
    per_lean = ", ".join(
        f"{w:g} N: {v:.1f}" for w, v in zip(t["wet_weight_n"], t["one_leg_lean_deg"], strict=True)
    )
    rows = [
        row(
            "pitch hold test on frozen legs matches the rigid-body formula sum (L - W) z",
            "formula",
            f"worst {rel.max() * 100:.1f} % (at {worst['wet_weight_n']:g} N)",
            "%",
            kind="check",
            holds=bool(rel.max() <= tol),
            note=f"frozen legs {worst['rigid_legs_n_m_rad']:+.4f} vs formula "
            f"{worst['rigid_estimate_n_m_rad']:+.4f} N m/rad; a check of the test, not of the robot",
        ),
        row(
            f"standing twin resists pitch at the paper's wet weight ({at['wet_weight_n']:.2f} N)",
            "stands upright",
            k,
            "N m/rad",
            kind="measured",
            holds=bool(k > 0),
            note=f"pitch stiffness of the stance in the original pose, bending legs (> 0 restores); "
            f"by wet weight: {per_w}; settle drift at most {t['drift_n_m'].max():.1e} N m",
        ),
        row(
            "wet weight above which the standing twin loses its pitch stiffness",
            "not stated",
            "none in the range" if w0 is None else round(w0, 3),
            "N",
            kind="measured",
            holds=None,
            note="rigid-body formula: "
            + ("no sign change in the range" if w0_rigid is None else f"{w0_rigid:.3f} N")
            + "; the legs' bending under the load takes the difference away"
            + (
                ""
                if w0 is None
                else f"; the paper's budget ({paper_wet_weight_n:.3f} N) is "
                f"{paper_wet_weight_n - w0:+.3f} N from it, as far as "
                f"{abs(paper_wet_weight_n - w0) / lift_per_mm:.2f} mm of balloon radius moves it "
                f"(the two {params.balloon_radius_mm / 10:g} cm balloons lift {lift_per_mm:.2f} N "
                "more per mm)"
            ),
        ),
        row(
            f"on one leg the swing foot can leave the floor at the paper's wet weight "
            f"({at['wet_weight_n']:.2f} N; rigid-body bound: lean < touchdown)",
            "lifts",
            "no upright equilibrium" if not np.isfinite(lean) else lean,
            "deg",
            kind="by-construction",
            holds=bool(lean < touch),
            note=f"net weight {at['one_leg_offset_mm']:.0f} mm beside the stance foot over the "
            f"rigid roll stiffness about it (small-angle lean, deg, by wet weight: {per_lean}); "
            f"the lifted foot lands at {touch:.1f} deg (its F bend under water over the leg "
            "spacing); bending legs only lean further, so a failed bound means the swing foot "
            "cannot stay up",
        ),
        row(
            "heaviest wet weight at which the rigid robot can stand on one leg",
            "not stated",
            "none in the range" if w1 is None else round(w1, 3),
            "N",
            kind="by-construction",
            holds=None,
            note="where the rigid lean on one foot reaches the lifted foot's touchdown angle: "
            "the zero of k theta - W_net d (the formula's stiffness times the touchdown angle, "
            "less the net weight's moment), which is linear in the wet weight, interpolated",
        ),
    ]
    if alternatives is not None:
        rows.append(one_leg_alternatives(alternatives))
    return rows


def one_leg_alternatives(bounds: Mapping[str, object]) -> Row:
    """Does any documented alternative of the twin at the paper's budget let the swing foot
    leave the floor, by the rigid-body bound on one leg
    (:class:`octolib.biped.stance.SingleSupport`, by-construction)? ``bounds`` maps each
    alternative's label to its bound; the note gives each lean against its touchdown."""
    if not bounds:
        raise ValueError("one_leg_alternatives needs at least one alternative")
    ok = [k for k, b in bounds.items() if b.possible]
    note = "; ".join(
        f"{k}: lean {b.lean_deg:.1f} vs touchdown {b.touchdown_deg:.1f} deg"
        for k, b in bounds.items()
    )
    return row(
        "a documented alternative of the twin stands on one leg at the paper's wet weight "
        "(rigid-body bound)",
        "lifts",
        ", ".join(ok) if ok else "none",
        kind="by-construction",
        holds=bool(ok),
        note=note + "; the bound does not depend on the foot's size, only on the heights and "
        "the spacing",
    )
