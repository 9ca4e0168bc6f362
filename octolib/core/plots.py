"""One figure style and one way to save figures: ``figures/NN_<name>.png``.

Importing this module changes no matplotlib setting: :func:`use_style` applies the style, and
each robot's plots module calls it when it is loaded, before it makes a figure."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt

from octolib.core import paths

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType  # the rcParams names, as a Literal

STYLE: dict[RcKeyType, Any] = {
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


def figure_texts(fig: plt.Figure) -> dict[str, list[str]]:
    """The words a reader sees on ``fig``: its titles (suptitle, axes titles), axis labels
    (colour bars included), legend entries and free texts, each list without blanks."""
    titles = [fig.get_suptitle()] if fig.get_suptitle() else []
    labels, legends = [], []
    for ax in fig.axes:
        titles += [ax.get_title(loc) for loc in ("left", "center", "right")]
        labels += [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "get_zlabel"):
            labels.append(ax.get_zlabel())
        legend = ax.get_legend()
        if legend is not None:
            legends += [t.get_text() for t in legend.get_texts()]
            if legend.get_title() is not None:
                legends.append(legend.get_title().get_text())
    for legend in getattr(fig, "legends", []):
        legends += [t.get_text() for t in legend.get_texts()]
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    texts += [t.get_text() for t in fig.texts if t is not getattr(fig, "_suptitle", None)]

    def keep(items):
        return [t.strip() for t in items if t and t.strip()]

    return {
        "titles": keep(titles),
        "labels": keep(labels),
        "legends": keep(legends),
        "texts": keep(texts),
    }


def caption(fig: plt.Figure) -> str:
    """A figure's caption from its own titles: the suptitle, else the panels' titles."""
    titles = figure_texts(fig)["titles"]
    return titles[0] if getattr(fig, "_suptitle", None) else "; ".join(dict.fromkeys(titles))


def written_caption(name: str) -> str | None:
    """The caption written for figure ``name`` in its robot's plots module (``CAPTIONS``,
    keyed by figure name), or None where none is written."""
    import importlib

    from octolib.core import robots

    for robot in robots.discover().values():
        try:
            module = importlib.import_module(f"{robot.package}.plots")
        except ModuleNotFoundError:
            continue
        found = getattr(module, "CAPTIONS", {}).get(name)
        if found:
            return found
    return None


def savefig(fig: plt.Figure, name: str, caption_text: str | None = None) -> Path:
    """Save ``fig`` as ``figures/<name>.png``; ``name`` is ``NN_words`` (notebook number first).

    The PNG carries its caption (``caption_text``, else the one written for it in its plots
    module, :func:`written_caption`, else :func:`caption`) as ``Description``
    and the figure's words (:func:`figure_texts`, JSON) as ``Texts``: the report site
    captions figures with the first, ``tests/test_figure_labels.py`` reads the second."""
    if not _NAME.match(name):
        raise ValueError(
            f"figure name {name!r} must look like '01_servo_pull' "
            "(two-digit notebook number, underscore, lower-case words)"
        )
    path = paths.figures_dir() / f"{name}.png"
    metadata = {
        "Title": name,
        "Description": caption_text or written_caption(name) or caption(fig),
        "Texts": json.dumps(figure_texts(fig), ensure_ascii=False),
    }
    fig.savefig(path, metadata=metadata)
    return path


def png_metadata(path: Path) -> dict[str, str]:
    """The text chunks of a PNG written by :func:`savefig` (empty for one written before)."""
    from PIL import Image

    with Image.open(path) as im:
        return {k: v for k, v in (getattr(im, "text", None) or {}).items() if isinstance(v, str)}
