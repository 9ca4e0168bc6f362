"""Every posture controller on the same episodes (notebook 03): inside the forward model
(:func:`compare_on_model`, with the :func:`~octolib.arm.posture_oracle.lattice_oracle`
ceiling) and closed loop on the twin through the stereo chain (:func:`closed_loop`, a
resumable, cached :class:`~octolib.core.sweep.Sweep`)."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pandas as pd

from octolib.arm import dataset as arm_dataset
from octolib.arm.pose_metrics import posture_error_mm
from octolib.arm.posture import PostureTask
from octolib.arm.posture_controllers import DQNController, QPolicy, make_controllers
from octolib.arm.posture_episodes import run_episode, run_episodes
from octolib.arm.posture_oracle import lattice_oracle
from octolib.arm.posture_plants import ModelPlant, StereoPlant
from octolib.arm.posture_pool import TargetPool
from octolib.core import cache, sweep


def _closed_loop_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Items ``(controller name, episode k)``: run each on the twin + stereo chain."""
    setup, calib, predict, qpolicy, y_mean, y_std, pool, episodes, task, seed = shared
    w = sweep.worker_state(
        ("arm_station", cache.config_hash({"setup": asdict(setup), "calib": calib})),
        lambda: arm_dataset._station(setup, calib),
    )
    plant = StereoPlant(w, seed)
    rows = []
    for name, k in chunk.items:
        ctrl = make_controllers(predict, qpolicy, y_mean, y_std, task.step_mm, seed)[name]
        i, j = episodes[k]
        row = run_episode(
            ctrl,
            plant,
            pool.pulls_mm[i],
            pool.measured_mm[j],
            task.success_mm,
            task.max_steps,
            episode=int(k),
        )
        rows.append(
            {
                "controller": name,
                **row,
                "failed_measurements": plant.failed,
                "true_final_error_mm": float(posture_error_mm(pool.true_mm[j], plant.true_mm)[0]),
            }
        )
    return pd.DataFrame(rows)


def closed_loop(
    setup,
    calib_arrays: dict,
    model,
    qpolicy: QPolicy,
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    seed: int,
    key: dict,
    executor=None,
    progress: bool = True,
) -> pd.DataFrame:
    """Every controller on the twin with the stereo chain in the loop, for each pair of
    ``episodes``; a resumable :class:`~octolib.core.sweep.Sweep` (one episode of one
    controller per item), cached under ``key`` (which must name the model, policy and pool).
    Rows as :func:`run_episodes`, plus ``failed_measurements`` and ``true_final_error_mm``
    (the twin's true markers against the target's true markers)."""
    names = list(
        make_controllers(model.predict, qpolicy, model.y_mean, model.y_std, task.step_mm, seed)
    )
    items = [(n, k) for k in range(len(episodes)) for n in names]
    shared = (
        setup,
        calib_arrays,
        model.predict,
        qpolicy,
        model.y_mean,
        model.y_std,
        pool,
        np.asarray(episodes),
        task,
        seed,
    )
    sw = sweep.Sweep(
        "posture_closed_loop",
        {
            **key,
            "episodes": np.asarray(episodes).tolist(),
            "task": asdict(task),
            "seed": seed,
            "calib": calib_arrays,
        },
        sweep.chunked(items, 1, seed),
        _closed_loop_chunk,
        shared=shared,
        desc=f"closed loop on the twin ({len(items)} episodes)",
    )
    df = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    order = {n: i for i, n in enumerate(names)}
    return df.sort_values(
        ["controller", "episode"], key=lambda s: s.map(order) if s.name == "controller" else s
    ).reset_index(drop=True)


def compare_on_model(
    predict,
    qpolicy: QPolicy | None,
    y_mean,
    y_std,
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    noise_mm: float = 0.0,
    max_steps: int | None = None,
    seed: int = 0,
    record: bool = False,
    oracle: "bool | pd.DataFrame" = True,
    extra_policies: dict[str, QPolicy] | None = None,
) -> pd.DataFrame:
    """Every controller of :func:`make_controllers` on the same ``episodes`` of ``pool`` inside
    the model (:class:`ModelPlant`, observation noise ``noise_mm`` per coordinate), budget
    ``max_steps`` (default the task's); rows of :func:`run_episodes` for all of them, then
    (``oracle``) the :func:`lattice_oracle` ceiling of the same episodes and budget (noise-free:
    the best a controller with these moves could reach). ``oracle`` may be the oracle rows of
    an earlier call on the same episodes and budget: its errors do not depend on the threshold
    or the noise, so they are judged again at this ``task.success_mm``. ``extra_policies``:
    more trained Q-networks, run as DQN controllers under their names (a variant's seeds)."""
    plant = ModelPlant(predict, noise_mm, seed)
    ctrls = make_controllers(predict, qpolicy, y_mean, y_std, task.step_mm, seed)
    for name, q in (extra_policies or {}).items():
        ctrls[name] = DQNController(q, y_mean, y_std, task.step_mm)
        ctrls[name].name = name
    runs = [
        run_episodes(
            c,
            plant,
            pool,
            episodes,
            task.success_mm,
            max_steps or task.max_steps,
            record=record,
        )
        for c in ctrls.values()
    ]
    if isinstance(oracle, pd.DataFrame):  # the same episodes and budget: judged again
        runs.append(oracle.assign(success=oracle["final_error_mm"] < task.success_mm))
    elif oracle:
        runs.append(lattice_oracle(predict, pool, episodes, task, max_steps))
    return pd.concat(runs, ignore_index=True)
