"""Measurement: what a stereo pair of two nearby poses can still hide.

Run: .venv/bin/python benchmarks/stereo_nearby_pairs.py [--poses 6] [--seed 44]
The left image of a pose p (pulses drawn uniformly in 0.8-2.2 ms) with the right image of
p + delta on one or two cables (delta 0.05, 0.1, 0.2 ms; six cable choices each). For each
delta it prints how many pairs the default :func:`octolib.arm.stereo_measure.measure_pair` (chain
spacing check on) measures ``usable``, the tip error of those against the true markers of p,
and the same with ``expected_mm`` (the twin's markers for the commanded pulses p, within
:data:`~octolib.arm.stereo_measure.MAX_EXPECTED_DIFF_MM`). True pairs are measured alongside.
About 100 s on one core.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from octolib.arm import stereo_board, stereo_measure, stereo_rig
from octolib.arm import twin as arm

MOVES = [(0,), (1,), (2,), (0, 1), (1, 2), (0, 2)]
DELTAS_MS = (0.05, 0.1, 0.2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--poses", type=int, default=6)
    ap.add_argument("--seed", type=int, default=44)
    args = ap.parse_args()
    t0 = time.time()
    board = stereo_board.Chessboard()
    tw, sc = stereo_rig.build_scene(arm.ArmParams(), "air", stereo_board.StereoRig(), board)
    cal = stereo_rig.calibrate_rendered(sc, board, n_views=5, seed=2)
    poses = np.random.default_rng(args.seed).uniform(0.8, 2.2, size=(args.poses, 3))
    true_rows, rows = [], {d: [] for d in DELTAS_MS}
    try:
        for p in poses:
            res = tw.settle(p)
            left, right = sc.render_pair()
            m = stereo_measure.measure_pair(left, right, cal.calib, expected_mm=res.markers_mm)
            true_rows.append((m.usable, np.linalg.norm(m.markers_mm[-1] - res.markers_mm[-1])))
            for d in DELTAS_MS:
                for cables in MOVES:
                    q = p.copy()
                    q[list(cables)] += d
                    tw.settle(q)
                    _, right_q = sc.render_pair()
                    plain = stereo_measure.measure_pair(left, right_q, cal.calib)
                    model = stereo_measure.measure_pair(
                        left, right_q, cal.calib, expected_mm=res.markers_mm
                    )
                    tip = float(np.linalg.norm(plain.markers_mm[-1] - res.markers_mm[-1]))
                    rows[d].append((plain.usable, model.usable, tip))
    finally:
        sc.close()
    ok = sum(u for u, _ in true_rows)
    worst = max(e for _, e in true_rows)
    print(f"true pairs: {ok}/{len(true_rows)} usable, tip error at most {worst:.2f} mm")
    for d, v in rows.items():
        a = np.array(v, dtype=float)
        plain, model = a[a[:, 0] == 1], a[a[:, 1] == 1]
        print(
            f"delta {d} ms: {len(a)} pairs; default usable {len(plain)}, their tip error "
            f"median {np.median(plain[:, 2]) if len(plain) else np.nan:.1f} / max "
            f"{plain[:, 2].max() if len(plain) else np.nan:.1f} mm; with expected_mm usable "
            f"{len(model)}, their tip error max "
            f"{model[:, 2].max() if len(model) else np.nan:.1f} mm"
        )
    print(f"wall {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
