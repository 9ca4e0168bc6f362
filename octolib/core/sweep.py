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

Each part has a sidecar ``part-NNNNN.json`` (chunk index, a digest of its seed and items, row
count, the sha256 of the part and of its extra files), written after the part. At resume a
part counts as done only when its sidecar matches its name, the chunk it stands for, its
own bytes and its ``chunk`` column; a truncated, empty, unreadable or misplaced part (a copy
of part 0 saved as part 1) is reported in one line, removed and computed again. Files are
fsynced before and their folder after each atomic rename (:func:`octolib.core.cache.write_atomic`).

Determinism: a chunk's items and its ``seed`` depend only on the sweep's configuration
(:func:`chunk_seed`), never on which worker ran it or in which order, so every executor and
worker count gives the same table.

A chunk that raises does not stop the others: they finish and are kept, and :func:`run` then
raises :class:`SweepFailed` naming each failed chunk, its first item and its error.
"""

from __future__ import annotations

import os
import shutil
import time
import traceback
from abc import ABC, abstractmethod
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import numpy as np
import pandas as pd

from octolib.core import cache

SWEEP_FORMAT = 2  # part of every sweep's cache key: bump when the part layout changes
EXECUTORS = ("local", "ray")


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
    call (sent once per worker on Ray)."""

    name: str
    config: dict
    chunks: list[Chunk]
    fn: ChunkFn
    shared: Any = None
    desc: str | None = None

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
        # keyed on the code of the system whose chunk function computes it (the stack walk
        # of cache.calling_system would stop at functools' frame and give "all")
        system = cache.module_system(getattr(self.fn, "__module__", "") or "") or "all"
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
        ok = set()
        if not self.parts_dir.exists():
            return ok
        for p in sorted(self.parts_dir.glob("part-*.parquet")):
            problem, index = check_part(self, p)
            if problem is None:
                ok.add(index)
            else:
                cache.report_damage(f"sweep {self.name!r} {p.name}", problem)
                p.unlink(missing_ok=True)
                p.with_suffix(".json").unlink(missing_ok=True)
        return ok


def items_digest(chunk: Chunk) -> str:
    """12 hex digits naming a chunk's seed and items (what its part's sidecar records)."""
    try:
        return cache.config_hash({"seed": chunk.seed, "items": list(chunk.items)})
    except TypeError:  # items that JSON cannot express
        import hashlib
        import re

        text = repr((chunk.seed, chunk.items))
        if re.search(r" at 0x[0-9a-f]+", text):  # addresses change between runs
            text = repr((chunk.seed, len(chunk.items)))
        return hashlib.sha256(text.encode()).hexdigest()[:12]


def check_part(sweep: Sweep, path: Path) -> tuple[str | None, int]:
    """``(None, index)`` when the part at ``path`` is whole and is the part of the chunk its
    name says, else ``(what is wrong, index)``."""
    import json

    try:
        index = int(path.stem.split("-")[1])
    except (IndexError, ValueError):
        return "not a part name", -1
    if not 0 <= index < len(sweep.chunks):
        return f"chunk {index} is not in this sweep (0..{len(sweep.chunks) - 1})", index
    side = path.with_suffix(".json")
    try:
        meta = json.loads(side.read_text())
    except (OSError, ValueError) as err:
        return f"no readable sidecar ({type(err).__name__}; an unfinished write)", index
    chunk = sweep.chunks[index]
    if meta.get("chunk") != index:
        return f"its sidecar is for chunk {meta.get('chunk')}, the name says {index}", index
    if meta.get("items") != items_digest(chunk):
        return f"its items are not chunk {index}'s (another configuration or layout)", index
    if meta.get("bytes") != path.stat().st_size:
        return f"{path.stat().st_size} bytes, the sidecar says {meta.get('bytes')}", index
    if cache.sha256_file(path) != meta.get("sha256"):
        return "sha256 differs from the sidecar's", index
    try:
        import pyarrow.parquet as pq

        col = pq.read_table(path, columns=["chunk"]).column("chunk").to_pylist()
    except Exception as err:
        return f"cannot be read ({type(err).__name__})", index
    if len(col) != meta.get("rows") or any(c != index for c in col):
        return f"its rows are not chunk {index}'s", index
    from octolib.core import paths

    for fname, sha in (meta.get("files") or {}).items():
        f = paths.data_dir() / fname
        if not f.is_file() or cache.sha256_file(f) != sha:
            return f"its file {fname} is missing or damaged", index
    return None, index


class SweepFailed(RuntimeError):
    """Some chunks raised; ``failures`` lists (chunk index, first item, error text). The
    other chunks' parts are on disk, so a new run computes only the failed ones."""

    def __init__(self, sweep: Sweep, failures: list[tuple[int, str, str]]):
        self.failures = failures
        lines = [
            f"  chunk {i} (first item {item}): {err.strip().splitlines()[-1] if err.strip() else err}"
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


# ---- executors -------------------------------------------------------------------------------
class Executor(ABC):
    """Runs chunk functions somewhere and yields their outcomes as they finish."""

    name: str

    @property
    @abstractmethod
    def workers(self) -> int:
        """How many chunks run at once."""

    @property
    def threads(self) -> int:
        """Threads a chunk may use (passed to the chunk function): one, so that results and
        speed depend on ``workers`` alone."""
        return 1

    @abstractmethod
    def map(
        self, fn: ChunkFn, chunks: list[Chunk], shared: Any
    ) -> Iterator[tuple[Chunk, Any, str | None]]:
        """Yield ``(chunk, result, None)`` or ``(chunk, None, error text)`` per chunk, in the
        order they finish."""

    def running(self) -> int:
        """Chunks in flight now (for the progress bar)."""
        return 0

    def close(self) -> None:
        """Release workers (a later sweep starts new ones)."""

    def describe(self) -> dict:
        return {"executor": self.name, "workers": self.workers}


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _ignore_sigint() -> None:
    """Worker processes leave Ctrl-C to the driver, which stops them (a terminal's or a
    Jupyter kernel's SIGINT reaches the whole process group)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_init(lifeline=None) -> None:
    """Start of every local worker process: leave Ctrl-C to the driver, and exit at once when
    the driver dies. ``lifeline`` is the read end of a pipe whose only write end the driver
    holds: when the driver is gone (``kill -9`` included) the read returns end-of-file and
    the worker exits, so no worker outlives its driver (nor, then, the resource tracker)."""
    _ignore_sigint()
    if lifeline is None:
        return
    import threading

    def watch() -> None:
        try:
            lifeline.recv_bytes()
        except (EOFError, OSError):
            pass
        os._exit(70)

    threading.Thread(target=watch, name="octolib-lifeline", daemon=True).start()


_GUARD = None


def _main_without_guard() -> str | None:
    """The path of the ``__main__`` script when it has no ``if __name__ == "__main__":``
    guard (spawned workers import it and would run its sweeps again), else None."""
    import re
    import sys

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if not path or not str(path).endswith(".py") or not Path(path).is_file():
        return None  # a notebook, python -c, the REPL
    try:
        text = Path(path).read_text(errors="replace")
    except OSError:
        return None
    if re.search(r"""__name__\s*==\s*['"]__main__['"]|['"]__main__['"]\s*==\s*__name__""", text):
        return None
    return str(path)


class MissingMainGuard(RuntimeError):
    """The driver script lacks ``if __name__ == "__main__":``, which local workers need."""


def _call(fn: ChunkFn, chunk: Chunk, shared: Any, threads: int):
    return fn(chunk, shared, threads)


class LocalExecutor(Executor):
    """Worker processes on this machine (``spawn``, so MuJoCo's GL contexts and torch stay
    per process). ``workers`` = 0 means all cores; 1 computes in this process. Every chunk
    gets one thread, so that ``workers`` is the parallelism whatever the chunk does. The pool is
    kept between sweeps and rebuilt when a worker dies; the chunks that were running then
    are run again one at a time, and one whose worker dies when it runs alone fails."""

    name = "local"

    def __init__(self, workers: int = 0):
        if workers < 0:
            raise ValueError(f"workers={workers}: use 0 for all cores or a positive count")
        self._workers = workers or _cores()
        self._pool: ProcessPoolExecutor | None = None
        self._lifeline = None
        self._inflight = 0

    @property
    def workers(self) -> int:
        return self._workers

    def running(self) -> int:
        return self._inflight

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            import multiprocessing as mp

            script = _main_without_guard()
            if script is not None:
                raise MissingMainGuard(
                    f'{script} has no `if __name__ == "__main__":` guard: the local '
                    "executor's worker processes start by importing it (multiprocessing "
                    "'spawn'), which would run its sweeps again in every worker. Put the "
                    "script's top-level code under that guard, or use workers=1."
                )
            ctx = mp.get_context("spawn")
            # the read end is kept open here too: workers are spawned as they are needed
            self._lifeline = ctx.Pipe(duplex=False)
            self._pool = ProcessPoolExecutor(
                self._workers,
                mp_context=ctx,
                initializer=_worker_init,
                initargs=(self._lifeline[0],),
            )
        return self._pool

    def _cut_lifeline(self) -> None:
        for conn in self._lifeline or ():
            conn.close()
        self._lifeline = None

    def _kill_pool(self) -> None:
        """Stop the workers now, running chunks included (after Ctrl-C or an error)."""
        if self._pool is None:
            return
        for proc in list(getattr(self._pool, "_processes", {}).values()):
            proc.kill()
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = None
        self._cut_lifeline()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._cut_lifeline()

    def map(self, fn, chunks, shared):
        if self._workers == 1:
            yield from self._inline(fn, chunks, shared)
            return
        queue = list(chunks)
        suspects: list[Chunk] = []  # running when a worker died: rerun one at a time
        running: dict[Future, Chunk] = {}
        fresh_pools_broken = 0
        try:
            while queue or suspects or running:
                pool = self._get_pool()
                alone = bool(suspects)
                try:
                    if alone and not running:
                        running[pool.submit(_call, fn, suspects[0], shared, self.threads)] = (
                            suspects[0]
                        )
                        suspects.pop(0)
                    while not alone and queue and len(running) < self._workers:
                        running[pool.submit(_call, fn, queue[0], shared, self.threads)] = queue[0]
                        queue.pop(0)
                except BrokenProcessPool:  # a running chunk's worker died meanwhile
                    if not running:  # or the workers die as they start
                        self._kill_pool()
                        fresh_pools_broken += 1
                        if fresh_pools_broken > 2:
                            raise RuntimeError(
                                "the local executor's worker processes die as "
                                "they start; see their messages above"
                            ) from None
                        continue
                self._inflight = len(running)
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                broken = False
                for fut in finished:
                    c = running.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        if alone:
                            yield (
                                c,
                                None,
                                (
                                    "a worker process died while computing this chunk, "
                                    "also when it ran alone"
                                ),
                            )
                        else:
                            suspects.append(c)
                    except Exception as err:  # the chunk raised
                        yield c, None, _error_text(err)
                    else:
                        yield c, result, None
                if broken:  # the pool is gone: new one
                    suspects += running.values()
                    running.clear()
                    self._kill_pool()
        except BaseException:  # Ctrl-C, or the caller stopped
            self._kill_pool()
            raise
        finally:
            self._inflight = 0

    def _inline(self, fn, chunks, shared):
        try:
            for c in chunks:
                self._inflight = 1
                try:
                    out = fn(c, shared, self.threads)
                except Exception as err:
                    yield c, None, _error_text(err)
                else:
                    yield c, out, None
                finally:
                    self._inflight = 0
        finally:
            close_worker_state()


def _error_text(err: BaseException) -> str:
    tb = "".join(traceback.format_exception(type(err), err, err.__traceback__))
    cause = err.__cause__
    if cause is not None and type(cause).__name__ == "_RemoteTraceback":
        tb = str(cause) + tb  # the worker's own traceback
    return tb


# Ray's switch for multi-machine clusters (on by default on Linux). Off, Ray takes 127.0.0.1
# as this node's address (ray._private.services.get_node_ip_address), and the GCS, raylet,
# object manager, agents and workers of a local Ray listen there and nowhere else. Ray 2.60
# has no bind option: ``ray.init(_node_ip_address="127.0.0.1")`` is turned back into the
# host's address (services.resolve_ip_for_localhost) while the switch is on.
RAY_CLUSTER_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def _ray_cluster_switch(ray_constants, enabled: bool | None) -> None:
    """Set Ray's cluster switch in the environment (read by the processes Ray starts) and in
    the imported ``ray_constants`` (read once, when ray was first imported); ``None``
    removes it, back to Ray's default."""
    if enabled is None:
        os.environ.pop(RAY_CLUSTER_ENV, None)
    else:
        os.environ[RAY_CLUSTER_ENV] = "1" if enabled else "0"
    ray_constants.ENABLE_RAY_CLUSTER = ray_constants.env_bool(
        RAY_CLUSTER_ENV, not ray_constants.IS_WINDOWS_OR_OSX
    )


def _on_loopback(address: str) -> bool:
    """Whether a Ray address (``host:port``, ``[::1]:port``, ``ray://host:port``) names
    this machine's loopback."""
    import ipaddress

    host = address.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class RayExecutor(Executor):
    """Ray tasks, one per chunk (``num_cpus=1`` each). ``address`` (or ``RAY_ADDRESS``) joins
    a running cluster; otherwise a local Ray with ``workers`` CPUs (0: all cores) is started,
    with its dashboard off and every process listening on 127.0.0.1 only (set
    ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=1`` to have it listen on all interfaces, as Ray does
    by default on Linux).
    Ray retries a task whose worker died once; an exception raised by the chunk is not
    retried. Workers must be able to import ``octolib`` (same environment on every node)."""

    name = "ray"

    def __init__(
        self, workers: int = 0, address: str | None = None, runtime_env: dict | None = None
    ):
        if workers < 0:
            raise ValueError(f"workers={workers}: use 0 for all CPUs or a positive count")
        self.address = address or os.environ.get("RAY_ADDRESS") or None
        self._want = workers
        self.runtime_env = runtime_env
        self._inflight = 0
        self._remote = None
        self._loopback_set = False  # this executor set Ray's cluster switch off

    def _ray(self):
        if self.address:
            # Ray >= 2.59 starts clusters with token auth on, but a client joining by address
            # sends no token unless told to (read when ray is imported); token mode works
            # with clusters that have auth off too
            os.environ.setdefault("RAY_AUTH_MODE", "token")
        try:
            import ray
        except ImportError as err:
            raise ImportError(
                "executor 'ray' needs Ray: pip install -r environment-ray.txt "
                "(README: 'Running profile paper on a Ray cluster')"
            ) from err
        if not ray.is_initialized():
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            kw: dict = {
                "include_dashboard": False,
                "log_to_driver": False,
                "ignore_reinit_error": True,
            }
            if self.runtime_env:
                kw["runtime_env"] = self.runtime_env
            # a Ray on this machine only: started here, or joined on a loopback address (a
            # driver with the switch on hung joining a loopback-only Ray, in the test)
            local = not self.address or _on_loopback(self.address)
            if local and RAY_CLUSTER_ENV not in os.environ:  # else the user's choice stands
                from ray._private import ray_constants

                _ray_cluster_switch(ray_constants, False)
                self._loopback_set = True
            try:
                if self.address:
                    ray.init(address=self.address, **kw)
                else:
                    ray.init(num_cpus=self._want or _cores(), **kw)
            except BaseException:
                self._restore_cluster_switch()
                raise
        if self._remote is None:
            self._remote = ray.remote(num_cpus=1, max_retries=1)(_call)
        return ray

    def start_local(self) -> str:
        """Start (or join) Ray in this process; the address other processes can join."""
        ray = self._ray()
        return ray.get_runtime_context().gcs_address

    @property
    def workers(self) -> int:
        ray = self._ray()
        cpus = int(ray.cluster_resources().get("CPU", 1))
        return min(self._want, cpus) if self._want else cpus

    def running(self) -> int:
        return self._inflight

    def describe(self) -> dict:
        return {"executor": self.name, "workers": self.workers, "address": self.address or "local"}

    def map(self, fn, chunks, shared):
        ray = self._ray()
        limit = self.workers  # chunks in flight: exactly the workers asked for
        shared_ref = ray.put(shared)
        queue = list(chunks)
        running: dict = {}
        try:
            while queue or running:
                while queue and len(running) < limit:
                    c = queue.pop(0)
                    running[self._remote.remote(fn, c, shared_ref, 1)] = c
                self._inflight = min(len(running), self.workers)
                ready, _ = ray.wait(list(running), num_returns=1)
                for ref in ready:
                    c = running.pop(ref)
                    try:
                        yield c, ray.get(ref), None
                    except Exception as err:
                        yield c, None, str(err)
        except BaseException:
            for ref in running:
                ray.cancel(ref, force=True)
            raise
        finally:
            self._inflight = 0

    def close(self) -> None:
        import ray

        if ray.is_initialized():
            ray.shutdown()
        self._remote = None
        self._restore_cluster_switch()

    def _restore_cluster_switch(self) -> None:
        """Undo the loopback switch once this executor's local Ray is gone, so a later join
        of a remote cluster from this process resolves this node's address as Ray would."""
        if self._loopback_set:
            from ray._private import ray_constants

            _ray_cluster_switch(ray_constants, None)
            self._loopback_set = False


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


# ---- per-worker state (scenes, renderers, compiled models) ----------------------------------
_STATE: dict = {}


def worker_state(key: Any, factory: Callable[[], Any], keep: int = 2) -> Any:
    """An object built once per worker process and reused by its later chunks (a rendered
    scene, a compiled model); the least recently used is closed when more than ``keep``
    are held."""
    if key in _STATE:
        _STATE[key] = _STATE.pop(key)  # most recent last
        return _STATE[key]
    while len(_STATE) >= keep:
        old_key = next(iter(_STATE))
        _close(_STATE.pop(old_key))
    _STATE[key] = factory()
    return _STATE[key]


def _close(obj: Any) -> None:
    if hasattr(obj, "close"):
        obj.close()


def close_worker_state() -> None:
    """Close what :func:`worker_state` holds in this process."""
    while _STATE:
        _close(_STATE.pop(next(iter(_STATE))))


# ---- running a sweep -------------------------------------------------------------------------
def _write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    cache.write_atomic(path, write)


def _first_item(chunk: Chunk) -> str:
    text = repr(chunk.items[0]) if chunk.items else "()"
    return text if len(text) <= 120 else text[:117] + "..."


def _save(sweep: Sweep, chunk: Chunk, result: Any) -> None:
    part = result if isinstance(result, Part) else Part(result)
    if not isinstance(part.frame, pd.DataFrame):
        raise TypeError(
            f"sweep {sweep.name!r}: chunk {chunk.index} returned "
            f"{type(part.frame).__name__}, expected a DataFrame or Part"
        )
    import hashlib
    import json

    from octolib.core import paths

    files = {}
    for fname, data in part.files.items():
        _write_atomic(paths.data_dir() / fname, lambda p, d=data: p.write_bytes(d))
        files[fname] = hashlib.sha256(data).hexdigest()
    frame = part.frame.copy()
    frame.insert(0, "chunk", chunk.index)
    path = sweep.part_path(chunk.index)
    path.with_suffix(".json").unlink(missing_ok=True)
    _write_atomic(path, lambda p: frame.to_parquet(p, index=False))
    meta = {
        "chunk": chunk.index,
        "items": items_digest(chunk),
        "rows": len(frame),
        "bytes": path.stat().st_size,
        "sha256": cache.sha256_file(path),
        "files": files,
    }
    _write_atomic(path.with_suffix(".json"), lambda p: p.write_text(json.dumps(meta) + "\n"))


def run(
    sweep: Sweep,
    executor: Executor | None = None,
    progress: bool = True,
    stop_after: int | None = None,
) -> pd.DataFrame:
    """The sweep's table: from the cache if complete, else the missing chunks computed on
    ``executor`` (default :func:`current`), each part saved as it arrives, then merged in
    chunk order (column ``chunk`` first). ``stop_after`` computes at most that many new chunks
    and raises :class:`SweepInterrupted` (for tests of resumption)."""
    from octolib.core.progress import bar as progress_bar

    entry = sweep.entry
    cached = entry.load(pd.read_parquet, cache.rows_match)
    if cached is not None:
        return cached
    sweep.parts_dir.mkdir(parents=True, exist_ok=True)
    done = sweep.heal()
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
                    _save(sweep, chunk, result)
                    bar.update(1)
                else:
                    failures.append((chunk.index, _first_item(chunk), error))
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
        extra.update(executor.describe())
    entry.commit(lambda p: merged.to_parquet(p, index=False), extra=extra)
    shutil.rmtree(sweep.parts_dir, ignore_errors=True)
    return merged
