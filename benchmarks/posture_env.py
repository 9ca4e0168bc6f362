"""Posture environment: steps per second against the bare forward-model call, wall time per
target of each controller (random, greedy, inverse, DQN) and of the lattice oracle inside the
model (its local search against scoring every reachable setting), and DQN training wall time
per 100k steps. Run: python benchmarks/posture_env.py
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np
import torch
from _timing import median_seconds

from octolib.arm import forward_model as fm
from octolib.arm import (
    posture,
    posture_compare,
    posture_dqn,
    posture_episodes,
    posture_oracle,
    posture_pool,
)


def main() -> None:
    torch.manual_seed(0)
    net = fm.MLP(7, 64)
    model = fm.ForwardModel(
        fm.MLPConfig(),
        np.full(3, 1.5),
        np.full(3, 0.5),
        np.zeros(15),
        np.full(15, 20.0),
        {k: v.detach() for k, v in net.state_dict().items()},
    )
    pool = np.random.default_rng(0).uniform(0, 32, (500, 3))
    env = posture.PostureEnv(model.predict, pool, None, model.y_mean, model.y_std)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    actions = rng.integers(0, 27, 5000)

    def run_steps() -> None:
        for a in actions:
            _, _, te, tr, _ = env.step(int(a))
            if te or tr:
                env.reset()

    per_step = median_seconds(run_steps, repeats=5) / len(actions)
    one = np.array([1.0, 1.5, 2.0])
    per_call = median_seconds(lambda: model.predict(one), number=5000)
    print(
        f"env: {1 / per_step:,.0f} steps/s; bare model call {1 / per_call:,.0f} calls/s "
        f"(env overhead {per_step / per_call:.1f}x the model call)"
    )

    os.environ["OCTOLIB_DATA"] = tempfile.mkdtemp()
    steps = 10_000

    def make():
        return posture.PostureEnv(model.predict, pool, None, model.y_mean, model.y_std)

    t0 = time.perf_counter()
    qpolicy, _ = posture_dqn.train_dqn(
        make, posture_dqn.DQNConfig(timesteps=steps), {"bench": 1}, progress=False
    )
    wall = time.perf_counter() - t0
    print(
        f"DQN training: {wall:.1f} s for {steps} steps -> "
        f"{wall * 100_000 / steps:.0f} s per 100k steps"
    )

    # controllers need a model whose markers move with the pulls: the analytic PCC stand-in
    pcc = posture.default_predict()
    y = pcc(posture.pulls_to_pulses(pool[:100]))
    targets = posture_pool.TargetPool(pool[:100], y, y, np.array(["bench"] * 100))
    episodes = posture_pool.episode_pairs(100, 100, 0)
    res = posture_compare.compare_on_model(
        pcc, qpolicy, y.mean(0), y.std(0), targets, episodes, posture.PostureTask(), seed=0
    )
    per = posture_episodes.summary(res)["median_ms_per_target"]
    print(
        "wall time per target on the PCC model (median ms; the DQN is untrained there): "
        + ", ".join(f"{c} {v:.1f}" for c, v in per.items())
    )
    few, task = episodes[:5], posture.PostureTask()
    local = median_seconds(
        lambda: posture_oracle.lattice_oracle(pcc, targets, few, task), repeats=3
    )
    full = median_seconds(
        lambda: posture_oracle.lattice_oracle(pcc, targets, few, task, radius_mm=None), repeats=1
    )
    print(
        f"lattice oracle per target (60 steps): local search {local / len(few) * 1e3:.0f} ms, "
        f"every reachable setting {full / len(few) * 1e3:.0f} ms ({full / local:.0f}x)"
    )


if __name__ == "__main__":
    main()
