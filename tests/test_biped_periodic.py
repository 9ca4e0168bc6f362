"""The steady-state test on a walk's per-cycle advance (octolib.biped.walk_metrics.steady_state) and
the measurement that starts at its periodic regime."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.biped import walk_metrics


def _frame(advances_cm, cycle_s=1.0, hz=50):
    """A CoM that advances ``advances_cm[k]`` in cycle k, linearly within each cycle."""
    t = np.arange(0, len(advances_cm) * cycle_s + 1e-9, 1 / hz)
    edges = np.r_[0, np.cumsum(advances_cm)] / 100
    x = np.interp(t, np.arange(len(edges)) * cycle_s, edges)
    df = pd.DataFrame({"t_s": t, "x_m": x, "y_m": 0.0, "z_m": 0.1, "yaw_rad": 0.0})
    df["tilt_deg"] = 0.0
    return df


def test_a_walk_that_settles_is_measured_from_its_periodic_regime():
    adv = [-3.0, 1.0, 3.0, 4.0, 4.1, 3.9, 4.0, 4.05, 3.95, 4.0]
    ss = walk_metrics.steady_state(_frame(adv), 1.0)
    assert ss.periodic and ss.first_cycle == 3 and ss.cycles == 8
    assert ss.tol_cm == pytest.approx(1.0) and ss.spread_cm < 1.0
    m = walk_metrics.metrics(_frame(adv), 1.0, skip_cycles=None)
    assert m.distance_per_cycle_cm == pytest.approx(np.mean(adv[2:]), rel=1e-6)
    # the old measure (after the first cycle) mixes in the start-up
    m1 = walk_metrics.metrics(_frame(adv), 1.0, skip_cycles=1)
    assert m1.distance_per_cycle_cm == pytest.approx(np.mean(adv[1:]), rel=1e-6)


def test_a_walk_that_does_not_settle_is_not_periodic():
    adv = [-3.0, 7.0, 6.0, -4.0, -3.5, 5.0, -1.8, -0.5, 3.0]
    ss = walk_metrics.steady_state(_frame(adv), 1.0)
    assert not ss.periodic and ss.first_cycle == 0 and ss.cycles == 0
    m = walk_metrics.metrics(_frame(adv), 1.0, skip_cycles=None)  # falls back to after the first
    assert m.distance_per_cycle_cm == pytest.approx(np.mean(adv[1:]), rel=1e-6)


def test_too_short_a_run_has_no_steady_state():
    ss = walk_metrics.steady_state(_frame([1.0, 2.0, 2.0]), 1.0)
    assert not ss.periodic and len(ss.advances_cm) == 3


def test_measured_cycles_counts_the_cycles_metrics_measures():
    settled = [-3.0, 1.0, 3.0, 4.0, 4.1, 3.9, 4.0, 4.05, 3.95, 4.0]
    assert walk_metrics.measured_cycles(_frame(settled), 1.0) == 8  # the periodic regime
    unsettled = [-3.0, 7.0, 6.0, -4.0, -3.5, 5.0, -1.8, -0.5, 3.0]
    assert walk_metrics.measured_cycles(_frame(unsettled), 1.0) == 8  # after the first
    assert walk_metrics.measured_cycles(_frame([2.0]), 1.0) == 1  # one cycle: measured whole
