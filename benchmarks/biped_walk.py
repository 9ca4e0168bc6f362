"""Benchmark: simulated seconds per wall-clock second for one biped walking run.

Usage: .venv/bin/python benchmarks/biped_walk.py [--cycles 2] [--period 0.5] [--floor flat]
       [--timestep 0.001] [--repeat 3] [--reading tangent|chord]

Times :func:`octolib.biped.walking.run_walk` (model build, 1 s of standing, the gait, CoM
recording at 100 Hz; no rendering, no cache) and prints one line per repeat and the best.
"""
from __future__ import annotations

import argparse
import platform
import time

import mujoco

from octolib.biped import twin as biped, walking


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=2)
    ap.add_argument("--period", type=float, default=0.5)
    ap.add_argument("--floor", default="flat")
    ap.add_argument("--timestep", type=float, default=1e-3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--reading", default=biped.DEFAULT_BEND_READING, choices=biped.BEND_READINGS,
                    help="which reading of the 25 deg bend the leg's cables are fitted to")
    a = ap.parse_args()
    cfg = walking.WalkConfig(floor=a.floor, period_s=a.period, cycles=a.cycles,
                             timestep_s=a.timestep, params=biped.params_for_reading(a.reading))
    print(f"biped walk: floor {a.floor}, T {a.period} s, {a.cycles} cycles, dt {a.timestep * 1e3:g} ms, {a.reading} reading, "
          f"mujoco {mujoco.__version__}, {platform.processor() or platform.machine()}")
    best = 0.0
    for i in range(a.repeat):
        t0 = time.perf_counter()
        run = walking.run_walk(cfg)
        wall = time.perf_counter() - t0
        rate = run.sim_s / wall
        best = max(best, rate)
        print(f"  run {i + 1}: {run.sim_s:.2f} sim-s in {wall:.2f} wall-s = {rate:.2f} sim-s per wall-s"
              f" ({run.sim_s / a.timestep / wall:.0f} steps/s), stable {run.stable}")
    print(f"best: {best:.2f} sim-s per wall-s")


if __name__ == "__main__":
    main()
