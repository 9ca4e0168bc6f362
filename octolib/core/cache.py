"""Expensive results cached in ``data/``, keyed by a hash of their configuration.

Each entry is ``data/<name>-<hash12>.<ext>`` with a provenance sidecar
``data/<name>-<hash12>.json`` (configuration, hash, code version, library versions, commit,
time). The hash covers the configuration *and* the version of the code that computes the
result (:func:`code_version`): the sha256 of the sources of the system subpackage that asked
for the entry, of the subpackages it imports, and of ``octolib.core``, leaving out the modules
that only present results (:data:`PRESENTATION`). A result is therefore never reused after the
code behind it changed. Files are written to a temporary name and renamed, so a crash never
leaves a half-written result behind. :func:`used_keys` lists the entries this process read or
wrote, for the claims tables' provenance.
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
    raise TypeError(f"configuration value {obj!r} ({type(obj).__name__}) cannot be hashed; "
                    "use numbers, strings, lists, dicts or dataclasses")


# Modules that only present results; editing them does not invalidate cached results.
PRESENTATION = {"plots.py", "widgets.py", "explorer.py", "report.py", "claims.py", "cli.py",
                "notebooks.py", "workbook.py", "media.py"}
# What each system's results are computed from, besides itself and octolib.core.
DEPENDS = {"arm": (), "biped": ("arm",), "snake": (), "all": ("arm", "biped", "snake")}
_PACKAGE = Path(__file__).resolve().parents[1]
_versions: dict[str, str] = {}
_used: dict[str, str] = {}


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
        found = self.path.exists() and self.sidecar.exists()
        if found:
            self.mark_used()
        return found

    def mark_used(self) -> None:
        _used[self.path.stem] = code_version(self.system)

    def provenance(self) -> dict:
        return json.loads(self.sidecar.read_text())

    def commit(self, write: Callable[[Path], None], extra: dict | None = None) -> Path:
        """Write the result with ``write(tmp_path)``, then the sidecar, both atomically."""
        from octolib.core.provenance import git_state, versions
        import octolib

        tmp = self.path.with_name(self.path.name + f".tmp{os.getpid()}")
        write(tmp)
        os.replace(tmp, self.path)
        commit, dirty = git_state()
        meta = {"name": self.name, "hash": self.key, "config": _jsonable(self.config),
                "system": self.system, "code_version": code_version(self.system),
                "octolib": octolib.__version__, "commit": commit, "dirty": dirty,
                "versions": versions(),
                "written_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                **(_jsonable(extra) if extra else {})}
        tmp_meta = self.sidecar.with_name(self.sidecar.name + f".tmp{os.getpid()}")
        tmp_meta.write_text(json.dumps(meta, indent=2) + "\n")
        os.replace(tmp_meta, self.sidecar)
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


def frame(name: str, config: dict, compute: Callable[[], pd.DataFrame],
          system: str | None = None) -> pd.DataFrame:
    """A DataFrame from ``data/`` if this configuration was computed before by the same code,
    else computed now."""
    e = entry(name, config, "parquet", system or calling_system())
    if e.exists():
        return pd.read_parquet(e.path)
    df = compute()
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"compute for {name!r} returned {type(df).__name__}, expected a DataFrame")
    e.commit(lambda p: df.to_parquet(p, index=False))
    return df


def arrays(name: str, config: dict, compute: Callable[[], dict[str, np.ndarray]],
           system: str | None = None) -> dict[str, np.ndarray]:
    """A dict of numpy arrays (``.npz``) from ``data/``, or computed now and stored."""
    e = entry(name, config, "npz", system or calling_system())
    if e.exists():
        with np.load(e.path) as z:
            return {k: z[k] for k in z.files}
    out = compute()

    def write(p: Path) -> None:
        with open(p, "wb") as f:
            np.savez(f, **out)

    e.commit(write)
    return out
