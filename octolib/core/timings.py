"""How long each notebook took the last time it ran on this machine, per profile.

``data/timings.json`` (machine-local, like the rest of ``data/``): ``{profile: {notebook stem:
{"seconds", "utc", "executor", "workers"}}}``, written by ``octolib run`` after each notebook.
A notebook's first output and the runner's line before it quote it, instead of constants
measured elsewhere. The time includes whatever ``data/`` had cached then, so a run from an
empty cache takes longer.

``docs/timings.json`` (committed) is the record the docs quote: each notebook's measured time
per profile on the project's 2-core machine, and ``make test``'s. The README's ``times``
block, ``octolib run --help``, the start line of a run where this machine has no time of
its own, and :func:`octolib.core.robots.notebook_minutes` (the manifests' estimates) all read
it; ``octolib run --profile standard --publish`` writes its notebooks' times into it, and
``python -m octolib.core.timings save PROFILE`` copies this machine's for ``PROFILE``.
"""

from __future__ import annotations

import json
import sys
from datetime import datetime, timezone
from pathlib import Path

from octolib.core import paths

FILE = "timings.json"
RECORD = Path("docs") / "timings.json"  # relative to the checkout (paths.PACKAGE_ROOT)


def _read() -> dict:
    try:
        found = json.loads((paths.data_dir() / FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return found if isinstance(found, dict) else {}


def record(stem: str, profile: str, seconds: float, publish: bool = False, **extra) -> None:
    """Store the wall time of ``stem`` at ``profile`` (replacing the last one; not kept in a
    read-only data folder); ``publish``: also in the committed record (:func:`save`)."""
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
    if publish:
        save(profile)


def last(stem: str, profile: str) -> dict | None:
    """The record of the last run of ``stem`` at ``profile`` here, or None."""
    entry = _read().get(profile, {}).get(stem)
    return entry if isinstance(entry, dict) and "seconds" in entry else None


def describe(stem: str, profile: str) -> str:
    """``about 4.1 min (its last `quick` run on this machine, 2026-12-17)``, or that it is
    not known."""
    entry = last(stem, profile)
    if entry is None:
        minutes = measured_minutes(profile).get(stem)
        if minutes is not None:
            when = str(((read_record().get(profile) or {}).get("utc")) or "")[:10]
            return f"about {minutes:.0f} min (measured on 2 cores, {when}, docs/timings.json)"
        guess = estimates(profile).get(stem)
        if guess is not None:
            return f"about {guess:.0f} min (its manifest's estimate, {_SCALED}; not measured alone)"
        return f"not known yet (no `{profile}` run of it is recorded on this machine)"
    minutes = entry["seconds"] / 60
    when = str(entry.get("utc", ""))[:10]
    return f"about {minutes:.1f} min (its last `{profile}` run on this machine, {when})"


def run_estimate(stems: list[str], profile: str) -> str:
    """The start line of a run: ``standard: about 228 min on this machine (...)``: each
    notebook's last time here, else the record's, else its manifest's estimate."""
    record = read_record()
    measured = measured_minutes(profile, record)
    guesses = estimates(profile, record)
    total, here, unknown = 0.0, 0, []
    for stem in stems:
        entry = last(stem, profile)
        if entry is not None:
            total, here = total + entry["seconds"] / 60, here + 1
        elif stem in measured:
            total += measured[stem]
        elif stem in guesses:
            total += guesses[stem]
        else:
            unknown.append(stem[:2])
    how = f"{here} of {len(stems)} notebook{'' if len(stems) == 1 else 's'} timed here, the rest "
    how += "from docs/timings.json or the manifests' estimates"
    if unknown:
        how += f"; no time for {', '.join(unknown)}"
    return f"{profile}: about {total:.0f} min on this machine ({how})"


def manifest_minutes(profile: str) -> dict[str, float]:
    """``{notebook stem: minutes}`` the robots' manifests estimate at ``profile``."""
    from octolib.core import robots

    return {
        stem: float(minutes[profile])
        for robot in robots.discover().values()
        for stem, minutes in robot.notebooks.items()
        if profile in minutes
    }


_SCALED = "scaled to the measured total where only the whole workbook was timed"


def estimates(profile: str, record: dict | None = None) -> dict[str, float]:
    """``{notebook stem: minutes}`` expected at ``profile`` on 2 cores: the time measured in
    the committed record where it has one, else the manifest's estimate. Where the record has
    only the whole workbook's total (``total_seconds``), the manifests' estimates of the
    notebooks not measured are scaled so that the workbook sums to it."""
    record = read_record() if record is None else record
    guesses = manifest_minutes(profile)
    measured = measured_minutes(profile, record)
    total = (record.get(profile) or {}).get("total_seconds")
    rest = {stem: m for stem, m in guesses.items() if stem not in measured}
    if total is not None and rest:
        left_min = float(total) / 60 - sum(measured.values())
        if left_min > 0:
            scale = left_min / sum(rest.values())
            rest = {stem: m * scale for stem, m in rest.items()}
    return {**guesses, **rest, **measured}


# ---- the committed record (docs/timings.json) -----------------------------------------------
def record_path(write: bool = False) -> Path:
    """The project's record (``--root``/``$OCTOLIB_ROOT``), else the checkout's the package
    came from; ``write``: always the project's."""
    own = paths.project_root() / RECORD
    return own if write or own.is_file() else paths.PACKAGE_ROOT / RECORD


def read_record(path: Path | None = None) -> dict:
    """The committed record, ``{}`` where there is none (a package installed outside a clone)."""
    try:
        found = json.loads(Path(path or record_path()).read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    return found if isinstance(found, dict) else {}


def measured_minutes(profile: str, record: dict | None = None) -> dict[str, float]:
    """``{notebook stem: minutes}`` measured at ``profile`` in the record (only those measured)."""
    record = read_record() if record is None else record
    notebooks = (record.get(profile) or {}).get("notebooks") or {}
    return {
        stem: float(entry["seconds"]) / 60
        for stem, entry in sorted(notebooks.items())
        if isinstance(entry, dict) and entry.get("seconds") is not None
    }


def profile_minutes(profile: str, record: dict | None = None) -> float | None:
    """The whole workbook's measured minutes at ``profile``: its own total where the record has
    one, else the sum of its notebooks where every one is measured, else None."""
    record = read_record() if record is None else record
    entry = record.get(profile) or {}
    if entry.get("total_seconds") is not None:
        return float(entry["total_seconds"]) / 60
    notebooks = entry.get("notebooks") or {}
    per = measured_minutes(profile, record)
    if notebooks and len(per) == len(notebooks):
        return sum(per.values())
    return None


def minutes_text(minutes: float) -> str:
    """``9.2 min``, ``about 3.8 h (228 min)``."""
    if minutes < 90:
        return f"{minutes:.1f} min"
    return f"about {minutes / 60:.1f} h ({minutes:.0f} min)"


def profile_help(profile: str, record: dict | None = None) -> str:
    """``12.9 min measured on 2 cores`` for ``octolib run --help``, or that it is not measured."""
    minutes = profile_minutes(profile, record)
    if minutes is None:
        return "not measured as a whole"
    return f"{minutes_text(minutes)} measured on 2 cores"


def save(profile: str, path: Path | None = None) -> dict:
    """Copy this machine's last times at ``profile`` (``data/timings.json``) into the record;
    returns the record. Notebooks this machine has not run at ``profile`` keep their entry."""
    path = Path(path or record_path(write=True))
    found = read_record(path) or read_record()
    entry = found.setdefault(profile, {})
    notebooks = entry.setdefault("notebooks", {})
    mine = _read().get(profile, {})
    for stem, run in sorted(mine.items()):
        if isinstance(run, dict) and "seconds" in run:
            notebooks[stem] = {"seconds": round(float(run["seconds"])), "utc": run.get("utc")}
    if mine:
        entry.pop("total_seconds", None)  # the notebooks' own times replace an outside total
        entry["utc"] = max(str(r.get("utc", "")) for r in mine.values() if isinstance(r, dict))
        entry["how"] = "each notebook's last run by `octolib run` on this machine"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(found, indent=2) + "\n")
    tmp.replace(path)
    return found


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "save":
        print("usage: python -m octolib.core.timings save PROFILE", file=sys.stderr)
        return 2
    save(argv[1])
    print(f"{record_path()}: {argv[1]}: {profile_help(argv[1])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())


def times_block(record: dict | None = None) -> str:
    """The README's first-screen ``times`` block: how long ``make reproduce``, ``make test``
    and a quick run took, from the record."""
    record = read_record() if record is None else record
    lines = []
    std = record.get("standard") or {}
    minutes = profile_minutes("standard", record)
    if minutes is not None:
        per = ", ".join(
            f"{stem[:2]}: {m:.1f}" for stem, m in measured_minutes("standard", record).items()
        )
        lines.append(
            f"- `make reproduce` (profile `standard`): {minutes_text(minutes)} on 2 cores "
            f"({per} min; {std.get('how', 'measured')}, {std.get('utc', '')})."
        )
    test = record.get("make_test") or {}
    if test.get("seconds") is not None:
        lines.append(
            f"- `make test`: {minutes_text(float(test['seconds']) / 60)} "
            f"({float(test['seconds']):,.0f} s; {test.get('how', 'measured')}, {test.get('utc', '')})."
        )
    quick = record.get("quick") or {}
    minutes = profile_minutes("quick", record)
    if minutes is not None:
        lines.append(
            f"- a quick run of the whole workbook (`make reproduce PROFILE=quick`): "
            f"{minutes_text(minutes)} ({quick.get('how', 'measured')}, {quick.get('utc', '')})."
        )
    lines.append(
        "- Times from `docs/timings.json`; a run prints its own estimate first and each "
        "notebook's time as it ends."
    )
    return "\n".join(lines)
