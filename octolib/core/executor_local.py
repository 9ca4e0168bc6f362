"""The local executor: worker processes on this machine (``spawn``), or this process alone."""

from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.connection import Connection
from pathlib import Path

from octolib.core.executor import Executor, _call, _cores, _error_text, close_worker_state
from octolib.core.sweep_model import Chunk


def _ignore_sigint() -> None:
    """Worker processes leave Ctrl-C to the driver, which stops them (a terminal's or a
    Jupyter kernel's SIGINT reaches the whole process group)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_init(lifeline: Connection | None = None) -> None:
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


DIED_ALONE = "a worker process died while computing this chunk, also when it ran alone"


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
        self._lifeline: tuple[Connection, Connection] | None = None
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
                alone = bool(suspects)
                if not self._submit(fn, shared, queue, suspects, running):
                    fresh_pools_broken += 1  # the workers die as they start
                    if fresh_pools_broken > 2:
                        raise RuntimeError(
                            "the local executor's worker processes die as "
                            "they start; see their messages above"
                        ) from None
                    continue
                self._inflight = len(running)
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                broken = yield from self._outcomes(finished, running, alone, suspects)
                if broken:  # the pool is gone: new one
                    suspects += running.values()
                    running.clear()
                    self._kill_pool()
        except BaseException:  # Ctrl-C, or the caller stopped
            self._kill_pool()
            raise
        finally:
            self._inflight = 0

    def _submit(self, fn, shared, queue: list, suspects: list, running: dict) -> bool:
        """Start chunks: the first suspect, alone, when there are suspects, else queued chunks
        up to the worker count. False when the pool broke with nothing running (then killed)."""
        pool = self._get_pool()
        alone = bool(suspects)
        try:
            if alone and not running:
                running[pool.submit(_call, fn, suspects[0], shared, self.threads)] = suspects[0]
                suspects.pop(0)
            while not alone and queue and len(running) < self._workers:
                running[pool.submit(_call, fn, queue[0], shared, self.threads)] = queue[0]
                queue.pop(0)
        except BrokenProcessPool:  # a running chunk's worker died meanwhile
            if not running:
                self._kill_pool()
                return False
        return True

    def _outcomes(self, finished, running: dict, alone: bool, suspects: list):
        """Yield the outcomes of the ``finished`` futures; returns whether the pool broke (the
        chunks it took down become suspects, or fail when they ran alone)."""
        broken = False
        for fut in finished:
            c = running.pop(fut)
            try:
                result = fut.result()
            except BrokenProcessPool:
                broken = True
                if alone:
                    yield c, None, DIED_ALONE
                else:
                    suspects.append(c)
            except Exception as err:  # the chunk raised
                yield c, None, _error_text(err)
            else:
                yield c, result, None
        return broken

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
