"""Sweeps: many independent chunks of work, on this machine or on a Ray cluster, durable and
resumable.

Every expensive sweep of the workbook (arm dataset, snake grids and ablations, walking
trials, PPO seeds, the MLP architecture grid) is a :class:`Sweep`: a cache name, the
configuration that fixes its result, a list of :class:`Chunk` s and a chunk function
``fn(chunk, shared, threads) -> DataFrame | Part``. :func:`run` hands the chunks to an
:class:`Executor`:

- ``local`` (default): worker processes on this machine, all cores unless ``workers`` says
  otherwise; ``workers=1`` computes in this process (no start-up cost, easiest to debug);
- ``ray``: Ray tasks. Without an address it starts a local Ray, on loopback only and with
  its dashboard off; with ``address`` (or the environment variable ``RAY_ADDRESS``, Ray's
  own) it joins an existing cluster.

Durability: each finished chunk is written at once, atomically, as
``data/<name>-<hash>.parts/part-NNNNN.parquet``; the driver writes it, so workers of a
cluster need no shared disk. A sweep stopped by Ctrl-C, ``kill -9`` or a dying worker
resumes on the next run from the parts on disk. When every chunk is done the parts are
merged in chunk order into the cache entry ``data/<name>-<hash>.parquet`` (with its
provenance sidecar) and removed.

Each part has a sidecar ``part-NNNNN.json`` (the sweep's key, chunk index, a digest of its
seed and items, row count, the sha256 of the part and of its extra files), written after the
part. At resume a
part counts as done only when its sidecar matches its name, the chunk it stands for, its
own bytes and its ``chunk`` column; a truncated, empty, unreadable or misplaced part (a copy
of part 0 saved as part 1) is reported in one line, removed and computed again. Files are
fsynced before and their folder after each atomic rename (:func:`octolib.core.cache.write_atomic`).

Concurrency: :func:`run` holds the sweep's lock (that of its cache entry) from the first look
at the cache to the merge, so two runs of one sweep on one data folder never remove each
other's parts: the second waits, then reads the merged table.

Determinism: a chunk's items and its ``seed`` depend only on the sweep's configuration
(:func:`chunk_seed`), never on which worker ran it or in which order, so every executor and
worker count gives the same table.

A chunk that raises does not stop the others: they finish and are kept, and :func:`run` then
raises :class:`SweepFailed` naming each failed chunk, its first item and its error.

The pieces: the model and its durable parts in :mod:`octolib.core.sweep_model`, what an
executor is in :mod:`octolib.core.executor`, the executors in
:mod:`octolib.core.executor_local` and :mod:`octolib.core.executor_ray`; this module keeps the
default executor of the process (:func:`use`, :func:`current`) and :func:`run`.
"""

from __future__ import annotations

import os
import shutil
import time

import pandas as pd

from octolib.core import cache
from octolib.core.executor import Executor, close_worker_state, worker_state
from octolib.core.executor_local import LocalExecutor, MissingMainGuard
from octolib.core.executor_ray import RayExecutor
from octolib.core.sweep_model import (
    Chunk,
    ChunkFn,
    Part,
    Sweep,
    SweepFailed,
    SweepInterrupted,
    chunk_seed,
    chunked,
    first_item,
    save_part,
)

# the public API of sweeps: what a chunk function, a notebook or a robot's module needs; the
# machinery (part files, digests, the Ray address checks) stays in the modules that own it
__all__ = [
    "EXECUTORS",
    "Chunk",
    "ChunkFn",
    "Executor",
    "LocalExecutor",
    "MissingMainGuard",
    "Part",
    "RayExecutor",
    "Sweep",
    "SweepFailed",
    "SweepInterrupted",
    "chunk_seed",
    "chunked",
    "close_worker_state",
    "current",
    "make",
    "run",
    "use",
    "worker_state",
]

EXECUTORS = ("local", "ray")

_CURRENT: Executor | None = None


def make(executor: str = "local", workers: int = 0, address: str | None = None) -> Executor:
    """An executor by name: ``local`` or ``ray`` (see the module docstring)."""
    if executor == "local":
        if address:
            raise ValueError(
                f"ray_address={address!r} given with executor 'local'; use executor='ray'"
            )
        return LocalExecutor(workers)
    if executor == "ray":
        return RayExecutor(workers, address)
    raise ValueError(f"executor {executor!r}: expected one of {', '.join(EXECUTORS)}")


def use(
    executor: str | Executor = "local", workers: int = 0, address: str | None = None
) -> Executor:
    """Make ``executor`` the default of every sweep in this process (notebooks call this
    with their ``executor`` and ``workers`` parameters); returns it."""
    global _CURRENT
    new = executor if isinstance(executor, Executor) else make(executor, workers, address)
    if _CURRENT is not None and _CURRENT is not new:
        _CURRENT.close()
    _CURRENT = new
    return new


def current() -> Executor:
    """The default executor: set by :func:`use`, else from the environment variables
    ``OCTOLIB_EXECUTOR`` (local | ray) and ``OCTOLIB_WORKERS`` (0 = all cores)."""
    global _CURRENT
    if _CURRENT is None:
        _CURRENT = make(
            os.environ.get("OCTOLIB_EXECUTOR", "local"),
            int(os.environ.get("OCTOLIB_WORKERS", "0") or 0),
        )
    return _CURRENT


def run(
    sweep: Sweep,
    executor: Executor | None = None,
    progress: bool = True,
    stop_after: int | None = None,
) -> pd.DataFrame:
    """The sweep's table: from the cache if complete, else the missing chunks computed on
    ``executor`` (default :func:`current`), each part saved as it arrives, then merged in
    chunk order (column ``chunk`` first). ``stop_after`` computes at most that many new chunks
    and raises :class:`SweepInterrupted` (for tests of resumption).

    The sweep's lock (its entry's, :meth:`octolib.core.cache.Entry.lock`) is held throughout:
    a second run of the same sweep on the same data folder waits, then reads the table the
    first one made."""
    with sweep.entry.lock():
        return _run_locked(sweep, executor, progress, stop_after)


def _prepare_parts(sweep: Sweep) -> set[int]:
    """The parts folder made ready under the sweep's lock (a file or link in its place moved
    aside, temporaries of dead writers removed, damaged parts healed); the done chunks."""
    if os.path.lexists(sweep.parts_dir) and not sweep.parts_dir.is_dir():
        cache.report_damage(
            f"sweep {sweep.name!r}",
            f"{sweep.parts_dir.name} is {cache.odd_file(sweep.parts_dir) or 'a file'}",
            f"moved to {cache.move_aside(sweep.parts_dir)}",
        )
    sweep.parts_dir.mkdir(parents=True, exist_ok=True)
    cache.clean_temporaries(sweep.parts_dir)
    return sweep.heal()


def _run_locked(
    sweep: Sweep, executor: Executor | None, progress: bool, stop_after: int | None
) -> pd.DataFrame:
    from octolib.core.progress import bar as progress_bar

    entry = sweep.entry
    cached = entry.load(pd.read_parquet, cache.rows_match)
    if cached is not None:
        return cached
    cache.require_writable(f"sweep {sweep.name!r} ({entry.path.name})")
    done = _prepare_parts(sweep)
    todo = [c for c in sweep.chunks if c.index not in done]
    if stop_after is not None:
        todo = todo[:stop_after]
    failures: list[tuple[int, str, str]] = []
    started = time.perf_counter()
    if todo:
        executor = executor or current()
        bar = progress_bar(
            len(sweep.chunks), len(done), "chunk", sweep.desc or sweep.name, disable=not progress
        )  # plain text in an executed notebook
        left = len(todo)
        try:
            for chunk, result, error in executor.map(sweep.fn, todo, sweep.shared):
                left -= 1
                if error is None:
                    save_part(sweep, chunk, result)
                    bar.update(1)
                else:
                    failures.append((chunk.index, first_item(chunk), error))
                bar.set_postfix_str(
                    f"running {executor.running()}, left {left}"
                    + (f", failed {len(failures)}" if failures else "")
                )
        except KeyboardInterrupt:
            bar.close()
            print(
                f"sweep {sweep.name!r} interrupted: {len(sweep.done())} of "
                f"{len(sweep.chunks)} chunks are saved in {sweep.parts_dir}; run again to resume"
            )
            raise
        bar.close()
    if failures:
        raise SweepFailed(sweep, failures)
    if stop_after is not None and len(sweep.done()) < len(sweep.chunks):
        raise SweepInterrupted(f"sweep {sweep.name!r} stopped after {len(todo)} new chunks")
    merged = pd.concat(
        [pd.read_parquet(sweep.part_path(c.index)) for c in sweep.chunks], ignore_index=True
    )
    extra = {
        "chunks": len(sweep.chunks),
        "rows": len(merged),
        "seconds": round(time.perf_counter() - started, 1),
    }
    if todo:
        extra.update((executor or current()).describe())  # the one that ran the chunks
    entry.commit(lambda p: merged.to_parquet(p, index=False), extra=extra)
    shutil.rmtree(sweep.parts_dir, ignore_errors=True)
    return merged
