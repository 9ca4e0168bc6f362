"""Benchmark: one stereo pair (render + SGBM + marker triangulation) and dataset throughput.

Run: .venv/bin/python benchmarks/stereo_pair.py [--repeats 10] [--poses 40] [--workers N]
Prints the median wall time of rendering a pair, measuring it (rectify, SGBM, markers,
triangulation), the marker-only path without SGBM, and the dataset collection rate in poses
per second with 1 worker and with every core.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

from octolib.arm import dataset as arm_dataset
from octolib.arm import stereo_measure, stereo_rig
from octolib.core import profiles, sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--poses", type=int, default=40)
    ap.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    args = ap.parse_args()
    P = profiles.get("quick")
    setup = arm_dataset.setup_for(P, seed=0)
    t0 = time.perf_counter()
    rendered = arm_dataset.calibrate_setup(setup, P.arm.calibration_views)
    print(
        f"calibration ({P.arm.calibration_views} views, render + calibrate): "
        f"{time.perf_counter() - t0:.2f} s"
    )
    calib = rendered.calib
    twin, scene = stereo_rig.build_scene(setup.arm, "air", setup.rig, setup.board)
    twin.settle([1.0, 2.0, 2.5])
    matcher = stereo_measure.sgbm_matcher(calib, (250.0, 550.0))
    rect = stereo_measure.Rectifier(calib)
    t_render, t_meas, t_tri = [], [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        left, right = scene.render_pair()
        t1 = time.perf_counter()
        stereo_measure.measure_pair(left, right, calib, matcher, rect)
        t2 = time.perf_counter()
        stereo_measure.measure_pair(left, right, calib, None)
        t3 = time.perf_counter()
        t_render.append(t1 - t0)
        t_meas.append(t2 - t1)
        t_tri.append(t3 - t2)
    w, h = setup.rig.width, setup.rig.height
    print(
        f"{w}x{h}: render pair {np.median(t_render) * 1e3:.1f} ms, "
        f"measure (rectify + SGBM + markers + triangulation) {np.median(t_meas) * 1e3:.1f} ms, "
        f"markers + triangulation only {np.median(t_tri) * 1e3:.1f} ms"
    )
    scene.close()
    poses = arm_dataset.poses_for(P.arm).sample(args.poses, random_state=0)
    for workers in sorted({1, args.workers}):
        executor = sweep.LocalExecutor(workers)
        with tempfile.TemporaryDirectory() as tmp:  # a fresh cache: nothing is reused
            os.environ["OCTOLIB_DATA"] = tmp
            t0 = time.perf_counter()
            arm_dataset.collect(poses, setup, calib, executor, progress=False)
            el = time.perf_counter() - t0
        executor.close()
        print(
            f"dataset: {args.poses} poses with {workers} worker(s): {el:.1f} s, "
            f"{args.poses / el:.2f} poses/s (includes worker start-up)"
        )


if __name__ == "__main__":
    main()
