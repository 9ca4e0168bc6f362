"""Servo pulses -> arm shape: the explorer of notebook 02."""

from __future__ import annotations

from typing import Callable

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from octolib.arm import servo
from octolib.core.explorer import Explorer
from octolib.core.plots import COLORS


def _pulse_slider(i: int, value: float) -> W.FloatSlider:
    return W.FloatSlider(
        value=value,
        min=servo.PULSE_MIN_MS,
        max=servo.PULSE_MAX_MS,
        step=0.05,
        description=f"x{i} (ms)",
        continuous_update=False,
        readout_format=".2f",
    )


def arm_explorer(
    predict_model: Callable[[np.ndarray], np.ndarray],
    settle_twin: Callable[[np.ndarray], np.ndarray],
    pulses_ms: tuple[float, float, float] = (1.0, 2.5, 2.5),
) -> Explorer:
    """Servo pulses -> arm shape in 3-D: the learned model's five markers beside the twin's.

    ``predict_model`` and ``settle_twin`` map pulses ``(3,)`` ms to markers ``(15,)`` mm.
    """

    def draw(x1: float, x2: float, x3: float) -> plt.Figure:
        x = np.array([x1, x2, x3])
        model = np.vstack([[0, 0, 0], np.asarray(predict_model(x)).reshape(5, 3)])
        twin = np.vstack([[0, 0, 0], np.asarray(settle_twin(x)).reshape(5, 3)])
        err = np.linalg.norm(model[1:] - twin[1:], axis=1).mean()
        fig = plt.figure(figsize=(5.5, 5))
        ax = fig.add_subplot(projection="3d")
        ax.plot(*twin.T, "o-", color=COLORS["paper"], lw=3, label="twin (settled)")
        ax.plot(*model.T, "o--", color=COLORS["cable1"], lw=1.5, label="learned model")
        ax.set(
            xlim=(-80, 80),
            ylim=(-80, 80),
            zlim=(-210, 0),
            xlabel="x (mm)",
            ylabel="y (mm)",
            zlabel="z (mm)",
            title=f"x = {x1:.2f}, {x2:.2f}, {x3:.2f} ms; model vs twin {err:.2f} mm",
        )
        ax.legend(loc="upper left")
        return fig

    controls = {f"x{i + 1}": _pulse_slider(i + 1, v) for i, v in enumerate(pulses_ms)}
    return Explorer(controls, draw)
