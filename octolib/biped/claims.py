"""The biped's "paper vs this run" rows for notebook 04: the twin itself and its walks.

Each function takes results the notebooks computed (tables, dicts, small dataclasses) and
returns :class:`octolib.core.report.Row` objects; a notebook's claims cell only collects them.
Kinds: read-backs of inputs and fitted values are ``by-construction``; the leg's stroke bound,
the buoyancy arithmetic and Samuelson's bound are ``check``; what a walk gives is ``measured``.
A number counts as reproduced within +-20 % of the paper's value (:func:`within`).

One row, one function: its docstring says what the row claims and how its verdict is read;
the group functions (:func:`design`, :func:`walking`, ...) only list them in the claims
table's order. The other rows live beside this module: the timestep, repeatability and servo
checks (:mod:`octolib.biped.claims_checks`), notebook 05's speed trials
(:mod:`octolib.biped.claims_trials`), the identification (:mod:`octolib.biped.claims_identify`),
the stance (:mod:`octolib.biped.claims_stance`) and the float, flight and envelope
(:mod:`octolib.biped.float_claims`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from octolib.biped.buoyancy import BuoyancyBudget
from octolib.biped.legs import LegStroke
from octolib.biped.params import G
from octolib.core.report import Row, row

TOLERANCE = 0.2
PAPER_DISTANCE_PER_CYCLE_CM = 14.5
PAPER_MASS_KG = 0.4
PAPER_HEIGHT_M = 0.2
PAPER_BEND_DEG = 25

# (label, paper's value, WalkMetrics column, unit, note) of the flat and sand walks' numbers;
# the flat cycles' note depends on the walk and is set by :func:`walking`
FLAT_NUMBERS = (
    ("mean speed", 7.78, "mean_speed_cm_s", "cm/s", "T = {T:g} s; the summary says 7.86"),
    (
        "max instantaneous speed",
        12.8,
        "max_speed_cm_s",
        "cm/s",
        "0.1 s moving average; the summary says 8.5",
    ),
    ("distance per cycle", 14.5, "distance_per_cycle_cm", "cm", ""),
    ("CoM peak-to-peak fluctuation", 0.65, "com_fluctuation_cm", "cm", ""),
)
SAND_NUMBERS = (
    ("mean speed (T = {T:g} s)", 5.3, "mean_speed_cm_s", "cm/s", ""),
    (
        "distance per cycle",
        10,
        "distance_per_cycle_cm",
        "cm",
        "paper's 10 cm and 5.3 cm/s imply a 1.9 s cycle, not 4 x 0.3 s",
    ),
    ("CoM peak-to-peak fluctuation", 0.95, "com_fluctuation_cm", "cm", ""),
    ("cycles to cover 0.8 m", 8, "cycles_over_0p8m", "cycles", ""),
)
EXTENSION_NUMBERS = (
    ("mean speed", 7.78, "mean_speed_cm_s", "cm/s"),
    ("distance per cycle", 14.5, "distance_per_cycle_cm", "cm"),
    ("CoM peak-to-peak fluctuation", 0.65, "com_fluctuation_cm", "cm"),
)


def within(ours: float, paper: float, tol: float = TOLERANCE) -> bool:
    """``ours`` is finite and within ``tol`` (relative) of ``paper``."""
    return bool(np.isfinite(ours) and abs(ours - paper) <= tol * abs(paper))


def _num(v: float, why: str = "not measured (run stopped before a whole cycle)") -> float | str:
    """``v``, or why it is missing: ``why`` for nan, "never" for +inf (a count of cycles to
    cover a distance when the walk does not advance)."""
    if np.isfinite(v):
        return float(v)
    return "never (the walk does not advance)" if v == np.inf else why


def reading_label(case: str) -> str:
    """A case's name in a claim: ``"<r> reading"`` for a bend reading, else the case itself."""
    return f"{case} reading" if case in ("tangent", "chord") else case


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


# -- the twin itself ---------------------------------------------------------------------------
def total_mass(total_mass_kg: float) -> Row:
    """Read-back: the robot's dry mass against the paper's 0.4 kg (to 1 mg): an input of the
    float resolution (:mod:`octolib.biped.float`); the one chosen by the paper's text keeps
    two full 3.5 cm balloons and raises the mass."""
    ok = abs(total_mass_kg - PAPER_MASS_KG) < 1e-6
    return row(
        "total mass of the robot",
        PAPER_MASS_KG,
        total_mass_kg,
        "kg",
        kind="by-construction",
        holds=ok,
        note="input"
        if ok
        else "input of the float chosen by the paper's text (octolib.biped.float): with two "
        "full 3.5 cm balloons and the water its legs and platform displace, 0.4 kg floats, so "
        "the dry mass is raised until the paper's 0.41 N wet weight is left",
    )


def height(height_m: float) -> Row:
    """Read-back: the robot's highest point stands about 0.2 m above the floor (within 15 %);
    it follows from the leg and platform sizes chosen."""
    return row(
        "height of the robot",
        PAPER_HEIGHT_M,
        height_m,
        "m",
        kind="by-construction",
        holds=within(height_m, PAPER_HEIGHT_M, 0.15),
        note="highest point above the floor; follows from the chosen leg and platform sizes",
    )


def balloons_balance(budget: BuoyancyBudget) -> Row:
    """The paper's arithmetic on the twin's dry mass: with two full 3.5 cm balloons, and the
    water the legs and platform displace counted too, the wet weight is >= 0 (the robot
    sinks). A check at 0.4 kg; on a float whose dry mass was raised until it does, a
    read-back (the 0.4 kg check is then the float's own row)."""
    mass_kg = budget.weight_n / G
    raised = abs(mass_kg - PAPER_MASS_KG) > 1e-3
    return row(
        f"two 3.5 cm balloons balance the robot at its dry mass ({mass_kg:.3f} kg; wet weight "
        ">= 0)",
        "balanced",
        f"{budget.paper_wet_weight_n:+.2f} N with full balloons",
        "N",
        kind="by-construction" if raised else "check",
        holds=bool(budget.paper_wet_weight_n >= 0),
        note=(
            "the dry mass is raised until it does (the float chosen by the paper's text); at "
            "the paper's 0.4 kg the float's row says it floats; "
            if raised
            else ""
        )
        + f"the legs and platform displace water too; the twin's balloons, of one "
        f"radius {budget.effective_balloon_radius_mm:.1f} mm for lift, collision, drag and "
        f"added mass, lift {budget.balloon_lift_n:.2f} N",
    )


def wet_weight(budget: BuoyancyBudget) -> Row:
    """Read-back: the twin's wet weight is the paper's budget, 0.4 kg g less the two 3.5 cm
    balloons' lift (within 0.01 N)."""
    from octolib.biped.identify import UNKNOWNS

    _ww = UNKNOWNS["wet_weight_n"]
    paper_n = 0.4 * 9.81 - budget.paper_balloon_lift_n
    return row(
        "wet weight (paper's budget: 0.4 kg g - two 3.5 cm balloons)",
        round(paper_n, 3),
        budget.wet_weight_n,
        "N",
        kind="by-construction",
        holds=abs(budget.wet_weight_n - paper_n) < 0.01,
        note="input: the twin's default; an unknown of the identification "
        f"({_ww.low:g}-{_ww.high:g} N)",
    )


def bend(bend_deg: float, reading: str) -> Row:
    """Read-back: one cable pulled 32 mm bends a leg 25 deg under ``reading`` (within 1 deg),
    the figure the cable stiffness is fitted to."""
    return row(
        f"one cable pulled 32 mm bends a leg ({reading} reading)",
        PAPER_BEND_DEG,
        bend_deg,
        "deg",
        kind="by-construction",
        holds=abs(bend_deg - PAPER_BEND_DEG) <= 1,
        note="cable stiffness fitted to this (within 1 deg)",
    )


def mirror(mirror_deg: float, bend_deg: float, bend23_deg: float) -> Row:
    """Check: cables 2 and 3 pulled together bend the leg opposite to cable 1 (directions
    180 deg apart, within 5 deg); the note gives both bends."""
    return row(
        "cables 2+3 pulled 32 mm mirror cable 1 (direction difference)",
        180,
        mirror_deg,
        "deg",
        kind="check",
        holds=abs(mirror_deg - 180) < 5,
        note=f"bend {bend23_deg:.1f} deg vs {bend_deg:.1f} deg",
    )


def stroke_travel(name: str, s: LegStroke) -> Row:
    """Check, no verdict: the leg's F-to-B tip travel under reading ``name`` (the paper gives
    none); the note gives the stiffness, the tips' lifts and both bend readings."""
    return row(
        f"leg stroke, {name} reading: F-to-B tip travel",
        "not stated",
        s.travel_mm,
        "mm",
        kind="check",
        note=f"stiffness {s.cable_stiffness_n_m:.0f} N/m; F tip lifts "
        f"{s.lift_f_mm:.1f} mm, B tip {s.lift_b_mm:.1f} mm; tangent "
        f"{s.tangent_f_deg:.1f} deg, chord {s.chord_f_deg:.1f} deg",
    )


def stroke_bound(name: str, s: LegStroke) -> Row:
    """Check: the paper's 14.5 cm per cycle does not exceed the no-slip bound of the twin's
    leg under reading ``name`` (two F-to-B tip travels a cycle)."""
    return row(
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
        total_mass(total_mass_kg),
        height(height_m),
        balloons_balance(budget),
        wet_weight(budget),
        bend(bend_deg, reading),
        mirror(mirror_deg, bend_deg, bend23_deg),
    ]
    for name, s in strokes.items():
        rows += [stroke_travel(name, s), stroke_bound(name, s)]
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


# -- the walks ---------------------------------------------------------------------------------
def number(where: str, label: str, paper: float, value: float, unit: str, note: str) -> Row:
    """Measured: one of a walk's numbers (``where``: ``flat floor`` or ``sand``) within 20 %
    of the paper's; a missing one says why (:func:`_num`)."""
    return row(
        f"{where}: {label}",
        paper,
        _num(value),
        unit,
        kind="measured",
        holds=within(value, paper),
        note=note,
    )


def sand_fluctuates_more(
    sand: pd.Series, flat: pd.Series, flat_same_t: pd.Series, sand_period_s: float, how: str
) -> Row:
    """Measured: the CoM fluctuates more on sand than on the flat floor at the same period
    (``flat_same_t``), by at least 10 % (the paper's is 46 % larger)."""
    return row(
        "sand fluctuates more than flat",
        "0.95 > 0.65",
        f"{sand.com_fluctuation_cm:.2f} vs {flat.com_fluctuation_cm:.2f}",
        "cm",
        kind="measured",
        holds=bool(sand.com_fluctuation_cm > 1.1 * flat_same_t.com_fluctuation_cm),
        note=f"both at T = {sand_period_s:g} s (flat at its own T: "
        f"{flat.com_fluctuation_cm:.2f}); holds if at least 10 % larger (the paper's is 46 % "
        f"larger); {how}",
    )


def turns_left(left_deg_per_cycle: float) -> Row:
    """Measured: the left-turn gait (ours, from straight_lift) turns counter-clockwise."""
    return row(
        "left turn turns left",
        "left (not quantified)",
        _num(left_deg_per_cycle),
        "deg/cycle",
        kind="measured",
        holds=bool(left_deg_per_cycle > 0),
        note="our gait design (from straight_lift); + = counter-clockwise",
    )


def turns_right(right_deg_per_cycle: float) -> Row:
    """Measured: the right-turn gait (ours) turns clockwise."""
    return row(
        "right turn turns right",
        "right (not quantified)",
        _num(right_deg_per_cycle),
        "deg/cycle",
        kind="measured",
        holds=bool(right_deg_per_cycle < 0),
        note="our gait design",
    )


def keeps_heading(heading_deg_per_cycle: float, left: float, right: float, how: str) -> Row:
    """Measured: the straight gait turns more slowly than either turning gait."""
    return row(
        "straight gait keeps its heading",
        "straight",
        _num(heading_deg_per_cycle),
        "deg/cycle",
        kind="measured",
        holds=bool(abs(heading_deg_per_cycle) < min(abs(left), abs(right))),
        note=f"holds if smaller than either turn's rate; {how}",
    )


def walking(
    M: pd.DataFrame,
    flat_period_s: float,
    sand_period_s: float,
    gait: str = "straight",
    servo_deg_s: float = 375.0,
    measured_cycles: Mapping[str, int] | None = None,
) -> list[Row]:
    """Rows of notebook 04's runs; ``M`` is indexed by run (flat, flat_T0.3, sand, left,
    right) with the columns of :class:`octolib.biped.walk_metrics.WalkMetrics`. ``gait`` names the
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

    def joined(run: str, note: str) -> str:
        return "; ".join(x for x in (how(run), note) if x)

    cycles_note = "measured" if fl.crossed_0p8m else "0.8 m / distance per cycle"
    flat_numbers = (
        *FLAT_NUMBERS,
        ("cycles to cover 0.8 m", 5.5, "cycles_over_0p8m", "cycles", cycles_note),
    )
    r = [
        number(
            "flat floor", label, paper, fl[key], unit, joined("flat", note.format(T=flat_period_s))
        )
        for label, paper, key, unit, note in flat_numbers
    ]
    r += [
        number("sand", label.format(T=sand_period_s), paper, sd[key], unit, joined("sand", note))
        for label, paper, key, unit, note in SAND_NUMBERS
    ]
    return r + [
        sand_slower(sd.mean_speed_cm_s, f03.mean_speed_cm_s, sand_period_s),
        sand_fluctuates_more(sd, fl, f03, sand_period_s, how("sand")),
        turns_left(left),
        turns_right(right),
        keeps_heading(fl.heading_deg_per_cycle, left, right, how("flat")),
    ]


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
        for label, paper, key, unit in EXTENSION_NUMBERS
    ]


def reaches_periodic(run: str, ss) -> Row:
    """Measured: the run's per-cycle advance settles (``ss``:
    :class:`octolib.biped.walk_metrics.SteadyState`); the note lists every cycle's advance."""
    adv = ", ".join(f"{x:.1f}" for x in ss.advances_cm)
    return row(
        f"{run}: the walk reaches a periodic regime (per-cycle advance)",
        "periodic",
        f"from cycle {ss.first_cycle}" if ss.periodic else "not periodic",
        "",
        kind="measured",
        holds=bool(ss.periodic),
        note=f"advance per cycle (cm): {adv}; periodic from the first cycle after which "
        f"every cycle lies within {ss.tol_cm:.2f} cm of the last three's mean",
    )


def periodic_cycles(run: str, ss, min_cycles: int) -> Row:
    """Check of the run length: at least ``min_cycles`` whole cycles lie in the periodic
    regime."""
    return row(
        f"{run}: whole cycles measured in the periodic regime",
        f">= {min_cycles}",
        int(ss.cycles),
        "cycles",
        kind="check",
        holds=bool(ss.periodic and ss.cycles >= min_cycles),
        note="our criterion: at least 8 whole periodic cycles (profiles standard and paper)",
    )


def periodic(steady: Mapping[str, object], min_cycles: int) -> list[Row]:
    """Per headline run (``steady[run]``: :class:`octolib.biped.walk_metrics.SteadyState`): does
    its per-cycle advance reach a periodic regime (measured), and are at least
    ``min_cycles`` whole cycles measured inside it (check of the run length)."""
    rows = []
    for run, ss in steady.items():
        rows += [reaches_periodic(run, ss), periodic_cycles(run, ss, min_cycles)]
    return rows
