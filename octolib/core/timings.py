"""How long each notebook took the last time it ran on this machine, per profile.

``data/timings.json`` (machine-local, like the rest of ``data/``): ``{profile: {notebook stem:
{"seconds", "utc", "executor", "workers"}}}``, written by ``octolib run`` after each notebook.
A notebook's first output and the runner's line before it quote it, instead of constants
measured elsewhere. The time includes whatever ``data/`` had cached then, so a run from an
empty cache takes longer.
"""

from __future__ import annotations

import json
from datetime import datetime, timezone

from octolib.core import paths

FILE = "timings.json"


def _read() -> dict:
    try:
        found = json.loads((paths.data_dir() / FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return found if isinstance(found, dict) else {}


def record(stem: str, profile: str, seconds: float, **extra) -> None:
    """Store the wall time of ``stem`` at ``profile`` (replacing the last one); not kept in
    a read-only data folder."""
    found = _read()
    found.setdefault(profile, {})[stem] = {
        "seconds": round(float(seconds), 1),
        "utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        **extra,
    }
    path = paths.data_dir() / FILE
    tmp = path.with_suffix(".tmp")
    try:
        tmp.write_text(json.dumps(found, indent=2, sort_keys=True) + "\n")
        tmp.replace(path)
    except OSError:  # a read-only data folder: the time is not kept, the run goes on
        pass


def last(stem: str, profile: str) -> dict | None:
    """The record of the last run of ``stem`` at ``profile`` here, or None."""
    entry = _read().get(profile, {}).get(stem)
    return entry if isinstance(entry, dict) and "seconds" in entry else None


def describe(stem: str, profile: str) -> str:
    """``about 4.1 min (its last `quick` run on this machine, 2026-12-17)``, or that it is
    not known."""
    entry = last(stem, profile)
    if entry is None:
        return f"not known yet (no `{profile}` run of it is recorded on this machine)"
    minutes = entry["seconds"] / 60
    when = str(entry.get("utc", ""))[:10]
    return f"about {minutes:.1f} min (its last `{profile}` run on this machine, {when})"
