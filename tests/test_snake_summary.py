"""octolib.snake.summary: notebook 06's tables and closing lines from crafted results."""

import numpy as np
import pandas as pd
import pytest

from octolib.snake import summary, twin


def test_models_table_reads_the_compiled_twins():
    t = summary.models_table(twin.SnakeParams())
    assert list(t.index) == ["soft", "rigid"]
    assert t.loc["soft", "mass_g"] == pytest.approx(t.loc["rigid", "mass_g"], rel=1e-6)
    assert t.loc["soft", "actuators"] == 60 and t.loc["rigid", "actuators"] == 5
    assert t.loc["rigid", "passive hinges"] == 0 and t.loc["soft", "passive hinges"] > 0
    assert t.loc["soft", "active range_deg"] == pytest.approx(3.0)


def test_contour_table_ratio_and_nan_beyond_a_contour():
    v = np.linspace(0.0, 0.03, 7)
    contours = {"soft": (v, 1e-3 * v), "rigid": (v, 4e-3 * v)}
    t = summary.contour_table(contours)
    at = t.set_index("V_m_s")
    assert at.loc[0.024, "P_soft / P_rigid_%"] == pytest.approx(25.0)
    assert at.loc[0.024, "P_soft_mW"] == pytest.approx(1e3 * 1e-3 * 0.024)
    assert np.isnan(at.loc[0.04, "P_soft_mW"])  # beyond the contour's fastest gait


def test_closing_lines_carry_each_result():
    head = pd.DataFrame({"reading": ["per hinge"], "method": ["iso-speed"], "ratio_pct": [50.8]})
    tow = pd.DataFrame({"along_vs_box": [1.0, 1.03], "across_vs_box": [1.0, 0.99]},
                       index=["box", "soft"])  # fmt: skip
    band = pd.DataFrame({"reading": ["per hinge"], "method": ["contour"], "median_pct": [59.1],
                         "lo_pct": [41.5], "hi_pct": [116.0]})  # fmt: skip
    modes = pd.DataFrame({"E_factor": [0.5, 1.0], "body_dry": [2.0, 2.89]})
    morris = pd.DataFrame({"display": ["rigid hinge scale"], "mu_star": [1.234]})
    budget = pd.DataFrame({"fluid_%": [60.0], "damping_active_%": [10.0], "damping_passive_%": [20.0],
                           "limits_%": [5.0], "elastic_%": [3.0], "kinetic_%": [2.0], "closure_%": [0.12]},
                          index=["soft"])  # fmt: skip
    lines = summary.closing_lines(head, np.array([1.0, 3.0]), np.array([2.0, 2.0]), tow, band,
                                  np.array([0.02, 0.028]), modes, {"omega_n": 2.8},
                                  {"omega_d": 2.5, "zeta": 0.3}, {"near": 1.0}, morris, budget)  # fmt: skip
    text = "\n".join(lines)
    assert "per hinge, iso-speed: 50.8 % (paper 19.60 %)" in text
    assert "soft contour below rigid at 50 % of the common speeds" in text
    assert "(translation): 3.00 %" in text
    assert "median 59.1 %, 90 % interval 41.5-116.0 %" in text
    assert "beam 2.89 rad/s" in text and "rigid hinge scale 1.23" in text
    assert "stored 5 %; budget closes to 0.12 %" in text
