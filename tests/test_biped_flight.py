"""Flight phases of a walk (octolib.biped.flight) on crafted frames."""

import numpy as np
import pandas as pd
import pytest

from octolib.biped import flight


def _frame(cycle_s=1.0, cycles=3, hz=100, fly=True):
    """A walk that advances 10 cm per cycle; with ``fly`` both feet leave the floor over the
    cycle's middle fifth, where the CoM is highest and moves fastest."""
    i = np.arange(int(cycles * cycle_s * hz) + 1)
    t = i / hz
    ph = (i % int(cycle_s * hz)) / (cycle_s * hz)
    air = fly & (ph >= 0.4) & (ph < 0.6)
    vx = np.where(air, 0.3, 0.05)  # m/s
    x = np.concatenate([[0.0], np.cumsum(vx[:-1]) / hz])
    z = 0.15 + 0.01 * np.sin(np.pi * ph) ** 2
    clear = np.where(air, 0.004, 0.0)
    return pd.DataFrame(
        {
            "t_s": t,
            "x_m": x,
            "y_m": 0.0,
            "z_m": z,
            "foot1_clear_m": clear,
            "foot2_clear_m": clear,
            "leg1_on_floor": ~air,
            "leg2_on_floor": ~air,
        }
    )


def test_a_gliding_walk_has_its_flight_share_glide_and_speed_peak_at_the_top():
    f = flight.flight(_frame(), 1.0)
    assert f.cycles == 2
    assert f.flight_share == pytest.approx(0.2, abs=0.01)
    assert f.glide_cm_per_cycle == pytest.approx(0.2 * 30, rel=0.05)
    assert f.longest_flight_s == pytest.approx(0.2, abs=0.011)
    assert f.peak_height_fraction > 0.9
    assert f.peak_airborne_share == 1.0


def test_a_walk_on_the_floor_has_no_flight():
    f = flight.flight(_frame(fly=False), 1.0)
    assert f.flight_share == 0 and f.glide_cm_per_cycle == 0 and f.longest_flight_s == 0
    assert f.peak_airborne_share == 0


def test_one_foot_down_is_not_flight():
    df = _frame()
    df["leg2_on_floor"] = True
    assert flight.flight(df, 1.0).flight_share == 0


def test_levers_are_checked():
    with pytest.raises(ValueError, match="servo_factors"):
        flight.flight_table(2, (0.0,), (0.41,))
    with pytest.raises(ValueError, match="cycles=1"):
        flight.flight_table(1, (1.0,), (0.41,))
