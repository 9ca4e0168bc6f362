"""The "paper vs this run" claims tables and the assembled ``figures/REPORT.md``.

A claim is one :class:`Row`: the paper's value, ours (computed by this run), the kind of
evidence it is (:data:`KINDS`) and whether it holds. Each system's ``claims`` module turns the
computed results into rows; a notebook collects them in a :class:`Claims` and writes them with
one call: ``figures/claims/<notebook>.csv`` and a provenance sidecar ``<notebook>.json``
(profile, seed, executor, commit with a dirty flag, UTC time, run id, and the cache keys of the
results the notebook used). :func:`assemble_report` gathers the tables into ``REPORT.md`` with
each table's own provenance, marks stale ones, and counts holds among measured rows only.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from octolib.core import cache, paths
from octolib.core.provenance import git_state, versions

COLUMNS = ["claim", "paper", "ours", "unit", "kind", "holds", "note"]
KINDS = {
    "measured": "computed by this run; it could have come out either way",
    "by-construction": "an input, a fitted value or a default read back",
    "check": "an implementation or mathematical check",
    "not-comparable": "our task differs from the paper's, so the verdict says nothing about it",
}
RUN_ID_ENV = "OCTOLIB_RUN_ID"


def _holds_text(holds: bool | None) -> str:
    if holds is None:
        return "n/a"
    if isinstance(holds, (bool, np.bool_)):
        return "true" if holds else "false"
    raise TypeError(f"holds must be True, False or None (n/a), not {holds!r}")


def _value_text(value: object) -> str:
    if isinstance(value, (float, np.floating)):
        if math.isnan(value):
            raise ValueError(
                "a claim's value is NaN: say why it is missing instead "
                "(pass a string such as 'not measured at quick')"
            )
        return f"{value:.4g}"
    if isinstance(value, (np.integer,)):
        return str(int(value))
    return str(value)


@dataclass(frozen=True)
class Row:
    """One claim. ``paper`` and ``ours`` are kept as text (numbers to 4 significant digits)."""

    claim: str
    paper: str
    ours: str
    unit: str
    kind: str
    holds: str
    note: str

    @property
    def held(self) -> bool | None:
        return {"true": True, "false": False, "n/a": None}[self.holds]


def row(
    claim: str,
    paper: object,
    ours: object,
    unit: str = "",
    *,
    kind: str,
    holds: bool | None = None,
    note: str = "",
) -> Row:
    """A checked :class:`Row`. ``kind`` is one of :data:`KINDS`; a ``not-comparable`` row has
    no verdict (``holds=None``) and must say why in its ``note``."""
    if not claim:
        raise ValueError("a claim needs a non-empty description")
    if kind not in KINDS:
        raise ValueError(f"claim {claim!r}: kind {kind!r}, expected one of {sorted(KINDS)}")
    if kind == "not-comparable" and (holds is not None or not note):
        raise ValueError(
            f"claim {claim!r}: a not-comparable row takes holds=None and a note "
            "that says why it is not comparable"
        )
    return Row(claim, _value_text(paper), _value_text(ours), unit, kind, _holds_text(holds), note)


@dataclass
class Claims:
    """Rows of one notebook's claims table, written to ``figures/claims/<notebook>.csv``.

    ``profile``, ``seed`` and ``executor`` are the notebook's parameters; they go into the
    provenance sidecar with the commit and the cache keys the notebook used."""

    notebook: str
    profile: str = "unknown"
    seed: int | None = None
    executor: str = "local"
    rows: list[Row] = field(default_factory=list)

    def add(
        self,
        claim: str,
        paper: object,
        ours: object,
        unit: str = "",
        *,
        kind: str,
        holds: bool | None = None,
        note: str = "",
    ) -> None:
        self.rows.append(row(claim, paper, ours, unit, kind=kind, holds=holds, note=note))

    def extend(self, rows: list[Row]) -> "Claims":
        for r in rows:
            if not isinstance(r, Row):
                raise TypeError(f"expected report.Row, got {type(r).__name__}")
            self.rows.append(r)
        return self

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame([asdict(r) for r in self.rows], columns=COLUMNS)

    def provenance(self) -> dict:
        commit, _ = git_state()
        dirty = source_dirty()
        return {
            "notebook": self.notebook,
            "profile": self.profile,
            "seed": self.seed,
            "executor": self.executor,
            "commit": commit,
            "dirty": dirty,
            "written_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "run_id": os.environ.get(RUN_ID_ENV, ""),
            "cache_keys": cache.used_keys(),
            "versions": versions(),
        }

    def write(self) -> pd.DataFrame:
        """Write the CSV and its sidecar; return the table (a notebook's last line shows it)."""
        if not self.rows:
            raise ValueError(f"notebook {self.notebook!r} recorded no claims")
        df = self.frame()
        out = paths.claims_dir() / f"{self.notebook}.csv"
        df.to_csv(out, index=False)
        out.with_suffix(".json").write_text(json.dumps(self.provenance(), indent=2) + "\n")
        return df


def read_claims(csv_path: Path) -> pd.DataFrame:
    """A claims CSV, checked to have exactly :data:`COLUMNS` and valid ``kind``/``holds``."""
    df = pd.read_csv(csv_path, dtype=str, keep_default_na=False)
    if list(df.columns) != COLUMNS:
        raise ValueError(f"{csv_path}: columns {list(df.columns)}, expected {COLUMNS}")
    bad = set(df["holds"]) - {"true", "false", "n/a"}
    if bad:
        raise ValueError(f"{csv_path}: column 'holds' has {sorted(bad)}, expected true/false/n/a")
    bad = set(df["kind"]) - set(KINDS)
    if bad:
        raise ValueError(f"{csv_path}: column 'kind' has {sorted(bad)}, expected {sorted(KINDS)}")
    return df


def read_provenance(csv_path: Path) -> dict | None:
    side = Path(csv_path).with_suffix(".json")
    if not side.exists():
        return None
    try:
        return json.loads(side.read_text())
    except json.JSONDecodeError:
        return None


def _markdown_table(df: pd.DataFrame) -> str:
    def cells(row):
        return "| " + " | ".join(str(v).replace("|", "\\|") for v in row) + " |"

    lines = [cells(df.columns), "|" + "---|" * len(df.columns)]
    lines += [cells(row) for row in df.itertuples(index=False)]
    return "\n".join(lines)


def _provenance_line(prov: dict | None) -> str:
    if prov is None:
        return "no provenance sidecar"
    commit = prov.get("commit", "?") + ("-dirty" if prov.get("dirty") else "")
    return (
        f"profile `{prov.get('profile')}`, seed `{prov.get('seed')}`, executor "
        f"`{prov.get('executor')}`, commit `{commit}`, written {prov.get('written_utc')}"
    )


def source_dirty() -> bool:
    """Whether tracked files other than the run's own outputs (``figures/``, ``data/``)
    differ from HEAD. A run rewrites the tracked figures as it goes; those do not make the
    code that computed them dirty."""
    try:
        out = subprocess.run(
            [
                "git",
                "status",
                "--porcelain",
                "--untracked-files=no",
                "--",
                ".",
                ":(exclude)figures",
                ":(exclude)data",
            ],
            cwd=paths.ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return bool(out)
    except (OSError, subprocess.CalledProcessError):
        return False


def _notebook_changed(stem: str, commit: str) -> bool:
    """Whether ``notebooks/<stem>.ipynb`` differs now from the file at ``commit`` (outputs
    aside: the committed notebooks carry none). False where git cannot tell."""
    source = paths.notebooks_dir() / f"{stem}.ipynb"
    if not source.is_file() or not commit or commit == "unknown":
        return False
    try:
        rel = source.resolve().relative_to(paths.ROOT)
    except ValueError:
        return False
    proc = subprocess.run(
        ["git", "diff", "--quiet", commit, "--", str(rel)],
        cwd=paths.ROOT,
        capture_output=True,
    )
    return proc.returncode == 1


def _code_changed(prov: dict) -> list[str]:
    """Cached results the table used whose computing code is no longer the current code."""
    from octolib.core import codehash

    current = set()
    for system in codehash.systems():
        try:
            current.add(cache.code_version(system))
        except (ValueError, OSError):
            continue
    return sorted(
        {
            key.rsplit("-", 1)[0]
            for key, version in (prov.get("cache_keys") or {}).items()
            if version not in current
        }
    )


def stale_reasons(prov: dict | None, reference: dict | None) -> list[str]:
    """Why a claims table is stale: the one definition REPORT.md, the site and the run's
    summary share. A table is stale when its profile or seed is not those of ``reference``
    (the newest table), or when the code it depends on has changed since it was written: its
    notebook differs from the notebook at the table's commit, or a cached result it used was
    computed by code that is no longer the current code (:func:`octolib.core.cache.code_version`).
    An earlier run at the same profile, seed and code is not stale."""
    if prov is None:
        return ["it has no provenance sidecar"]
    out = []
    if reference is not None and reference is not prov:
        for key in ("profile", "seed"):
            if prov.get(key) != reference.get(key):
                out.append(f"{key} {prov.get(key)} (newest table: {reference.get(key)})")
    if _notebook_changed(str(prov.get("notebook", "")), str(prov.get("commit", ""))):
        out.append(f"the notebook has changed since commit {prov.get('commit')}")
    changed = _code_changed(prov)
    if changed:
        named = ", ".join(changed[:4]) + (
            f" and {len(changed) - 4} more" if len(changed) > 4 else ""
        )
        out.append(f"the code behind its cached results ({named}) has changed since")
    return out


def newest(provenances: list[dict | None]) -> dict | None:
    """The latest sidecar by its write time: the reference for :func:`stale_reasons`."""
    dated = [p for p in provenances if p is not None]
    return max(dated, key=lambda p: p.get("written_utc", "")) if dated else None


def tables(figures: Path | None = None) -> list[tuple[Path, pd.DataFrame, dict | None]]:
    """(CSV path, table, sidecar) of every claims table under ``figures/claims``."""
    folder = (Path(figures) if figures is not None else paths.figures_dir()) / "claims"
    return [(c, read_claims(c), read_provenance(c)) for c in sorted(folder.glob("*.csv"))]


def profile_banner(profile: str | None) -> str | None:
    """The warning a report or site built from a run at another profile than ``standard``
    carries (None at ``standard``)."""
    if profile in (None, "standard"):
        return None
    return (
        f"Profile `{profile}`: not the reproduction. These tables come from a `{profile}` "
        "run, whose sizes are not those every claim is tested at; the committed results are "
        "`figures/REPORT.md` of `make reproduce` (profile `standard`)."
    )


@dataclass
class Tally:
    """What a set of claims tables says, counted once for REPORT.md, the site and the run's
    closing summary: holds among measured rows, rows per kind, and the stale tables."""

    measured: dict[str, int]
    by_kind: dict[str, int]
    stale: dict[str, list[str]]  # notebook -> reasons
    reference: dict | None  # the newest table's sidecar
    held: dict[str, int] = field(default_factory=dict)  # kind -> rows with holds true

    def by_kind_line(self) -> str:
        """``measured 27 of 79, check 18 of 21, ...``: rows that hold, per kind."""
        parts = []
        for k in KINDS:
            if k == "not-comparable":
                parts.append(f"{k} {self.by_kind[k]} (no verdict)")
            else:
                parts.append(f"{k} {self.held.get(k, 0)} of {self.by_kind[k]}")
        return ", ".join(parts)

    @property
    def profile(self) -> str | None:
        return self.reference.get("profile") if self.reference else None

    def headline(self) -> str:
        m = self.measured
        return (
            f"measured claims: {m['true']} of {sum(m.values())} hold, {m['false']} do not, "
            f"{m['n/a']} not judged"
        )

    def others(self) -> str:
        return ", ".join(f"{self.by_kind[k]} {k}" for k in KINDS if k != "measured")


def tally(found: list[tuple[Path, pd.DataFrame, dict | None]]) -> Tally:
    reference = newest([p for _, _, p in found])
    measured = {"true": 0, "false": 0, "n/a": 0}
    by_kind: dict[str, int] = {k: 0 for k in KINDS}
    stale: dict[str, list[str]] = {}
    held: dict[str, int] = {}
    for csv_path, df, prov in found:
        for k, v in df.loc[df["kind"] == "measured", "holds"].value_counts().items():
            measured[k] += int(v)
        for k, v in df["kind"].value_counts().items():
            by_kind[k] += int(v)
        for k, v in df.loc[df["holds"] == "true", "kind"].value_counts().items():
            held[k] = held.get(k, 0) + int(v)
        reasons = stale_reasons(prov, reference)
        if reasons:
            stale[csv_path.stem] = reasons
    return Tally(measured, by_kind, stale, reference, held)


def assemble_report(notebooks: list[str] | None = None) -> Path:
    """Write ``figures/REPORT.md`` from the claims CSVs and their sidecars.

    The headline counts holds among ``measured`` rows only; the other kinds are listed apart.
    Stale tables (:func:`stale_reasons`) are named at the top and marked in their section.
    A report of another profile than ``standard`` opens with a banner that says so. (The
    README's generated blocks follow with :func:`octolib.core.readme.update_if_published`.)"""
    found = tables()
    if notebooks is not None:
        found = [t for t in found if t[0].stem in notebooks]
    t = tally(found)
    body = []
    for csv_path, df, prov in found:
        body += [f"## {csv_path.stem}", "", f"- {_provenance_line(prov)}"]
        if csv_path.stem in t.stale:
            body.append(f"- **stale**: {'; '.join(t.stale[csv_path.stem])}")
        body += ["", _markdown_table(df), ""]
    vers = ", ".join(f"{k} {v}" for k, v in versions().items())
    head = ["# Paper vs this run", ""]
    banner = profile_banner(t.profile)
    if banner:
        head += [f"> **{banner}**", ""]
    head += [
        f"- {t.headline().replace(': ', ': **', 1).replace(' hold,', ' hold**,', 1)}",
        f"- other rows, which do not count as holding: {t.others()}",
        f"- newest table: {_provenance_line(t.reference)}",
        f"- report written {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC; versions: {vers}",
    ]
    if t.stale:
        head.append(f"- stale tables: {', '.join(t.stale)} ({STALE_MEANS})")
    head += ["", "Kinds: " + "; ".join(f"`{k}`: {v}" for k, v in KINDS.items()) + ".", ""]
    out = paths.figures_dir() / "REPORT.md"
    text = "\n".join(head + body) + "\n"
    if not out.is_file() or _without_written_line(out.read_text()) != _without_written_line(text):
        out.write_text(text)  # a rebuild that changes only the timestamp leaves git clean
    return out


_WRITTEN = re.compile(r"^- report written [^;]*; ", re.MULTILINE)


def _without_written_line(text: str) -> str:
    """``text`` with the time on its ``- report written`` line removed (the versions stay)."""
    return _WRITTEN.sub("- report written; ", text)


STALE_MEANS = "another profile or seed than the newest table, or changed code since"
