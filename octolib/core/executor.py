"""What an executor is (:class:`Executor`: runs chunk functions somewhere and yields their
outcomes as they finish) and the per-worker state its chunks share (:func:`worker_state`).
The executors themselves: :mod:`octolib.core.executor_local`, :mod:`octolib.core.executor_ray`."""

from __future__ import annotations

import os
import traceback
from abc import ABC, abstractmethod
from typing import Any, Callable, Iterator

from octolib.core.sweep_model import Chunk, ChunkFn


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
        return None

    def describe(self) -> dict:
        return {"executor": self.name, "workers": self.workers}


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _call(fn: ChunkFn, chunk: Chunk, shared: Any, threads: int):
    return fn(chunk, shared, threads)


def _error_text(err: BaseException) -> str:
    tb = "".join(traceback.format_exception(type(err), err, err.__traceback__))
    cause = err.__cause__
    if cause is not None and type(cause).__name__ == "_RemoteTraceback":
        tb = str(cause) + tb  # the worker's own traceback
    return tb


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
