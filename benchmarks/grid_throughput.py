"""Throughput of the snake grid engine (issue 6), medians over repeats.

Compares, on the same model and the same number of threads:
  * engine: ``octolib.snake.grid.Engine.run`` (controls, rollout in time blocks, metric reduction);
  * raw rollout: one ``mujoco.rollout`` call on precomputed controls, nothing else (the limit);
  * Python loop: a plain ``mj_step`` loop per gait with metrics in Python, as peer scripts do;
and the PPO environment's steps per second against raw control steps per second
(``mj_step`` x substeps, no observation or reward).

Usage: .venv/bin/python benchmarks/grid_throughput.py [--kind soft] [--gaits 8]
       [--steps 100] [--repeat 3] [--threads 2]
"""
from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import mujoco.rollout
import numpy as np

from octolib.snake import twin as snake, grid as snake_grid, rl as snake_rl


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def python_loop(kind, params, gaits, steps):
    model = snake.build_model(kind, params)
    data = mujoco.MjData(model)
    ctrl = snake_grid.gait_controls(kind, params, gaits, steps, model)
    lay = snake.sensor_layout(model)
    for g in range(len(gaits)):
        mujoco.mj_resetData(model, data)
        speed, power = [], []
        for k in range(ctrl.shape[1]):
            data.ctrl[:] = ctrl[g, k]
            mujoco.mj_step(model, data)
            power.append(np.abs(data.sensordata[lay.force] * data.sensordata[lay.velocity]).sum())
            if k % params.substeps == 0:
                speed.append(np.hypot(*data.sensordata[:2]))
        float(np.mean(speed)), float(np.mean(power))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kind", default="soft", choices=["soft", "rigid"])
    ap.add_argument("--gaits", type=int, default=8)
    ap.add_argument("--steps", type=int, default=100, help="control steps per gait")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    params = snake.SnakeParams()
    gaits = snake_grid.table1_gaits(2, 3, 3).sample(a.gaits, random_state=0)

    engine = snake_grid.Engine(a.kind, params, a.threads)
    ctrl = snake_grid.gait_controls(a.kind, params, gaits, a.steps, engine.model)
    x0 = np.repeat(engine.x0[None], len(gaits), axis=0)
    pool = mujoco.rollout.Rollout(nthread=a.threads)
    datas = [mujoco.MjData(engine.model) for _ in range(a.threads)]
    # interleaved repeats (raw, engine, loop, raw, ...) so that load from other processes
    # on a shared machine hits all three alike; medians of each
    runs = {"raw": lambda: pool.rollout(engine.model, datas, x0, ctrl),
            "engine": lambda: engine.run(gaits, a.steps),
            "loop": lambda: python_loop(a.kind, params, gaits, a.steps)}
    times = {k: [] for k in runs}
    for _ in range(a.repeat):
        for k, fn in runs.items():
            times[k].append(median_time(fn, 1))
    t_raw, t_engine, t_loop = (statistics.median(times[k]) for k in ("raw", "engine", "loop"))
    pool.close()
    engine.close()
    per_min = lambda t: 60 * len(gaits) / t
    print(f"{a.kind} robot, {len(gaits)} gaits x {a.steps} control steps "
          f"({a.steps * params.substeps} physics steps), {a.threads} threads, median of {a.repeat}")
    print(f"  raw mujoco.rollout : {per_min(t_raw):8.1f} gaits/min")
    print(f"  octolib engine     : {per_min(t_engine):8.1f} gaits/min  "
          f"({t_raw / t_engine:.2f}x raw rollout; aim >= 0.9x)")
    print(f"  Python mj_step loop: {per_min(t_loop):8.1f} gaits/min  "
          f"(engine is {t_loop / t_engine:.2f}x faster; aim >= 1.7x)")

    n = a.steps * 2
    env = snake_rl.SnakeSwimEnv(a.kind, snake_rl.RewardConfig(), params, episode_steps=n + 1)
    env.reset(seed=0)
    act = np.full(5, 0.5)
    t_env = median_time(lambda: [env.step(act) for _ in range(n)], a.repeat)
    model = snake.build_model(a.kind, params)
    data = mujoco.MjData(model)
    data.ctrl[:] = 0.5 * params.torque_scale_nm

    def raw():
        for _ in range(n * params.substeps):
            mujoco.mj_step(model, data)

    t_sim = median_time(raw, a.repeat)
    print(f"  PPO env            : {n / t_env:8.1f} control steps/s  "
          f"({t_sim / t_env:.2f}x raw mj_step at {n / t_sim:.1f} control steps/s, one thread)")


if __name__ == "__main__":
    main()
