"""The paper-size Table 1 grid on record.

The full grid (3,600 gaits per robot, 1,000 control steps) takes about 2.5 core-hours, too
long for ``make reproduce`` at ``standard``. :func:`record` runs it once, resumably (through
the ordinary cached :func:`octolib.snake.grid.grid` sweep, so an interrupted run picks up
where it stopped), and writes the per-gait table beside the cache, in the tracked folder
``data/paper/``:

- ``snake_table1.parquet``: one row per (robot, gait), columns :data:`COLUMNS`;
- ``snake_table1.json``: provenance (git commit and dirty flag, :func:`twin_version`, the
  twin's parameters, MuJoCo version, run length, the file's sha256, when and how long),
  signed with its own checksum (:mod:`octolib.core.sidecar`).

:func:`load` reads it back, verifies both checksums and the sidecar's rows and gaits against
the table, and says whether the twin that produced it is the twin of this checkout. Run it
with ``python -m octolib.snake.paper_grid`` (options: ``--executor``, ``--workers``,
``--ray-address``; ``--resign`` signs a sidecar written before sidecars were signed).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd

from octolib.core import cache, codehash, paths, profiles, progress, provenance, sidecar, sweep
from octolib.snake import analysis as sa
from octolib.snake import grid as snake_grid
from octolib.snake import metrics, twin
from octolib.snake.manifest import ROBOT

NAME = "snake_table1"
#: what to do about a damaged or edited record
FIX = (
    "restore it with `git checkout -- data/paper` or rerun python -m octolib.snake.paper_grid "
    "(about 1.5 core-hours)"
)
#: the modules whose code decides a gait's V and P (with every module they import): the
#: manifest's scope of the grid, on which the grid sweeps' cache keys are computed too
TWIN_MODULES = ROBOT.scopes["grid"]
COLUMNS = [
    "robot",
    "omega",
    "amplitude",
    "phi_deg",
    "speed_m_s",
    *metrics.POWER_COLUMNS,
    "reactive_share",
    "net_speed_m_s",
    "speed_cv",
    "unstable",
]
#: the columns every record has had (a record of a former twin has these and is read as stale)
FORMER_COLUMNS = [
    "robot",
    "omega",
    "amplitude",
    "phi_deg",
    "speed_m_s",
    "power_w",
    "power_seg_w",
    "unstable",
]


def work_dir() -> Path:
    """Where ``--work`` keeps a long record's finished chunks in the tracked ``data/paper/``
    (``snake_table1.work/``): committed part-done, the record resumes in a later session's
    clean clone of the same twin (the chunks are keyed on the twin's code and parameters);
    removed once the record is written."""
    return record_dir() / f"{NAME}.work"


def record_dir() -> Path:
    """``data/paper/`` of the checkout the package came from (tracked by git, unlike the
    cache): the committed record is found there whatever ``--root`` or the current folder
    say."""
    return paths.PACKAGE_ROOT / "data" / "paper"


def twin_version() -> str:
    """12-hex-digit sha256 of the code of :data:`TWIN_MODULES`, the modules they import and
    the MuJoCo version (:func:`octolib.core.codehash.modules_version`, the cache keys' hash):
    what must be equal for a recorded grid to be this checkout's twin."""
    return codehash.modules_version(codehash.system_modules("snake:grid"), mujoco.__version__)


@dataclass
class Record:
    """A recorded grid: ``table`` (columns :data:`COLUMNS`), ``meta`` (the sidecar) and
    ``current`` (whether :func:`twin_version` and the parameters match this checkout's)."""

    table: pd.DataFrame
    meta: dict
    current: bool

    def describe(self) -> str:
        """One line: which commit and twin produced it, and whether it is this twin."""
        m = self.meta
        state = (
            "this checkout's twin"
            if self.current
            else "NOT this checkout's twin (a former twin's record)"
        )
        return (
            f"{m['gaits_per_robot']} gaits x {m['control_steps']} control steps per robot, "
            f"commit {m['commit'][:7]}{' (dirty)' if m['dirty'] else ''}, "
            f"twin {m['twin_version']}, {m['finished_utc'][:10]}; {state}"
        )

    def contours(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Each robot's lower contour (V, P) of the recorded grid (:func:`analysis.grid_contour`)."""
        return {k: sa.grid_contour(self.table[self.table.robot == k]) for k in ("soft", "rigid")}


def record(
    executor: sweep.Executor | None = None,
    progress: bool = True,
    out_dir: Path | None = None,
    params: twin.SnakeParams = twin.SnakeParams(),
    gaits: pd.DataFrame | None = None,
    control_steps: int | None = None,
) -> Path:
    """Run (or resume) the full Table 1 grid of both robots and write the record; returns
    the parquet's path. ``gaits`` and ``control_steps`` default to the ``paper`` profile's
    (the whole Table 1, 1,000 steps); smaller values are for tests."""
    sizes = profiles.get("paper").snake
    gaits = snake_grid.gaits_for(sizes) if gaits is None else gaits
    steps = sizes.control_steps if control_steps is None else control_steps
    t0, load0 = time.time(), os.getloadavg()
    # the checkout's state when the run starts: writing the record into the tracked
    # data/paper/ would otherwise mark every record's own run "dirty"
    commit, dirty = provenance.git_state()
    frames = [
        snake_grid.grid(
            "snake_grid",
            kind,
            params,
            gaits,
            steps,
            sizes.chunk_gaits,
            executor,
            progress=progress,
            label="paper record",
        )
        for kind in ("soft", "rigid")
    ]
    table = pd.concat(frames, ignore_index=True)[COLUMNS]
    out = Path(out_dir) if out_dir is not None else record_dir()
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{NAME}.parquet"
    tmp = path.with_suffix(".parquet.tmp")
    table.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    meta = {
        "name": NAME,
        "rows": len(table),
        "gaits_per_robot": len(gaits),
        "control_steps": steps,
        "params": params.as_dict(),
        "twin_version": twin_version(),
        "mujoco": mujoco.__version__,
        "commit": commit,
        "dirty": dirty,
        "sha256": cache.sha256_file(path),
        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "wall_s_this_call": round(time.time() - t0, 1),
        # with the load averages: whether the run had the cores to itself (records are measured
        # alone), so that wall_s x cores / gaits is the cost per gait
        "cores": os.cpu_count(),
        "loadavg_1min_start_end": [round(load0[0], 2), round(os.getloadavg()[0], 2)],
    }
    sidecar.write(path.with_suffix(".json"), meta)
    return path


def load(
    folder: Path | None = None, params: twin.SnakeParams = twin.SnakeParams()
) -> Record | None:
    """The recorded grid, or None when ``folder`` holds none.
    :class:`~octolib.core.sidecar.DamagedRecord` (a ``ValueError``, one line naming the file
    and the fix) when the sidecar is not JSON or its own checksum differs (an edited
    sidecar), or the table's sha256, rows, columns or gaits per robot disagree with it.
    Without ``folder``, the checkout's committed record (:func:`record_dir`): when it is
    missing from a git checkout, or half of it is missing anywhere, ``FileNotFoundError``
    naming the file, never a silent "not recorded"."""
    committed = folder is None and (paths.PACKAGE_ROOT / ".git").exists()
    folder = Path(folder) if folder is not None else record_dir()
    path, side = folder / f"{NAME}.parquet", folder / f"{NAME}.json"
    if not (path.exists() and side.exists()):
        if committed or path.exists() or side.exists():
            gone = side if path.exists() else path
            raise FileNotFoundError(
                f"{gone}: the paper-grid record is missing (committed in data/paper/; "
                "restore it with `git checkout -- data/paper`, or rerun "
                "python -m octolib.snake.paper_grid, about 2.5 core-hours)"
            )
        return None
    meta = sidecar.read(side, FIX)
    if cache.sha256_file(path) != meta.get("sha256"):
        raise sidecar.DamagedRecord(
            f"{path}: sha256 differs from {side.name}; the record is damaged or was edited; {FIX}"
        )
    table = pd.read_parquet(path)
    problem = table_problem(table, meta)
    if problem is not None:
        raise sidecar.DamagedRecord(f"{path}: {problem}; {FIX}")
    current = (
        list(table.columns) == COLUMNS
        and meta.get("twin_version") == twin_version()
        and meta.get("params") == params.as_dict()
    )
    return Record(table, meta, current)


def table_problem(table: pd.DataFrame, meta: dict) -> str | None:
    """What in the sidecar ``meta`` disagrees with ``table`` (rows, columns, gaits per robot,
    a positive whole number of control steps), or None."""
    if len(table) != meta.get("rows"):
        return f"{len(table)} rows, the sidecar says {meta.get('rows')}"
    missing = [c for c in FORMER_COLUMNS if c not in table.columns]
    if missing:  # a former twin's record has fewer columns and is read as stale
        return f"no column(s) {missing}; expected {COLUMNS}"
    per_robot = table.robot.value_counts().to_dict()
    want = meta.get("gaits_per_robot")
    if per_robot != {"soft": want, "rigid": want}:
        return f"gaits per robot {per_robot}, the sidecar says {want} each"
    steps = meta.get("control_steps")
    if not (isinstance(steps, int) and not isinstance(steps, bool) and steps > 0):
        return f"control_steps {steps!r} is not a positive whole number"
    return None


def resign(folder: Path | None = None) -> Path:
    """Sign the sidecar of the record in ``folder`` (default :func:`record_dir`) written
    before sidecars were signed, after checking its table against it; returns the sidecar.
    A sidecar already signed is left as it is; one whose checksum differs is refused."""
    folder = Path(folder) if folder is not None else record_dir()
    side = folder / f"{NAME}.json"
    meta = sidecar.read(side, FIX, warn=False)
    path = folder / f"{NAME}.parquet"
    if cache.sha256_file(path) != meta.get("sha256"):
        raise sidecar.DamagedRecord(f"{path}: sha256 differs from {side.name}; {FIX}")
    problem = table_problem(pd.read_parquet(path), meta)
    if problem is not None:
        raise sidecar.DamagedRecord(f"{path}: {problem}; {FIX}")
    if sidecar.FIELD not in meta:
        sidecar.write(side, meta)
    return side


@dataclass
class SubGrid:
    """A profile's sub-grid of both robots (columns :data:`COLUMNS`), whether its rows were
    read from the record, and one line saying where they came from."""

    table: pd.DataFrame
    from_record: bool
    source: str


def robot_grids(
    sizes,
    params: twin.SnakeParams = twin.SnakeParams(),
    folder: Path | None = None,
) -> SubGrid:
    """The profile's Table 1 sub-grid of both robots (the gaits of
    :func:`octolib.snake.grid.robot_grids`). When the record is this twin's (:func:`load`:
    same twin code, parameters and MuJoCo), was run at the profile's number of control steps
    and holds every gait of the sub-grid, its rows are the sub-grid: the same simulations,
    already run. Otherwise the sub-grid is swum now (cached, resumable)."""
    gaits = snake_grid.gaits_for(sizes)
    try:
        rec, damaged = load(folder, params), ""
    except sidecar.DamagedRecord as err:
        if len(gaits) >= len(snake_grid.gaits_for(profiles.get("paper").snake)):
            raise  # the whole grid: 1.5 core-hours, not swum behind the user's back
        rec, damaged = None, str(err).splitlines()[0]
        progress.message(f"octolib record: {damaged}; treated as absent: this sub-grid is swum now")
    if rec is not None and rec.current and rec.meta.get("control_steps") == sizes.control_steps:
        cols = snake_grid.GAIT_COLUMNS
        keys = gaits[cols].round(6)
        table = rec.table.assign(**{c: rec.table[c].round(6) for c in cols})
        out = pd.concat(
            [keys.merge(table[table.robot == k], on=cols, how="left") for k in ("soft", "rigid")],
            ignore_index=True,
        )
        if out["speed_m_s"].notna().all() and len(out) == 2 * len(gaits):
            return SubGrid(out[COLUMNS], True, f"rows read from the record ({rec.describe()})")
    why = (
        "the record is damaged"
        if damaged
        else "no record"
        if rec is None
        else "the record is not this run's twin, parameters or length"
    )
    grid = snake_grid.robot_grids(sizes, params)[COLUMNS]
    return SubGrid(grid, False, f"swum now ({why})")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m octolib.snake.paper_grid",
        description="Run the full Table 1 grid and record it in data/paper/.",
    )
    ap.add_argument("--executor", default="local", choices=["local", "ray"])
    ap.add_argument("--workers", type=int, default=0, help="0: one per core")
    ap.add_argument("--ray-address", default=None)
    ap.add_argument(
        "--resign",
        action="store_true",
        help="sign the sidecar of a record written before sidecars were signed, and exit",
    )
    ap.add_argument(
        "--work",
        type=Path,
        default=None,
        help="data folder for the run's finished chunks (default: the cache's data/); a folder "
        "under data/paper/ is tracked, so a record that outlasts a session can be committed "
        "part-done and resumed from a fresh clone (paper_grid.work_dir())",
    )
    args = ap.parse_args(argv)
    if args.work is not None:
        args.work.mkdir(parents=True, exist_ok=True)
        os.environ["OCTOLIB_DATA"] = str(args.work.resolve())
    if args.resign:
        try:
            print(f"signed {resign()}")
        except (ValueError, OSError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        return 0
    executor = sweep.use(args.executor, args.workers, args.ray_address)
    try:
        path = record(executor)
    finally:
        executor.close()
    if args.work is not None and args.work.resolve() == work_dir().resolve():
        shutil.rmtree(work_dir())  # the record holds every row now
    print(f"recorded {path}: {load(path.parent).describe()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
