"""The sweep executors: durable parts, resumption after kill -9, determinism across
executors and worker counts, failures reported per chunk."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest

from octolib.core import sweep
from octolib.snake import grid as snake_grid
from octolib.snake import twin

TESTS = Path(__file__).resolve().parent
P = twin.SnakeParams()
GAITS = snake_grid.table1_gaits(6, 7, 4).head(12)
STEPS = 40


@pytest.fixture
def tmp_data(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    return tmp_path / "data"


@pytest.fixture(scope="module")
def ray_executor():
    """A local Ray with 2 CPUs whose workers can import this test module (fails, does not
    skip, without Ray: `make venv` installs it; deselect with -m "not ray")."""
    path = os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    ex = sweep.RayExecutor(workers=2, runtime_env={"env_vars": {"PYTHONPATH": path}})
    yield ex
    ex.close()


def _square(chunk: sweep.Chunk, shared, threads: int) -> pd.DataFrame:
    """Test chunk function: raises on the items listed in ``shared["bad"]``; kills its own
    worker process on the items in ``shared["die"]`` (once, if ``shared["once"]`` names a
    marker file that is then created)."""
    bad, die, once = shared.get("bad", ()), shared.get("die", ()), shared.get("once")
    rows = []
    for x in chunk.items:
        if x in bad:
            raise ValueError(f"item {x} is bad on purpose")
        if x in die and not (once and Path(once).exists()):
            if once:
                Path(once).touch()
            os.kill(os.getpid(), signal.SIGKILL)
        rows.append({"x": x, "x2": x * x, "seed": chunk.seed})
    return pd.DataFrame(rows)


def _toy(n: int = 10, size: int = 3, **shared) -> sweep.Sweep:
    return sweep.Sweep(
        "toy",
        {
            "n": n,
            **{k: list(v) if isinstance(v, tuple) else v for k, v in shared.items() if k != "once"},
        },
        sweep.chunked(range(n), size, seed=7),
        _square,
        shared,
    )


def test_chunks_and_seeds_depend_only_on_sweep_seed_and_index():
    a, b = sweep.chunked(range(10), 3, seed=5), sweep.chunked(range(10), 3, seed=5)
    assert [len(c.items) for c in a] == [3, 3, 3, 1]
    assert [c.seed for c in a] == [c.seed for c in b]
    assert len({c.seed for c in a}) == 4
    assert sweep.chunked(range(10), 3, seed=6)[0].seed != a[0].seed
    with pytest.raises(ValueError, match="chunk size 0"):
        sweep.chunked(range(3), 0)


def test_bad_executor_names_the_choices():
    with pytest.raises(ValueError, match="executor 'spark': expected one of local, ray"):
        sweep.make("spark")
    with pytest.raises(ValueError, match="workers=-1"):
        sweep.make("local", workers=-1)


@pytest.mark.ray
def test_grid_is_identical_inline_on_two_workers_and_on_ray(tmp_path, monkeypatch, ray_executor):
    tables = {}
    for name, ex in (
        ("inline", sweep.LocalExecutor(1)),
        ("local2", sweep.LocalExecutor(2)),
        ("ray", ray_executor),
    ):
        monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / name))
        tables[name] = snake_grid.grid(
            "snake_test", "rigid", P, GAITS, STEPS, chunk_gaits=2, executor=ex, progress=False
        )
        if ex is not ray_executor:
            ex.close()
        meta = snake_grid.grid_sweep("snake_test", "rigid", P, GAITS, STEPS, 2).entry.provenance()
        assert meta["executor"] == ex.name and meta["chunks"] == 6
    assert len(tables["inline"]) == len(GAITS)
    assert tables["inline"]["gait_id"].tolist() == list(range(len(GAITS)))
    pd.testing.assert_frame_equal(tables["inline"], tables["local2"])
    pd.testing.assert_frame_equal(tables["inline"], tables["ray"])


_JOIN_RUN = """
from octolib.snake import grid as snake_grid, twin
from octolib.core import sweep
gaits = snake_grid.table1_gaits(6, 7, 4).head(6)
ex = sweep.RayExecutor(address="{address}")
snake_grid.grid("snake_join", "rigid", twin.SnakeParams(), gaits, 40, chunk_gaits=2,
                executor=ex, progress=False)
print("workers", ex.workers)
"""


@pytest.mark.ray
def test_joining_a_cluster_started_with_ray_start(tmp_path, monkeypatch):
    """The README's cluster recipe: `ray start --head`, then a driver joins by address
    (Ray >= 2.59 turns token auth on for such clusters; the executor sends the token)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ray_cli = str(Path(sys.executable).with_name("ray"))
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env.update(RAY_USAGE_STATS_ENABLED="0", OCTOLIB_DATA=str(tmp_path / "joined"))
    short = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # Ray's sockets need a short path
    # --block keeps this cluster in one process group, so stopping it leaves other Rays alone
    head = subprocess.Popen(
        [
            ray_cli,
            "start",
            "--head",
            "--block",
            "--port",
            str(port),
            "--num-cpus",
            "2",
            "--include-dashboard=false",
            "--temp-dir",
            short,
        ],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _JOIN_RUN.format(address=f"127.0.0.1:{port}")],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
    finally:
        os.killpg(head.pid, signal.SIGTERM)
        try:
            head.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(head.pid, signal.SIGKILL)
        shutil.rmtree(short, ignore_errors=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "workers 2" in proc.stdout
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "joined"))
    gaits = snake_grid.table1_gaits(6, 7, 4).head(6)
    sw = snake_grid.grid_sweep("snake_join", "rigid", P, gaits, 40, chunk_gaits=2)
    assert sw.entry.provenance()["executor"] == "ray"
    joined = pd.read_parquet(sw.entry.path)
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "inline"))
    inline = sweep.run(sw, sweep.LocalExecutor(1), progress=False)
    pd.testing.assert_frame_equal(joined, inline)


@pytest.mark.parametrize("where", ["inline", "local2", pytest.param("ray", marks=pytest.mark.ray)])
def test_a_failing_chunk_is_named_and_the_others_are_kept(tmp_data, where, request):
    ex = (
        request.getfixturevalue("ray_executor")
        if where == "ray"
        else sweep.LocalExecutor(1 if where == "inline" else 2)
    )
    sw = _toy(bad=(4,))
    with pytest.raises(sweep.SweepFailed, match=r"1 of 4 chunks failed") as err:
        sweep.run(sw, ex, progress=False)
    assert err.value.failures[0][0] == 1  # items 3, 4, 5
    assert "chunk 1 (first item 3)" in str(err.value)
    assert "item 4 is bad on purpose" in str(err.value)
    assert sw.done() == {0, 2, 3}  # the others are on disk
    # once the cause is gone (same configuration), only chunk 1 is computed
    fixed = _toy(bad=(4,))
    fixed.shared = {}
    calls = []
    fixed.fn = lambda c, s, t: (calls.append(c.index), _square(c, s, t))[1]
    out = sweep.run(fixed, sweep.LocalExecutor(1), progress=False)
    assert calls == [1]
    assert out["x"].tolist() == list(range(10)) and out["chunk"].tolist()[:4] == [0, 0, 0, 1]
    if where != "ray":
        ex.close()


@pytest.mark.ray
def test_a_ray_task_whose_worker_died_is_retried(tmp_data, tmp_path, ray_executor):
    once = _toy(die=(7,), once=str(tmp_path / "died-once"))
    out = sweep.run(once, ray_executor, progress=False)
    assert (tmp_path / "died-once").exists() and out["x"].tolist() == list(range(10))
    always = _toy(n=9, die=(1,))
    with pytest.raises(sweep.SweepFailed, match="1 of 3 chunks failed") as err:
        sweep.run(always, ray_executor, progress=False)
    assert [f[0] for f in err.value.failures] == [0] and always.done() == {1, 2}


def test_a_dying_worker_is_retried_alone_then_reported(tmp_data, tmp_path):
    ex = sweep.LocalExecutor(2)
    once = _toy(die=(7,), once=str(tmp_path / "died-once"))
    out = sweep.run(once, ex, progress=False)  # died once, retried: complete
    assert (tmp_path / "died-once").exists() and out["x"].tolist() == list(range(10))
    always = _toy(n=9, die=(1,))
    with pytest.raises(sweep.SweepFailed, match="worker process died") as err:
        sweep.run(always, ex, progress=False)
    assert [f[0] for f in err.value.failures] == [0]
    assert always.done() == {1, 2}
    ex.close()


_KILLED_RUN = """
import sys
from octolib.snake import grid as snake_grid, twin
from octolib.core import sweep
gaits = snake_grid.table1_gaits(6, 7, 4).head({n})
snake_grid.grid("snake_kill", "soft", twin.SnakeParams(), gaits, {steps}, chunk_gaits=1,
                executor=sweep.LocalExecutor(2), progress=False)
print("finished", flush=True)
"""


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["kill-9", "ctrl-c"])
@pytest.mark.slow  # over 20 s on 2 cores
def test_killed_sweep_resumes_to_the_uninterrupted_rows(tmp_path, monkeypatch, sig):
    n, steps = 16, 300  # long enough chunks that a loaded machine still sees some finish
    gaits = snake_grid.table1_gaits(6, 7, 4).head(n)
    killed_data = tmp_path / "killed"
    sw = snake_grid.grid_sweep("snake_kill", "soft", P, gaits, steps, chunk_gaits=1)
    env = {**os.environ, "OCTOLIB_DATA": str(killed_data)}
    # Ctrl-C must reach the driver as in a terminal, even when this test runs under a parent
    # that ignores SIGINT (a background job, nohup): an ignored disposition is inherited
    proc = subprocess.Popen(
        [sys.executable, "-c", _KILLED_RUN.format(n=n, steps=steps)],
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    monkeypatch.setenv("OCTOLIB_DATA", str(killed_data))
    deadline = time.monotonic() + 120
    while len(sw.done()) < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, sig)  # the driver and its workers
    proc.wait(timeout=60)
    output = proc.stdout.read()
    done = sw.done()
    assert 3 <= len(done) < n, f"kill came too late or too early: {len(done)} parts; {output}"
    if sig == signal.SIGINT:
        assert "interrupted" in output and "run again to resume" in output, output
    assert not sw.entry.exists()
    calls = []
    sw.fn = lambda c, s, t: (calls.append(c.index), snake_grid._grid_chunk(c, s, t))[1]
    resumed = sweep.run(sw, sweep.LocalExecutor(1), progress=False)
    assert sorted(calls) == sorted(set(range(n)) - done)  # nothing finished is redone
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "whole"))
    whole = snake_grid.grid(
        "snake_kill",
        "soft",
        P,
        gaits,
        steps,
        chunk_gaits=1,
        executor=sweep.LocalExecutor(1),
        progress=False,
    )
    pd.testing.assert_frame_equal(resumed, whole)  # no row lost or duplicated
    assert resumed["gait_id"].tolist() == list(range(n))


def test_interrupted_run_keeps_parts_and_cache_needs_same_config(tmp_data):
    sw = _toy()
    with pytest.raises(sweep.SweepInterrupted):
        sweep.run(sw, sweep.LocalExecutor(1), progress=False, stop_after=2)
    assert sw.done() == {0, 1}
    other = _toy(size=2)  # other chunking: other key
    assert other.entry.key != sw.entry.key and other.done() == set()
    out = sweep.run(sw, sweep.LocalExecutor(1), progress=False)
    assert not sw.parts_dir.exists() and sw.entry.exists()  # merged, parts removed
    assert out["x2"].tolist() == [x * x for x in range(10)]


def test_worker_state_is_built_once_and_closed(monkeypatch):
    built, closed = [], []

    class Thing:
        def __init__(self, k):
            built.append(k)
            self.k = k

        def close(self):
            closed.append(self.k)

    sweep.close_worker_state()
    a = sweep.worker_state("a", lambda: Thing("a"))
    assert sweep.worker_state("a", lambda: Thing("a")) is a
    sweep.worker_state("b", lambda: Thing("b"))
    sweep.worker_state("c", lambda: Thing("c"))  # keep=2: "a" is closed
    assert built == ["a", "b", "c"] and closed == ["a"]
    sweep.close_worker_state()
    assert sorted(closed) == ["a", "b", "c"]
