"""The interactive explorer: ipywidgets controls over a matplotlib figure.

Each explorer is a row of ipywidgets controls over a matplotlib figure that is redrawn when a
control changes. :meth:`Explorer.show` displays, in a notebook with a front end, the controls
over one ``ipywidgets.Output`` that holds the figure, what the drawing prints (V, P, ...)
and any extras (a GIF); moving a control redraws them there. Under papermill (no front end
to move a slider) it displays only the static figure and extras, which the executed notebook
keeps. It returns nothing, so a cell ending in ``explorer.show(...)`` shows no stray value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import ipywidgets as W
import matplotlib.pyplot as plt
from IPython.display import display

from octolib.core.progress import papermill_run

CONTROL_WIDTH = "400px"  # wide enough to read a slider's position
DESCRIPTION_WIDTH = "90px"  # room for a label with units, "w (rad/s)"


def headless() -> bool:
    """True where no front end can move a control: outside an IPython kernel, or in a run
    papermill executes (its injected ``# Parameters`` cell is in the input history)."""
    from IPython import get_ipython

    ip = get_ipython()
    return ip is None or getattr(ip, "kernel", None) is None or papermill_run()


def readable(widget: W.Widget) -> W.Widget:
    """Give a control a readable width and room for its description (unless set already)."""
    if not widget.layout.width:
        widget.layout.width = CONTROL_WIDTH
    if hasattr(widget, "style") and hasattr(widget.style, "description_width"):
        widget.style.description_width = widget.style.description_width or DESCRIPTION_WIDTH
    return widget


@dataclass
class Explorer:
    """Controls (name -> widget) and ``draw(**values) -> Figure``, wired together."""

    controls: dict[str, W.ValueWidget]
    draw: Callable[..., plt.Figure]
    extras: Callable[[], list] | None = None  # more to display after each figure (a GIF, ...)
    output: W.Output = field(default_factory=W.Output)
    figure: plt.Figure | None = None
    live: bool = False

    def values(self) -> dict:
        return {k: w.value for k, w in self.controls.items()}

    def _draw_and_display(self) -> None:
        if self.figure is not None:
            plt.close(self.figure)
        self.figure = self.draw(**self.values())
        plt.close(self.figure)  # displayed once, below; the inline backend must not repeat it
        display(self.figure)
        for item in self.extras() if self.extras else []:
            display(item)

    def redraw(self, *_: object) -> plt.Figure:
        """Draw for the current values; in a live explorer, into its Output."""
        if self.live:
            with self.output:
                self.output.clear_output(wait=True)
                self._draw_and_display()
        else:
            self._draw_and_display()
        assert self.figure is not None  # drawn just above
        return self.figure

    def show(self, save_as: str | None = None) -> None:
        """Display the explorer (live controls, or the static figure under papermill) and
        save the figure for the initial values as ``figures/<save_as>.png``."""
        from octolib.core.plots import savefig

        self.live = not headless()
        for w in self.controls.values():
            readable(w)
            w.observe(self.redraw, names="value")
        if self.live:
            row = W.HBox(list(self.controls.values()), layout=W.Layout(flex_flow="row wrap"))
            display(W.VBox([row, self.output]))
        figure = self.redraw()
        if save_as is not None:
            savefig(figure, save_as)
