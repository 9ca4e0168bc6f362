"""Sidecars of the tracked records (``data/paper/``) covered by their own checksum.

A record is a data file (a parquet, a policy) with a JSON sidecar that says how it was made
(control steps, gaits, rows, test metrics, provenance). The data file's sha256 is in the
sidecar, but an edit of the sidecar itself (``control_steps`` 1000 -> 250, a test speed
0.005 -> 0.5 m/s) would pass unseen. :func:`sign` therefore adds :data:`FIELD`, the sha256
of the sidecar's canonical JSON without that field, and :func:`read` checks it:

- a sidecar that is not JSON, not an object, or whose checksum differs raises
  :class:`DamagedRecord` (a ``ValueError``), one line naming the file and the fix;
- a sidecar without the field (written before it existed) is read with a one-line warning
  on stderr naming the command that signs it (``--resign``).

Like the cache's sidecars this is integrity, not authentication: whoever edits a sidecar
and recomputes its checksum is not stopped; an edit by hand or a damaged file is.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

#: the sidecar's own checksum: sha256 of :func:`canonical` of the sidecar without this field
FIELD = "sidecar_sha256"
_warned: list[str] = []  # one line per unsigned sidecar read by this process (for tests)


class DamagedRecord(ValueError):
    """A record (data file or sidecar) that is damaged or was edited: one line naming the
    file, what is wrong and the fix."""


def canonical(meta: dict) -> str:
    """The sidecar's content as one JSON text (sorted keys, no blanks, NaN allowed) without
    :data:`FIELD`: what :data:`FIELD` is the sha256 of."""
    body = {k: v for k, v in meta.items() if k != FIELD}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), default=float)


def digest(meta: dict) -> str:
    """sha256 (64 hex digits) of :func:`canonical` of ``meta``."""
    return hashlib.sha256(canonical(meta).encode()).hexdigest()


def sign(meta: dict) -> dict:
    """``meta`` as it reads back from JSON (numpy scalars made floats), with :data:`FIELD`."""
    body = {k: v for k, v in meta.items() if k != FIELD}
    body = json.loads(json.dumps(body, default=float))  # key order kept
    body[FIELD] = digest(body)
    return body


def text(meta: dict) -> str:
    """The signed sidecar's file text (indented JSON and a newline)."""
    return json.dumps(sign(meta), indent=1) + "\n"


def read(path: Path, fix: str, warn: bool = True) -> dict:
    """The sidecar at ``path``, checked. :class:`DamagedRecord` (one line naming ``path``,
    ending in ``fix``) when it cannot be read, is not a JSON object or its checksum differs;
    a sidecar without :data:`FIELD` is returned after a one-line warning on stderr (unless
    ``warn`` is False: the signing command itself)."""
    path = Path(path)
    try:
        raw = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise DamagedRecord(f"{path}: cannot be read ({type(err).__name__}); {fix}") from None
    try:
        meta: Any = json.loads(raw)
    except ValueError as err:
        raise DamagedRecord(f"{path}: not JSON ({err}); {fix}") from None
    if not isinstance(meta, dict):
        raise DamagedRecord(
            f"{path}: a JSON {type(meta).__name__}, not a record's sidecar; {fix}"
        ) from None
    want = meta.get(FIELD)
    if want is None:
        if not warn:
            return meta
        line = (
            f"octolib record: {path} has no {FIELD} (written before sidecars were signed); "
            "read unchecked: sign it with --resign"
        )
        _warned.append(line)
        from octolib.core.progress import message

        message(line)
        return meta
    if want != digest(meta):
        raise DamagedRecord(
            f"{path}: its {FIELD} differs from its content; the sidecar was edited or is "
            f"damaged; {fix}"
        )
    return meta


def write(path: Path, meta: dict) -> Path:
    """Write the signed sidecar ``meta`` to ``path`` atomically; returns ``path``."""
    from octolib.core import cache

    body = text(meta)
    return cache.write_atomic(Path(path), lambda p: p.write_text(body))
