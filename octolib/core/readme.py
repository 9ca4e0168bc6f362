"""The README's generated blocks: numbers in the README come from here, never typed by hand.

Each block sits between ``<!-- begin generated: NAME ... -->`` and ``<!-- end generated: NAME
-->`` in ``README.md``; :func:`update` rewrites them (``octolib report`` does, after a
standard run), and ``tests/test_readme.py`` fails when one differs from what this module
generates now, so the README cannot drift from the results:

- ``findings``: the headline claims listed in ``docs/headline.csv`` as the committed claims
  tables (``figures/claims/``) have them, with the run's counts (:func:`findings_block`);
- ``envs``: the Gymnasium environments' spaces, episode limit and render modes, read from
  the registered environments, and their steps per second from the benchmark's record
  ``benchmarks/results/gym_envs.json`` (``python benchmarks/gym_envs.py``) (:func:`envs_block`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Callable

import pandas as pd

from octolib.core import paths, report, timings

VERDICT = {"true": "holds", "false": "does not hold", "n/a": "not judged"}
ENV_IDS = ("octolib/Posture-v0", "octolib/SnakeSwim-v2")
ENV_BENCHMARK = Path("benchmarks") / "results" / "gym_envs.json"


def markers(name: str) -> tuple[str, str]:
    return (
        f"<!-- begin generated: {name} (by `octolib report`; do not edit) -->",
        f"<!-- end generated: {name} -->",
    )


def headline_claims() -> pd.DataFrame:
    """``docs/headline.csv``: which claims (notebook, claim text) the findings table shows."""
    path = paths.ROOT / "docs" / "headline.csv"
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    if list(df.columns) != ["notebook", "claim"]:
        raise ValueError(f"{path}: columns {list(df.columns)}, expected ['notebook', 'claim']")
    return df


def _one_line(note: str, width: int = 90) -> str:
    """The first clause of a claim's note, cut at a word to ``width`` characters."""
    first = note.split(";")[0].strip()
    if len(first) <= width:
        return first
    return first[: width - 1].rsplit(" ", 1)[0] + " …"


COLUMNS = ["nb", "claim", "paper", "ours", "unit", "kind", "verdict", "why"]


def headline_rows(found: list, strict: bool = True) -> pd.DataFrame:
    """The headline claims of ``docs/headline.csv`` as the tables ``found``
    (:func:`octolib.core.report.tables`) have them, one row each (:data:`COLUMNS`). A headline
    claim no table has raises ValueError (``strict``; its text changed: update
    docs/headline.csv) or is left out."""
    by_stem = {c.stem: df for c, df, _ in found}
    rows = []
    for want in headline_claims().itertuples(index=False):
        df = by_stem.get(want.notebook)
        hit = df[df["claim"] == want.claim] if df is not None else None
        if hit is None or hit.empty:
            if not strict:
                continue
            raise ValueError(
                f"docs/headline.csv: claim {want.claim!r} is not in the claims table of "
                f"{want.notebook} (renamed? update docs/headline.csv)"
            )
        r = hit.iloc[0]
        verdict = "not comparable" if r["kind"] == "not-comparable" else VERDICT[r["holds"]]
        rows.append(
            [
                want.notebook[:2],
                r["claim"],
                r["paper"],
                r["ours"],
                r["unit"],
                r["kind"],
                verdict,
                _one_line(r["note"]),
            ]
        )
    return pd.DataFrame(rows, columns=COLUMNS)


def findings_block(figures: Path | None = None) -> str:
    """The README's findings: :func:`headline_rows` of the claims tables under ``figures``,
    with the run's counts."""
    found = report.tables(figures)
    t = report.tally(found)
    ref = t.reference or {}
    commits = sorted({str(p.get("commit")) for _, _, p in found if p})
    return "\n".join(
        [
            f"From the `{ref.get('profile')}` run (seed {ref.get('seed')}, commit "
            f"{', '.join(commits)}), all tables in [figures/REPORT.md](figures/REPORT.md): "
            f"**{t.headline()}**; {t.others()} rows do not count as holding.",
            *(
                [
                    "",
                    f"**Stale: {len(t.stale)} of {len(found)} tables** "
                    f"({', '.join(sorted(t.stale))}) no longer match the code, profile or seed "
                    "of the newest table (reasons in [figures/REPORT.md](figures/REPORT.md)); "
                    "their numbers are those of the code that made them, until the next "
                    "`make reproduce`.",
                ]
                if t.stale
                else []
            ),
            "",
            report._markdown_table(headline_rows(found)),
        ]
    )


def _space(space) -> str:
    """``Discrete(27)``, or ``Box(15,) float32: 10 in [-1, 1], 5 in [-0.27, 0.27]``."""
    import numpy as np

    if hasattr(space, "n"):
        return f"`Discrete({int(space.n)})`"
    pairs = np.stack([space.low.ravel(), space.high.ravel()], axis=1)
    bounds, counts = np.unique(pairs, axis=0, return_counts=True)
    order = np.argsort(-counts, kind="stable")
    if len(bounds) == 1:
        text = f"[{bounds[0][0]:g}, {bounds[0][1]:g}]"
    else:
        text = ", ".join(f"{counts[i]} in [{bounds[i][0]:g}, {bounds[i][1]:g}]" for i in order)
    return f"`Box{tuple(space.shape)}` {space.dtype}: {text}"


def envs_block() -> str:
    """Each registered environment's spaces, episode limit, render modes and (from the
    benchmark's record) steps per second."""
    import gymnasium as gym

    from octolib.core import robots

    robots.register_envs()

    record_path = paths.ROOT / ENV_BENCHMARK
    record = json.loads(record_path.read_text()) if record_path.is_file() else {}
    rows = []
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        try:
            rate = record.get("envs", {}).get(env_id)
            cpu = record.get("envs_cpu", {}).get(env_id)
            rows.append(
                [
                    f"`{env_id}`",
                    _space(env.observation_space),
                    _space(env.action_space),
                    str(gym.spec(env_id).max_episode_steps),
                    ", ".join(env.metadata.get("render_modes", [])) or "none",
                    f"{rate:,.0f}" if rate else "not measured",
                    f"{cpu:,.0f}" if cpu else "not measured",
                ]
            )
        finally:
            env.close()
    columns = [
        "id",
        "observation",
        "action",
        "max_episode_steps",
        "render",
        "steps per wall s",
        "steps per CPU s",
    ]
    where = (
        f"steps per second: median of {record.get('repeats')} runs of {record.get('steps')} random "
        f"steps, `python {ENV_BENCHMARK.parent.parent / 'gym_envs.py'}` on "
        f"{record.get('date')} (load average {record.get('load_average')}, "
        f"{record.get('machine')})"
        if record
        else f"steps/s: not measured yet (`python benchmarks/gym_envs.py` writes {ENV_BENCHMARK})"
    )
    return "\n".join([report._markdown_table(pd.DataFrame(rows, columns=columns)), "", where + "."])


# the README describes the committed standard run: its findings come from the checkout's figures/
BLOCKS: dict[str, Callable[[], str]] = {
    "findings": lambda: findings_block(paths.ROOT / "figures"),
    "envs": envs_block,
    "times": timings.times_block,
}


def blocks(text: str) -> dict[str, str]:
    """The generated blocks found in a README's ``text``: name -> content between markers."""
    found = {}
    for name in BLOCKS:
        start, end = markers(name)
        if start in text and end in text:
            found[name] = text.split(start, 1)[1].split(end, 1)[0].strip("\n")
    return found


def update(readme: Path | None = None, names: list[str] | None = None) -> list[str]:
    """Rewrite the README's generated blocks (all, or ``names``); returns those rewritten."""
    readme = Path(readme) if readme is not None else paths.ROOT / "README.md"
    if not readme.is_file():
        return []
    text = readme.read_text(encoding="utf-8")
    done = []
    for name in names or list(BLOCKS):
        start, end = markers(name)
        if start not in text or end not in text:
            continue
        before, rest = text.split(start, 1)
        after = rest.split(end, 1)[1]
        text = f"{before}{start}\n{BLOCKS[name]()}\n{end}{after}"
        done.append(name)
    if text != readme.read_text(encoding="utf-8"):
        readme.write_text(text, encoding="utf-8")
    return done


def update_if_published() -> list[str]:
    """:func:`update` when the figures folder of this process is the checkout's own
    ``figures/`` and its newest table is of profile ``standard`` (what ``make reproduce`` and
    ``octolib report`` after it do); a renamed headline claim is reported on stderr, not
    raised, so it never fails a finished run."""
    if paths.figures_dir().resolve() != (paths.ROOT / "figures").resolve():
        return []
    if report.tally(report.tables()).profile != "standard":
        return []
    try:
        return update()
    except ValueError as err:
        print(f"README's generated blocks not updated: {err}", file=sys.stderr)
        return []
