"""PPO at the paper's budget on record in ``data/paper/snake_ppo/``.

``python -m octolib.snake.ppo_record`` trains every (robot, reward, seed) asked for up to
``--timesteps`` (default the paper's 500 iterations, 2,048,000 steps) with
:class:`octolib.snake.ppo_train.Trainer`, checkpointing every ``--checkpoint-every``
iterations under ``data/snake_ppo_checkpoints/`` (not tracked); rerun the same command and it
resumes. After every checkpoint it rewrites the run's record, so an interrupted run leaves
its finished part on record, marked ``partial``, with a copy of its checkpoint
(``checkpoint.pt``): a fresh clone of a committed partial record resumes from it::

    data/paper/snake_ppo/<robot>_<reward>_s<seed>/curve.parquet   one row per iteration
    data/paper/snake_ppo/<robot>_<reward>_s<seed>/policy.pt       policy tensors (no pickle)
    data/paper/snake_ppo/<robot>_<reward>_s<seed>/record.json     test metrics, plateau,
        steps/s, provenance: commit, env version (:func:`env_version`), twin version
        (:func:`octolib.snake.paper_grid.twin_version`), params, hyperparameters, versions;
        signed with its own checksum (:mod:`octolib.core.sidecar`)

:func:`load` reads all runs back for notebook 06, each flagged ``current`` when its twin
and env versions are this checkout's; a stale record is shown, not judged. The command runs
on whatever twin the checkout has, so after a twin change the same command (with
``--fresh``, which drops old checkpoints of other twin versions) repeats the record.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from octolib.core import cache, paths, progress, sidecar
from octolib.snake import paper_grid, ppo_sweep, ppo_train, rl, twin

PAPER_ITERATIONS = 500
FINGERPRINT_STEPS = 20
_env_version: list[str] = []


def record_dir() -> Path:
    return paper_grid.record_dir() / "snake_ppo"


def env_version() -> str:
    """12-hex-digit sha256 of what the env and the training do, not of their source text (so
    a comment does not stale the record, a changed reward, observation, reset or
    hyperparameter does): the env id, :class:`~octolib.snake.ppo_train.Hyper`, and a
    fingerprint rollout of both robots under both rewards (``FINGERPRINT_STEPS`` steps of a
    fixed action sequence from ``reset(seed=0)``; observations and rewards to 6 significant
    digits). The twin's own version is recorded beside it."""
    if not _env_version:
        h = hashlib.sha256(rl.ENV_ID.encode())
        h.update(json.dumps(ppo_train.Hyper().as_dict(), sort_keys=True).encode())
        for robot in ("soft", "rigid"):
            for rk in ("R1", "R2"):
                env = rl.SnakeSwimEnv(robot, rk, episode_steps=FINGERPRINT_STEPS)
                obs, _ = env.reset(seed=0)
                vals = [*obs]
                for k in range(FINGERPRINT_STEPS):
                    obs, r, *_ = env.step(0.5 * np.sin(0.7 * k + np.arange(twin.N_SEGMENTS)))
                    vals += [*obs, r]
                h.update(" ".join(f"{v:.6g}" for v in vals).encode())
        _env_version.append(h.hexdigest()[:12])
    return _env_version[0]


def _git(*args: str) -> str:
    try:
        out = subprocess.run(
            ["git", *args], cwd=paths.PACKAGE_ROOT, capture_output=True, text=True, timeout=10
        )
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


CHECKPOINT = "checkpoint.pt"  # a partial run's resumable state, kept beside its record


def checkpoint_key(run: ppo_train.Run, params: twin.SnakeParams, hyper: ppo_train.Hyper) -> str:
    """What a checkpoint belongs to: the run, the twin's parameters, the hyperparameters and
    the twin's and env's versions."""
    return cache.config_hash(
        {
            "run": run.__dict__,
            "params": params.as_dict(),
            "hyper": hyper.as_dict(),
            "twin": paper_grid.twin_version(),
            "env": env_version(),
        }
    )


def variant(hyper: ppo_train.Hyper) -> str:
    """The hyperparameters in which ``hyper`` differs from :class:`~octolib.snake.ppo_train.Hyper`'s
    defaults, as a folder suffix (``"_log_std_init-4"``); "" for the defaults (the paper's
    settings as we read them). A variant is our change and is recorded beside the runs it
    varies, never in their place."""
    base = ppo_train.Hyper().as_dict()
    return "".join(f"_{k}{v:g}" for k, v in hyper.as_dict().items() if v != base[k])


def record_label(run: ppo_train.Run, hyper: ppo_train.Hyper = ppo_train.Hyper()) -> str:
    """The run's folder name under :func:`record_dir`: its label and :func:`variant`."""
    return run.label + variant(hyper)


def checkpoint_path(run: ppo_train.Run, params: twin.SnakeParams, hyper: ppo_train.Hyper) -> Path:
    folder = paths.data_dir() / "snake_ppo_checkpoints"
    folder.mkdir(parents=True, exist_ok=True)
    return folder / f"{record_label(run, hyper)}-{checkpoint_key(run, params, hyper)}.pt"


def _seed_checkpoint(ck: Path, folder: Path, key: str) -> bool:
    """Copy a partial record's own checkpoint (``folder/checkpoint.pt``, committed with it) to
    ``ck`` when there is none there yet and the record's ``checkpoint_key`` is ``key``: a
    fresh clone resumes where the record stopped. True when it did."""
    kept, meta_path = folder / CHECKPOINT, folder / "record.json"
    if ck.exists() or not kept.exists() or not meta_path.exists():
        return False
    try:
        meta = sidecar.read(meta_path, FIX, warn=False)
    except sidecar.DamagedRecord:
        return False
    if meta.get("checkpoint_key") != key or cache.sha256_file(kept) != meta["sha256"].get(
        CHECKPOINT
    ):
        return False
    cache.write_atomic(ck, lambda p: p.write_bytes(kept.read_bytes()))
    return True


def code_state() -> dict:
    """Commit and dirty flag of the checkout now (taken once, when a training starts)."""
    return {
        "commit": _git("rev-parse", "--short", "HEAD"),
        "dirty": bool(_git("status", "--porcelain", "--", "octolib")),
    }


def write_record(
    tr: ppo_train.Trainer, target: int, test_steps: int, rollout_sps: float, code: dict
) -> Path:
    """The run's record (module docstring) from the trainer's state now; ``code`` is
    :func:`code_state` at the start of the training. A partial run keeps a copy of its last
    checkpoint beside it (``checkpoint.pt``, signed like its other files), so that a clone of
    the committed record resumes it; a finished run drops it."""
    import torch

    run, params = tr.run, tr.params
    folder = record_dir() / record_label(run, tr.hyper)
    folder.mkdir(parents=True, exist_ok=True)
    curve = tr.curve_frame()
    cache.write_atomic(folder / "curve.parquet", lambda p: curve.to_parquet(p, index=False))
    state = tr.tensors()
    cache.write_atomic(folder / "policy.pt", lambda p: torch.save(state, p))
    finished = tr.timesteps >= target
    files = ["curve.parquet", "policy.pt"]
    ck = tr.checkpoint
    if not finished and ck is not None and Path(ck).exists():
        cache.write_atomic(folder / CHECKPOINT, lambda p: p.write_bytes(Path(ck).read_bytes()))
        files.append(CHECKPOINT)
    elif (folder / CHECKPOINT).exists():
        (folder / CHECKPOINT).unlink()
    test = ppo_train.evaluate(tr, run, params, test_steps)
    meta = {
        "run": {
            "robot": run.robot,
            "reward": run.reward,
            "seed": run.seed,
            "target_speed_m_s": run.target_speed_m_s,
            "episode_steps": run.episode_steps,
        },
        "status": "finished" if finished else "partial",
        "timesteps": tr.timesteps,
        "target_timesteps": target,
        "iterations": len(curve),
        "test": test,
        "test_steps": test_steps,
        "plateau": ppo_train.plateau(curve),
        "train_env_steps_per_s": tr.steps_per_s(),
        "rollout_env_steps_per_s": rollout_sps,
        "wall_s": tr.wall_s,
        "reward": run.reward_config().as_dict(),
        "hyper": tr.hyper.as_dict(),
        "params": params.as_dict(),
        "env_id": rl.ENV_ID,
        "env_version": env_version(),
        "twin_version": paper_grid.twin_version(),
        **code,
        "mujoco": mujoco.__version__,
        "updated_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "checkpoint_key": checkpoint_key(run, params, tr.hyper),
        "sha256": {n: cache.sha256_file(folder / n) for n in files},
    }
    sidecar.write(folder / "record.json", meta)
    return folder


def train_on_record(
    run: ppo_train.Run,
    timesteps: int,
    params: twin.SnakeParams = twin.SnakeParams(),
    hyper: ppo_train.Hyper = ppo_train.Hyper(),
    checkpoint_every: int = 10,
    test_steps: int = 1000,
    subproc: bool = False,
    fresh: bool = False,
) -> Path:
    """Train (or resume) one run to ``timesteps`` and keep its record up to date."""
    ck = checkpoint_path(run, params, hyper)
    label = record_label(run, hyper)
    if fresh:
        for old in ck.parent.glob(f"{label}-*.pt"):
            if old != ck:
                old.unlink()
    if _seed_checkpoint(ck, record_dir() / label, checkpoint_key(run, params, hyper)):
        print(f"{label}: resuming from the checkpoint kept with its record", file=sys.stderr)
    code = code_state()
    tr = ppo_train.Trainer(run, params, hyper, checkpoint=ck, subproc=subproc)
    t0 = time.perf_counter()
    print(f"{label}: from {tr.timesteps} to {timesteps} steps ({ck.name})", file=sys.stderr)

    def report(t, total, row):
        rate = tr.steps_per_s()
        eta = (total - t) / rate / 60 if rate > 0 else float("nan")
        print(
            f"{label}: {t}/{total} steps, return {row['mean_return']:.1f}, "
            f"vel_x {row['mean_vel_x_m_s']:.4f} m/s, {rate:.0f} steps/s, "
            f"ETA {eta:.0f} min",
            file=sys.stderr,
            flush=True,
        )
        write_record(tr, total, test_steps, float("nan"), code)

    tr.learn(timesteps, checkpoint_every=checkpoint_every, progress=report)
    sps = tr.rollout_steps_per_s(min(4096, 4 * hyper.n_envs * 256))
    folder = write_record(tr, timesteps, test_steps, sps, code)
    tr.close()
    print(f"{label}: done in {time.perf_counter() - t0:.0f} s -> {folder}", file=sys.stderr)
    return folder


@dataclass
class RecordedRun:
    meta: dict
    curve: pd.DataFrame
    folder: Path

    @property
    def current(self) -> bool:
        """The record was made by this checkout's twin and env."""
        return (
            self.meta["twin_version"] == paper_grid.twin_version()
            and self.meta["env_version"] == env_version()
        )

    def describe(self) -> str:
        m = self.meta
        stale = (
            ""
            if self.current
            else (
                f"; STALE: twin {m['twin_version']} / env {m['env_version']} vs this checkout's "
                f"{paper_grid.twin_version()} / {env_version()}"
            )
        )
        return (
            f"{self.folder.name}: {m['status']}, {m['timesteps']:,} of "
            f"{m['target_timesteps']:,} steps ({m['iterations']} iterations), commit "
            f"{m['commit']}{' (dirty)' if m['dirty'] else ''}, {m['updated_utc']}{stale}"
        )

    @property
    def variant(self) -> str:
        """:func:`variant` of the hyperparameters it was trained with ("" for the defaults)."""
        return variant(ppo_train.Hyper(**self.meta["hyper"]))

    def policy(self):
        return ppo_train.load_policy(self.folder / "policy.pt", self.meta["run"]["robot"])


FIX = (
    "restore it with `git checkout -- data/paper/snake_ppo` or rerun "
    "python -m octolib.snake.ppo_record"
)


def load(folder: Path | None = None, retries: int = 3) -> list[RecordedRun]:
    """Every run on record (sorted by label), with checksums checked. A run whose
    ``record.json`` is damaged or was edited (not JSON, its own checksum differs, its
    iterations are not its curve's rows) is named in one line on stderr and left out, as if
    it were not recorded. A running training rewrites its files one by one, so a data file's
    mismatch is read again up to ``retries`` times a second apart; one that stays is an error
    naming the file."""
    root = Path(folder) if folder is not None else record_dir()
    out = []
    for meta_path in sorted(root.glob("*/record.json")):
        try:
            for attempt in range(retries + 1):
                meta = sidecar.read(meta_path, FIX)
                sums = meta.get("sha256")
                if not isinstance(sums, dict):
                    raise sidecar.DamagedRecord(f"{meta_path}: no sha256 of its files; {FIX}")
                bad = [n for n, d in sums.items() if cache.sha256_file(meta_path.parent / n) != d]
                if not bad:
                    break
                if attempt == retries:
                    raise ValueError(
                        f"{meta_path.parent / bad[0]}: checksum differs from record.json"
                    )
                time.sleep(1.0)
            curve = pd.read_parquet(meta_path.parent / "curve.parquet")
            if meta.get("iterations") != len(curve):
                raise sidecar.DamagedRecord(
                    f"{meta_path}: iterations {meta.get('iterations')!r}, its curve has "
                    f"{len(curve)} rows; {FIX}"
                )
        except sidecar.DamagedRecord as err:
            progress.message(f"octolib record: {str(err).splitlines()[0]}; treated as absent")
            continue
        out.append(RecordedRun(meta, curve, meta_path.parent))
    return out


def resign(folder: Path | None = None) -> list[Path]:
    """Sign every ``record.json`` under ``folder`` (default :func:`record_dir`) written before
    sidecars were signed, after checking its files' sha256 and its curve's rows; returns
    them. Signed ones are left as they are; a damaged one is refused."""
    root = Path(folder) if folder is not None else record_dir()
    done = []
    for meta_path in sorted(root.glob("*/record.json")):
        meta = sidecar.read(meta_path, FIX, warn=False)
        for n, d in meta["sha256"].items():
            if cache.sha256_file(meta_path.parent / n) != d:
                raise sidecar.DamagedRecord(f"{meta_path.parent / n}: checksum differs; {FIX}")
        if meta.get("iterations") != len(pd.read_parquet(meta_path.parent / "curve.parquet")):
            raise sidecar.DamagedRecord(f"{meta_path}: iterations are not its curve's rows")
        if sidecar.FIELD not in meta:
            sidecar.write(meta_path, meta)
        done.append(meta_path)
    return done


def table(records: list[RecordedRun]) -> pd.DataFrame:
    """One row per recorded run: test metrics, the plateau verdict (:func:`ppo_train.plateau`
    of this checkout on its recorded curve), steps/s, status, current, variant."""
    rows = []
    for r in records:
        m = r.meta
        pl = ppo_train.plateau(r.curve)  # the test of this checkout, on the recorded curve
        rows.append(
            {
                **m["run"],
                **m["test"],
                "what": "test",
                "status": m["status"],
                "timesteps": m["timesteps"],
                "converged": pl["converged"],
                "rel_rise": pl["rel_rise"],
                "final_return": pl["end"],
                "env_steps_per_s": m["train_env_steps_per_s"],
                "rollout_env_steps_per_s": m["rollout_env_steps_per_s"],
                "current": r.current,
                "variant": r.variant,
            }
        )
    return pd.DataFrame(rows)


def curves(records: list[RecordedRun]) -> pd.DataFrame:
    parts = [
        r.curve.assign(
            robot=r.meta["run"]["robot"],
            reward=r.meta["run"]["reward"],
            seed=r.meta["run"]["seed"],
            variant=r.variant,
        )
        for r in records
    ]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def baselines(params: twin.SnakeParams = twin.SnakeParams(), test_steps: int = 1000):
    """Zero-torque and random-policy test rows at the record's test length (cached)."""
    return ppo_sweep.baselines(params, test_steps)


def _one(args: tuple) -> str:
    run, hyper, timesteps, every, test_steps, subproc, fresh = args
    return str(
        train_on_record(
            run,
            timesteps,
            hyper=hyper,
            checkpoint_every=every,
            test_steps=test_steps,
            subproc=subproc,
            fresh=fresh,
        )
    )


def main(argv: list[str] | None = None) -> int:
    hyper = ppo_train.Hyper()
    ap = argparse.ArgumentParser(
        prog="python -m octolib.snake.ppo_record",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--robots", nargs="+", default=["soft", "rigid"], choices=["soft", "rigid"])
    ap.add_argument("--rewards", nargs="+", default=["R1", "R2"], choices=["R1", "R2"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0], help="default: 0")
    ap.add_argument(
        "--timesteps",
        type=int,
        default=PAPER_ITERATIONS * hyper.iteration_steps,
        help="steps per run (default: the paper's 500 iterations, %(default)s)",
    )
    ap.add_argument(
        "--checkpoint-every",
        type=int,
        default=10,
        help="iterations between checkpoints (default %(default)s)",
    )
    ap.add_argument("--test-steps", type=int, default=1000, help="default %(default)s")
    ap.add_argument(
        "--log-std-init",
        type=float,
        default=hyper.log_std_init,
        help="initial log action std (default %(default)s); another value is a variant, "
        "ours, recorded in its own folder beside the default runs",
    )
    ap.add_argument("--jobs", type=int, default=1, help="runs trained at once (default 1)")
    ap.add_argument(
        "--subproc",
        action="store_true",
        help="step each run's envs in worker processes (SubprocVecEnv)",
    )
    ap.add_argument(
        "--fresh", action="store_true", help="drop checkpoints of other twin/env versions first"
    )
    ap.add_argument(
        "--resign",
        action="store_true",
        help="sign the record.json files written before sidecars were signed, and exit",
    )
    a = ap.parse_args(argv)
    if a.resign:
        try:
            print("\n".join(f"signed {p}" for p in resign()))
        except (ValueError, OSError, KeyError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        return 0
    if a.timesteps < 1 or a.checkpoint_every < 1 or a.jobs < 1:
        ap.error("--timesteps, --checkpoint-every and --jobs must be >= 1")
    if not np.isfinite(a.log_std_init):
        ap.error(f"--log-std-init {a.log_std_init}: must be finite")
    h = replace(hyper, log_std_init=a.log_std_init)
    runs = [ppo_train.Run(k, r, s) for k in a.robots for r in a.rewards for s in a.seeds]
    jobs = [
        (run, h, a.timesteps, a.checkpoint_every, a.test_steps, a.subproc, a.fresh) for run in runs
    ]
    if a.jobs == 1:
        for j in jobs:
            _one(j)
    else:
        with ProcessPoolExecutor(a.jobs) as ex:
            list(ex.map(_one, jobs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
