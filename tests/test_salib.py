"""The one SALib module both robots use (octolib.core.salib)."""

import numpy as np
import pandas as pd
import pytest

from octolib.core import salib

U = {
    "a": salib.Unknown("a", 1.0, 100.0, True, "x", "a log range", default=10.0),
    "b": salib.Unknown("b", -1.0, 1.0, False, "", "a linear range"),
    "c": salib.Unknown("c", 0.0, 2.0, False, display="the third"),
}


def test_unknown_maps_the_unit_interval_both_ways_and_refuses_bad_ranges():
    a = U["a"]
    assert a.from_unit([0, 0.5, 1]) == pytest.approx([1, 10, 100])
    assert a.to_unit(a.from_unit(0.3)) == pytest.approx(0.3)
    assert U["b"].from_unit(0.25) == pytest.approx(-0.5)
    assert U["c"].label == "the third" and U["b"].label == "b"
    with pytest.raises(ValueError, match="'d'.*empty"):
        salib.Unknown("d", 2.0, 1.0, False)
    with pytest.raises(ValueError, match="log range needs low > 0"):
        salib.Unknown("d", 0.0, 1.0, True)
    with pytest.raises(ValueError, match="default 5"):
        salib.Unknown("d", 0.0, 1.0, False, default=5.0)


def test_morris_ranks_a_known_function_and_drops_broken_trajectories():
    d = salib.morris_design(U, r=10, seed=1)
    assert len(d) == 10 * 4 and set(d.trajectory) == set(range(10))
    assert d["a"].between(1 - 1e-9, 100 + 1e-9).all()
    y = 4 * d.u_b.to_numpy() + 1 * d.u_a.to_numpy()
    idx = salib.morris_indices(d, y, seed=1, unknowns=U)
    assert list(idx.unknown) == ["b", "a", "c"]
    assert idx.set_index("unknown").loc["b", "mu_star"] == pytest.approx(4, rel=1e-9)
    assert idx.set_index("unknown").loc["c", "mu_star"] == pytest.approx(0, abs=1e-12)
    assert idx.display.tolist()[2] == "the third"
    y[0] = np.nan  # one point lost: its whole trajectory is left out
    idx = salib.morris_indices(d, y, seed=1)
    assert (idx.trajectories_used == 9).all()
    with pytest.raises(ValueError, match="shape"):
        salib.morris_indices(d, y[:-1], seed=1)
    with pytest.raises(ValueError, match="unknown name"):
        salib.morris_design(U, r=2, seed=1, names=["z"])


def test_sobol_finds_the_variance_shares_of_an_additive_function():
    d = salib.sobol_design(U, n=512, seed=2, names=["a", "b"], fixed={"c": 1.0})
    assert len(d) == 512 * 4 and (d.c == 1.0).all()
    y = 3 * d.u_a.to_numpy() + 1 * d.u_b.to_numpy()  # variances 9/12 and 1/12: 90 % / 10 %
    s = salib.sobol_indices(d, y, seed=2).set_index("unknown")
    assert s.loc["a", "S1"] == pytest.approx(0.9, abs=0.05)
    assert s.loc["b", "ST"] == pytest.approx(0.1, abs=0.05)
    with pytest.raises(ValueError, match="power of 2"):
        salib.sobol_design(U, n=100, seed=2)
    y[3] = np.nan
    with pytest.raises(ValueError, match="1 of 2048 Sobol points"):
        salib.sobol_indices(d, y, seed=2)


def test_region_finds_the_points_near_a_target():
    pts = pd.DataFrame({"ratio": [10.0, 19.0, 25.0, 60.0, np.nan]})
    near, closest = salib.region(pts, "ratio", 19.6)
    assert near.ratio.tolist() == [19.0, 25.0] and closest.ratio == 19.0
    near, closest = salib.region(pts.iloc[[3, 4]], "ratio", 19.6)
    assert near.empty and closest.ratio == 60.0
    assert salib.region(pts.iloc[[4]], "ratio", 19.6)[1].empty
