import numpy as np
import pytest

from octolib.core.stats import max_classic_z, three_sigma


def test_classic_rule_cannot_remove_one_of_ten():
    x = np.array([7.8, 7.7, 7.9, 7.8, 7.6, 7.8, 7.9, 7.7, 7.8, 100.0])
    res = three_sigma(x, "classic")
    assert res.removed == 0
    assert res.z.max() <= max_classic_z(10)
    # the bound is attained when the other nine are equal
    assert three_sigma(np.append(np.ones(9), 5.0)).z[-1] == pytest.approx(max_classic_z(10))
    assert max_classic_z(10) == pytest.approx(2.846, abs=1e-3)


def test_leave_one_out_removes_the_wild_trial():
    x = np.array([7.8, 7.7, 7.9, 7.8, 7.6, 7.8, 7.9, 7.7, 7.8, 100.0])
    res = three_sigma(x, "loo")
    assert res.keep.tolist() == [True] * 9 + [False]
    assert res.reasons[-1].startswith("dropped")


def test_classic_rule_removes_with_enough_values():
    rng = np.random.default_rng(0)
    x = np.append(rng.normal(0, 1, 50), 10.0)
    assert not three_sigma(x, "classic").keep[-1]


def test_loo_matches_brute_force():
    x = np.random.default_rng(1).normal(size=12)
    res = three_sigma(x, "loo")
    for i in range(12):
        others = np.delete(x, i)
        assert res.z[i] == pytest.approx(abs(x[i] - others.mean()) / others.std(ddof=1))


def test_bad_input():
    with pytest.raises(ValueError, match="at least 3"):
        three_sigma([1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        three_sigma([1.0, np.nan, 2.0, 3.0])
    with pytest.raises(ValueError, match="rule 'x'"):
        three_sigma([1.0, 2.0, 3.0], "x")
