"""Expensive results cached in ``data/``, keyed by a hash of their configuration.

Each entry is ``data/<name>-<hash12>.<ext>`` with a provenance sidecar
``data/<name>-<hash12>.json`` (configuration, hash, code version, library versions, commit,
time). The hash covers the configuration *and* the version of the code that computes the
result (:func:`code_version`): the sha256 of the sources of the system subpackage that asked
for the entry, of the subpackages it imports, and of ``octolib.core``, leaving out the modules
that only present results (:data:`PRESENTATION`). A result is therefore never reused after the
code behind it changed. :func:`used_keys` lists the entries this process read or wrote, for
the claims tables' provenance.

Durability and healing: files are written to a temporary name, fsynced, renamed and their
folder fsynced (:func:`write_atomic`), so a crash never leaves a half-written result behind.
The sidecar records the file's sha256, size and row count (rows of a table, shapes of
arrays). :meth:`Entry.exists` checks the sha256 before anything reads the file, and
:func:`frame`/:func:`arrays` check the rows/shapes after reading: a damaged, truncated or
unreadable entry (or a sidecar that is not JSON) is reported in one line on stderr (which
entry, what is wrong), removed and recomputed; it is never returned and never fatal.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pandas as pd

from octolib.core import paths


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        return float(obj)
    if hasattr(obj, "__dataclass_fields__"):
        from dataclasses import asdict

        return _jsonable(asdict(obj))
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    raise TypeError(
        f"configuration value {obj!r} ({type(obj).__name__}) cannot be hashed; "
        "use numbers, strings, lists, dicts or dataclasses"
    )


# Modules that only present results; editing them does not invalidate cached results.
# The profile table is left out too: the sizes it gives enter every key through the
# configuration, so a new size for one notebook does not recompute the others.
PRESENTATION = {
    "plots.py",
    "widgets.py",
    "explorer.py",
    "report.py",
    "claims.py",
    "cli.py",
    "notebooks.py",
    "workbook.py",
    "media.py",
    "site.py",
    "progress.py",
    "profiles.py",
    "readme.py",
    "timings.py",
}
# What each system's results are computed from, besides itself and octolib.core.
DEPENDS = {"arm": (), "biped": ("arm",), "snake": (), "all": ("arm", "biped", "snake")}
_PACKAGE = Path(__file__).resolve().parents[1]
_versions: dict[str, str] = {}
_used: dict[str, str] = {}
_healed: list[str] = []  # one line per damaged entry found by this process (for tests)


def report_damage(what: str, problem: str) -> None:
    """One line on stderr: which cached file is damaged and what is wrong; it is recomputed."""
    line = f"octolib cache: {what}: {problem}; recomputing it"
    _healed.append(line)
    print(line, file=sys.stderr, flush=True)


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(path: Path, write: Callable[[Path], None]) -> Path:
    """``write(tmp)`` to a temporary name beside ``path``, fsync it, rename it to ``path`` and
    fsync the folder: after a crash ``path`` is either the old file or the complete new one."""
    path = Path(path)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)
    return path


def describe_file(path: Path) -> dict:
    """``sha256``, ``bytes`` and, where the format has them, ``rows`` (parquet) or ``shapes``
    (npz) of a file: what the sidecar records and :meth:`Entry.check` compares."""
    path = Path(path)
    out: dict = {"sha256": sha256_file(path), "bytes": path.stat().st_size}
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        out["rows"] = int(pq.ParquetFile(path).metadata.num_rows)
    elif path.suffix == ".npz":
        with np.load(path) as z:
            out["shapes"] = {k: list(z[k].shape) for k in z.files}
    return out


def code_version(system: str) -> str:
    """12-hex-digit sha256 of the computing sources behind ``system`` (``arm``, ``biped``,
    ``snake``, or ``all``): its subpackage, those it imports and ``octolib.core``, without
    :data:`PRESENTATION` modules. Computed once per process."""
    if system not in DEPENDS:
        raise ValueError(f"unknown system {system!r}, expected one of {sorted(DEPENDS)}")
    if system not in _versions:
        h = hashlib.sha256()
        packages = ["core"] + ([] if system == "all" else [system]) + list(DEPENDS[system])
        for pkg in sorted(set(packages)):
            for src in sorted((_PACKAGE / pkg).glob("*.py")):
                if src.name not in PRESENTATION:
                    h.update(f"{pkg}/{src.name}\0".encode() + src.read_bytes())
        _versions[system] = h.hexdigest()[:12]
    return _versions[system]


def module_system(module: str) -> str | None:
    """The system subpackage of a module name (``octolib.snake.grid`` -> ``snake``), or None
    for a module outside the systems (core, a notebook, a test, the standard library)."""
    parts = module.split(".")
    if parts[0] == "octolib" and len(parts) > 2 and parts[1] in DEPENDS:
        return parts[1]
    return None


def calling_system(depth: int = 2) -> str:
    """The system subpackage (``arm``/``biped``/``snake``) of the nearest caller outside
    ``octolib.core``; ``all`` when the caller is a notebook, a test or a script."""
    frame = sys._getframe(depth)
    while frame is not None:
        mod = frame.f_globals.get("__name__", "")
        parts = mod.split(".")
        if parts[0] == "octolib" and len(parts) > 2 and parts[1] in DEPENDS:
            return parts[1]
        if not (parts[0] == "octolib" and (len(parts) < 2 or parts[1] == "core")):
            return "all"
        frame = frame.f_back
    return "all"


def used_keys() -> dict[str, str]:
    """``{entry file stem: code version}`` of every entry this process read or wrote."""
    return dict(sorted(_used.items()))


def config_hash(config: dict) -> str:
    """Stable 12-hex-digit hash of a JSON-able configuration."""
    text = json.dumps(_jsonable(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Entry:
    """One cached result: ``name``, its ``config``, file extension ``ext`` and ``system``, whose
    :func:`code_version` is part of the key."""

    name: str
    config: dict
    ext: str
    system: str = "all"

    @property
    def key(self) -> str:
        return config_hash({"config": self.config, "code": code_version(self.system)})

    @property
    def path(self) -> Path:
        return paths.data_dir() / f"{self.name}-{self.key}.{self.ext}"

    @property
    def sidecar(self) -> Path:
        return self.path.with_suffix(".json")

    def exists(self) -> bool:
        """True when the file and its sidecar are on disk and the file's sha256 and size are
        the sidecar's; a damaged entry is reported (:func:`report_damage`), removed, and
        False returned, so the caller recomputes it."""
        if not (self.path.exists() or self.sidecar.exists()):
            return False
        problem = self.check()
        if problem is not None:
            self.discard(problem)
            return False
        self.mark_used()
        return True

    def check(self) -> str | None:
        """None when the entry is whole, else what is wrong with it (one phrase)."""
        if not self.path.exists():
            return "the sidecar has no data file"
        if not self.sidecar.exists():
            return "no sidecar (an unfinished write)"
        try:
            meta = json.loads(self.sidecar.read_text())
            want_sha, want_bytes = meta["sha256"], int(meta["bytes"])
        except (OSError, ValueError, KeyError, TypeError) as err:
            return f"sidecar unreadable or without a checksum ({type(err).__name__})"
        try:
            size = self.path.stat().st_size
            if size != want_bytes:
                return f"{size} bytes, the sidecar says {want_bytes}"
            sha = sha256_file(self.path)
        except OSError as err:
            return f"cannot be read ({type(err).__name__})"
        if sha != want_sha:
            return f"sha256 {sha[:12]}, the sidecar says {str(want_sha)[:12]}"
        return None

    def discard(self, problem: str) -> None:
        """Report ``problem`` and remove the entry's files, so it is recomputed."""
        report_damage(f"{self.name} ({self.path.name})", problem)
        for p in (self.path, self.sidecar):
            p.unlink(missing_ok=True)

    def load(
        self, read: Callable[[Path], Any], check: Callable[[Any, dict], str | None] | None = None
    ) -> Any | None:
        """``read(path)`` of a whole entry, or None (the entry is then recomputed) when it is
        missing, damaged, cannot be read, or ``check(value, sidecar)`` names a problem."""
        if not self.exists():
            return None
        try:
            value = read(self.path)
            problem = check(value, self.provenance()) if check else None
        except Exception as err:  # unreadable despite its checksum
            problem = f"cannot be read ({type(err).__name__}: {str(err).splitlines()[0][:120]})"
        if problem is not None:
            self.discard(problem)
            return None
        return value

    def mark_used(self) -> None:
        _used[self.path.stem] = code_version(self.system)

    def provenance(self) -> dict:
        return json.loads(self.sidecar.read_text())

    def commit(self, write: Callable[[Path], None], extra: dict | None = None) -> Path:
        """Write the result with ``write(tmp_path)``, then the sidecar, both atomically."""
        import octolib
        from octolib.core.provenance import git_state, versions

        self.sidecar.unlink(missing_ok=True)  # a data file without its sidecar is not whole
        write_atomic(self.path, write)
        commit, dirty = git_state()
        meta = {
            "name": self.name,
            "hash": self.key,
            "config": _jsonable(self.config),
            "system": self.system,
            "code_version": code_version(self.system),
            "octolib": octolib.__version__,
            "commit": commit,
            "dirty": dirty,
            "versions": versions(),
            "written_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            **(_jsonable(extra) if extra else {}),
            **describe_file(self.path),
        }
        text = json.dumps(meta, indent=2) + "\n"
        write_atomic(self.sidecar, lambda p: p.write_text(text))
        self.mark_used()
        return self.path


def entry(name: str, config: dict, ext: str, system: str | None = None) -> Entry:
    """The cache entry of ``name`` at ``config``. ``system`` names whose code computes it;
    by default the system subpackage of the caller (``all`` from a notebook or test)."""
    if not name.replace("_", "").isalnum():
        raise ValueError(f"cache name {name!r} must be letters, digits and underscores")
    system = system or calling_system()
    code_version(system)  # validates the name
    return Entry(name, dict(config), ext, system)


def frame(
    name: str, config: dict, compute: Callable[[], pd.DataFrame], system: str | None = None
) -> pd.DataFrame:
    """A DataFrame from ``data/`` if this configuration was computed before by the same code,
    else computed now."""
    e = entry(name, config, "parquet", system or calling_system())
    cached = e.load(pd.read_parquet, rows_match)
    if cached is not None:
        return cached
    df = compute()
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"compute for {name!r} returned {type(df).__name__}, expected a DataFrame")
    e.commit(lambda p: df.to_parquet(p, index=False))
    return df


def arrays(
    name: str, config: dict, compute: Callable[[], dict[str, np.ndarray]], system: str | None = None
) -> dict[str, np.ndarray]:
    """A dict of numpy arrays (``.npz``) from ``data/``, or computed now and stored."""
    e = entry(name, config, "npz", system or calling_system())
    cached = e.load(_read_npz, _shapes_match)
    if cached is not None:
        return cached
    out = compute()

    def write(p: Path) -> None:
        with open(p, "wb") as f:
            np.savez(f, **out)

    e.commit(write)
    return out


def rows_match(df: pd.DataFrame, meta: dict) -> str | None:
    """A table's row count against its sidecar's."""
    if len(df) != meta.get("rows"):
        return f"{len(df)} rows, the sidecar says {meta.get('rows')}"
    return None


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _shapes_match(arrays: dict[str, np.ndarray], meta: dict) -> str | None:
    shapes = {k: list(v.shape) for k, v in arrays.items()}
    if shapes != meta.get("shapes"):
        return f"arrays {shapes}, the sidecar says {meta.get('shapes')}"
    return None
