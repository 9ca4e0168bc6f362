"""SnakeSwim env and PPO training throughput, as ratios: the env's control steps/s against
raw ``mj_step`` on the same model (same physics steps), PPO training env steps/s against a
bare rollout of the same model through the same vectorised envs (policy forward + env step,
no learning), and what the paper's budget (500 iterations, 2,048,000 steps) would cost at
the training rate. Medians over ``--repeat``; one thread; run next to other work, so quote
the load average it prints. Run: python benchmarks/ppo_env.py [--robots soft rigid]
"""

from __future__ import annotations

import argparse
import os
import statistics

import mujoco
import numpy as np
from _timing import median_seconds

from octolib.snake import ppo_train, rl, twin


def env_rates(kind: str, n: int, repeat: int) -> tuple[float, float]:
    params = twin.SnakeParams()
    env = rl.SnakeSwimEnv(kind, "R2", params=params, episode_steps=10**9)
    env.reset(seed=0)
    acts = 0.3 * np.sin(0.5 * np.arange(n)[:, None] + np.arange(5))
    t_env = median_seconds(lambda: [env.step(a) for a in acts], repeat)
    model = twin.build_model(kind, params)
    data = mujoco.MjData(model)
    data.ctrl[:] = 0.3 * params.torque_scale_nm

    def raw():
        for _ in range(n * params.substeps):
            mujoco.mj_step(model, data)

    t_raw = median_seconds(raw, repeat)
    return n / t_env, n / t_raw


def ppo_rates(kind: str, iterations: int, n_steps: int, repeat: int) -> tuple[float, float]:
    hyper = ppo_train.Hyper(n_steps=n_steps)
    train, roll = [], []
    for r in range(repeat):
        tr = ppo_train.Trainer(ppo_train.Run(kind, "R2", r), hyper=hyper)
        tr.learn(iterations * hyper.iteration_steps, checkpoint_every=iterations)
        train.append(tr.steps_per_s())
        roll.append(tr.rollout_steps_per_s(hyper.iteration_steps))
        tr.close()
    return statistics.median(train), statistics.median(roll)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--robots", nargs="+", default=["soft", "rigid"])
    ap.add_argument("--steps", type=int, default=200, help="env steps per timing")
    ap.add_argument("--iterations", type=int, default=2, help="PPO iterations per timing")
    ap.add_argument("--n-steps", type=int, default=256, help="steps per env and iteration")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}; {ppo_train.Hyper().n_envs} envs per training")
    budget = 500 * ppo_train.Hyper().iteration_steps
    for kind in a.robots:
        env_sps, raw_sps = env_rates(kind, a.steps, a.repeat)
        train_sps, roll_sps = ppo_rates(kind, a.iterations, a.n_steps, a.repeat)
        print(f"{kind}:")
        print(
            f"  env                : {env_sps:8.0f} control steps/s "
            f"({env_sps / raw_sps:.2f}x raw mj_step at {raw_sps:.0f})"
        )
        print(
            f"  PPO training       : {train_sps:8.0f} env steps/s "
            f"({train_sps / roll_sps:.2f}x a bare rollout of the model at {roll_sps:.0f})"
        )
        print(
            f"  paper budget       : {budget:,} steps = {budget / train_sps / 3600:.1f} h per run "
            f"at this rate (one process; x12 for 2 robots x 2 rewards x 3 seeds)"
        )


if __name__ == "__main__":
    main()
