"""Throughput of the snake grid engine, medians over repeats.

Compares, on the same model and the same number of threads:
  * engine: ``octolib.snake.grid.Engine.run`` (controls, rollout in time blocks, metric reduction);
  * raw rollout: one ``mujoco.rollout`` call on precomputed controls, nothing else (the limit);
  * Python loop: a plain ``mj_step`` loop per gait with metrics in Python, as peer scripts do;
and the PPO environment's steps per second against raw control steps per second
(``mj_step`` x substeps, no observation or reward).

and, with ``--solvers``, raw rollout of the same gaits with the dense and the sparse
Jacobian and the Newton and PGS solvers (the twin uses the fastest: dense + PGS), and the
estimated time of the ``paper`` grid (3,600 gaits x 1,000 steps per robot) on N cores;
with ``--roots``, raw rollout of the twin (rooted at its middle slice) against the same robot
rooted at its head (``root_slice=0``, the former twin), with the speed each gives.

Usage: .venv/bin/python benchmarks/grid_throughput.py [--kind soft] [--gaits 8]
       [--steps 100] [--repeat 3] [--threads 2] [--solvers | --roots]
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import mujoco.rollout
import numpy as np

from octolib.snake import grid as snake_grid
from octolib.snake import metrics, twin
from octolib.snake import rl as snake_rl


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def python_loop(kind, params, gaits, steps):
    model = twin.build_model(kind, params)
    data = mujoco.MjData(model)
    ctrl = snake_grid.gait_controls(kind, params, gaits, steps, model)
    lay = metrics.sensor_layout(model)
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


def solvers(a, params, gaits) -> None:
    """Interleaved medians of raw rollout for each (Jacobian, solver) on one model."""
    J, S = mujoco.mjtJacobian, mujoco.mjtSolver
    model = twin.build_model(a.kind, params)
    ctrl = snake_grid.gait_controls(a.kind, params, gaits, a.steps, model)
    x0 = np.repeat(twin.initial_state(model)[None], len(gaits), axis=0)
    datas = [mujoco.MjData(model) for _ in range(a.threads)]
    pool = mujoco.rollout.Rollout(nthread=a.threads)
    combos = [
        (j, s) for j in (J.mjJAC_DENSE, J.mjJAC_SPARSE) for s in (S.mjSOL_NEWTON, S.mjSOL_PGS)
    ]
    times = {c: [] for c in combos}
    speed = {}
    for _ in range(a.repeat):
        for j, s in combos:
            model.opt.jacobian, model.opt.solver = j, s
            t = time.perf_counter()
            _, sens = pool.rollout(model, datas, x0, ctrl)
            times[(j, s)].append(time.perf_counter() - t)
            speed[(j, s)] = np.linalg.norm(sens[:, :: params.substeps, :2], axis=-1).mean()
    pool.close()
    nsteps = len(gaits) * ctrl.shape[1]
    ref = speed[(J.mjJAC_DENSE, S.mjSOL_PGS)]
    for (j, s), ts in times.items():
        rate = nsteps / statistics.median(ts)
        print(
            f"  {j.name:12s} {s.name:12s}: {rate:9.0f} physics steps/s on {a.threads} threads; "
            f"mean V {speed[(j, s)]:.6f} ({100 * (speed[(j, s)] / ref - 1):+.4f} % vs dense PGS)"
        )
    model.opt.jacobian, model.opt.solver = J.mjJAC_DENSE, S.mjSOL_PGS
    best = nsteps / statistics.median(times[(J.mjJAC_DENSE, S.mjSOL_PGS)]) / a.threads
    hours = 3600 * 1000 * params.substeps / best / 3600
    print(
        f"  paper grid ({a.kind}, 3,600 gaits x 1,000 steps): {hours:.2f} core-hours; "
        f"{hours / 2:.2f} h on 2 cores, {60 * hours / 64:.1f} min on a 64-core Ray cluster"
    )


def roots(a, params, gaits) -> None:
    """Interleaved medians of raw rollout of the mid-body-rooted twin and the head-rooted one."""
    models = {
        "middle": twin.build_model(a.kind, params),
        "head": twin.build_model(a.kind, params, root_slice=0),
    }
    pool = mujoco.rollout.Rollout(nthread=a.threads)
    jobs = {}
    for k, model in models.items():
        ctrl = snake_grid.gait_controls(a.kind, params, gaits, a.steps, model)
        x0 = np.repeat(twin.initial_state(model)[None], len(gaits), axis=0)
        jobs[k] = (model, [mujoco.MjData(model) for _ in range(a.threads)], x0, ctrl)
    times = {k: [] for k in jobs}
    speed = {}
    for _ in range(a.repeat):
        for k, (model, datas, x0, ctrl) in jobs.items():
            t = time.perf_counter()
            _, sens = pool.rollout(model, datas, x0, ctrl)
            times[k].append(time.perf_counter() - t)
            speed[k] = np.linalg.norm(sens[:, :: params.substeps, :2], axis=-1).mean()
    pool.close()
    nsteps = len(gaits) * jobs["head"][3].shape[1]
    for k, ts in times.items():
        print(
            f"  root at the {k:6s}: {nsteps / statistics.median(ts):9.0f} physics steps/s on "
            f"{a.threads} threads; mean V {speed[k]:.6f} "
            f"({100 * (speed[k] / speed['head'] - 1):+.3f} % vs head)"
        )
    ratio = statistics.median(times["head"]) / statistics.median(times["middle"])
    print(f"  middle root is {ratio:.2f}x the head-rooted chain's throughput")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kind", default="soft", choices=["soft", "rigid"])
    ap.add_argument("--gaits", type=int, default=8)
    ap.add_argument("--steps", type=int, default=100, help="control steps per gait")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--solvers", action="store_true", help="compare Jacobian and solver choices")
    ap.add_argument("--roots", action="store_true", help="compare the mid-body and head roots")
    a = ap.parse_args()
    params = twin.SnakeParams()
    gaits = snake_grid.table1_gaits(2, 3, 3).sample(a.gaits, random_state=0)
    if a.solvers:
        solvers(a, params, gaits)
        return
    if a.roots:
        roots(a, params, gaits)
        return

    engine = snake_grid.Engine(a.kind, params, a.threads)
    ctrl = snake_grid.gait_controls(a.kind, params, gaits, a.steps, engine.model)
    x0 = np.repeat(engine.x0[None], len(gaits), axis=0)
    pool = mujoco.rollout.Rollout(nthread=a.threads)
    datas = [mujoco.MjData(engine.model) for _ in range(a.threads)]
    # interleaved repeats (raw, engine, loop, raw, ...) so that load from other processes
    # on a shared machine hits all three alike; medians of each
    runs = {
        "raw": lambda: pool.rollout(engine.model, datas, x0, ctrl),
        "engine": lambda: engine.run(gaits, a.steps),
        "loop": lambda: python_loop(a.kind, params, gaits, a.steps),
    }
    times = {k: [] for k in runs}
    for _ in range(a.repeat):
        for k, fn in runs.items():
            times[k].append(median_time(fn, 1))
    t_raw, t_engine, t_loop = (statistics.median(times[k]) for k in ("raw", "engine", "loop"))
    pool.close()
    engine.close()

    def per_min(t):
        return 60 * len(gaits) / t

    print(
        f"{a.kind} robot, {len(gaits)} gaits x {a.steps} control steps "
        f"({a.steps * params.substeps} physics steps), {a.threads} threads, median of {a.repeat}"
    )
    print(f"  raw mujoco.rollout : {per_min(t_raw):8.1f} gaits/min")
    print(
        f"  octolib engine     : {per_min(t_engine):8.1f} gaits/min  "
        f"({t_raw / t_engine:.2f}x raw rollout; aim >= 0.9x)"
    )
    print(
        f"  Python mj_step loop: {per_min(t_loop):8.1f} gaits/min  "
        f"(engine is {t_loop / t_engine:.2f}x faster; aim >= 1.7x)"
    )

    n = a.steps * 2
    env = snake_rl.SnakeSwimEnv(a.kind, "R1", params=params, episode_steps=n + 1)
    env.reset(seed=0)
    act = np.full(5, 0.5)
    t_env = median_time(lambda: [env.step(act) for _ in range(n)], a.repeat)
    model = twin.build_model(a.kind, params)
    data = mujoco.MjData(model)
    data.ctrl[:] = 0.5 * params.torque_scale_nm

    def raw():
        for _ in range(n * params.substeps):
            mujoco.mj_step(model, data)

    t_sim = median_time(raw, a.repeat)
    print(
        f"  PPO env            : {n / t_env:8.1f} control steps/s  "
        f"({t_sim / t_env:.2f}x raw mj_step at {n / t_sim:.1f} control steps/s, one thread)"
    )


if __name__ == "__main__":
    main()
