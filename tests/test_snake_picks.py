"""Notebook 06's gait picks (octolib.snake.picks) on a small crafted grid and one short run."""

import numpy as np
import pandas as pd
import pytest

from octolib.snake import analysis, picks, twin

P = twin.SnakeParams()


def _grid():
    rows = []
    for robot, gain in (("soft", 0.02), ("rigid", 0.03)):
        for w in (1.1, 1.6):
            for ph in (36.0, 54.0):
                for a in (0.2, 0.6, 1.0):
                    v = gain * a * w / 1.6
                    rows.append({"robot": robot, "omega": w, "phi_deg": ph, "amplitude": a,
                                 "speed_m_s": v, "power_w": 1e-5 * a**2 * (1 + ph / 100),
                                 "unstable": False})  # fmt: skip
    return pd.DataFrame(rows)


def test_picks_are_iso_speed_where_a_line_reaches_the_speed_else_the_cheapest_near():
    g = _grid()
    soft = picks.pick_gait(g, "soft", 0.012)
    iso = analysis.iso_speed_power(g[g.robot == "soft"], 0.012)
    assert soft["how"] == "iso-speed" and soft["amplitude"] == pytest.approx(iso["amplitude"])
    assert (soft["omega"], soft["phi_deg"]) == (iso["omega"], iso["phi_deg"])
    # 0.05 m/s is beyond every soft line (fastest 0.02): the cheapest gait in the widened band
    far = picks.pick_gait(g, "soft", 0.05)
    near = analysis.cheapest_near(g[g.robot == "soft"], 0.05, 0.003)
    assert far["how"] == "cheapest near" and np.isnan(
        analysis.iso_speed_power(g[g.robot == "soft"], 0.05)["power_w"]
    )
    assert [far[c] for c in picks.GAIT_KEYS] == [float(near[c]) for c in picks.GAIT_KEYS]
    with pytest.raises(ValueError, match="'eel'"):
        picks.pick_gait(g, "eel", 0.01)


def test_selected_runs_carry_their_pick_and_measured_columns():
    g = _grid()
    chosen = picks.headline_picks(g, 0.012)
    runs = picks.simulate_picks(chosen, 20, P)
    table = picks.selected_table(chosen, runs)
    assert list(table.columns) == list(picks.SELECTED_COLUMNS) and list(table.index) == [
        "soft",
        "rigid",
    ]
    for k in ("soft", "rigid"):
        assert table.loc[k, "power_w"] == pytest.approx(float(runs[k]["power_w"][0]))
        assert table.loc[k, "amplitude"] == pytest.approx(chosen[k]["amplitude"])
        assert table.loc[k, "speed_m_s"] > 0
    cvs = picks.speed_cvs(runs)
    assert set(cvs) == {"soft", "rigid"} and all(np.isfinite(list(cvs.values())))
    shares = picks.stop_shares(g, runs["soft"], 0.012, (0.008, 0.05), 20, P)
    assert list(shares) == ["0.012 m/s", "0.008 m/s"]  # 0.05 m/s: no soft line reaches it
    assert 0 <= shares["0.012 m/s"]["time_at_stops"] <= 1


def test_ablation_powers_read_each_family_at_the_speed_or_their_common_one():
    line = lambda top, scale: (np.linspace(0.0, top, 5), scale * np.linspace(0.0, top, 5) ** 2)  # noqa: E731
    contours = {("range_deg", 18.0): line(0.05, 2.0), ("range_deg", 36.0): line(0.05, 1.0),
                ("torque_limit", 0.5): line(0.01, 4.0), ("torque_limit", 1.0): line(0.05, 1.5),
                ("torque_limit", 12.0): line(0.05, 1.0)}  # fmt: skip
    gaits = pd.DataFrame({"amplitude": [0.2, 0.6, 1.0, 1.4]})
    ab = analysis.ablation_powers(contours, gaits, (0.5, 1.0, 12.0), 0.024)
    assert ab.v_range_m_s == ab.v_torque_m_s == 0.024
    assert ab.p_range_w[18.0] == pytest.approx(2 * ab.p_range_w[36.0])
    assert set(ab.p_torque_w) == {1.0, 12.0}
    assert ab.v_low_m_s == pytest.approx(0.005)  # the 0.5 limit reaches 0.01 m/s only
    assert ab.binding_pct == {0.5: 75.0, 1.0: 25.0, 12.0: 0.0}
    t = ab.table()
    assert t.loc["range 18 deg", "contour P (mW)"] == pytest.approx(1e3 * 2 * 0.024**2, rel=0.05)
    assert t.loc["limit 0.5", "gaits clipped (%)"] == 75.0
