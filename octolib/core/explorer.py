"""The interactive explorer: ipywidgets controls over a matplotlib figure.

Each explorer is a row of ipywidgets controls over a matplotlib figure that is redrawn when a
control changes. :meth:`Explorer.show` displays the controls and the figure for the current
values; under papermill (no front end to move a slider) the cell still runs and leaves that
static figure in the executed notebook.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import ipywidgets as W
import matplotlib.pyplot as plt
from IPython.display import display



@dataclass
class Explorer:
    """Controls (name -> widget) and ``draw(**values) -> Figure``, wired together."""

    controls: dict[str, W.ValueWidget]
    draw: Callable[..., plt.Figure]
    extras: Callable[[], list] | None = None  # more to display after each figure (a GIF, ...)
    output: W.Output = field(default_factory=W.Output)
    figure: plt.Figure | None = None

    def values(self) -> dict:
        return {k: w.value for k, w in self.controls.items()}

    def redraw(self, *_: object) -> plt.Figure:
        if self.figure is not None:
            plt.close(self.figure)
        self.figure = self.draw(**self.values())
        with self.output:
            self.output.clear_output(wait=True)
            display(self.figure)
            for item in (self.extras() if self.extras else []):
                display(item)
        return self.figure

    def show(self) -> plt.Figure:
        """Display controls and figure; returns the figure (for saving)."""
        for w in self.controls.values():
            w.observe(self.redraw, names="value")
        display(W.VBox([W.HBox(list(self.controls.values())), self.output]))
        fig = self.redraw()
        display(fig)  # the static copy papermill keeps (a widget view needs a front end)
        for item in (self.extras() if self.extras else []):
            display(item)
        return fig
