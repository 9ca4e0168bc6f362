"""The arm dataset: servo pulses -> stereo-measured feature points, with the twin's truth.

Like the paper's data collection, the servos traverse their range at equal pulse intervals
(an ``n x n x n`` grid over 0.5-2.5 ms), plus single-cable motion primitives (one servo swept,
the other two at 2.5 ms = no pull). For every pose the twin settles, the rig renders the pair
(with sensor noise), :func:`octolib.arm.stereo_measure.measure_pair` measures the five markers,
and the twin's true marker positions are kept beside the measurement. Screening (the paper's
"available image data are screened") marks a pose unusable, with the reason, when it did not
settle, or a marker is missing, ambiguous, off its epipolar line, disagrees with the SGBM depth,
or the measured markers are not spaced like points on the arm.

Use :func:`load_or_collect`; the table is cached as ``data/arm_dataset-<hash>.parquet`` with a
provenance sidecar, keyed by the profile's sizes, the arm parameters, medium, rig and seed.
Columns (mm in the arm base frame, ms): see :data:`REQUIRED_COLUMNS`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from octolib.arm import servo, stereo_board, stereo_calib, stereo_measure, stereo_rig
from octolib.arm import twin as arm_twin
from octolib.arm.sizes import ArmSizes
from octolib.core import cache, profiles, sweep

AXES = ("x", "y", "z")
MARKER_COLUMNS = [f"p{m}_{a}_mm" for m in range(1, arm_twin.N_MARKERS + 1) for a in AXES]
TRUE_COLUMNS = [f"true_{c}" for c in MARKER_COLUMNS]
PULSE_COLUMNS = ["x1_ms", "x2_ms", "x3_ms"]
PULL_COLUMNS = ["pull1_mm", "pull2_mm", "pull3_mm"]
REQUIRED_COLUMNS = [
    "pose_id",
    "kind",
    "medium",
    *PULSE_COLUMNS,
    *PULL_COLUMNS,
    *MARKER_COLUMNS,
    *TRUE_COLUMNS,
    "settled",
    "usable",
    "drop_reason",
]
# bump when the measurement or screening code changes what a row contains: part of the cache key
DATASET_VERSION = 2
NOISE_SIGMA = 2.0  # grey levels of Gaussian sensor noise on every rendered image
SPACING_TOL_MM = 6.0  # screening: measured marker spacing vs the arc spacing
MAX_ROW_DIFF_PX = 1.5  # screening: rectified row mismatch of a marker (epipolar check)
MAX_DEPTH_DIFF_MM = 15.0  # screening: triangulated marker vs the SGBM surface near it
DEPTH_WINDOW_PX = 6  # half-width of the SGBM window searched around a marker


def pulse_grid(points_per_servo: int) -> np.ndarray:
    """Equal pulse intervals over 0.5-2.5 ms for every servo: shape (n^3, 3), ms."""
    if points_per_servo < 2:
        raise ValueError(f"points_per_servo={points_per_servo}: need at least 2")
    axis = np.linspace(servo.PULSE_MIN_MS, servo.PULSE_MAX_MS, points_per_servo)
    g = np.meshgrid(axis, axis, axis, indexing="ij")
    return np.column_stack([a.ravel() for a in g])


def primitive_pulses(points: int, cable: int) -> np.ndarray:
    """Single-cable primitive: servo ``cable`` (1..3) from 2.5 to 0.5 ms in equal steps, the
    others at 2.5 ms (no pull); shape (points, 3), ms."""
    x = np.full((points, 3), servo.PULSE_MAX_MS)
    x[:, cable - 1] = np.linspace(servo.PULSE_MAX_MS, servo.PULSE_MIN_MS, points)
    return x


Sizes = ArmSizes | profiles.Profile | str  # the arm's sizes, a profile, or a profile's name


def arm_sizes(sizes: Sizes) -> ArmSizes:
    """The arm's sizes: ``sizes`` itself, a profile's ``arm``, or the ``arm`` of the profile
    called ``sizes`` (the only place this module looks a profile up by name)."""
    if isinstance(sizes, ArmSizes):
        return sizes
    if isinstance(sizes, str):
        sizes = profiles.get(sizes)
    if isinstance(sizes, profiles.Profile):
        return sizes.arm
    raise TypeError(f"expected ArmSizes, a Profile or a profile name, not {type(sizes).__name__}")


def poses_for(sizes: ArmSizes) -> pd.DataFrame:
    """The pose list of a profile: ``kind`` (grid / primitive1..3) and the pulses."""
    parts = [
        pd.DataFrame(pulse_grid(sizes.grid_points_per_servo), columns=PULSE_COLUMNS).assign(
            kind="grid"
        )
    ]
    for c in (1, 2, 3):
        parts.append(
            pd.DataFrame(primitive_pulses(sizes.primitive_points, c), columns=PULSE_COLUMNS).assign(
                kind=f"primitive{c}"
            )
        )
    df = pd.concat(parts, ignore_index=True)
    df.insert(0, "pose_id", np.arange(len(df)))
    return df


@dataclass(frozen=True)
class CollectionSetup:
    """Everything that changes the dataset (hashed into its cache key)."""

    arm: arm_twin.ArmParams
    rig: stereo_board.StereoRig
    board: stereo_board.Chessboard
    medium: str
    seed: int
    noise_sigma: float = NOISE_SIGMA
    settle: arm_twin.SettleOptions = arm_twin.SettleOptions()


def setup_for(
    sizes: Sizes,
    seed: int,
    medium: str = "air",
    params: arm_twin.ArmParams | None = None,
) -> CollectionSetup:
    """The collection setup (arm, rig at the sizes' image size, board, medium, seed)."""
    sizes = arm_sizes(sizes)
    rig = stereo_board.StereoRig(width=sizes.image_width, height=sizes.image_height)
    return CollectionSetup(
        params or arm_twin.ArmParams(), rig, stereo_board.Chessboard(), medium, seed
    )


# ---- one worker: scene + calibration, measures chunks of poses ------------------------------
POSES_PER_CHUNK = 16  # poses per saved part of the collection sweep (part of its cache key)


@dataclass
class _Station:
    """What a worker builds once and reuses: the twin in its scene, the calibration, SGBM."""

    setup: CollectionSetup
    twin: object
    scene: object
    calib: stereo_calib.StereoCalibration
    matcher: object
    rectifier: stereo_measure.Rectifier

    def close(self) -> None:
        self.scene.close()


def _station(setup: CollectionSetup, calib_arrays: dict) -> _Station:
    twin, scene = stereo_rig.build_scene(setup.arm, setup.medium, setup.rig, setup.board)
    calib = stereo_calib.StereoCalibration.from_arrays(calib_arrays)
    return _Station(
        setup,
        twin,
        scene,
        calib,
        stereo_measure.sgbm_matcher(calib, (250.0, 550.0)),
        stereo_measure.Rectifier(calib),
    )


def _screen(settled: bool, meas: stereo_measure.PairMeasurement, spacing_mm: float) -> str:
    if not settled:
        return "not settled"
    for reason in ("missing", "ambiguous", "epipolar", "depth"):
        bad = [f"p{m + 1}" for m, s in enumerate(meas.status) if s == reason]
        if bad:
            return f"{reason} {','.join(bad)}"
    gaps = np.linalg.norm(np.diff(np.vstack([[0, 0, 0], meas.markers_mm]), axis=0), axis=1)[1:]
    if np.any(np.abs(gaps - spacing_mm) > SPACING_TOL_MM):
        return "spacing"
    return ""


def measure_pose(w: _Station, pose_id: int, pulses_ms: np.ndarray) -> dict:
    """Settle, render, measure and screen one pose at station ``w``; one dataset row."""
    setup = w.setup
    res = w.twin.settle(pulses_ms, setup.settle)
    left, right = w.scene.render_pair()
    rng = np.random.default_rng([setup.seed, pose_id])
    left, right = (
        stereo_rig.add_noise(left, setup.noise_sigma, rng),
        stereo_rig.add_noise(right, setup.noise_sigma, rng),
    )
    meas = stereo_measure.measure_pair(
        left,
        right,
        w.calib,
        w.matcher,
        w.rectifier,
        max_row_diff_px=MAX_ROW_DIFF_PX,
        max_depth_diff_mm=MAX_DEPTH_DIFF_MM,
        depth_window_px=DEPTH_WINDOW_PX,
    )
    spacing = setup.arm.length_mm / arm_twin.N_MARKERS
    row = {
        "pose_id": int(pose_id),
        "medium": setup.medium,
        **{c: float(v) for c, v in zip(PULSE_COLUMNS, res.pulses_ms, strict=False)},
        **{c: float(v) for c, v in zip(PULL_COLUMNS, res.pull_mm, strict=False)},
        **dict(zip(MARKER_COLUMNS, meas.markers_mm.ravel().tolist(), strict=False)),
        **dict(zip(TRUE_COLUMNS, res.markers_mm.ravel().tolist(), strict=False)),
        **{
            f"axis_{c}": v
            for c, v in zip(MARKER_COLUMNS, res.features_mm.ravel().tolist(), strict=False)
        },
        **{
            f"sgbm_{c}": v
            for c, v in zip(MARKER_COLUMNS, meas.markers_sgbm_mm.ravel().tolist(), strict=False)
        },
        **{f"status_p{m + 1}": s for m, s in enumerate(meas.status)},
        **{
            f"err_p{m + 1}_mm": float(np.linalg.norm(meas.markers_mm[m] - res.markers_mm[m]))
            for m in range(arm_twin.N_MARKERS)
        },
        "settled": bool(res.settled),
        "settle_sim_s": res.sim_time_s,
        "tip_bend_deg": res.tip_bend_deg,
        "bend_azimuth_deg": res.bend_azimuth_deg,
    }
    row["drop_reason"] = _screen(res.settled, meas, spacing)
    row["usable"] = row["drop_reason"] == ""
    return row


def _measure_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """A chunk of poses (items: pose_id, kind, x1, x2, x3 ms) measured at this worker's
    station; column ``kind`` second."""
    setup, calib_arrays = shared
    w = sweep.worker_state(
        ("arm_station", cache.config_hash({"setup": asdict(setup), "calib": calib_arrays})),
        lambda: _station(setup, calib_arrays),
    )
    df = pd.DataFrame([measure_pose(w, i, np.array(x)) for i, _, *x in chunk.items])
    df.insert(1, "kind", [kind for _, kind, *_ in chunk.items])
    return df


# ---- collection ----------------------------------------------------------------------------
def calibrate_setup(setup: CollectionSetup, n_views: int) -> stereo_rig.RenderedCalibration:
    """Calibrate the setup's rig from ``n_views`` rendered chessboard pairs (seeded)."""
    twin, scene = stereo_rig.build_scene(setup.arm, setup.medium, setup.rig, setup.board)
    try:
        return stereo_rig.calibrate_rendered(
            scene, setup.board, n_views, setup.seed, setup.noise_sigma
        )
    finally:
        scene.close()


def collection_sweep(
    poses: pd.DataFrame, setup: CollectionSetup, calib_arrays: dict | None, config: dict
) -> sweep.Sweep:
    """The pose measurements as an :class:`~octolib.core.sweep.Sweep`, cached as
    ``data/arm_dataset-<hash>.parquet`` under ``config``. ``calib_arrays``
    (:meth:`~octolib.arm.stereo_calib.StereoCalibration.to_arrays`) may be filled in later, once
    it is known that the sweep has work to do."""
    items = [
        (int(r.pose_id), str(r.kind), float(r.x1_ms), float(r.x2_ms), float(r.x3_ms))
        for r in poses.itertuples()
    ]
    return sweep.Sweep(
        "arm_dataset",
        config,
        sweep.chunked(items, POSES_PER_CHUNK, setup.seed),
        _measure_chunk,
        shared=(setup, calib_arrays),
        desc=f"arm poses ({setup.medium})",
    )


def _rows_by_pose(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns="chunk").sort_values("pose_id").reset_index(drop=True)


def collect(
    poses: pd.DataFrame,
    setup: CollectionSetup,
    calib: stereo_calib.StereoCalibration,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Measure every pose of ``poses`` (columns ``pose_id``, ``kind``, x1..x3 ms) on
    ``executor`` (default: the current one); rows in ``pose_id`` order whatever the executor
    or the number of workers. Finished chunks are saved as they arrive (keyed by the setup,
    the calibration and the poses), so an interrupted collection resumes."""
    arrays = calib.to_arrays()
    config = {
        "setup": asdict(setup),
        "calib": arrays,
        "poses": poses.to_numpy().tolist(),
        "version": DATASET_VERSION,
    }
    return _rows_by_pose(
        sweep.run(collection_sweep(poses, setup, arrays, config), executor, progress=progress)
    )


def calibration_for(
    sizes: Sizes, seed: int, medium: str = "air", params: arm_twin.ArmParams | None = None
) -> stereo_calib.StereoCalibration:
    """The rig calibration, cached as ``data/arm_stereo_calibration-<hash>.npz``."""
    sizes = arm_sizes(sizes)
    return _calibration(setup_for(sizes, seed, medium, params), sizes)


def _calibration(setup: CollectionSetup, sizes: ArmSizes) -> stereo_calib.StereoCalibration:
    config = {"setup": asdict(setup), "views": sizes.calibration_views}
    arrays = cache.arrays(
        "arm_stereo_calibration",
        config,
        lambda: calibrate_setup(setup, sizes.calibration_views).calib.to_arrays(),
    )
    return stereo_calib.StereoCalibration.from_arrays(arrays)


def dataset_config(
    sizes: Sizes, seed: int, medium: str = "air", params: arm_twin.ArmParams | None = None
) -> dict:
    """What fixes the dataset (its cache key): setup, sizes, version and screening."""
    sizes = arm_sizes(sizes)
    return _dataset_config(setup_for(sizes, seed, medium, params), sizes)


def _dataset_config(setup: CollectionSetup, sizes: ArmSizes) -> dict:
    return {
        "setup": asdict(setup),
        "sizes": asdict(sizes),
        "version": DATASET_VERSION,
        "screening": {
            "spacing_tol_mm": SPACING_TOL_MM,
            "max_row_diff_px": MAX_ROW_DIFF_PX,
            "max_depth_diff_mm": MAX_DEPTH_DIFF_MM,
            "depth_window_px": DEPTH_WINDOW_PX,
        },
    }


def load_or_collect(
    sizes: Sizes,
    seed: int = 0,
    medium: str = "air",
    params: arm_twin.ArmParams | None = None,
    executor: sweep.Executor | None = None,
    screened: bool = False,
    progress: bool = True,
) -> pd.DataFrame:
    """The arm dataset at ``sizes`` (the arm's sizes, or a profile): from ``data/`` when the
    configuration matches, else collected now (calibration first, then every pose) and cached.

    ``screened=True`` returns only the usable rows. Columns: :data:`REQUIRED_COLUMNS` plus
    diagnostics (``status_p*``, ``err_p*_mm``, ``axis_*`` centre-line points, ``sgbm_*``).
    """
    sizes = arm_sizes(sizes)
    setup = setup_for(sizes, seed, medium, params)
    sw = collection_sweep(poses_for(sizes), setup, None, _dataset_config(setup, sizes))
    if not sw.entry.exists():  # calibrate only when poses are to be measured
        sw.shared = (setup, _calibration(setup, sizes).to_arrays())
    df = _rows_by_pose(sweep.run(sw, executor, progress=progress))
    check_columns(df, "arm_dataset")
    return df[df["usable"]].reset_index(drop=True) if screened else df


def check_columns(
    df: pd.DataFrame,
    source: str = "dataset",
    required: list[str] | None = None,
    extrapolate: bool = False,
) -> None:
    """``ValueError`` naming every missing column of ``required`` (default: the dataset's),
    or a bad pulse (:func:`check_pulse_columns`)."""
    missing = [c for c in (required or REQUIRED_COLUMNS) if c not in df.columns]
    if missing:
        raise ValueError(f"{source} lacks column(s) {', '.join(missing)}")
    check_pulse_columns(df, source, extrapolate)


def check_pulse_columns(
    df: pd.DataFrame, source: str = "dataset", extrapolate: bool = False
) -> None:
    """``ValueError`` naming the row, column and value of the first pulse that is NaN/inf or
    (unless ``extrapolate``) outside the servo range 0.5-2.5 ms: no servo gives such a pulse,
    and a model trained on it would learn a pose the arm cannot take."""
    cols = [c for c in PULSE_COLUMNS if c in df.columns]
    if not cols or df.empty:
        return
    x = df[cols].to_numpy(dtype=float)
    bad = ~np.isfinite(x)
    if not extrapolate:
        bad |= (x < servo.PULSE_MIN_MS) | (x > servo.PULSE_MAX_MS)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ValueError(
            f"{source}: row {r} {cols[c]} = {x[r, c]:g} ms, expected a finite pulse "
            f"in {servo.PULSE_MIN_MS}-{servo.PULSE_MAX_MS} ms ({int(bad.any(1).sum())}"
            " rows affected)"
        )


def read_dataset(path, extrapolate: bool = False) -> pd.DataFrame:
    """A dataset parquet file written by this module, with its columns and pulses checked
    (``extrapolate=True`` accepts finite pulses outside 0.5-2.5 ms, e.g. another servo's)."""
    df = pd.read_parquet(path)
    check_columns(df, str(path), extrapolate=extrapolate)
    return df


def drop_summary(df: pd.DataFrame) -> pd.DataFrame:
    """How many poses each screening reason dropped (reason -> count), and how many kept."""
    reason = df["drop_reason"].where(df["drop_reason"] != "", "kept")
    coarse = reason.str.replace(r" p[0-9,p]+$", "", regex=True)
    return coarse.value_counts().rename_axis("reason").reset_index(name="poses")


def marker_arrays(df: pd.DataFrame, which: str = "measured") -> np.ndarray:
    """Markers as an array (n, 5, 3) mm: ``measured``, ``true`` (pin heads) or ``axis``."""
    prefix = {"measured": "", "true": "true_", "axis": "axis_"}[which]
    return df[[prefix + c for c in MARKER_COLUMNS]].to_numpy().reshape(-1, arm_twin.N_MARKERS, 3)


def gap_deg(a: float, b: float) -> float:
    """The angle between two directions ``a`` and ``b`` (deg), in 0-180."""
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def primitive_directions(df: pd.DataFrame, which: str = "measured") -> dict[str, float]:
    """Bend direction (deg about the base z axis, from +x) of each single-cable primitive at its
    strongest pull, from the tip marker's horizontal displacement relative to the zero-pull
    pose of the same table; keys ``cable1..3``. ``which``: measured / true / axis."""
    pts = marker_arrays(df, which)
    zero = (df[PULSE_COLUMNS] == servo.PULSE_MAX_MS).all(axis=1).to_numpy()
    if not zero.any():
        raise ValueError("the table has no zero-pull pose (all pulses 2.5 ms) to measure from")
    ref = pts[zero][0, -1]
    out = {}
    for c in (1, 2, 3):
        rows = np.nonzero((df["kind"] == f"primitive{c}").to_numpy())[0]
        if not len(rows):
            raise ValueError(f"the table has no rows of kind primitive{c}")
        strongest = rows[np.argmax(df[f"pull{c}_mm"].to_numpy()[rows])]
        d = pts[strongest, -1] - ref
        out[f"cable{c}"] = float(np.degrees(np.arctan2(d[1], d[0])))
    return out


def direction_gaps(directions: dict[str, float]) -> dict[str, float]:
    """Pairwise angles between the three bend directions (deg, 0-180)."""
    d = directions
    return {
        "1-2": gap_deg(d["cable1"], d["cable2"]),
        "2-3": gap_deg(d["cable2"], d["cable3"]),
        "3-1": gap_deg(d["cable3"], d["cable1"]),
    }
