"""Interactive explorers for JupyterLab, one per notebook that has one.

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
import numpy as np
from IPython.display import display

from octolib import servo
from octolib.plots import COLORS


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


def _pulse_slider(i: int, value: float) -> W.FloatSlider:
    return W.FloatSlider(value=value, min=servo.PULSE_MIN_MS, max=servo.PULSE_MAX_MS,
                         step=0.05, description=f"x{i} (ms)", continuous_update=False,
                         readout_format=".2f")


def arm_explorer(predict_model: Callable[[np.ndarray], np.ndarray],
                 settle_twin: Callable[[np.ndarray], np.ndarray],
                 pulses_ms: tuple[float, float, float] = (1.0, 2.5, 2.5)) -> Explorer:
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
        ax.set(xlim=(-80, 80), ylim=(-80, 80), zlim=(-210, 0), xlabel="x (mm)", ylabel="y (mm)",
               zlabel="z (mm)", title=f"x = {x1:.2f}, {x2:.2f}, {x3:.2f} ms; "
                                      f"model vs twin {err:.2f} mm")
        ax.legend(loc="upper left")
        return fig

    controls = {f"x{i + 1}": _pulse_slider(i + 1, v) for i, v in enumerate(pulses_ms)}
    return Explorer(controls, draw)


def snake_explorer(grid, params, n_control_steps: int, gif_path,
                   gait: tuple[str, float, float, float] = ("soft", 1.0, 4.6, 72.0)) -> Explorer:
    """Gait equation explorer: one gait tau = A sin(w t + n phi) on either snake.

    Runs it (:func:`octolib.snake.simulate_gait`), marks its V and P on the grid scatter
    ``grid`` (columns robot, speed_m_s, power_w, unstable), and shows a short top-view clip
    of its last second as a GIF written to ``gif_path``.
    """
    from IPython.display import Image

    from octolib import filming, snake, snake_analysis

    state: dict = {}

    def draw(robot: str, amplitude: float, omega: float, phi_deg: float) -> plt.Figure:
        run = snake.simulate_gait(robot, amplitude, omega, phi_deg, n_control_steps, params)
        v, p = float(run["speed_m_s"][0]), float(run["power_w"][0])
        fig, ax = plt.subplots(figsize=(6.2, 4))
        for kind in ("rigid", "soft"):
            g = grid[(grid.robot == kind) & ~grid.unstable.astype(bool)]
            ax.scatter(g.speed_m_s, 1e3 * g.power_w, s=6, alpha=0.25, color=COLORS[kind],
                       label=f"{kind} grid")
        ax.scatter([v], [1e3 * p], s=160, marker="*", color=COLORS[robot], edgecolor="k",
                   zorder=5, label=f"this {robot} gait")
        ax.set_yscale("log")
        flag = " (unstable!)" if bool(run["unstable"][0]) else ""
        ax.set(xlabel="V, mean CoM speed (m/s)", ylabel="P, mean power (mW)",
               title=f"A={amplitude:.1f}, w={omega:.1f}, phi={phi_deg:.0f} deg: "
                     f"V={v:.4f} m/s, P={1e3 * p:.4f} mW{flag}")
        ax.legend(fontsize=8)
        q = run["qpos"]
        last = q[-min(len(q), 50)::4]  # the last second at 12.5 frames/s
        state["frames"] = np.array(snake_analysis.render_frames(robot, last, params, 320, 140))
        print(f"V = {v:.5f} m/s, P = {1e3 * p:.5f} mW")
        return fig

    def extras() -> list:
        filming.write_gif(state["frames"], gif_path, fps=12)
        return [Image(filename=str(gif_path))]

    robot, a, w, phi = gait
    controls = {
        "robot": W.Dropdown(options=["soft", "rigid"], value=robot, description="robot"),
        "amplitude": W.FloatSlider(value=a, min=0.1, max=2.0, step=0.1, description="A",
                                   continuous_update=False),
        "omega": W.FloatSlider(value=w, min=0.1, max=8.6, step=0.5, description="w (rad/s)",
                               continuous_update=False),
        "phi_deg": W.FloatSlider(value=phi, min=18, max=180, step=18, description="phi (deg)",
                                 continuous_update=False),
    }
    return Explorer(controls, draw, extras)


def walk_explorer(cycles: int, floor: str = "flat", period_s: float = 0.5,
                  seed: int = 0) -> Explorer:
    """Walking period -> the biped twin's straight walk: CoM track and mean speed."""
    from octolib import walking

    def draw(period_s: float, floor: str) -> plt.Figure:
        cfg = walking.WalkConfig(floor=floor, period_s=round(period_s, 2), cycles=cycles,
                                 seed=seed)
        run = walking.cached_run("biped_explorer", cfg)
        m = walking.metrics(run.frame, run.cycle_s, run.stable)
        f = run.frame
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.2))
        a.plot(f.t_s, (f.x_m - f.x_m.iloc[0]) * 100, color=COLORS["soft"])
        a.set(xlabel="t (s)", ylabel="forward CoM displacement (cm)",
              title=f"T = {period_s:.1f} s on {floor}: {m.mean_speed_cm_s:.2f} cm/s")
        b.plot(f.x_m * 100, f.y_m * 100, color=COLORS["soft"])
        b.set(xlabel="x (cm)", ylabel="y (cm)", title="seen from above")
        b.set_aspect("equal", adjustable="datalim")
        fig.tight_layout()
        return fig

    controls = {
        "period_s": W.FloatSlider(value=period_s, min=0.3, max=1.0, step=0.1,
                                  description="T (s)", continuous_update=False),
        "floor": W.Dropdown(options=["flat", "sand"], value=floor, description="floor"),
    }
    return Explorer(controls, draw)
