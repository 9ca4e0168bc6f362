"""Sweep executors: speed-up from 1 to 2 workers, local processes and Ray, against the limit.

Two sweeps of the workbook, each computed from scratch (a fresh ``data/`` every time):

* the soft snake grid (``octolib.snake.grid``): ``--gaits`` gaits of ``--steps`` control
  steps, ``--chunk`` gaits a chunk;
* walking trials of the biped (``octolib.biped.speed_trials``): ``--trials`` trials of one cycle.

For each: ``limit`` is the same work in one call in this process on one thread (for the grid,
one ``mujoco.rollout`` call over all gaits), then the executors ``local`` (1 worker = in this
process, 2 = worker processes) and ``ray`` (a local Ray with 2 CPUs, 1 and 2 tasks at once).
Executors are started and warmed up before timing (worker start-up is printed separately),
every configuration is repeated ``--repeats`` times and the median is reported.

Run: .venv/bin/python benchmarks/sweep_scaling.py [--repeats 3] [--gaits 16] [--steps 300]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

from octolib.biped import speed_trials
from octolib.core import sweep  # noqa: E402
from octolib.snake import grid as snake_grid
from octolib.snake import twin


def timed(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:  # nothing cached is reused
            os.environ["OCTOLIB_DATA"] = tmp
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--gaits", type=int, default=16)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--chunk", type=int, default=2)
    ap.add_argument("--trials", type=int, default=8)
    a = ap.parse_args()
    params = twin.SnakeParams()
    gaits = snake_grid.table1_gaits(2, 3, 3).sample(a.gaits, random_state=0)
    periods = [0.5]

    def grid(ex):
        snake_grid.grid("bench_grid", "soft", params, gaits, a.steps, a.chunk, ex, progress=False)

    def trials(ex):
        speed_trials.run_trials(["flat"], periods, a.trials, 0, 1, ex, progress=False)

    def grid_limit():
        with snake_grid.Engine("soft", params, nthread=1) as e:
            e.run(gaits, a.steps)

    def trials_limit():
        for k in range(a.trials):
            cfg = speed_trials.trial_config("flat", periods[0], k, 0, 1)
            speed_trials._one("flat", periods[0], k, cfg)

    t0 = time.perf_counter()
    ray2 = sweep.RayExecutor(workers=2)
    ray2.start_local()
    ray_start = time.perf_counter() - t0
    executors = {
        "local x1": sweep.LocalExecutor(1),
        "local x2": sweep.LocalExecutor(2),
        "ray x1": sweep.RayExecutor(workers=1),
        "ray x2": ray2,
    }
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:  # warm up: start the worker processes
        os.environ["OCTOLIB_DATA"] = tmp
        for name, ex in executors.items():
            if name != "local x1":  # in process: nothing to start
                trials(ex)
    print(
        f"start-up: local Ray {ray_start:.1f} s; warm-up of all executors "
        f"{time.perf_counter() - t0:.1f} s (not counted below)"
    )

    for label, fn, limit in (
        (
            f"snake grid, {a.gaits} soft gaits x {a.steps} steps, {a.chunk} a chunk",
            grid,
            grid_limit,
        ),
        (f"walking trials, {a.trials} x 1 cycle", trials, trials_limit),
    ):
        _compare(label, fn, limit, executors, a.repeats)
    for ex in executors.values():
        ex.close()


def _compare(label: str, fn, limit, executors: dict, repeats: int) -> None:
    """Print the median time of ``fn`` on each executor against the ``limit`` call's."""
    t_limit = timed(limit, repeats)
    res = {name: timed(lambda ex=ex: fn(ex), repeats) for name, ex in executors.items()}
    print(f"\n{label}\n  limit (one call, one thread, no sweep): {t_limit:.2f} s")
    for name, t in res.items():
        print(f"  {name:9s} {t:6.2f} s   {t_limit / t:4.2f}x the limit's speed")
    for kind in ("local", "ray"):
        print(f"  {kind}: 1 -> 2 workers speed-up {res[f'{kind} x1'] / res[f'{kind} x2']:.2f}x")


if __name__ == "__main__":
    main()
