"""The numbers the docs state, checked against the claims tables they come from.

A :class:`Statement` names a doc (``docs/findings.md``, ``docs/running.md``, ``README.md``), a
pattern that finds the number there (its first group), and where the number comes from: a
cell of a claims table in ``figures/claims/`` (the row whose ``claim`` matches, its ``ours``
or ``note`` column, a pattern picking the number out of the cell), or any other source (a
profile's size, the registered Gymnasium ids). :func:`contradictions` lists every statement
whose number the source contradicts, and every statement whose pattern no longer finds its
sentence (a rewrite must update the statement, not drop it silently);
``tests/test_docnumbers.py`` fails on any. A stated number agrees when it equals the source's
value rounded to the digits stated.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from octolib.core import paths

_NUMBER = r"[-+]?\d[\d,]*(?:\.\d+)?"


@dataclass(frozen=True)
class Statement:
    """A number a doc states and its source. ``pattern``: a regex whose first group is the
    number in ``doc`` (relative to the checkout); ``source``: the value it must equal, from
    the tables of ``figures`` (a folder: the checkout's ``figures/``)."""

    doc: str
    pattern: str
    source: Callable[[Path], float]
    what: str


def _table(figures: Path, stem: str):
    import pandas as pd

    path = figures / "claims" / f"{stem}.csv"
    if not path.is_file():
        raise ValueError(f"{path}: no such claims table")
    return pd.read_csv(path, dtype=str, keep_default_na=False)


def cell(stem: str, claim: str, column: str = "ours", pick: str = f"({_NUMBER})"):
    """A source: the number ``pick`` (a regex, first group) finds in ``column`` of the row of
    ``figures/claims/<stem>.csv`` whose claim matches ``claim`` (a regex)."""

    def read(figures: Path) -> float:
        df = _table(figures, stem)
        rows = df[df["claim"].str.contains(claim, regex=True)]
        if len(rows) != 1:
            raise ValueError(f"{stem}: {len(rows)} rows match claim {claim!r} (expected one)")
        text = rows.iloc[0][column]
        m = re.search(pick, text)
        if m is None:
            raise ValueError(f"{stem}, {claim!r}: {column} {text!r} has no match for {pick!r}")
        return float(m.group(1).replace(",", ""))

    return read


def value(get: Callable[[], float]):
    """A source that is not a claims table (a profile's size, a count)."""
    return lambda figures: float(get())


def agrees(stated: str, actual: float) -> bool:
    """``stated`` (as written, ``1,047``, ``0.29``) equals ``actual`` rounded to its digits."""
    text = stated.replace(",", "")
    digits = len(text.split(".")[1]) if "." in text else 0
    return round(float(text), digits) == round(actual, digits)


def contradictions(
    statements: list[Statement], root: Path | None = None, figures: Path | None = None
) -> list[str]:
    """One line per statement the docs and their sources disagree on (or that is not found)."""
    root = Path(root) if root is not None else paths.PACKAGE_ROOT
    figures = Path(figures) if figures is not None else root / "figures"
    out = []
    for s in statements:
        text = " ".join((root / s.doc).read_text(encoding="utf-8").split())
        m = re.search(s.pattern, text)
        if m is None:
            out.append(f"{s.doc}: {s.what}: the sentence is gone (pattern {s.pattern!r})")
            continue
        try:
            actual = s.source(figures)
        except ValueError as err:
            out.append(f"{s.doc}: {s.what}: {err}")
            continue
        if not agrees(m.group(1), actual):
            out.append(f"{s.doc}: {s.what}: states {m.group(1)}, the source says {actual:g}")
    return out


def _speed_cycles() -> int:
    from octolib.core import profiles

    return profiles.get("standard").speed.cycles


def _registered_ids() -> int:
    from octolib.core import robots

    return sum(len(r.envs) for r in robots.discover().values())


N = _NUMBER
# docs/findings.md (the arm, the biped and the snake's standard table), README.md, running.md
STATEMENTS: list[Statement] = [
    Statement(
        "docs/findings.md",
        rf"RMS reprojection ({N}) px",
        cell("01_calibration", r"^stereo RMS reprojection"),
        "stereo RMS reprojection (px)",
    ),
    Statement(
        "docs/findings.md",
        rf"focal length within ({N}) %",
        cell("01_calibration", r"^recovered focal length error"),
        "focal length error (%)",
    ),
    Statement(
        "docs/findings.md",
        rf"baseline within ({N}) mm",
        cell("01_calibration", r"^recovered baseline error", pick=r"-?(\d[\d.]*)"),
        "baseline error (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"five markers to ({N}) mm mean",
        cell("01_calibration", r"^mean 3-D marker error"),
        "mean 3-D marker error (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"over ({N}) kept poses",
        cell("01_calibration", r"^dataset poses kept"),
        "poses kept",
    ),
    Statement(
        "docs/findings.md",
        rf"test RMSE of ({N}) mm \(tip",
        cell("02_data_model", r"^MLP error lower", pick=rf"MLP ({N})"),
        "MLP test RMSE (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"against ({N}) mm for the fitted piecewise",
        cell("02_data_model", r"^MLP error lower", pick=rf"PCC ({N})"),
        "PCC test RMSE (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"3x128 is best \(({N}) mm\)",
        cell("02_data_model", r"^accuracy saturates", pick=rf"best 3x128 ({N})"),
        "best architecture's RMSE (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"RMS \(({N}) mm\)\. On",
        cell("03_dqn_posture", r"^success threshold", pick=rf"= ({N})"),
        "success threshold (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"inverse on \d+ % \(median error ({N}) mm\)",
        cell("03_dqn_posture", r"^least-squares inverse"),
        "inverse's median error (mm)",
    ),
    Statement(
        "docs/findings.md",
        rf"oracle ({N}) % against greedy",
        cell("03_dqn_posture", r"^the tight threshold", pick=rf"oracle ({N})"),
        "tight threshold: oracle (%)",
    ),
    Statement(
        "docs/findings.md",
        rf"against greedy ({N}) %, \d+ % of greedy",
        cell("03_dqn_posture", r"^the tight threshold", pick=rf"greedy ({N})"),
        "tight threshold: greedy (%)",
    ),
    Statement(
        "docs/findings.md",
        rf"flat, T = 0\.5 s: ({N}) cm/s \(paper",
        cell("04_gait_design", r"^flat floor: mean speed$"),
        "flat mean speed (cm/s)",
    ),
    Statement(
        "docs/findings.md",
        rf"cm/s \(paper 7\.78\), ({N}) cm per cycle",
        cell("04_gait_design", r"^flat floor: distance per cycle$"),
        "flat distance per cycle (cm)",
    ),
    Statement(
        "docs/findings.md",
        rf"sand, T = 0\.3 s: ({N}) cm/s \(paper 5\.3",
        cell("04_gait_design", r"^sand: mean speed \(T = 0\.3 s\)$"),
        "sand mean speed (cm/s)",
    ),
    Statement(
        "docs/findings.md",
        rf"per cycle \(14\.5\), ({N}) cm CoM fluctuation",
        cell("04_gait_design", r"^flat floor: CoM peak-to-peak fluctuation$"),
        "flat CoM fluctuation (cm)",
    ),
    Statement(
        "docs/findings.md",
        rf"The robot tips by up to ({N}) deg",
        cell("04_gait_design", r"^no run tips over or blows up$", pick=rf"max tilt ({N})"),
        "largest tilt (deg)",
    ),
    Statement(
        "docs/findings.md",
        rf"the heading drifts by ({N}) deg per cycle",
        cell("04_gait_design", r"^straight gait keeps its heading$"),
        "heading drift (deg per cycle)",
    ),
    Statement(
        "docs/findings.md",
        rf"steps in place \(({N}) cm per cycle\)",
        cell("04_gait_design", r"^sand: distance per cycle"),
        "sand distance per cycle (cm)",
    ),
    Statement(
        "docs/findings.md",
        rf"Spearman rho \+?({N}), p {N}, over {N} stable",
        cell("05_speed_3sigma", r"^flat: speed rises with frequency", pick=rf"rho \+?({N})"),
        "Spearman rho",
    ),
    Statement(
        "docs/findings.md",
        rf"Spearman rho \+?{N}, p {N}, over ({N}) stable trials",
        cell("05_speed_3sigma", r"^flat: speed rises", "note", rf"({N}) stable trials"),
        "stable flat trials",
    ),
    Statement(
        "docs/findings.md",
        rf"R² of the line through 0 is ({N})",
        cell("05_speed_3sigma", r"^flat: speed approximately proportional"),
        "R² through 0",
    ),
    Statement(
        "docs/findings.md",
        rf"({N}) of 90 trials tip over or blow up",
        cell("05_speed_3sigma", r"^unstable trials$"),
        "unstable trials",
    ),
    Statement(
        "docs/findings.md",
        rf"Only ({N}) of the 90 stable trials become periodic",
        cell("05_speed_3sigma", r"^whole cycles measured", "note", rf"({N}) of \d+ stable"),
        "periodic trials",
    ),
    Statement(
        "docs/findings.md",
        rf"the fewest measured cycles is ({N})",
        cell("05_speed_3sigma", r"^whole cycles measured"),
        "fewest measured cycles",
    ),
    Statement(
        "docs/findings.md",
        rf"Sand at 0\.3 s makes ({N}) cm/s",
        cell("05_speed_3sigma", r"^sand: mean speed at T = 0\.3 s$"),
        "sand mean speed, notebook 05 (cm/s)",
    ),
    Statement(
        "docs/findings.md",
        rf"slower than flat at the same period \(({N}) cm/s\)",
        cell("05_speed_3sigma", r"^flat: mean speed at T = 0\.3 s$"),
        "flat mean speed at 0.3 s, notebook 05 (cm/s)",
    ),
    Statement(
        "README.md",
        rf"Table S5\), ({N})-cycle trials",
        value(_speed_cycles),
        "cycles per speed trial at standard",
    ),
    *[
        Statement(
            "docs/findings.md", pattern, cell("06_soft_vs_rigid_energy", claim, pick=pick), what
        )
        for pattern, claim, pick, what in (
            (
                rf"0\.024 m/s is ({N}) % on the lower contour",
                r"^P_soft / P_rigid at V = 0\.024 m/s \(per hinge, contour\)$",
                f"({N})",
                "snake headline per hinge, contour (%)",
            ),
            (
                rf"and ({N}) % iso-speed per hinge",
                r"^P_soft / P_rigid at V = 0\.024 m/s \(per hinge, iso-speed\)$",
                f"({N})",
                "snake headline per hinge, iso-speed (%)",
            ),
            (
                rf"per hinge, ({N}) % and {N} % per segment",
                r"^P_soft / P_rigid at V = 0\.024 m/s \(per segment, contour\)$",
                f"({N})",
                "snake headline per segment, contour (%)",
            ),
            (
                rf"per hinge, {N} % and ({N}) % per segment",
                r"^P_soft / P_rigid at V = 0\.024 m/s \(per segment, iso-speed\)$",
                f"({N})",
                "snake headline per segment, iso-speed (%)",
            ),
            (
                rf"has a median of ({N}) % and a 90 % interval",
                r"^19\.6 % within our band \(per hinge, iso-speed",
                rf"median ({N})",
                "snake band median (%)",
            ),
            (
                rf"a 90 % interval of ({N})-{N} %",
                r"^19\.6 % within our band \(per hinge, iso-speed",
                rf"interval ({N})-",
                "snake band's lower end (%)",
            ),
            (
                rf"the `standard` ratio is ({N}) % per hinge",
                r"per hinge, iso-speed\), twin variant: driven hinges elastic",
                f"({N})",
                "snake variant, driven hinges elastic (%)",
            ),
            (
                rf"the `standard` iso-speed gaits ({N}) % \(soft\)",
                r"^share of eq\. 6's sum \|tau omega\| that is negative work, soft",
                f"({N})",
                "soft negative-work share (%)",
            ),
            (
                rf"eq\. 6 per hinge \+({N}) % above its limit",
                r"^soft power_w at the chosen .* crossed step x stop",
                rf"\+({N}) %",
                "soft eq. 6 per hinge against its crossed limit (%)",
            ),
        )
    ],
    Statement(
        "README.md",
        rf"`import octolib.envs` registers ({N}) Gymnasium ids",
        value(_registered_ids),
        "Gymnasium ids registered",
    ),
    Statement(
        "README.md",
        rf"`max_episode_steps`: the ({N}) below, and",
        value(lambda: len(_readme_env_ids())),
        "Gymnasium ids in the README's table",
    ),
    Statement(
        "docs/running.md",
        rf"({N}) tests collected",
        value(lambda: _record()["make_test"]["tests"]),
        "tests of the make test on record",
    ),
    Statement(
        "docs/running.md",
        rf"fresh clone's `make test` at \w+, [^:]*: ({N}) s wall",
        value(lambda: _record()["make_test"]["seconds"]),
        "make test's time on record",
    ),
    Statement(
        "docs/running.md",
        rf"the six notebooks at `quick` took ({N}) s",
        value(lambda: _quick_seconds()),
        "quick workbook's time on record",
    ),
]


def _quick_seconds() -> float:
    from octolib.core import timings

    minutes = timings.profile_minutes("quick", _record())
    if minutes is None:
        raise ValueError("docs/timings.json has no whole quick workbook")
    return round(60 * minutes)


def _record() -> dict:
    from octolib.core import timings

    return timings.read_record()


def _readme_env_ids() -> list[str]:
    from octolib.core import readme

    return list(readme.ENV_IDS)
