"""Progress bars that read well where they are seen, and where they are saved.

:func:`bar` gives a ``tqdm.auto`` bar in a terminal or a live notebook. In a notebook that
papermill executes nobody watches, and a widget bar would be saved as its first state
(``0%| 0/7``); there it gives a :class:`StatusLine` instead, which prints one line when the
work starts and one when it ends, both saved as plain text in the executed notebook.
Sweeps, the MLP's epochs and the DQN's training steps all go through it.
"""

from __future__ import annotations

import sys
import time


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
        self.closed = False
        cached = f", {initial} saved before" if initial else ""
        self._print(f"{desc}: {total} {unit}s{cached}, running")

    def _print(self, text: str) -> None:
        if not self.disable:
            print(text, file=self.file, flush=True)

    def update(self, n: int = 1) -> None:
        self.n += n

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
