"""Figures speak the reader's words: every title, axis label, legend entry and text of a saved
figure uses the plots modules' display names, never a field name (``cable_stiffness_n_m``,
``rigid_hinge_scale``). Checked on each figure the quick workbook saves (its PNG carries its
words, :func:`octolib.core.plots.savefig`), and on notebook 01's figures drawn here."""

from __future__ import annotations

import importlib
import json
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from octolib.arm import plots as arm_plots  # noqa: E402
from octolib.core import paths, plots  # noqa: E402

PLOTS_MODULES = [
    "octolib.core.plots",
    "octolib.arm.plots",
    "octolib.biped.plots",
    "octolib.snake.plots",
]
_MATH = re.compile(r"\$[^$]*\$")
_FIELD = re.compile(r"(?<![\w\\])[a-z][a-z0-9]*(?:_[a-z0-9]+)+(?![\w(])")


def display_names() -> dict[str, str]:
    """Field name -> display name, over every plots module that defines DISPLAY_NAMES."""
    names = {}
    for mod in PLOTS_MODULES:
        names.update(getattr(importlib.import_module(mod), "DISPLAY_NAMES", {}))
    return names


def field_names_in(texts: dict[str, list[str]]) -> list[str]:
    """The words of a figure that are field names: snake_case identifiers outside maths, and
    any key of a plots module's DISPLAY_NAMES."""
    keys = set(display_names())
    bad = []
    for kind, items in texts.items():
        for text in items:
            plain = _MATH.sub("", text)
            hits = set(_FIELD.findall(plain)) | {k for k in keys if k in plain}
            if hits:
                bad.append(f"{kind}: {text!r} ({', '.join(sorted(hits))})")
    return bad


def test_field_names_are_found_outside_maths():
    assert field_names_in({"labels": ["cable_stiffness_n_m (N/m)"]})
    assert field_names_in({"titles": ["rigid_hinge_scale = 0.0833333"]})
    assert not field_names_in(
        {"labels": ["cable stiffness (N/m)", "$x_1$ (ms)", "P_soft / P_rigid"]}
    )


# figures known to show field names, expected to fail until they are fixed (none now)
KNOWN: dict[str, str] = {}
COMMITTED = sorted(p.stem for p in (paths.ROOT / "figures").glob("[0-9][0-9]_*.png"))


@pytest.mark.workbook
@pytest.mark.parametrize(
    "stem",
    [
        pytest.param(s, marks=pytest.mark.xfail(reason=KNOWN[s], strict=False)) if s in KNOWN else s
        for s in COMMITTED
    ],
)
def test_every_quick_figure_uses_display_names(quick_workbook, stem):
    png = quick_workbook["figures"] / f"{stem}.png"
    if not png.exists():
        pytest.skip(f"{stem} is not saved at profile quick")
    meta = plots.png_metadata(png)
    assert "Texts" in meta, f"{stem}.png was not saved through octolib.core.plots.savefig"
    assert field_names_in(json.loads(meta["Texts"])) == []


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_servo_pull_legend_clears_the_title_and_uses_display_names():
    x = np.linspace(0.5, 2.5, 50)
    fig = arm_plots.servo_pull(x, 32 * (2.5 - x) / 2, 90 * x - 45)
    fig.canvas.draw()
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    assert not _overlap(legend, ax.title.get_window_extent(renderer))
    assert not _overlap(legend, ax.get_window_extent(renderer))  # below the axes, clear of data
    assert field_names_in(plots.figure_texts(fig)) == []
    plt.close(fig)


def test_air_and_water_traces_span_the_same_time_axis():
    t_air, t_water = np.linspace(0, 0.6, 61), np.linspace(0, 0.5, 51)
    traces = {
        "air": np.column_stack([t_air, np.zeros((61, 2)), np.tanh(8 * t_air)]),
        "water": np.column_stack([t_water, np.zeros((51, 2)), np.tanh(6 * t_water)]),
    }
    media = pd.DataFrame(
        {"medium": ["air", "water"], "pull_mm": [32.0, 32.0], "tip_bend_deg": [26.7, 27.6]}
    )
    fig = arm_plots.air_water(traces, media, 0.5)
    a1 = fig.axes[0]
    assert a1.get_xlim() == (0.0, 0.6)
    water = [ln for ln in a1.get_lines() if ln.get_linestyle() == ":"]
    assert len(water) == 1 and water[0].get_xdata()[-1] == 0.6  # carried to the common end
    assert field_names_in(plots.figure_texts(fig)) == []
    plt.close(fig)
