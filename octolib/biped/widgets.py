"""The walking-period explorer of notebook 05."""

from __future__ import annotations

import ipywidgets as W
import matplotlib.pyplot as plt

from octolib.biped import walk_metrics, walking
from octolib.core.explorer import Explorer
from octolib.core.plots import COLORS


def walk_explorer(
    cycles: int, floor: str = "flat", period_s: float = 0.5, seed: int = 0
) -> Explorer:
    """Walking period -> the biped twin's straight walk: CoM track and mean speed."""

    def draw(period_s: float, floor: str) -> plt.Figure:
        cfg = walking.WalkConfig(floor=floor, period_s=round(period_s, 2), cycles=cycles, seed=seed)
        run = walking.cached_run("biped_explorer", cfg)
        m = walk_metrics.metrics(run.frame, run.cycle_s, run.stable)
        f = run.frame
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.2))
        a.plot(f.t_s, (f.x_m - f.x_m.iloc[0]) * 100, color=COLORS["soft"])
        a.set(
            xlabel="t (s)",
            ylabel="forward CoM displacement (cm)",
            title=f"T = {period_s:.1f} s on {floor}: {m.mean_speed_cm_s:.2f} cm/s",
        )
        b.plot(f.x_m * 100, f.y_m * 100, color=COLORS["soft"])
        b.set(xlabel="x (cm)", ylabel="y (cm)", title="seen from above")
        b.set_aspect("equal", adjustable="datalim")
        fig.tight_layout()
        return fig

    controls = {
        "period_s": W.FloatSlider(
            value=period_s, min=0.3, max=1.0, step=0.1, description="T (s)", continuous_update=False
        ),
        "floor": W.Dropdown(options=["flat", "sand"], value=floor, description="floor"),
    }
    return Explorer(controls, draw)
