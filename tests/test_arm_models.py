import numpy as np
import pandas as pd
import pytest

from octolib.arm import dataset as arm_dataset
from octolib.arm import models as arm_models
from octolib.arm import pcc, posture_pool, servo
from octolib.arm import twin as arm_twin


def crafted_dataset(n=60, seed=0) -> pd.DataFrame:
    """A dataset table whose markers follow the PCC model exactly (known parameters)."""
    rng = np.random.default_rng(seed)
    pulses = rng.uniform(0.5, 2.5, (n, 3))
    pulls = servo.pulse_to_pull(pulses)
    params = arm_twin.ArmParams()
    truth = pcc.PCCParams(d_mm=40.0, axial_ratio=0.2)
    y = arm_models.pcc_predict(pulls, truth, params)
    df = pd.DataFrame(pulses, columns=arm_dataset.PULSE_COLUMNS)
    df[arm_dataset.PULL_COLUMNS] = pulls
    df[arm_dataset.MARKER_COLUMNS] = y + rng.normal(0, 0.05, y.shape)
    df[arm_dataset.TRUE_COLUMNS] = y
    df["pose_id"], df["kind"], df["medium"] = np.arange(n), "grid", "air"
    df["settled"], df["usable"], df["drop_reason"] = True, True, ""
    return df


def test_pcc_fit_through_arm_models_recovers_parameters():
    data = arm_models.arrays(crafted_dataset(), "h")
    fitted = arm_models.fit_pcc(data, np.arange(50))
    assert fitted.d_mm == pytest.approx(40.0, rel=0.02)
    assert fitted.axial_ratio == pytest.approx(0.2, abs=0.05)


def test_arrays_drop_unusable_and_nan_rows_with_a_count(capsys):
    df = crafted_dataset(20)
    df.loc[3, "usable"] = False
    df.loc[5, "p2_x_mm"] = np.nan
    data = arm_models.arrays(df, "h")
    assert len(data.pulses_ms) == 18
    assert "dropping 1 usable rows with NaN" in capsys.readouterr().out


def test_missing_columns_are_named():
    df = crafted_dataset(10).drop(columns=["x2_ms", "true_p5_z_mm"])
    with pytest.raises(ValueError, match="x2_ms, true_p5_z_mm"):
        arm_models.arrays(df, "h")


def test_pin_offsets_face_the_cameras():
    off = arm_models.pin_offsets_mm()
    assert off.shape == (5, 3)
    assert np.all(off[:, 1] < 0) and np.allclose(off[:, 0], 0, atol=1e-9)
    assert 0 < arm_models.geometric_moment_arm_mm() < arm_twin.ArmParams().base_radius_mm


def test_target_pool_is_the_test_split_plus_usable_fresh_poses():
    from octolib.arm import forward_model as fm

    df = crafted_dataset(40)
    data = arm_models.arrays(df, "h")
    train, test = fm.split_indices(len(data.pulses_ms), 0.15, 0)
    fitted = arm_models.Fitted(data, None, fm.MLPConfig(), train, test)
    fresh = crafted_dataset(6, seed=1).assign(kind="fresh")
    fresh.loc[2, "usable"] = False

    pool = posture_pool.target_pool(fitted, fresh)
    assert len(pool) == len(test) + 5
    assert list(pool.source).count("fresh") == 5
    # no training pose among the targets, and targets are the measured markers
    train_pulls = {tuple(p) for p in data.pulls_mm[train]}
    assert not any(tuple(p) in train_pulls for p in pool.pulls_mm)
    np.testing.assert_allclose(pool.measured_mm[: len(test)], data.measured_mm[test])
    assert not np.allclose(pool.measured_mm, pool.true_mm)  # measurement noise kept


def test_fresh_pulses_cover_the_servo_range_and_are_seeded():
    a, b = arm_models.fresh_pulses(200, 0), arm_models.fresh_pulses(200, 0)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (200, 3) and a.min() >= 0.5 and a.max() <= 2.5
    assert not np.allclose(a, arm_models.fresh_pulses(200, 1))
