"""Notebook 06's sections as library calls: the bending modes (cached), the sensitivity study
(Morris, the region near the paper's ratio, Sobol), the headline bands and the record's
scatter. The studies' physics is tested elsewhere; here, that each section composes its
parts, caches what it should and reads back what they computed."""

from __future__ import annotations

from dataclasses import replace

import matplotlib
import numpy as np
import pandas as pd
import pytest

from octolib.core import profiles
from octolib.snake import analysis as sa
from octolib.snake import modes, paper_grid, plots, twin
from octolib.snake import sensitivity as ss

matplotlib.use("Agg")
P = twin.SnakeParams()


def test_modes_study_caches_the_table_and_runs_both_decays(monkeypatch):
    calls = []
    table = pd.DataFrame({"E_factor": [1.0], "discrete": [2.9]})
    monkeypatch.setattr(modes, "mode_table", lambda p, f: calls.append(f) or table)
    monkeypatch.setattr(modes, "free_decay", lambda p, fluid: {"fluid": fluid})
    first = modes.modes_study(P, (1.0, 2.0))
    again = modes.modes_study(P, (1.0, 2.0))
    assert calls == [(1.0, 2.0)]  # the second call reads data/
    pd.testing.assert_frame_equal(again.table, table)
    assert first.decay_dry == {"fluid": False} and first.decay_wet == {"fluid": True}
    modes.modes_study(P, (1.0,))  # other factors: computed anew
    assert calls == [(1.0, 2.0), (1.0,)]


def test_hinge_line_states_k_c_and_the_bend_under_full_torque():
    k = P.hinge_stiffness_nm_per_rad()
    line = modes.hinge_line(P)
    assert f"k = {k:.3g} N m/rad" in line
    assert f"bends {np.degrees(P.torque_scale_nm / k):.2f} deg" in line
    assert modes.hinge_line(P.with_(elastomer_modulus_pa=2 * P.elastomer_modulus_pa)) != line


def _crafted_runs(design, sizes, params, v_m_s, *a, **k):
    """A ratio set by the log modulus only: 10 x 2^(2 u) %, so 19.6 % lies inside its range."""
    out = design.copy()
    out["ratio_per_hinge_pct"] = 10.0 * 2 ** (2 * design["u_elastomer_modulus_pa"])
    out["ratio_per_segment_pct"] = out["ratio_per_hinge_pct"]
    out["v_used_m_s"] = v_m_s
    return out


def test_sensitivity_study_ranks_finds_the_region_and_runs_sobol_on_the_top(monkeypatch):
    monkeypatch.setattr(ss, "morris_runs", _crafted_runs)
    sizes = replace(profiles.get("quick").snake_morris, sobol_top=1, sobol_n=16)
    s = ss.study(sizes, P, 0.024, seed=0, target_pct=19.6)
    assert s.indices.unknown.iloc[0] == "elastomer_modulus_pa"
    assert s.top == ("elastomer_modulus_pa",)
    near = s.near_target.ratio_per_hinge_pct
    assert len(near) and ((near > 19.6 / 1.5) & (near < 19.6 * 1.5)).all()
    assert len(s.sobol_runs) == 16 * 3 and not s.sobol_indices.empty
    assert f"{sizes.r} trajectories x {len(ss.UNKNOWNS) + 1} points" in s.title(sizes)
    far = ss.study(sizes, P, 0.024, seed=0, target_pct=1000.0)  # out of the response's range
    assert far.near_target.empty


def _grid() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for robot, scale in (("soft", 1.0), ("rigid", 2.0)):
        for omega in (1.0, 1.5):
            for phi in (30.0, 60.0):
                for amp in (0.2, 0.5, 1.0):
                    v = 0.03 * amp * omega / 1.5 * (1 + 0.1 * rng.random())
                    rows.append({"robot": robot, "omega": omega, "phi_deg": phi, "amplitude": amp,
                                 "speed_m_s": v, "power_w": scale * 1e-5 * amp**2,
                                 "power_seg_w": scale * 0.8e-5 * amp**2, "unstable": False})  # fmt: skip
    return pd.DataFrame(rows)


def test_headline_bands_are_both_readings_of_headline_band():
    grid, speeds = _grid(), np.array([0.015, 0.02])
    hinge, segment, table = sa.headline_bands(grid, speeds, n_boot=20, seed=1)
    np.testing.assert_array_equal(
        hinge["iso_boot"], sa.headline_band(grid, speeds, 20, 1, "power_w")["iso_boot"]
    )
    np.testing.assert_array_equal(
        segment["contour_point"],
        sa.headline_band(grid, speeds, 20, 1, "power_seg_w")["contour_point"],
    )
    assert table.reading.tolist() == ["per hinge"] * 2 + ["per segment"] * 2
    assert table.median_pct.notna().all()


@pytest.mark.parametrize("current", [True, False])
def test_record_contours_and_scatter_say_whose_twin_it_is(current):
    grid = _grid()
    rec = paper_grid.Record(table=grid, meta={}, current=current)
    c = rec.contours()
    np.testing.assert_array_equal(c["soft"][1], sa.grid_contour(grid[grid.robot == "soft"])[1])
    title = plots.record_scatter(rec, 0.024).axes[0].get_title()
    assert ("FORMER twin" in title) is not current


@pytest.mark.parametrize("workers, chunk", [(1, 18), (2, 9), (4, 5), (64, 1)])
def test_morris_points_split_their_gaits_over_every_worker(monkeypatch, workers, chunk):
    """A design point's 18 gaits go out in as many chunks as there are workers (one chunk per
    point left one of two cores idle for most of notebook 06's Morris and Sobol stages)."""
    from octolib.snake import grid as snake_grid

    sizes = profiles.get("standard").snake_morris
    seen = []

    def fake_grid(name, kind, p, gaits, steps, chunk_gaits, executor, **kw):
        seen.append(chunk_gaits)
        return gaits.assign(speed_m_s=0.03, power_w=1e-5, unstable=False)

    class Workers:
        def __init__(self, n):
            self.workers = n

    monkeypatch.setattr(snake_grid, "grid", fake_grid)
    monkeypatch.setattr(ss, "point_ratio", lambda res, v: {"ratio_per_hinge_pct": 50.0})
    design = ss.morris_design(sizes.r, 0).head(1)
    ss.morris_runs(design, sizes, executor=Workers(workers), progress=False)
    assert len(ss.sensitivity_gaits(sizes)) == 18 and seen == [chunk, chunk]
