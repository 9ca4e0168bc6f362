"""Notebook 03's "paper vs this run" rows (posture control) and its findings text.

Summaries are :func:`octolib.arm.posture_episodes.summary` tables (index: controller, with
the lattice-oracle ceiling ``oracle`` beside the controllers). Kinds: the success threshold
is ``by-construction``; the controllers' comparisons are ``measured``; the DQN success rate
against the paper's 71 % is ``not-comparable``. Each verdict is a small function of numbers
(:func:`at_ceiling`, :func:`has_headroom`, :func:`beats_every_seed`, :func:`inside`), the
prose beside it in the rows; :func:`posture_findings` uses the same verdicts, so the text
cannot disagree with the table.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from octolib.core.report import Row, row

PAPER_DQN_SUCCESS = 0.71
GREEDY_SOLVES = 0.90  # "one-step search solves the task": >= 90 % success
REACHABLE_TOL_MM = 1e-3  # the inverse's median error above this: targets not hit exactly
CEILING_TOL = 0.01  # greedy within 1 point of the lattice oracle: it sits on the ceiling
HEADROOM_MIN = 0.05  # a variant has headroom when the oracle beats greedy by 5 points or more
NOT_COMPARABLE_71 = (
    "the paper's 71 % is a success rate during training, at a threshold, "
    "action step, state and reward given only in its Supplementary Tables "
    "S2-S3, which the text does not include; our task (measured targets, "
    "our threshold and actions) is a different one"
)


# ---- verdicts --------------------------------------------------------------------------------
def at_ceiling(greedy_rate: float, oracle_rate: float) -> bool:
    """Greedy search within :data:`CEILING_TOL` of the lattice-oracle ceiling."""
    return bool(greedy_rate >= oracle_rate - CEILING_TOL)


def has_headroom(oracle_rate: float, greedy_rate: float) -> bool:
    """The ceiling at least :data:`HEADROOM_MIN` above greedy search."""
    return bool(oracle_rate >= greedy_rate + HEADROOM_MIN)


def beats_every_seed(seed_rates: pd.Series, greedy_rate: float) -> bool:
    """Every DQN seed's success rate above greedy search's."""
    return bool(seed_rates.min() > greedy_rate)


def inside(low: float, value: float, high: float) -> bool:
    """``low <= value <= high`` (a rate inside a Wilson interval)."""
    return bool(low <= value <= high)


# ---- notebook 03 ----------------------------------------------------------------------------
def posture(
    model_summary: pd.DataFrame,
    twin_summary: pd.DataFrame,
    twin_model_summary: pd.DataFrame,
    variants: dict[str, pd.DataFrame],
    headroom: "Headroom | None",
    training_rate: float,
    success_mm: float,
    k_rms: float,
    stereo_rms_mm: float,
    max_steps: int,
) -> list[Row]:
    """Rows of notebook 03. Summaries are :func:`octolib.arm.posture_episodes.summary` tables
    (index: controller, with the ``oracle`` ceiling beside the controllers).
    ``model_summary``: all episodes on the model; ``twin_summary``: the closed loop on the twin
    (:func:`octolib.arm.posture_episodes.twin_summary`, with Wilson intervals);
    ``twin_model_summary``: the same episodes on the model; ``variants``: name -> summary of
    a harder variant on the model (the DQN trained on the main task); ``headroom``: the
    variant with headroom above greedy and its own DQN seeds (:class:`Headroom`)."""
    s = model_summary
    n = int(s["episodes"].iloc[0])
    baselines = s.drop(index=["DQN", "oracle"], errors="ignore")
    best = baselines["success_rate"].idxmax()
    rows = [
        row(
            "success threshold",
            "not given (Tables S2-S3)",
            f"{k_rms:g} x {stereo_rms_mm:.3f} = {success_mm:.3f}",
            "mm",
            kind="by-construction",
            note="k times the stereo chain's RMS 3-D marker error (mean marker distance)",
        ),
        row(
            "greedy one-step search on the model solves the task (>= 90 % of targets)",
            "no baseline in the paper",
            100 * float(s.loc["greedy", "success_rate"]),
            "%",
            kind="measured",
            holds=bool(s.loc["greedy", "success_rate"] >= GREEDY_SOLVES),
            note=f"{n} stereo-measured targets, at most {max_steps} steps of 1 mm; "
            f"median final error {s.loc['greedy', 'median_final_error_mm']:.2f} mm",
        ),
        row(
            "least-squares inverse leaves a non-zero error (targets not hit by construction)",
            "n/a",
            s.loc["inverse", "median_final_error_mm"],
            "mm median",
            kind="measured",
            holds=bool(s.loc["inverse", "median_final_error_mm"] > REACHABLE_TOL_MM),
            note=f"success {100 * s.loc['inverse', 'success_rate']:.0f} %, one shot, "
            f"{s.loc['inverse', 'median_ms_per_target']:.1f} ms per target",
        ),
    ]
    if "oracle" in s.index:
        rows.append(_at_ceiling("the task", s, n))
        rows += [_at_ceiling(name, v, int(v["episodes"].iloc[0])) for name, v in variants.items()]
    if "DQN" in s.index:
        rows += _dqn_rows(s, baselines, best, variants, training_rate)
    if headroom is not None:
        rows += _headroom_rows(headroom)
    rows += _twin_rows(twin_summary, twin_model_summary)
    return rows


def _dqn_rows(
    s: pd.DataFrame,
    baselines: pd.DataFrame,
    best: str,
    variants: dict[str, pd.DataFrame],
    training_rate: float,
) -> list[Row]:
    """The DQN against the best baseline, the paper's 71 % (not comparable) and the DQN
    against greedy search on each variant."""
    dqn = float(s.loc["DQN", "success_rate"])
    rows = [
        row(
            "DQN succeeds at least as often as the best baseline (model)",
            "n/a (no baseline in the paper)",
            f"DQN {100 * dqn:.0f} vs {best} {100 * baselines.loc[best, 'success_rate']:.0f}",
            "%",
            kind="measured",
            holds=bool(dqn >= baselines.loc[best, "success_rate"]),
            note=f"median final error DQN {s.loc['DQN', 'median_final_error_mm']:.2f} mm, "
            f"{best} {baselines.loc[best, 'median_final_error_mm']:.2f} mm",
        ),
        row(
            "DQN success rate in simulation",
            100 * PAPER_DQN_SUCCESS,
            100 * dqn,
            "%",
            kind="not-comparable",
            note=NOT_COMPARABLE_71,
        ),
        row(
            "rolling training success at the end of training",
            100 * PAPER_DQN_SUCCESS,
            100 * training_rate,
            "%",
            kind="not-comparable",
            note="a training-time rate like the paper's, but at our threshold, actions "
            "and reward; the paper's are in Supplementary Tables S2-S3, not in its "
            "text, and its training targets are its own",
        ),
    ]
    for name, v in variants.items():
        rows.append(
            row(
                f"DQN beats greedy search: {name}",
                "n/a",
                f"DQN {100 * v.loc['DQN', 'success_rate']:.0f} vs greedy "
                f"{100 * v.loc['greedy', 'success_rate']:.0f}",
                "%",
                kind="measured",
                holds=bool(v.loc["DQN", "success_rate"] > v.loc["greedy", "success_rate"]),
                note=f"inverse {100 * v.loc['inverse', 'success_rate']:.0f} %"
                + _oracle_note(v)
                + f"; {int(v['episodes'].iloc[0])} episodes",
            )
        )
    return rows


@dataclass(frozen=True)
class Headroom:
    """The variant with headroom above greedy: its ``name``, its summary (controllers, the
    ``oracle`` and one ``DQN seed <s>`` row per seed trained on it), why it has headroom
    (``why``) and the share of greedy episodes that stopped at a local minimum (``stuck``)."""

    name: str
    summary: pd.DataFrame
    why: str
    stuck: float

    def seeds(self) -> pd.Series:
        """Success rate of each DQN seed."""
        rates = self.summary["success_rate"]
        return rates[[c for c in rates.index if str(c).startswith("DQN seed")]]


def _span(rates: pd.Series) -> str:
    """``lo-hi`` of a few rates in %, one number when they agree."""
    lo, hi = f"{100 * rates.min():.0f}", f"{100 * rates.max():.0f}"
    return lo if lo == hi else f"{lo}-{hi}"


def _oracle_note(v: pd.DataFrame) -> str:
    return (
        f"; lattice-oracle ceiling {100 * v.loc['oracle', 'success_rate']:.0f} %"
        if ("oracle" in v.index)
        else ""
    )


def _at_ceiling(name: str, v: pd.DataFrame, n: int) -> Row:
    g, o = float(v.loc["greedy", "success_rate"]), float(v.loc["oracle", "success_rate"])
    return row(
        f"greedy one-step search reaches the lattice-oracle ceiling: {name}",
        "n/a",
        f"greedy {100 * g:.0f} vs oracle {100 * o:.0f}",
        "%",
        kind="measured",
        holds=at_ceiling(g, o),
        note=f"holds within {100 * CEILING_TOL:.0f} point: then no controller with these 27 "
        f"moves can beat greedy here; {n} episodes",
    )


def _headroom_rows(h: Headroom) -> list[Row]:
    v = h.summary
    g, o = float(v.loc["greedy", "success_rate"]), float(v.loc["oracle", "success_rate"])
    seeds = h.seeds()
    n = int(v["episodes"].iloc[0])
    rows = [
        row(
            f"the {h.name} variant leaves headroom above greedy "
            f"(oracle >= greedy + {100 * HEADROOM_MIN:.0f} points)",
            "n/a",
            f"oracle {100 * o:.0f} vs greedy {100 * g:.0f}",
            "%",
            kind="measured",
            holds=has_headroom(o, g),
            note=f"{h.why}; {100 * h.stuck:.0f} % of greedy's episodes stop early at a local "
            f"minimum; {n} episodes",
        )
    ]
    if len(seeds):
        rows.append(
            row(
                f"DQN trained on the {h.name} variant beats greedy search there (every seed)",
                "n/a",
                f"DQN {_span(seeds)} (mean {100 * seeds.mean():.0f}, {len(seeds)} seeds) "
                f"vs greedy {100 * g:.0f}",
                "%",
                kind="measured",
                holds=beats_every_seed(seeds, g),
                note=f"oracle ceiling {100 * o:.0f} %, inverse "
                f"{100 * v.loc['inverse', 'success_rate']:.0f} %; {n} episodes per seed",
            )
        )
    return rows


def _twin_rows(twin: pd.DataFrame, model: pd.DataFrame) -> list[Row]:
    n = int(twin["episodes"].iloc[0])
    ctrl = [c for c in twin.index if c in model.index]
    carried = {
        c: inside(twin.loc[c, "ci_low"], model.loc[c, "success_rate"], twin.loc[c, "ci_high"])
        for c in ctrl
    }
    truth = {
        c: inside(twin.loc[c, "ci_low"], twin.loc[c, "true_success_rate"], twin.loc[c, "ci_high"])
        for c in twin.index
    }

    def rate(c, col="success_rate", lo="ci_low", hi="ci_high"):
        t = twin.loc[c]
        return f"{c} {100 * t[col]:.0f} [{100 * t[lo]:.0f}-{100 * t[hi]:.0f}]"

    return [
        row(
            "model-only success carries over to the twin in closed loop "
            "(the model's rate inside the twin's 95 % interval, every controller)",
            "not tested in the paper",
            ", ".join(rate(c) for c in twin.index),
            "% on the twin (measured)",
            kind="measured",
            holds=bool(all(carried.values())),
            note=f"{n} episodes per controller through the stereo chain; model on the same "
            "episodes "
            + ", ".join(f"{c} {100 * model.loc[c, 'success_rate']:.0f}" for c in ctrl)
            + (
                f"; oracle ceiling {100 * model.loc['oracle', 'success_rate']:.0f}"
                if "oracle" in model.index
                else ""
            ),
        ),
        row(
            "closed-loop success on the twin's truth agrees with success on the measurement "
            "(inside its 95 % interval, every controller)",
            "not tested in the paper",
            ", ".join(
                rate(c, "true_success_rate", "true_ci_low", "true_ci_high") for c in twin.index
            ),
            "% on the twin (truth)",
            kind="measured",
            holds=bool(all(truth.values())),
            note="truth: the twin's true markers against the target pose's true markers; "
            "Wilson 95 % intervals",
        ),
    ]


TIGHT_WHY = (
    "at so tight a threshold the 1-mm lattice has local minima of the posture error: one-step "
    "search stops where no single move improves, though a setting the moves can reach within "
    "the budget lies under the threshold"
)


def _pct(v: pd.DataFrame, c: str, col: str = "success_rate") -> str:
    return f"{100 * float(v.loc[c, col]):.0f} %"


def _headroom_finding(headroom: Headroom) -> str:
    """The findings' paragraph on the variant with headroom and its DQN seeds."""
    v, seeds = headroom.summary, headroom.seeds()
    g = float(v.loc["greedy", "success_rate"])
    text = (
        f"- **Headroom, {headroom.name}:** the ceiling is {_pct(v, 'oracle')} against "
        f"greedy's {_pct(v, 'greedy')}: {headroom.why} ({100 * headroom.stuck:.0f} % of "
        f"greedy's episodes stop early at a local minimum). The inverse reaches "
        f"{_pct(v, 'inverse')}."
    )
    if len(seeds):
        verdict = (
            "beats greedy search with every seed"
            if beats_every_seed(seeds, g)
            else "does not beat greedy search with every seed"
            if seeds.max() > g
            else "does not beat greedy search with any seed"
        )
        text += (
            f" A DQN trained on this variant reaches {_span(seeds)} % over {len(seeds)} "
            f"seeds (mean "
            f"{100 * seeds.mean():.0f} %): it {verdict}."
        )
    return text


def posture_findings(
    model_summary: pd.DataFrame,
    twin_summary: pd.DataFrame,
    twin_model_summary: pd.DataFrame,
    variants: dict[str, pd.DataFrame],
    headroom: Headroom | None,
    profile: str,
) -> str:
    """Notebook 03's findings as Markdown, every number from this run's tables (the same ones
    that fill its claims table), so the text cannot disagree with the CSV."""
    s = model_summary
    n = int(s["episodes"].iloc[0])
    lines = [
        f"*Generated from this run's tables (profile `{profile}`, {n} episodes on the model, "
        f"{int(twin_summary['episodes'].iloc[0])} per controller on the twin).*",
        "",
    ]
    lines.append(
        f"- **The least-squares inverse of the model** succeeds on {_pct(s, 'inverse')} of "
        f"the measured targets in one move (median final error "
        f"{s.loc['inverse', 'median_final_error_mm']:.2f} mm, the network's own error on a "
        f"measured posture; {s.loc['inverse', 'median_ms_per_target']:.0f} ms per target)."
    )
    if "oracle" in s.index:
        lines.append(
            f"- **Greedy one-step search** succeeds on {_pct(s, 'greedy')} in "
            f"{s.loc['greedy', 'mean_steps']:.1f} steps on average; the lattice-oracle ceiling "
            f"(the best any controller with the 27 moves can reach within the budget) is "
            f"{_pct(s, 'oracle')}, so on this task "
            + (
                "no controller with these moves can beat greedy search."
                if at_ceiling(s.loc["greedy", "success_rate"], s.loc["oracle", "success_rate"])
                else "there is room above greedy search."
            )
        )
    if "DQN" in s.index:
        lines.append(
            f"- **The DQN** (trained on the task) succeeds on {_pct(s, 'DQN')} against greedy's "
            f"{_pct(s, 'greedy')} (median final error {s.loc['DQN', 'median_final_error_mm']:.2f} "
            f"vs {s.loc['greedy', 'median_final_error_mm']:.2f} mm)."
        )
    for name, v in variants.items():
        parts = [f"{c} {_pct(v, c)}" for c in v.index]
        lines.append(f"- **Variant, {name}:** " + ", ".join(parts) + ".")
    if headroom is not None:
        lines.append(_headroom_finding(headroom))
    t, m = twin_summary, twin_model_summary
    lines.append(
        "- **Closed loop on the twin** (stereo chain in the loop), success on the measurement "
        "[95 % interval] / on the twin's truth: "
        + "; ".join(
            f"{c} {100 * t.loc[c, 'success_rate']:.0f} [{100 * t.loc[c, 'ci_low']:.0f}-"
            f"{100 * t.loc[c, 'ci_high']:.0f}] / {100 * t.loc[c, 'true_success_rate']:.0f} %"
            for c in t.index
        )
        + "; the model on the same episodes: "
        + ", ".join(f"{c} {_pct(m, c)}" for c in m.index)
        + "."
    )
    lines.append(
        "- **The paper's 71 %** is a success rate during training at a threshold, actions and "
        "reward given only in its Supplementary Tables S2-S3: `not-comparable`."
    )
    return "\n".join(lines)
