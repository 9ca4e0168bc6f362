"""One figure style and one way to save figures: ``figures/NN_<name>.png``.

Importing this module changes no matplotlib setting: :func:`use_style` applies the style, and
each robot's plots module calls it when it is loaded, before it makes a figure."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.pyplot as plt

from octolib.core import paths

STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 10,
    "axes.titlesize": 11,
    "legend.frameon": False,
}
# colour per system, used by every notebook so soft/rigid and cables look the same everywhere
COLORS = {
    "soft": "#1b9e77",
    "rigid": "#d95f02",
    "paper": "#555555",
    "cable1": "#e41a1c",
    "cable2": "#377eb8",
    "cable3": "#4daf4a",
}

_NAME = re.compile(r"^\d\d_[a-z0-9_]+$")


def use_style() -> None:
    """Apply :data:`STYLE` to matplotlib's rcParams (figures made afterwards use it)."""
    plt.rcParams.update(STYLE)


def savefig(fig: plt.Figure, name: str) -> Path:
    """Save ``fig`` as ``figures/<name>.png``; ``name`` is ``NN_words`` (notebook number first)."""
    if not _NAME.match(name):
        raise ValueError(
            f"figure name {name!r} must look like '01_servo_pull' "
            "(two-digit notebook number, underscore, lower-case words)"
        )
    path = paths.figures_dir() / f"{name}.png"
    fig.savefig(path)
    return path
