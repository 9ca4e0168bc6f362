import matplotlib.pyplot as plt
import numpy as np

from octolib.arm import widgets as arm_widgets
from octolib.biped import widgets as biped_widgets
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
    fig = ex.show()
    assert isinstance(fig, plt.Figure) and "1.00, 2.50, 2.50" in fig.axes[0].get_title()
    ex.controls["x2"].value = 1.5  # what a user's drag does: the observer redraws
    assert ("twin", (1.0, 1.5, 2.5)) in calls
    assert "1.00, 1.50, 2.50" in ex.figure.axes[0].get_title()
    assert ex.controls["x1"].min == 0.5 and ex.controls["x1"].max == 2.5


def test_snake_explorer_marks_the_gait_and_writes_a_clip(tmp_path):
    import pandas as pd

    from octolib.snake import twin as snake

    grid = pd.DataFrame({"robot": ["soft", "rigid"], "speed_m_s": [0.01, 0.02],
                         "power_w": [1e-5, 2e-5], "unstable": [False, False]})
    ex = snake_widgets.snake_explorer(grid, snake.SnakeParams(), 60, tmp_path / "clip.gif",
                                ("soft", 1.0, 4.6, 72.0))
    fig = ex.show()
    assert "A=1.0" in fig.axes[0].get_title() and "V=" in fig.axes[0].get_title()
    assert (tmp_path / "clip.gif").stat().st_size > 0
    ex.controls["robot"].value = "rigid"
    assert "rigid" in [t.get_text() for t in ex.figure.axes[0].get_legend().get_texts()][-1]


def test_walk_explorer_reports_speed_for_the_period(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    ex = biped_widgets.walk_explorer(cycles=1, period_s=0.5)
    fig = ex.show()
    assert "T = 0.5 s on flat" in fig.axes[0].get_title() and "cm/s" in fig.axes[0].get_title()
    assert len(list(tmp_path.glob("biped_explorer-*.parquet"))) == 1
