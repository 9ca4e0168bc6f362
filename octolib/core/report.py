"""The "paper vs this run" claims tables and the assembled ``figures/REPORT.md``.

A notebook collects its rows in a :class:`Claims` and writes them with one call; each row's
``ours`` must be a value the run computed. The runner then gathers every notebook's CSV into
``REPORT.md`` with the profile, seed, commit and library versions on top.
"""
from __future__ import annotations

import math
import platform
import subprocess
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from octolib.core import paths

COLUMNS = ["claim", "paper", "ours", "unit", "holds", "note"]
VERSIONED = ["mujoco", "torch", "stable_baselines3", "gymnasium", "opencv-python-headless",
             "numpy", "pandas", "papermill"]


def _holds_text(holds: bool | None) -> str:
    if holds is None:
        return "n/a"
    if isinstance(holds, (bool, np.bool_)):
        return "true" if holds else "false"
    raise TypeError(f"holds must be True, False or None (n/a), not {holds!r}")


def _value_text(value: object) -> str:
    if isinstance(value, (float, np.floating)):
        if math.isnan(value):
            return "nan"
        return f"{value:.4g}"
    if isinstance(value, (np.integer,)):
        return str(int(value))
    return str(value)


@dataclass
class Claims:
    """Rows of one notebook's claims table, written to ``figures/claims/<notebook>.csv``."""

    notebook: str
    rows: list[dict] = field(default_factory=list)

    def add(self, claim: str, paper: object, ours: object, unit: str = "",
            holds: bool | None = None, note: str = "") -> None:
        """One claim: the paper's value, ours (computed by this run), and whether it holds."""
        if not claim:
            raise ValueError("a claim needs a non-empty description")
        self.rows.append({"claim": claim, "paper": _value_text(paper), "ours": _value_text(ours),
                          "unit": unit, "holds": _holds_text(holds), "note": note})

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=COLUMNS)

    def write(self) -> pd.DataFrame:
        """Write the CSV and return the table (so a notebook's last line displays it)."""
        if not self.rows:
            raise ValueError(f"notebook {self.notebook!r} recorded no claims")
        df = self.frame()
        df.to_csv(paths.claims_dir() / f"{self.notebook}.csv", index=False)
        return df


def read_claims(csv_path: Path) -> pd.DataFrame:
    """A claims CSV, checked to have exactly :data:`COLUMNS` and valid ``holds`` values."""
    df = pd.read_csv(csv_path, dtype=str, keep_default_na=False)
    if list(df.columns) != COLUMNS:
        raise ValueError(f"{csv_path}: columns {list(df.columns)}, expected {COLUMNS}")
    bad = set(df["holds"]) - {"true", "false", "n/a"}
    if bad:
        raise ValueError(f"{csv_path}: column 'holds' has {sorted(bad)}, expected true/false/n/a")
    return df


def git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=paths.ROOT,
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=paths.ROOT, capture_output=True, text=True).stdout.strip()
        return out + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def versions() -> dict[str, str]:
    found = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def _markdown_table(df: pd.DataFrame) -> str:
    cells = lambda row: "| " + " | ".join(str(v).replace("|", "\\|") for v in row) + " |"
    lines = [cells(df.columns), "|" + "---|" * len(df.columns)]
    lines += [cells(row) for row in df.itertuples(index=False)]
    return "\n".join(lines)


def assemble_report(profile: str, seed: int, notebooks: list[str] | None = None) -> Path:
    """Write ``figures/REPORT.md``: one claims table per notebook, run facts on top."""
    claims = sorted(paths.claims_dir().glob("*.csv"))
    if notebooks is not None:
        claims = [c for c in claims if c.stem in notebooks]
    vers = ", ".join(f"{k} {v}" for k, v in versions().items())
    parts = ["# Paper vs this run", "",
             f"- profile: `{profile}`, seed: `{seed}`",
             f"- commit: `{git_commit()}`, written {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC",
             f"- versions: {vers}", ""]
    total = {"true": 0, "false": 0, "n/a": 0}
    for csv_path in claims:
        df = read_claims(csv_path)
        for k, v in df["holds"].value_counts().items():
            total[k] += int(v)
        parts += [f"## {csv_path.stem}", "", _markdown_table(df), ""]
    parts.insert(5, f"- claims: {total['true']} hold, {total['false']} do not, "
                    f"{total['n/a']} not judged")
    out = paths.figures_dir() / "REPORT.md"
    out.write_text("\n".join(parts) + "\n")
    return out
