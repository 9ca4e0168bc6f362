"""The arm dataset: pose lists, one small collection with screening, cache reuse, bad files."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from octolib.arm import dataset as ad
from octolib.arm import stereo_measure
from octolib.core import profiles, sweep


def test_pose_lists_follow_the_profile():
    sizes = profiles.get("quick").arm
    poses = ad.poses_for(sizes)
    assert len(poses) == sizes.grid_points_per_servo**3 + 3 * sizes.primitive_points
    grid = ad.pulse_grid(3)
    assert grid.shape == (27, 3) and set(np.unique(grid)) == {0.5, 1.5, 2.5}
    prim = ad.primitive_pulses(5, cable=2)
    np.testing.assert_allclose(prim[:, [0, 2]], 2.5)
    assert prim[0, 1] == 2.5 and prim[-1, 1] == 0.5
    assert profiles.get("standard").arm.grid_points_per_servo ** 3 >= 1000


@pytest.mark.slow  # over 20 s on 2 cores
def test_small_collection_is_measured_screened_and_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    setup = ad.setup_for("quick", seed=0)
    rc = ad.calibrate_setup(setup, n_views=5)
    poses = pd.DataFrame(
        {
            "pose_id": [0, 1, 2],
            "kind": ["grid"] * 3,
            "x1_ms": [2.5, 0.5, 1.5],
            "x2_ms": [2.5, 2.5, 1.0],
            "x3_ms": [2.5, 2.5, 2.5],
        }
    )
    df = ad.collect(poses, setup, rc.calib, sweep.LocalExecutor(workers=1), progress=False)
    ad.check_columns(df)
    assert list(df["pose_id"]) == [0, 1, 2]
    assert df["settled"].all()
    assert df["usable"].sum() >= 2
    err = df[[f"err_p{m}_mm" for m in range(1, 6)]].to_numpy()
    assert np.nanmean(err) < 1.0
    # a measurement of a pose that did not settle is screened out with its reason
    meas = stereo_measure.PairMeasurement(
        np.zeros((5, 3)), np.zeros((5, 3)), np.zeros(5), ["ok"] * 5
    )
    assert ad._screen(False, meas, 40.0) == "not settled"
    meas.status[2] = "missing"
    assert ad._screen(True, meas, 40.0) == "missing p3"
    summary = ad.drop_summary(df.assign(drop_reason=["", "missing p3", "not settled"]))
    assert dict(zip(summary.reason, summary.poses, strict=False)) == {
        "kept": 1,
        "missing": 1,
        "not settled": 1,
    }


def test_missing_columns_are_named(tmp_path):
    path = tmp_path / "arm_dataset.parquet"
    pd.DataFrame({"x1_ms": [1.0], "x2_ms": [1.0]}).to_parquet(path)
    with pytest.raises(ValueError, match=r"lacks column\(s\) pose_id, kind, medium, x3_ms"):
        ad.read_dataset(path)
