"""Inputs to the models: NaN and out-of-range pulses refused (with an explicit flag to
extrapolate), a numerically stable 3-sigma rule, servo geometry validated."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.arm import dataset, servo
from octolib.arm import forward_model as fm
from octolib.core import stats


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(0)
    x = rng.uniform(0.5, 2.5, (80, 3))
    return fm.train(x, np.tile(x, 5) * 10, fm.MLPConfig(depth=1, width=4, epochs=2), progress=False)


@pytest.mark.parametrize(
    "pulses, message",
    [
        ([np.nan, 1.0, 1.0], r"pulses_ms\[0, 0\] = nan: expected finite pulses"),
        ([[1.0, 1.0, 1.0], [1.0, np.inf, 1.0]], r"pulses_ms\[1, 1\] = inf"),
        ([9.0, 1.0, 1.0], r"pulses_ms\[0, 0\] = 9 ms is outside the servo range 0.5-2.5 ms"),
        ([1.0, 0.1, 1.0], r"pulses_ms\[0, 1\] = 0.1 ms is outside"),
        ([1.0, 1.0], r"pulses_ms has shape \(2,\), expected \(3,\) or \(n, 3\)"),
        (np.zeros((0, 3)), r"pulses_ms has shape \(0, 3\), expected .* with n >= 1"),
        (np.zeros((4, 2)), r"pulses_ms has shape \(4, 2\), expected \(3,\) or \(n, 3\)"),
        (np.zeros((2, 2, 3)), r"pulses_ms has shape \(2, 2, 3\)"),
        (1.5, r"pulses_ms has shape \(\), expected"),
    ],
)
def test_predict_refuses_nan_and_out_of_range_pulses(model, pulses, message):
    with pytest.raises(ValueError, match=message):
        model.predict(np.array(pulses))


def test_predict_extrapolates_only_when_asked(model):
    big = np.full((200, 3), 1.5)  # the torch path (more than TORCH_BATCH poses)
    big[7, 2] = 9.0
    with pytest.raises(ValueError, match=r"pulses_ms\[7, 2\] = 9 ms"):
        model.predict(big)
    assert np.isfinite(model.predict(big, extrapolate=True)).all()
    assert model.predict([9.0, 1.0, 1.0], extrapolate=True).shape == (15,)
    with pytest.raises(ValueError, match="expected finite"):
        model.predict([np.nan, 1.0, 1.0], extrapolate=True)
    # the range ends and pulses computed from pulls are inside
    model.predict(np.array([[0.5, 2.5, 1.0], servo.pull_to_pulse([0.0, 32.0, 0.0])]))


def _table(pulse: float) -> pd.DataFrame:
    row = {c: 0.0 for c in dataset.REQUIRED_COLUMNS}
    row.update(pose_id=0, kind="grid", medium="air", x1_ms=1.5, x2_ms=pulse, x3_ms=2.5)
    return pd.DataFrame([row, {**row, "pose_id": 1, "x2_ms": 1.0}])


@pytest.mark.parametrize(
    "pulse, message",
    [
        (
            7.0,
            r"row 0 x2_ms = 7 ms, expected a finite pulse "
            r"in 0.5-2.5 ms",
        ),
        (np.nan, r"row 0 x2_ms = nan ms"),
    ],
)
def test_the_dataset_loader_refuses_bad_pulses(tmp_path, pulse, message):
    path = tmp_path / "ds.parquet"
    _table(pulse).to_parquet(path, index=False)
    with pytest.raises(ValueError, match=message):
        dataset.read_dataset(path)
    if np.isfinite(pulse):
        assert len(dataset.read_dataset(path, extrapolate=True)) == 2
    _table(2.0).to_parquet(path, index=False)
    assert len(dataset.read_dataset(path)) == 2


@pytest.mark.parametrize("rule", ["classic", "loo"])
def test_three_sigma_does_not_depend_on_a_large_offset(rule):
    rng = np.random.default_rng(3)
    noise = 0.1 * rng.normal(size=5)
    for values in (noise, np.r_[noise, 5.0]):
        at0 = stats.three_sigma(values, rule)
        far = stats.three_sigma(1e8 + values, rule)
        np.testing.assert_array_equal(far.keep, at0.keep)
        np.testing.assert_allclose(far.z, at0.z, rtol=1e-6)
    far = stats.three_sigma(1e8 + noise, "loo")
    assert far.keep.all() and np.isfinite(far.z).all()


def test_three_sigma_loo_still_finds_the_wild_value():
    x = np.r_[np.full(9, 10.0) + np.linspace(-0.1, 0.1, 9), 30.0] + 1e8
    res = stats.three_sigma(x, "loo")
    assert res.keep.tolist() == [True] * 9 + [False]


@pytest.mark.parametrize(
    "kw",
    [
        {"r_mm": 0.0},
        {"r_mm": -16.0},
        {"r_mm": np.nan},
        {"l0_mm": np.inf},
        {"l0_mm": -1.0},
        {"l0_mm": "15"},
    ],
)
def test_servo_geometry_must_be_positive_and_finite(kw):
    name = next(iter(kw))
    with pytest.raises(ValueError, match=rf"{name}=.*expected a positive, finite length in mm"):
        servo.pulse_to_pull(1.5, **kw)
    with pytest.raises(ValueError, match=rf"{name}="):
        servo.pull_to_pulse(10.0, **kw)


def test_servo_angles_and_time_steps_are_checked():
    with pytest.raises(ValueError, match="theta_rad contains NaN"):
        servo.angle_to_pull(np.nan)
    s = servo.Servos(np.zeros(6))
    with pytest.raises(ValueError, match="dt_s=nan"):
        s.update(np.zeros(6), np.nan)
    with pytest.raises(ValueError, match="servo speed nan"):
        servo.Servos(np.zeros(6), np.nan)
