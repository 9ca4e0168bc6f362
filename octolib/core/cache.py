"""Expensive results cached in ``data/``, keyed by a hash of their configuration.

Each entry is ``data/<name>-<hash12>.<ext>`` with a provenance sidecar
``data/<name>-<hash12>.json`` (configuration, hash, octolib version, library versions, time).
An entry is reused only when the configuration hashes the same; files are written to a
temporary name and renamed, so a crash never leaves a half-written result behind.
"""
from __future__ import annotations

import hashlib
import json
import os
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


def config_hash(config: dict) -> str:
    """Stable 12-hex-digit hash of a JSON-able configuration."""
    text = json.dumps(_jsonable(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Entry:
    name: str
    config: dict
    ext: str

    @property
    def key(self) -> str:
        return config_hash(self.config)

    @property
    def path(self) -> Path:
        return paths.data_dir() / f"{self.name}-{self.key}.{self.ext}"

    @property
    def sidecar(self) -> Path:
        return self.path.with_suffix(".json")

    def exists(self) -> bool:
        return self.path.exists() and self.sidecar.exists()

    def provenance(self) -> dict:
        return json.loads(self.sidecar.read_text())

    def commit(self, write: Callable[[Path], None], extra: dict | None = None) -> Path:
        """Write the result with ``write(tmp_path)``, then the sidecar, both atomically."""
        from octolib.core.report import versions
        import octolib

        tmp = self.path.with_name(self.path.name + f".tmp{os.getpid()}")
        write(tmp)
        os.replace(tmp, self.path)
        meta = {"name": self.name, "hash": self.key, "config": _jsonable(self.config),
                "octolib": octolib.__version__, "versions": versions(),
                "written_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                **(_jsonable(extra) if extra else {})}
        tmp_meta = self.sidecar.with_name(self.sidecar.name + f".tmp{os.getpid()}")
        tmp_meta.write_text(json.dumps(meta, indent=2) + "\n")
        os.replace(tmp_meta, self.sidecar)
        return self.path


def entry(name: str, config: dict, ext: str) -> Entry:
    if not name.replace("_", "").isalnum():
        raise ValueError(f"cache name {name!r} must be letters, digits and underscores")
    return Entry(name, dict(config), ext)


def frame(name: str, config: dict, compute: Callable[[], pd.DataFrame]) -> pd.DataFrame:
    """A DataFrame from ``data/`` if this configuration was computed before, else computed now."""
    e = entry(name, config, "parquet")
    if e.exists():
        return pd.read_parquet(e.path)
    df = compute()
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"compute for {name!r} returned {type(df).__name__}, expected a DataFrame")
    e.commit(lambda p: df.to_parquet(p, index=False))
    return df


def arrays(name: str, config: dict, compute: Callable[[], dict[str, np.ndarray]]
           ) -> dict[str, np.ndarray]:
    """A dict of numpy arrays (``.npz``) from ``data/``, or computed now and stored."""
    e = entry(name, config, "npz")
    if e.exists():
        with np.load(e.path) as z:
            return {k: z[k] for k in z.files}
    out = compute()

    def write(p: Path) -> None:
        with open(p, "wb") as f:
            np.savez(f, **out)

    e.commit(write)
    return out
