"""Benchmark: simulated seconds per wall-clock second for one biped walking run.

Usage: .venv/bin/python benchmarks/biped_walk.py [--cycles 2] [--period 0.5] [--floor flat]
       [--timestep 0.00025] [--integrator euler|implicitfast] [--repeat 3]
       [--reading tangent|chord] [--breakdown] [--clock wall|cpu]

Times :func:`octolib.biped.walking.run_walk` (model build, 1 s of standing, the gait, CoM
recording at 100 Hz; no rendering, no cache) and prints one line per repeat and the median.
Against the limit: a bare ``mj_step`` loop of the flat-floor model for as many steps (no servos,
no recording, no sand forces). On sand, against the obvious alternative: the same walk with
the explicit RFT force (``SandFeet(implicit=False)``, which is not timestep-converged) and
with the first implicit solve, which held the floor's contact force at its sand-free value
(``SandFeet(constraint_aware=False)``, wrong once a foot rests on the tank bottom), and,
with ``--breakdown``, one more walk with counters on the implicit sand force: the share of the
walk's time in ``SandFeet.apply``, in its mobility (MuJoCo's stages and factor) and in the RFT
element evaluations, and how many evaluations (each with its three finite-difference probes)
a step takes (the counters' own overhead is inside the shares).
"""

from __future__ import annotations

import argparse
import functools
import platform
import statistics
import time
from unittest import mock

import mujoco

from octolib.biped import legs, sand_feet, walking
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin

CLOCK = time.perf_counter  # --clock cpu: time.process_time (this process's CPU time)


def _walk_rate(cfg: walking.WalkConfig) -> tuple[float, float]:
    t0 = CLOCK()
    run = walking.run_walk(cfg)
    return run.sim_s / (CLOCK() - t0), run.sim_s


def _bare_rate(cfg: walking.WalkConfig, sim_s: float) -> float:
    twin = biped_twin.BipedTwin(cfg.params, "flat", cfg.timestep_s, integrator=cfg.integrator)
    m, d = twin.model, twin.data
    n = int(round(sim_s / m.opt.timestep))
    t0 = CLOCK()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return sim_s / (CLOCK() - t0)


def _sand_breakdown(cfg: walking.WalkConfig) -> str:
    """One sand walk with timers on the implicit force's parts; a line of shares."""
    spent = {"apply": 0.0, "mobility": 0.0, "rft": 0.0}
    calls = {"apply": 0, "rft": 0}

    def timed(key, fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            t0 = CLOCK()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[key] += CLOCK() - t0
                if key in calls:
                    calls[key] += 1

        return wrapper

    with (
        mock.patch.object(sand_feet.SandFeet, "apply", timed("apply", sand_feet.SandFeet.apply)),
        mock.patch.object(
            sand_feet.SandFeet, "mobility", timed("mobility", sand_feet.SandFeet.mobility)
        ),
        mock.patch.object(sand_feet, "_rft_grid", timed("rft", sand_feet._rft_grid)),
    ):
        t0 = CLOCK()
        walking.run_walk(cfg)
        wall = CLOCK() - t0
    steps = max(calls["apply"], 1)
    return (
        f"sand breakdown: apply {spent['apply'] / wall:.0%} of the walk "
        f"({1e3 * spent['apply'] / steps:.2f} ms a step), of which mobility "
        f"{spent['mobility'] / wall:.0%} and RFT evaluations {spent['rft'] / wall:.0%}; "
        f"{calls['rft'] / steps:.2f} evaluations a step"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=2)
    ap.add_argument("--period", type=float, default=0.5)
    ap.add_argument("--floor", default="flat")
    ap.add_argument("--timestep", type=float, default=biped_params.DEFAULT_TIMESTEP_S)
    ap.add_argument(
        "--integrator", default=biped_params.DEFAULT_INTEGRATOR, choices=biped_params.INTEGRATORS
    )
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--breakdown", action="store_true", help="sand: time the force's parts")
    ap.add_argument(
        "--clock",
        default="wall",
        choices=("wall", "cpu"),
        help="cpu: this process's CPU time, steadier than wall time on a shared machine",
    )
    ap.add_argument(
        "--reading",
        default=legs.DEFAULT_BEND_READING,
        choices=legs.BEND_READINGS,
        help="which reading of the 25 deg bend the leg's cables are fitted to",
    )
    a = ap.parse_args()
    global CLOCK
    CLOCK = time.process_time if a.clock == "cpu" else time.perf_counter
    cfg = walking.WalkConfig(
        floor=a.floor,
        period_s=a.period,
        cycles=a.cycles,
        timestep_s=a.timestep,
        integrator=a.integrator,
        params=biped_params.params_for_reading(a.reading),
    )
    print(
        f"biped walk: floor {a.floor}, T {a.period} s, {a.cycles} cycles, "
        f"dt {a.timestep * 1e3:g} ms ({a.integrator}), {a.reading} reading, "
        f"mujoco {mujoco.__version__}, {platform.processor() or platform.machine()}, "
        f"{a.clock} clock"
    )
    walk, bare, explicit, blind = [], [], [], []
    for i in range(a.repeat):
        rate, sim_s = _walk_rate(cfg)
        walk.append(rate)
        bare.append(_bare_rate(cfg, sim_s))
        line = (
            f"  run {i + 1}: {rate:.2f} sim-s per clock-s ({rate / a.timestep:.0f} steps/s); "
            f"bare mj_step loop {bare[-1]:.2f}"
        )
        if a.floor == "sand":
            with mock.patch.object(
                sand_feet, "SandFeet", functools.partial(sand_feet.SandFeet, implicit=False)
            ):
                explicit.append(_walk_rate(cfg)[0])
            with mock.patch.object(
                sand_feet, "SandFeet", functools.partial(sand_feet.SandFeet, constraint_aware=False)
            ):
                blind.append(_walk_rate(cfg)[0])
            line += f"; explicit sand {explicit[-1]:.2f}; contact held {blind[-1]:.2f}"
        print(line)
    med = statistics.median
    print(
        f"median: {med(walk):.2f} sim-s per clock-s, {med(walk) / med(bare):.2f}x the bare loop"
        + (
            f", {med(walk) / med(explicit):.2f}x the explicit sand force, "
            f"{med(walk) / med(blind):.2f}x the solve with the contact held"
            if explicit
            else ""
        )
    )
    if a.breakdown and a.floor == "sand":
        print(_sand_breakdown(cfg))


if __name__ == "__main__":
    main()
