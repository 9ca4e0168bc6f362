"""Notebook 06's PPO sweep: every (robot, reward, seed) training of
:mod:`octolib.snake.ppo_train` as one chunk of an :mod:`octolib.core.sweep` (in parallel, one
per core), cached in ``data/`` with its policy tensors, and the zero-torque and random
baselines tested like the policies."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pandas as pd

from octolib.core import cache, sweep
from octolib.snake import rl, twin
from octolib.snake.ppo_train import FORMAT, Hyper, Run, load_policy, train


def _ppo_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> sweep.Part:
    """One PPO training (items: a single (robot, reward kind, seed)); the model comes back
    as a file for ``data/`` so that it lands on the driver's disk, not a worker's."""
    import tempfile

    params, timesteps, episode_steps, test_steps = shared
    ((kind, rk, s),) = chunk.items
    run = Run(kind, rk, s, episode_steps=episode_steps)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.pt"
        df = train(run, params, timesteps, test_steps, model_path=path)
        model = path.read_bytes()
    df["model_sha256"] = hashlib.sha256(model).hexdigest()  # the driver commits only this file
    return sweep.Part(df, {f"{model_file_stem(chunk.items[0], shared)}.incoming": model})


def model_config(run: tuple, shared: tuple) -> dict:
    """The cache configuration of one training (robot, reward kind, seed) and its sizes."""
    params, timesteps, episode_steps, test_steps = shared
    kind, rk, s = run
    return {
        "kind": kind,
        "reward": rl.default_reward(rk).as_dict(),
        "params": params.as_dict(),
        "hyper": Hyper().as_dict(),
        "timesteps": timesteps,
        "episode_steps": episode_steps,
        "test_steps": test_steps,
        "seed": s,
        "env": rl.ENV_ID,
        "format": FORMAT,
    }


def model_entry(run: tuple, shared: tuple):
    """The :func:`octolib.core.cache.entry` (``snake_ppo_model-<key>.pt`` plus sidecar) of one
    training's policy tensors."""
    return cache.entry("snake_ppo_model", model_config(run, shared), "pt", system="snake")


def model_file_stem(run: tuple, shared: tuple) -> str:
    """Name stem under which a worker returns one training's policy tensors (the driver then
    commits them to :func:`model_entry`)."""
    return f"snake_ppo_incoming-{cache.config_hash(model_config(run, shared))}"


def _commit_models(runs: list[tuple], shared: tuple, results: pd.DataFrame) -> None:
    """Move the policies the workers returned into their cache entries (with sidecars). An
    ``.incoming`` file is committed only when its sha256 is the one its training's rows
    record (``model_sha256``) and the entry is not already whole; any other is reported in
    one line and removed, never used."""
    from octolib.core import paths

    for run in runs:
        raw = paths.data_dir() / f"{model_file_stem(run, shared)}.incoming"
        e = model_entry(run, shared)
        with e.lock():
            odd = cache.odd_file(raw)
            if odd is not None:
                cache.report_damage(raw.name, f"is {odd}", f"moved to {cache.move_aside(raw)}")
                continue
            if not raw.exists():
                continue
            mine = results[
                (results.robot == run[0]) & (results.reward == run[1]) & (results.seed == run[2])
            ]
            want = set(mine["model_sha256"]) if "model_sha256" in mine else set()
            data = raw.read_bytes()
            if hashlib.sha256(data).hexdigest() not in want:
                cache.report_damage(
                    raw.name,
                    "not the policy this training returned (its sha256 is not the one its "
                    "rows record)",
                    "removed, not used",
                )
            elif not e.exists():
                e.commit(
                    lambda p, d=data: p.write_bytes(d),
                    extra={"robot": run[0], "reward": run[1], "seed": run[2]},
                )
            raw.unlink(missing_ok=True)


def saved_policy(run: tuple, sizes, params: twin.SnakeParams = twin.SnakeParams()):
    """The trained policy of ``run`` (robot, reward kind, seed) at ``sizes`` from its cache
    entry (:func:`load_policy`), or None if it is not there."""
    shared = (params, sizes.ppo_timesteps, sizes.ppo_episode_steps, sizes.control_steps)
    e = model_entry(run, shared)
    return load_policy(e.path, run[0], params) if e.exists() else None


def ppo_results(
    sizes,
    params: twin.SnakeParams = twin.SnakeParams(),
    seed: int = 0,
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """PPO for both robots, both rewards and ``sizes.ppo_seeds`` seeds (from ``seed``): one
    training a chunk of an :mod:`octolib.core.sweep` on ``executor`` (trainings run in
    parallel, one per core; each steps its ``n_envs`` environments in its own process),
    cached in ``data/`` (the policies as tensors in :func:`model_entry`). Also the baselines
    (``what`` = "zero torque", "random") of each robot, tested like the policies."""
    runs = [
        (kind, rk, s)
        for kind in ("soft", "rigid")
        for rk in ("R1", "R2")
        for s in range(seed, seed + sizes.ppo_seeds)
    ]
    shared = (params, sizes.ppo_timesteps, sizes.ppo_episode_steps, sizes.control_steps)
    config = {
        "runs": runs,
        "rewards": {rk: rl.default_reward(rk).as_dict() for rk in ("R1", "R2")},
        "params": params.as_dict(),
        "hyper": Hyper().as_dict(),
        "timesteps": sizes.ppo_timesteps,
        "episode_steps": sizes.ppo_episode_steps,
        "test_steps": sizes.control_steps,
        "env": rl.ENV_ID,
        "format": FORMAT,
    }
    sw = sweep.Sweep(
        "snake_ppo",
        config,
        sweep.chunked(runs, 1, seed),
        _ppo_chunk,
        shared,
        desc=f"PPO trainings ({len(runs)})",
    )
    out = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    _commit_models(runs, shared, out)
    out = out.drop(columns="model_sha256", errors="ignore")
    return pd.concat([out, baselines(params, sizes.control_steps, seed)], ignore_index=True)


def baselines(params: twin.SnakeParams, test_steps: int, seed: int = 0) -> pd.DataFrame:
    """Zero-torque and random-policy test rows of both robots (cached in ``data/``)."""
    return cache.frame(
        "snake_ppo_baselines",
        {"params": params.as_dict(), "steps": test_steps, "seed": seed, "env": rl.ENV_ID},
        lambda: pd.DataFrame(
            [r for k in ("soft", "rigid") for r in rl.baselines(k, params, test_steps, seed)]
        ),
    )
