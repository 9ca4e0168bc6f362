"""The gait-equation explorer of notebook 06."""

from __future__ import annotations

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from octolib.core import media
from octolib.core.explorer import Explorer
from octolib.core.plots import COLORS
from octolib.snake import budget, filming


def snake_explorer(
    grid,
    params,
    n_control_steps: int,
    gif_path,
    gait: tuple[str, float, float, float] = ("soft", 1.0, 4.6, 72.0),
) -> Explorer:
    """Gait equation explorer: one gait tau = A sin(w t + n phi) on either snake.

    Runs it (:func:`octolib.snake.budget.simulate_gait`), marks its V and P on the grid scatter
    ``grid`` (columns robot, speed_m_s, power_w, unstable), and shows a short top-view clip
    of its last second as a GIF written to ``gif_path``.
    """
    from IPython.display import Image

    state: dict = {}

    def draw(robot: str, amplitude: float, omega: float, phi_deg: float) -> plt.Figure:
        run = budget.simulate_gait(robot, amplitude, omega, phi_deg, n_control_steps, params)
        v, p = float(run["speed_m_s"][0]), float(run["power_w"][0])
        fig, ax = plt.subplots(figsize=(6.2, 4))
        for kind in ("rigid", "soft"):
            g = grid[(grid.robot == kind) & ~grid.unstable.astype(bool)]
            ax.scatter(
                g.speed_m_s,
                1e3 * g.power_w,
                s=6,
                alpha=0.25,
                color=COLORS[kind],
                label=f"{kind} grid",
            )
        ax.scatter(
            [v],
            [1e3 * p],
            s=160,
            marker="*",
            color=COLORS[robot],
            edgecolor="k",
            zorder=5,
            label=f"this {robot} gait",
        )
        ax.set_yscale("log")
        flag = " (unstable!)" if bool(run["unstable"][0]) else ""
        ax.set(
            xlabel="V, mean CoM speed (m/s)",
            ylabel="P, mean power (mW)",
            title=f"A={amplitude:.1f}, w={omega:.1f}, phi={phi_deg:.0f} deg: "
            f"V={v:.4f} m/s, P={1e3 * p:.4f} mW{flag}",
        )
        ax.legend(fontsize=8)
        q = run["qpos"]
        last = q[-min(len(q), 50) :: 4]  # the last second at 12.5 frames/s
        state["frames"] = np.array(filming.render_frames(robot, last, params, 320, 140))
        print(f"V = {v:.5f} m/s, P = {1e3 * p:.5f} mW")
        return fig

    def extras() -> list:
        media.write_gif(state["frames"], gif_path, fps=12)
        return [Image(filename=str(gif_path))]

    robot, a, w, phi = gait
    controls = {
        "robot": W.Dropdown(options=["soft", "rigid"], value=robot, description="robot"),
        "amplitude": W.FloatSlider(
            value=a, min=0.1, max=2.0, step=0.1, description="A", continuous_update=False
        ),
        "omega": W.FloatSlider(
            value=w, min=0.1, max=8.6, step=0.5, description="w (rad/s)", continuous_update=False
        ),
        "phi_deg": W.FloatSlider(
            value=phi, min=18, max=180, step=18, description="phi (deg)", continuous_update=False
        ),
    }
    return Explorer(controls, draw, extras)
