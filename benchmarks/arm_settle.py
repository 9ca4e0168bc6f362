"""Benchmark: wall time to settle one arm pose (air and water), median of repeats.

Run: .venv/bin/python benchmarks/arm_settle.py [--repeats 5]
Prints, per medium and pose, the median wall time of ``ArmTwin.settle`` and the simulated time
it needed, plus the simulation speed in steps per second.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from octolib.arm import twin as arm_twin

POSES = {
    "zero pull": [2.5, 2.5, 2.5],
    "cable 1 full": [0.5, 2.5, 2.5],
    "cable 1 half": [1.5, 2.5, 2.5],
    "cables 2+3 full": [2.5, 0.5, 0.5],
    "mixed": [1.0, 1.7, 2.2],
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    for medium in ("air", "water"):
        twin = arm_twin.ArmTwin(medium=medium)
        walls, sims = [], []
        for name, x in POSES.items():
            w = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                res = twin.settle(x)
                w.append(time.perf_counter() - t0)
            walls.append(np.median(w))
            sims.append(res.sim_time_s)
            print(
                f"{medium:5s} {name:16s} settle {np.median(w) * 1e3:7.1f} ms wall "
                f"(sim {res.sim_time_s:.2f} s, settled={res.settled})"
            )
        steps = np.sum(sims) / twin.model.opt.timestep
        print(
            f"{medium:5s} median over poses {np.median(walls) * 1e3:.1f} ms/pose; "
            f"{steps / np.sum(walls):,.0f} steps/s (nv={twin.model.nv})"
        )


if __name__ == "__main__":
    main()
