"""Progress bars that read well where they are seen, and where they are saved.

:func:`bar` gives a ``tqdm.auto`` bar in a terminal or a live notebook. In a notebook that
papermill executes nobody watches, and a widget bar would be saved as its first state
(``0%| 0/7``); there it gives a :class:`StatusLine` instead, which prints one line when the
work starts and one when it ends, both saved as plain text in the executed notebook.
Sweeps, the MLP's epochs and the DQN's training steps all go through it.

Under ``octolib run`` nobody sees a notebook's output until it has finished, so a status line
also goes to the runner's terminal: the kernel appends it to the file named by
``$OCTOLIB_PROGRESS_LOG`` (:data:`LOG_ENV`), which the runner follows and copies to stderr
(:class:`Follower`): the start line, then one line at most every :data:`EVERY_S` seconds
while it runs (how many done, the rate and the time left), and the end line.

Messages (:func:`message`: a damaged entry repaired, a wait on another process's lock, a
record treated as absent) go to the notebook's stderr and, tagged (:data:`MESSAGE_TAG`), to
the same log: the runner shows them even with ``--no-progress`` and keeps them for its
closing summary (:meth:`Follower.take_messages`). Every run follows a log of its own
(:func:`run_log`), so runs that share ``build/`` never show each other's lines.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from pathlib import Path

LOG_ENV = "OCTOLIB_PROGRESS_LOG"
EVERY_S = 20.0  # seconds between two terminal lines of one loop


MESSAGE_TAG = "[octolib message] "  # a log line that is a message, not progress


def run_log(build: Path, run_id: str) -> Path:
    """The progress log of one run: ``build/logs/progress-<run id>.log``."""
    return Path(build) / "logs" / f"progress-{run_id}.log"


def message(text: str) -> None:
    """One line that the user must see (a repair, a wait, a record set aside): on stderr and,
    under ``octolib run``, on the runner's terminal and in its summary."""
    print(text, file=sys.stderr, flush=True)
    to_terminal(MESSAGE_TAG + text)


def kind_of(line: str) -> str:
    """What a message says happened: ``waited``, ``read after waiting``, ``read-only``, or
    ``repaired`` (a damaged entry or record named and set aside)."""
    if "read after waiting" in line:
        return "read after waiting"
    if "waiting for it" in line:
        return "waited"
    if "read-only" in line:
        return "read-only"
    return "repaired"


def to_terminal(text: str) -> None:
    """Append ``text`` as one line to the runner's progress log, if a runner follows one."""
    log = os.environ.get(LOG_ENV)
    if not log:
        return
    try:
        with open(log, "a", encoding="utf-8") as f:
            f.write(text.replace("\n", " ") + "\n")
    except OSError:  # the terminal copy is a courtesy; the work goes on without it
        pass


class Follower:
    """Copies the lines that kernels append to a progress log to ``out`` (stderr), each
    after ``prefix``, from a daemon thread; :meth:`close` copies what is left and stops.
    ``progress=False`` copies only the messages (:func:`message`); every message is also
    kept, with ``prefix``, for :meth:`take_messages`."""

    def __init__(
        self,
        log: Path,
        out=None,
        prefix: str = "  ",
        poll_s: float = 0.5,
        progress: bool = True,
    ):
        self.log, self.out, self.prefix, self.poll_s = Path(log), out, prefix, poll_s
        self.progress = progress
        self.messages: list[str] = []
        self._lock = threading.Lock()
        self.log.parent.mkdir(parents=True, exist_ok=True)
        self.log.write_text("")
        self._offset = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _copy(self) -> None:
        with self._lock:
            try:
                with open(self.log, encoding="utf-8") as f:
                    f.seek(self._offset)
                    chunk = f.read()
            except OSError:
                return
            done = chunk.rfind("\n") + 1  # whole lines only; a half-written one waits
            self._offset += len(chunk[:done].encode("utf-8"))
            for line in chunk[:done].splitlines():
                if line.startswith(MESSAGE_TAG):
                    line = line[len(MESSAGE_TAG) :]
                    self.messages.append(self.prefix.strip(" |") + " " + line)
                elif not self.progress:
                    continue
                write_line(self.prefix + line, self.out)

    def take_messages(self) -> list[str]:
        """The messages copied since the last call (each after its notebook's prefix)."""
        self._copy()
        with self._lock:
            out, self.messages = self.messages, []
        return [m.strip() for m in out]

    def _loop(self) -> None:
        while not self._stop.wait(self.poll_s):
            self._copy()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self._copy()


def write_line(text: str, out=None) -> None:
    """One line on ``out`` (stderr), above any tqdm bar there (papermill's cell bar)."""
    from tqdm import tqdm

    tqdm.write(text, file=out or sys.stderr)


class StatusLine:
    """The part of tqdm's interface the sweeps use, printed as a start and an end line."""

    def __init__(
        self,
        total: int,
        initial: int = 0,
        unit: str = "it",
        desc: str = "",
        disable: bool = False,
        file=None,
    ):
        self.total, self.n, self.unit, self.desc = total, initial, unit, desc
        self.initial, self.disable, self.postfix = initial, disable, ""
        self.file = file or sys.stdout
        self.started = time.perf_counter()
        self._told = self.started
        self.closed = False
        cached = f", {initial} saved before" if initial else ""
        self._print(f"{desc}: {total} {unit}s{cached}, running")

    def _print(self, text: str) -> None:
        if not self.disable:
            print(text, file=self.file, flush=True)
            to_terminal(text)

    def update(self, n: int = 1) -> None:
        self.n += n
        if self.disable or not os.environ.get(LOG_ENV):
            return
        now = time.perf_counter()
        if now - self._told >= EVERY_S and self.n < self.total:
            self._told = now
            to_terminal(self.running_line(now - self.started))

    def running_line(self, seconds: float) -> str:
        """``desc: 40/336 gaits, 2.5 s/gait, about 12.3 min left``."""
        done_now = self.n - self.initial
        if done_now <= 0 or seconds <= 0:
            return f"{self.desc}: {self.n}/{self.total} {self.unit}s, {seconds:.0f} s so far"
        left_s = seconds / done_now * (self.total - self.n)
        left = f"{left_s / 60:.1f} min" if left_s >= 90 else f"{left_s:.0f} s"
        return (
            f"{self.desc}: {self.n}/{self.total} {self.unit}s, "
            f"{_rate(seconds, done_now, self.unit)}, about {left} left"
        )

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        self.postfix = s

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        seconds = time.perf_counter() - self.started
        state = "done" if self.n >= self.total else "stopped"
        done_now = self.n - self.initial
        rate = f", {_rate(seconds, done_now, self.unit)}" if done_now else ""
        extra = f" ({self.postfix})" if self.postfix and state != "done" else ""
        self._print(
            f"{self.desc}: {state}, {self.n}/{self.total} {self.unit}s in "
            f"{seconds:.1f} s{rate}{extra}"
        )

    def __enter__(self) -> "StatusLine":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _rate(seconds: float, count: int, unit: str) -> str:
    """Seconds per unit for slow work (``2.5 s/chunk``), units per second for fast work
    (``850 steps/s``), so neither reads as ``0.0``."""
    if seconds >= 0.1 * count or seconds <= 0:
        return f"{seconds / count:.1f} s/{unit}"
    per_s = count / seconds
    return f"{per_s:.0f} {unit}s/s" if per_s >= 10 else f"{per_s:.1f} {unit}s/s"


def papermill_run() -> bool:
    """True inside a kernel that papermill executes (its injected cell is in the history)."""
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover
        return False
    ip = get_ipython()
    if ip is None or getattr(ip, "kernel", None) is None:
        return False
    return any(str(s).lstrip().startswith("# Parameters") for s in ip.user_ns.get("In", []))


def bar(
    total: int,
    initial: int = 0,
    unit: str = "it",
    desc: str = "",
    disable: bool = False,
    leave: bool = True,
):
    """A labelled bar: a :class:`StatusLine` in an executed notebook, else ``tqdm.auto``
    (``leave=False``: the live bar disappears when done; the status line always stays).
    Advance it with ``update(n)``; ``n`` is the count so far."""
    if papermill_run():
        return StatusLine(total, initial, unit, desc, disable)
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit=unit, desc=desc, disable=disable, leave=leave)
