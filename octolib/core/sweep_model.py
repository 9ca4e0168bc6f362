"""The sweep model and its durable parts: :class:`Chunk`, :class:`Part`, :class:`Sweep`, the
per-chunk seeds, and the part files ``data/<name>-<hash>.parts/part-NNNNN.parquet`` with their
sidecars (written by :func:`save_part`, checked by :func:`check_part`). How the chunks are
computed is the executors' job (:mod:`octolib.core.executor`); :mod:`octolib.core.sweep` runs a
sweep end to end."""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import pandas as pd

from octolib.core import cache, paths

SWEEP_FORMAT = 2  # part of every sweep's cache key: bump when the part layout changes


@dataclass(frozen=True)
class Chunk:
    """One unit of work: ``index`` in the sweep (from 0), a ``seed`` derived from the sweep
    seed and the index only, and the picklable ``items`` to compute."""

    index: int
    seed: int
    items: tuple


@dataclass
class Part:
    """What a chunk function returns when it also makes files: the rows, and files for
    ``data/`` (file name -> bytes), written by the driver before the part itself."""

    frame: pd.DataFrame
    files: dict[str, bytes] = field(default_factory=dict)


ChunkFn = Callable[[Chunk, Any, int], "pd.DataFrame | Part"]


def chunk_seed(sweep_seed: int, index: int) -> int:
    """The seed of chunk ``index``: a function of the sweep seed and the index only."""
    return int(np.random.SeedSequence([int(sweep_seed), int(index)]).generate_state(1)[0])


def chunked(items: Sequence, size: int, seed: int = 0) -> list[Chunk]:
    """``items`` cut into chunks of ``size`` (the last may be shorter), in order."""
    if size < 1:
        raise ValueError(f"chunk size {size}: need at least 1 item per chunk")
    items = list(items)
    return [
        Chunk(i, chunk_seed(seed, i), tuple(items[s : s + size]))
        for i, s in enumerate(range(0, len(items), size))
    ]


@dataclass
class Sweep:
    """A named, cached sweep. ``config`` must fix the result completely (it is hashed into
    the cache key, together with the chunk layout); ``shared`` is passed to every chunk
    call (sent once per worker on Ray). ``system`` names whose code computes it (see
    :func:`octolib.core.cache.entry`), by default that of ``fn``'s module; a chunk function
    of ``__main__`` (a running script) must name it."""

    name: str
    config: dict
    chunks: list[Chunk]
    fn: ChunkFn
    shared: Any = None
    desc: str | None = None
    system: str | None = None

    def __post_init__(self) -> None:
        if not self.chunks:
            raise ValueError(f"sweep {self.name!r} has no chunks")
        if [c.index for c in self.chunks] != list(range(len(self.chunks))):
            raise ValueError(
                f"sweep {self.name!r}: chunk indices must be 0..{len(self.chunks) - 1} in order"
            )

    @cached_property
    def entry(self) -> cache.Entry:
        """The cache entry of the merged table (hash of the configuration and the layout)."""
        layout = [len(c.items) for c in self.chunks]
        system = self.system or cache.system_of(self.fn)  # the code of its chunk function
        return cache.entry(
            self.name,
            {"sweep": self.config, "chunks": layout, "format": SWEEP_FORMAT},
            "parquet",
            system,
        )

    @property
    def parts_dir(self) -> Path:
        return self.entry.path.with_suffix(".parts")

    def part_path(self, index: int) -> Path:
        return self.parts_dir / f"part-{index:05d}.parquet"

    def done(self) -> set[int]:
        """Indices of the chunks whose part is on disk and whole (:func:`check_part`); reads
        only, so it may watch a sweep that another process runs."""
        if not self.parts_dir.exists():
            return set()
        return {
            i
            for p in self.parts_dir.glob("part-*.parquet")
            for problem, i in [check_part(self, p)]
            if problem is None
        }

    def heal(self) -> set[int]:
        """:meth:`done`, after reporting (one line each) and removing the damaged or
        misplaced parts, so that they are computed again."""
        ok: set[int] = set()
        if not self.parts_dir.exists():
            return ok
        for p in sorted(self.parts_dir.glob("part-*.parquet")):
            problem, index = check_part(self, p)
            if problem is None:
                ok.add(index)
            else:
                cache.report_damage(f"sweep {self.name!r} {p.name}", problem)
                for f in (p, p.with_suffix(".json")):
                    if cache.odd_file(f) is not None:
                        cache.move_aside(f)  # a directory or link: kept, out of the way
                    else:
                        f.unlink(missing_ok=True)
        return ok


def items_digest(chunk: Chunk) -> str:
    """12 hex digits naming a chunk's seed and items (what its part's sidecar records)."""
    try:
        return cache.config_hash({"seed": chunk.seed, "items": list(chunk.items)})
    except TypeError:  # items that JSON cannot express
        text = repr((chunk.seed, chunk.items))
        if re.search(r" at 0x[0-9a-f]+", text):  # addresses change between runs
            text = repr((chunk.seed, len(chunk.items)))
        return hashlib.sha256(text.encode()).hexdigest()[:12]


def check_part(sweep: Sweep, path: Path) -> tuple[str | None, int]:
    """``(None, index)`` when the part at ``path`` is whole and is the part of the chunk its
    name says, else ``(what is wrong, index)``."""
    try:
        index = int(path.stem.split("-")[1])
    except (IndexError, ValueError):
        return "not a part name", -1
    if not 0 <= index < len(sweep.chunks):
        return f"chunk {index} is not in this sweep (0..{len(sweep.chunks) - 1})", index
    for f in (path, path.with_suffix(".json")):
        if cache.odd_file(f) is not None:
            return f"{f.name} is {cache.odd_file(f)}, not a part file", index
    try:
        meta = json.loads(path.with_suffix(".json").read_text())
    except (OSError, ValueError) as err:
        return f"no readable sidecar ({type(err).__name__}; an unfinished write)", index
    problem = _sidecar_problem(sweep.chunks[index], path, meta, sweep.entry.key)
    problem = problem or _rows_problem(index, path, meta)
    return problem, index


def _sidecar_problem(chunk: Chunk, path: Path, meta: dict, sweep_key: str) -> str | None:
    """What differs between a part's sidecar and the chunk and bytes it should stand for."""
    index = chunk.index
    if meta.get("sweep") != sweep_key:
        return f"its sidecar is a part of sweep {meta.get('sweep')}, not of this one"
    if meta.get("chunk") != index:
        return f"its sidecar is for chunk {meta.get('chunk')}, the name says {index}"
    if meta.get("items") != items_digest(chunk):
        return f"its items are not chunk {index}'s (another configuration or layout)"
    if meta.get("bytes") != path.stat().st_size:
        return f"{path.stat().st_size} bytes, the sidecar says {meta.get('bytes')}"
    if cache.sha256_file(path) != meta.get("sha256"):
        return "sha256 differs from the sidecar's"
    return None


def _rows_problem(index: int, path: Path, meta: dict) -> str | None:
    """What is wrong with a part's rows (``chunk`` column) and extra files, or None."""
    try:
        import pyarrow.parquet as pq

        col = pq.read_table(path, columns=["chunk"]).column("chunk").to_pylist()
    except Exception as err:
        return f"cannot be read ({type(err).__name__})"
    if len(col) != meta.get("rows") or any(c != index for c in col):
        return f"its rows are not chunk {index}'s"
    for fname, sha in (meta.get("files") or {}).items():
        f = paths.data_dir() / fname
        if not f.is_file() or cache.sha256_file(f) != sha:
            return f"its file {fname} is missing or damaged"
    return None


class SweepFailed(RuntimeError):
    """Some chunks raised; ``failures`` lists (chunk index, first item, error text). The
    other chunks' parts are on disk, so a new run computes only the failed ones."""

    def __init__(self, sweep: Sweep, failures: list[tuple[int, str, str]]):
        self.failures = failures
        lines = [
            f"  chunk {i} (first item {item}): "
            + (err.strip().splitlines()[-1] if err.strip() else err)
            for i, item, err in failures
        ]
        kept = len(sweep.done())
        super().__init__(
            f"sweep {sweep.name!r}: {len(failures)} of {len(sweep.chunks)} chunks failed; "
            f"{kept} finished chunks are kept in {sweep.parts_dir}\n"
            + "\n".join(lines)
            + "\nfirst traceback:\n"
            + failures[0][2]
        )


class SweepInterrupted(RuntimeError):
    """The sweep stopped on purpose before its last chunk (``stop_after``, for tests)."""


def first_item(chunk: Chunk) -> str:
    """The first item of a chunk as text (at most 120 characters), for error messages."""
    text = repr(chunk.items[0]) if chunk.items else "()"
    return text if len(text) <= 120 else text[:117] + "..."


def _bytes_writer(data: bytes) -> Callable[[Path], int]:
    """A writer for :func:`octolib.core.cache.write_atomic` that writes ``data``."""
    return lambda p: p.write_bytes(data)


def save_part(sweep: Sweep, chunk: Chunk, result: Any) -> None:
    """Write a finished chunk's files, its part and then its sidecar, each atomically."""
    part = result if isinstance(result, Part) else Part(result)
    if not isinstance(part.frame, pd.DataFrame):
        raise TypeError(
            f"sweep {sweep.name!r}: chunk {chunk.index} returned "
            f"{type(part.frame).__name__}, expected a DataFrame or Part"
        )
    files = {}
    for fname, data in part.files.items():
        cache.write_atomic(paths.data_dir() / fname, _bytes_writer(data))
        files[fname] = hashlib.sha256(data).hexdigest()
    frame = part.frame.copy()
    frame.insert(0, "chunk", chunk.index)
    path = sweep.part_path(chunk.index)
    path.with_suffix(".json").unlink(missing_ok=True)
    cache.write_atomic(path, lambda p: frame.to_parquet(p, index=False))
    meta = {
        "sweep": sweep.entry.key,
        "chunk": chunk.index,
        "items": items_digest(chunk),
        "rows": len(frame),
        "bytes": path.stat().st_size,
        "sha256": cache.sha256_file(path),
        "files": files,
    }
    cache.write_atomic(path.with_suffix(".json"), lambda p: p.write_text(json.dumps(meta) + "\n"))
