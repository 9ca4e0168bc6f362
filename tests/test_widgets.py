import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np
import pytest

from octolib.arm import widgets as arm_widgets
from octolib.biped import widgets as biped_widgets
from octolib.core import explorer as core_explorer
from octolib.snake import widgets as snake_widgets


def test_arm_explorer_redraws_when_a_slider_moves():
    calls = []

    def model(x):
        calls.append(("model", tuple(x)))
        return np.tile([0.0, 0.0, -40.0], 5) * np.repeat(np.arange(1, 6), 3) + x[0]

    def twin(x):
        calls.append(("twin", tuple(x)))
        return np.tile([0.0, 0.0, -40.0], 5) * np.repeat(np.arange(1, 6), 3)

    ex = arm_widgets.arm_explorer(model, twin, (1.0, 2.5, 2.5))
    assert ex.show() is None  # a cell ending in show() shows no stray value
    fig = ex.figure
    assert isinstance(fig, plt.Figure) and "1.00, 2.50, 2.50" in fig.axes[0].get_title()
    ex.controls["x2"].value = 1.5  # what a user's drag does: the observer redraws
    assert ("twin", (1.0, 1.5, 2.5)) in calls
    assert "1.00, 1.50, 2.50" in ex.figure.axes[0].get_title()
    assert ex.controls["x1"].min == 0.5 and ex.controls["x1"].max == 2.5


@pytest.mark.slow  # over 20 s on 2 cores
def test_snake_explorer_marks_the_gait_and_writes_a_clip(tmp_path):
    import pandas as pd

    from octolib.snake import twin

    grid = pd.DataFrame(
        {
            "robot": ["soft", "rigid"],
            "speed_m_s": [0.01, 0.02],
            "power_w": [1e-5, 2e-5],
            "unstable": [False, False],
        }
    )
    ex = snake_widgets.snake_explorer(
        grid, twin.SnakeParams(), 60, tmp_path / "clip.gif", ("soft", 1.0, 4.6, 72.0)
    )
    ex.show()
    fig = ex.figure
    assert "A=1.0" in fig.axes[0].get_title() and "V=" in fig.axes[0].get_title()
    assert (tmp_path / "clip.gif").stat().st_size > 0
    ex.controls["robot"].value = "rigid"
    assert "rigid" in [t.get_text() for t in ex.figure.axes[0].get_legend().get_texts()][-1]


def test_walk_explorer_reports_speed_for_the_period(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    ex = biped_widgets.walk_explorer(cycles=1, period_s=0.5)
    ex.show()
    fig = ex.figure
    assert "T = 0.5 s on flat" in fig.axes[0].get_title() and "cm/s" in fig.axes[0].get_title()
    assert len(list(tmp_path.glob("biped_explorer-*.parquet"))) == 1


def _tiny_explorer(printed: list):
    def draw(a: float) -> plt.Figure:
        fig, ax = plt.subplots()
        ax.set_title(f"a = {a:.1f}")
        print(f"V = {a:.1f}")
        printed.append(a)
        return fig

    return core_explorer.Explorer(
        {"a": W.FloatSlider(value=1.0, min=0, max=2, description="a (mm)")},
        draw,
        extras=lambda: ["a GIF"],
    )


@pytest.fixture
def shown(monkeypatch):
    items = []
    monkeypatch.setattr(core_explorer, "display", lambda obj: items.append(obj))
    return items


def test_live_explorer_shows_one_box_and_no_static_copy(monkeypatch, shown, tmp_path):
    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path))
    monkeypatch.setattr(core_explorer, "headless", lambda: False)
    printed = []
    ex = _tiny_explorer(printed)
    ex.show(save_as="99_tiny")
    boxes = [i for i in shown if isinstance(i, W.VBox)]
    assert len(boxes) == 1 and ex.output in boxes[0].children
    # the figure and the extras went into the Output (display inside it), once each
    assert [type(i) for i in shown].count(plt.Figure) == 1 and shown.count("a GIF") == 1
    assert not plt.fignum_exists(ex.figure.number), "left open, the inline backend shows it twice"
    assert (tmp_path / "99_tiny.png").exists()
    slider = ex.controls["a"]
    assert slider.layout.width == core_explorer.CONTROL_WIDTH
    assert slider.style.description_width == core_explorer.DESCRIPTION_WIDTH
    slider.value = 1.5
    assert printed == [1.0, 1.5] and ex.figure.axes[0].get_title() == "a = 1.5"


def test_headless_explorer_shows_the_static_figure_only(monkeypatch, shown):
    monkeypatch.setattr(core_explorer, "headless", lambda: True)
    ex = _tiny_explorer([])
    assert ex.show() is None
    assert not any(isinstance(i, W.Widget) for i in shown)
    assert shown == [ex.figure, "a GIF"]


def test_headless_outside_a_kernel():
    assert core_explorer.headless()
