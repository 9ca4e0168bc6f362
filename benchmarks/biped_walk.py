"""Benchmark: simulated seconds per wall-clock second for one biped walking run.

Usage: .venv/bin/python benchmarks/biped_walk.py [--cycles 2] [--period 0.5] [--floor flat]
       [--timestep 0.001] [--repeat 3] [--reading tangent|chord]

Times :func:`octolib.biped.walking.run_walk` (model build, 1 s of standing, the gait, CoM
recording at 100 Hz; no rendering, no cache) and prints one line per repeat and the median.
Against the limit: a bare ``mj_step`` loop of the flat-floor model for as many steps (no servos,
no recording, no sand forces). On sand, against the obvious alternative: the same walk with
the explicit RFT force (``SandFeet(implicit=False)``, which is not timestep-converged).
"""

from __future__ import annotations

import argparse
import functools
import platform
import statistics
import time
from unittest import mock

import mujoco

from octolib.biped import sand, walking
from octolib.biped import twin as biped


def _walk_rate(cfg: walking.WalkConfig) -> tuple[float, float]:
    t0 = time.perf_counter()
    run = walking.run_walk(cfg)
    return run.sim_s / (time.perf_counter() - t0), run.sim_s


def _bare_rate(cfg: walking.WalkConfig, sim_s: float) -> float:
    twin = biped.BipedTwin(cfg.params, "flat", cfg.timestep_s)
    m, d = twin.model, twin.data
    n = int(round(sim_s / m.opt.timestep))
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return sim_s / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=2)
    ap.add_argument("--period", type=float, default=0.5)
    ap.add_argument("--floor", default="flat")
    ap.add_argument("--timestep", type=float, default=1e-3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--reading",
        default=biped.DEFAULT_BEND_READING,
        choices=biped.BEND_READINGS,
        help="which reading of the 25 deg bend the leg's cables are fitted to",
    )
    a = ap.parse_args()
    cfg = walking.WalkConfig(
        floor=a.floor,
        period_s=a.period,
        cycles=a.cycles,
        timestep_s=a.timestep,
        params=biped.params_for_reading(a.reading),
    )
    print(
        f"biped walk: floor {a.floor}, T {a.period} s, {a.cycles} cycles, "
        f"dt {a.timestep * 1e3:g} ms, {a.reading} reading, "
        f"mujoco {mujoco.__version__}, {platform.processor() or platform.machine()}"
    )
    walk, bare, explicit = [], [], []
    for i in range(a.repeat):
        rate, sim_s = _walk_rate(cfg)
        walk.append(rate)
        bare.append(_bare_rate(cfg, sim_s))
        line = (
            f"  run {i + 1}: {rate:.2f} sim-s per wall-s ({rate / a.timestep:.0f} steps/s); "
            f"bare mj_step loop {bare[-1]:.2f}"
        )
        if a.floor == "sand":
            with mock.patch.object(
                sand, "SandFeet", functools.partial(sand.SandFeet, implicit=False)
            ):
                explicit.append(_walk_rate(cfg)[0])
            line += f"; explicit sand {explicit[-1]:.2f}"
        print(line)
    med = statistics.median
    print(
        f"median: {med(walk):.2f} sim-s per wall-s, {med(walk) / med(bare):.2f}x the bare loop"
        + (f", {med(walk) / med(explicit):.2f}x the explicit sand force" if explicit else "")
    )


if __name__ == "__main__":
    main()
