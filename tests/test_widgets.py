import matplotlib.pyplot as plt
import numpy as np

from octolib import widgets


def test_arm_explorer_redraws_when_a_slider_moves():
    calls = []

    def model(x):
        calls.append(("model", tuple(x)))
        return np.tile([0.0, 0.0, -40.0], 5) * np.repeat(np.arange(1, 6), 3) + x[0]

    def twin(x):
        calls.append(("twin", tuple(x)))
        return np.tile([0.0, 0.0, -40.0], 5) * np.repeat(np.arange(1, 6), 3)

    ex = widgets.arm_explorer(model, twin, (1.0, 2.5, 2.5))
    fig = ex.show()
    assert isinstance(fig, plt.Figure) and "1.00, 2.50, 2.50" in fig.axes[0].get_title()
    ex.controls["x2"].value = 1.5  # what a user's drag does: the observer redraws
    assert ("twin", (1.0, 1.5, 2.5)) in calls
    assert "1.00, 1.50, 2.50" in ex.figure.axes[0].get_title()
    assert ex.controls["x1"].min == 0.5 and ex.controls["x1"].max == 2.5
