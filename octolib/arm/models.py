"""Fit and compare models of the arm on the arm dataset (notebook 02).

Glue between :mod:`octolib.arm.dataset` (the measured table), :mod:`octolib.arm.forward_model`
(the paper's MLP) and :mod:`octolib.arm.pcc` (the analytic baseline): one split, the same
metrics, errors against the stereo measurement and against the twin's true markers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from octolib.arm import dataset as arm_dataset
from octolib.arm import forward_model as fm
from octolib.arm import pcc, servo
from octolib.arm import twin as arm_twin
from octolib.arm.pose_metrics import error_summary, marker_distances
from octolib.core import cache, profiles


@dataclass(frozen=True)
class ArmData:
    """The arrays of a screened dataset: pulses (n, 3) ms, pulls (n, 3) mm, markers (n, 15) mm."""

    pulses_ms: np.ndarray
    pulls_mm: np.ndarray
    measured_mm: np.ndarray
    true_mm: np.ndarray
    kind: np.ndarray
    data_hash: str


def arrays(df: pd.DataFrame, data_hash: str) -> ArmData:
    """Arrays of the usable rows of ``df``; rows with NaN are dropped with a printed count."""
    arm_dataset.check_columns(df, "arm dataset")
    usable = df[df["usable"]]
    cols = arm_dataset.PULSE_COLUMNS + arm_dataset.MARKER_COLUMNS + arm_dataset.TRUE_COLUMNS
    finite = np.isfinite(usable[cols].to_numpy(dtype=float)).all(axis=1)
    if (~finite).any():
        print(f"dropping {int((~finite).sum())} usable rows with NaN coordinates")
    usable = usable[finite]
    return ArmData(
        usable[arm_dataset.PULSE_COLUMNS].to_numpy(float),
        usable[arm_dataset.PULL_COLUMNS].to_numpy(float),
        usable[arm_dataset.MARKER_COLUMNS].to_numpy(float),
        usable[arm_dataset.TRUE_COLUMNS].to_numpy(float),
        usable["kind"].to_numpy(),
        data_hash,
    )


def dataset_hash(sizes: arm_dataset.Sizes, seed: int, medium: str) -> str:
    """The hash of the dataset's configuration at ``sizes`` (the arm's sizes or a profile)."""
    return cache.config_hash(arm_dataset.dataset_config(sizes, seed, medium))


def pin_offsets_mm(params: arm_twin.ArmParams = arm_twin.ArmParams()) -> np.ndarray:
    """Where each marker pin's head sits relative to its centre-line point on the straight arm,
    ``(5, 3)`` mm, from the arm's geometry (the twin puts pins on the surface facing the
    cameras; the tip pin also sits ``pin radius`` above the tip face)."""
    s = params.marker_arc_mm()
    pin_r = params.marker_pin_radius_mm
    side = np.radians(params.marker_side_deg)
    radial = params.radius_mm(s) + 0.4 * pin_r
    off = np.stack([radial * np.cos(side), radial * np.sin(side), np.zeros_like(s)], axis=1)
    off[-1, 2] += pin_r
    return off


def geometric_moment_arm_mm(params: arm_twin.ArmParams = arm_twin.ArmParams()) -> float:
    """Cable distance from the axis, averaged along the arm (mm): PCC's ``d_mm`` for an
    inextensible cable."""
    s = np.linspace(0, params.length_mm, 201)
    return float(np.mean(params.cable_offset_ratio * params.radius_mm(s)))


def fit_pcc(
    data: ArmData, train_idx: np.ndarray, params: arm_twin.ArmParams = arm_twin.ArmParams()
) -> pcc.PCCParams:
    """PCC parameters fitted to the measured markers of the training split."""
    return pcc.fit(
        data.pulls_mm[train_idx],
        data.measured_mm[train_idx],
        params.marker_arc_mm(),
        params.length_mm,
        start=pcc.PCCParams(d_mm=params.cable_offset_ratio * params.base_radius_mm),
        cable_angles_rad=params.cable_angles_rad(),
        offsets_mm=pin_offsets_mm(params),
    )


def pcc_predict(
    pulls_mm: np.ndarray, fitted: pcc.PCCParams, params: arm_twin.ArmParams = arm_twin.ArmParams()
) -> np.ndarray:
    return pcc.markers(
        pulls_mm,
        params.marker_arc_mm(),
        params.length_mm,
        fitted,
        params.cable_angles_rad(),
        pin_offsets_mm(params),
    )


def compare(
    data: ArmData,
    model: fm.ForwardModel,
    fitted: pcc.PCCParams,
    test_idx: np.ndarray,
    params: arm_twin.ArmParams = arm_twin.ArmParams(),
) -> pd.DataFrame:
    """Test-split metrics of MLP and PCC, against measured and true markers (one row each)."""
    preds = {
        "MLP 7x64": model.predict(data.pulses_ms[test_idx]),
        "PCC": pcc_predict(data.pulls_mm[test_idx], fitted, params),
    }
    rows = []
    for name, pred in preds.items():
        for ref_name, ref in (("measured", data.measured_mm), ("true", data.true_mm)):
            s = error_summary(ref[test_idx], pred, model.config.accuracy_tol_mm)
            rows.append({"model": name, "against": ref_name, **s})
    s = error_summary(
        data.true_mm[test_idx], data.measured_mm[test_idx], model.config.accuracy_tol_mm
    )
    rows.append({"model": "stereo measurement itself", "against": "true", **s})
    return pd.DataFrame(rows)


def tip_error_map(data: ArmData, model: fm.ForwardModel) -> pd.DataFrame:
    """Tip error (mm) of the MLP against the measurement for every usable pose, with pulses."""
    err = marker_distances(data.measured_mm, model.predict(data.pulses_ms))[:, -1]
    return pd.DataFrame(
        {
            "x1_ms": data.pulses_ms[:, 0],
            "x2_ms": data.pulses_ms[:, 1],
            "x3_ms": data.pulses_ms[:, 2],
            "tip_error_mm": err,
            "kind": data.kind,
        }
    )


def primitive_curves(
    data: ArmData, model: fm.ForwardModel, points: int = 41
) -> dict[int, dict[str, np.ndarray]]:
    """Per cable: measured primitive markers ``(k, 5, 3)`` and the model's dense curve
    ``(points, 5, 3)`` over the full pulse range with the other two cables slack."""
    out = {}
    dense = np.linspace(servo.PULSE_MIN_MS, servo.PULSE_MAX_MS, points)
    for c in range(3):
        kind = f"primitive{c + 1}"
        sel = data.kind == kind
        x = np.full((points, 3), servo.PULSE_MAX_MS)
        x[:, c] = dense
        out[c + 1] = {
            "measured": data.measured_mm[sel].reshape(-1, 5, 3),
            "true": data.true_mm[sel].reshape(-1, 5, 3),
            "model": model.predict(x).reshape(-1, 5, 3),
        }
    return out


@dataclass(frozen=True)
class Fitted:
    """The arm dataset's usable arrays, the paper's network trained on them and its split."""

    data: ArmData
    model: fm.ForwardModel
    config: fm.MLPConfig
    train_idx: np.ndarray
    test_idx: np.ndarray


def fitted_model(
    profile: profiles.Profile | str,
    seed: int = 0,
    medium: str = "air",
    executor=None,
    progress: bool = True,
) -> Fitted:
    """The one forward model of a profile, as notebooks 02 and 03 both use it: the dataset
    at its arm sizes (:func:`octolib.arm.dataset.load_or_collect`), the 7 x 64 network with its
    model epochs (:func:`octolib.arm.forward_model.load_or_train`) and its train/test split."""
    P = profiles.get(profile) if isinstance(profile, str) else profile
    df = arm_dataset.load_or_collect(P.arm, seed, medium, executor=executor, progress=progress)
    data = arrays(df, dataset_hash(P.arm, seed, medium))
    config = fm.MLPConfig(epochs=P.model.epochs, seed=seed)
    model = fm.load_or_train(
        data.pulses_ms, data.measured_mm, config, data.data_hash, progress=progress
    )
    train_idx, test_idx = fm.train_test_indices(len(data.pulses_ms), config)
    return Fitted(data, model, config, train_idx, test_idx)


def fresh_pulses(n: int, seed: int) -> np.ndarray:
    """``n`` random servo settings ``(n, 3)`` ms, uniform over 0.5-2.5 ms (seeded)."""
    rng = np.random.default_rng([seed, 2022])
    return rng.uniform(servo.PULSE_MIN_MS, servo.PULSE_MAX_MS, (n, 3))


def measure_fresh(
    sizes: arm_dataset.Sizes,
    seed: int,
    n: int,
    medium: str = "air",
    executor=None,
    progress: bool = True,
) -> pd.DataFrame:
    """Poses at :func:`fresh_pulses` measured through the same stereo chain and screening as
    the dataset (cached like it); pose ids from 100,000 so their noise differs."""
    pulses = fresh_pulses(n, seed)
    poses = pd.DataFrame(pulses, columns=arm_dataset.PULSE_COLUMNS).assign(kind="fresh")
    poses.insert(0, "pose_id", 100_000 + np.arange(n))
    sizes = arm_dataset.arm_sizes(sizes)
    setup = arm_dataset.setup_for(sizes, seed, medium)
    calib = arm_dataset.calibration_for(sizes, seed, medium)
    return arm_dataset.collect(poses, setup, calib, executor=executor, progress=progress)
