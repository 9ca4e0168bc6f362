"""Gymnasium environments: steps per second of each registered id through ``gym.make`` (with
its wrappers), random actions, resets included, per wall-clock second and per CPU second of
this process (the second moves less when other jobs share the cores); the medians of
``--repeats`` runs are written to ``benchmarks/results/gym_envs.json``, which the README's
generated ``envs`` block quotes. Run: python benchmarks/gym_envs.py [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import gymnasium as gym

import octolib.envs  # noqa: F401  registers the ids
from octolib.core.readme import ENV_IDS

OUT = Path(__file__).resolve().parent / "results" / "gym_envs.json"


def steps_per_s(env_id: str, steps: int, repeats: int) -> tuple[float, float]:
    """(median steps per wall second, median steps per CPU second) over ``repeats`` runs."""
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    wall, cpu = [], []
    try:
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(steps):
                _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                if terminated or truncated:
                    env.reset()
            wall.append(steps / (time.perf_counter() - t0))
            cpu.append(steps / max(time.process_time() - c0, 1e-9))
    finally:
        env.close()
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps per run (default 2000)")
    parser.add_argument("--repeats", type=int, default=5, help="runs per env (default 5)")
    args = parser.parse_args()
    rates = {i: steps_per_s(i, args.steps, args.repeats) for i in ENV_IDS}
    for env_id, (wall, cpu) in rates.items():
        print(f"{env_id}: {wall:,.0f} steps per wall s, {cpu:,.0f} per CPU s")
    record = {
        "envs": {i: round(w) for i, (w, _) in rates.items()},
        "envs_cpu": {i: round(c) for i, (_, c) in rates.items()},
        "steps": args.steps,
        "repeats": args.repeats,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
        "load_average": round(os.getloadavg()[0], 1),
        "machine": f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}",
    }
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
