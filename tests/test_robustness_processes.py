"""Processes: local workers exit when their driver dies (kill -9 of the driver alone), and a
script without a __main__ guard is told so at once."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, sweep
from octolib.core.executor_ray import _on_loopback

_DRIVER = """
import os, sys, time
from pathlib import Path
import pandas as pd
from octolib.core import sweep

def slow(chunk, shared, threads):
    Path(shared, f"{{os.getpid()}}.pid").write_text(str(os.getppid()))
    time.sleep(120)
    return pd.DataFrame({{"x": list(chunk.items)}})

if __name__ == "__main__":
    sw = sweep.Sweep("orphans", {{}}, sweep.chunked(range(4), 1), slow, shared=sys.argv[1],
                     system="all")
    sweep.run(sw, sweep.LocalExecutor(2), progress=False)
"""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in ("Z", "X")


def _children(pid: int) -> set[int]:
    out = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.add(int(stat.parent.name))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
def test_workers_and_resource_tracker_exit_when_the_driver_is_killed(tmp_path):
    script = tmp_path / "driver.py"
    script.write_text(_DRIVER.format())
    pids = tmp_path / "pids"
    pids.mkdir()
    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "data")}
    driver = subprocess.Popen(
        [sys.executable, str(script), str(pids)], env=env, start_new_session=True
    )
    try:
        deadline = time.monotonic() + 120
        while len(list(pids.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = {int(p.stem) for p in pids.glob("*.pid")}
        assert len(workers) == 2, "the workers did not start"
        helpers = _children(driver.pid)  # the workers and the resource tracker
        assert workers <= helpers
        os.kill(driver.pid, signal.SIGKILL)  # the driver alone, not its process group
        driver.wait(timeout=30)
        deadline = time.monotonic() + 20
        while any(_alive(p) for p in helpers) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [p for p in helpers if _alive(p)]
        assert not left, f"processes outlived their driver: {left}"
    finally:
        for p in _children(driver.pid) | {int(f.stem) for f in pids.glob("*.pid")}:
            try:
                os.kill(p, signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_a_script_without_main_guard_is_told_so_at_once(tmp_path):
    script = tmp_path / "noguard.py"
    script.write_text(
        textwrap.dedent("""
        import pandas as pd
        from octolib.core import sweep

        def square(chunk, shared, threads):
            return pd.DataFrame({"x": [x * x for x in chunk.items]})

        sw = sweep.Sweep("noguard", {}, sweep.chunked(range(4), 1), square, system="all")
        print(sweep.run(sw, sweep.LocalExecutor(2), progress=False))
    """)
    )
    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "data")}
    start = time.monotonic()
    out = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode != 0
    assert 'has no `if __name__ == "__main__":` guard' in out.stderr, out.stderr[-2000:]
    assert "MissingMainGuard" in out.stderr
    assert time.monotonic() - start < 60
    # with the guard, the same script runs
    guarded = tmp_path / "guarded.py"
    body = (
        script.read_text()
        .replace("\nsw = ", "\nif __name__ == '__main__':\n    sw = ")
        .replace("\nprint(", "\n    print(")
    )
    guarded.write_text(body)
    ok = subprocess.run(
        [sys.executable, str(guarded)], env=env, capture_output=True, text=True, timeout=120
    )
    assert ok.returncode == 0, ok.stderr[-2000:]


_RAY_DRIVER = """
import json, os, socket, subprocess, sys
import psutil
from octolib.core import sweep
from octolib.core.executor_ray import RAY_CLUSTER_ENV

def square(chunk, shared, threads):
    return [x * x for x in chunk.items]

JOIN = '''
import sys
from octolib.core import sweep
ex = sweep.RayExecutor(address=sys.argv[1])
print(ex.workers, flush=True)
'''

if __name__ == "__main__":
    ex = sweep.RayExecutor(2)                       # the local Ray octolib starts
    address = ex.start_local()
    done = sorted(r for _, r, _ in ex.map(square, sweep.chunked(range(4), 1), None))
    # a second driver joins by address from an environment without the switch (a user's own
    # Lab kernel); the executor sets it for a loopback address; its worker count shows it
    env = {k: v for k, v in os.environ.items() if k != RAY_CLUSTER_ENV}
    joined = subprocess.run([sys.executable, "-c", JOIN, address], env=env,
                            capture_output=True, text=True, timeout=120)
    import ray
    node = ray._private.worker._global_node
    me = psutil.Process()
    listening, dashboards = [], []
    for p in [me, *me.children(recursive=True)]:
        try:
            name, cmd, conns = p.name(), p.cmdline(), p.net_connections(kind="inet")
        except psutil.Error:
            continue
        mine = [[name, c.laddr.ip, c.laddr.port] for c in conns      # TCP listeners, UDP
                if c.status == psutil.CONN_LISTEN or c.type == socket.SOCK_DGRAM]
        listening += mine
        if any(a.endswith("dashboard/dashboard.py") for a in cmd):
            dashboards.append([cmd, mine])
    print(json.dumps({"address": address, "done": done, "listening": listening,
                      "dashboards": dashboards,
                      "webui_url": node.address_info.get("webui_url"),
                      "joined": [joined.returncode, joined.stdout.strip(), joined.stderr[-1500:]],
                      "switch_during": os.environ.get(RAY_CLUSTER_ENV)}))
    ex.close()
    print(json.dumps({"switch_after": os.environ.get(RAY_CLUSTER_ENV)}))
"""


def _loopback(ip: str) -> bool:
    import ipaddress

    addr = ipaddress.ip_address(ip)
    mapped = getattr(addr, "ipv4_mapped", None)  # ::ffff:127.0.0.1
    return addr.is_loopback or (mapped is not None and mapped.is_loopback)


@pytest.mark.ray
def test_a_local_ray_listens_on_loopback_only_with_its_dashboard_off(tmp_path):
    """The local Ray of the `ray` executor: every TCP listener and UDP socket of the driver,
    the GCS, the raylet, the agents and the workers is on 127.0.0.1 (or ::1), the dashboard
    is not started, a second driver can still join it by address, and the switch that does
    it is undone when the executor closes."""
    import json

    script = tmp_path / "ray_driver.py"
    script.write_text(_RAY_DRIVER)
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env.update(RAY_USAGE_STATS_ENABLED="0", OCTOLIB_DATA=str(tmp_path / "data"))
    proc = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    seen, after = lines
    assert seen["done"] == [[0], [1], [4], [9]]
    assert seen["address"].startswith("127.0.0.1:"), seen["address"]
    names = {name for name, _, _ in seen["listening"]}
    assert {"gcs_server", "raylet"} <= names, seen["listening"]
    wide = [entry for entry in seen["listening"] if not _loopback(entry[1])]
    assert not wide, f"Ray processes listen beyond loopback: {wide}"
    # dashboard off: no web UI; Ray 2.60 still starts dashboard.py as its "API server" for
    # usage stats only (--minimal, --disable-frontend), which listens on nothing
    assert not seen["webui_url"] and 8265 not in {port for _, _, port in seen["listening"]}
    for cmd, listeners in seen["dashboards"]:
        assert "--minimal" in cmd and "--disable-frontend" in cmd and not listeners, cmd
    assert seen["joined"][0] == 0 and seen["joined"][1] == "2", seen["joined"]
    assert seen["switch_during"] == "0" and after["switch_after"] is None


def test_loopback_addresses_are_recognised():
    assert _on_loopback("127.0.0.1:6379") and _on_loopback("localhost:6379")
    assert _on_loopback("[::1]:6379") and _on_loopback("ray://127.0.0.1:10001")
    assert not _on_loopback("10.0.0.5:6379") and not _on_loopback("head:6379")
    assert not _on_loopback("auto")


_TWO_DRIVERS = """
import hashlib, os, sys, time
from pathlib import Path
import pandas as pd
from octolib.core import cache, sweep

def toy(chunk, shared, threads):
    Path(shared, f"ran-{chunk.seed}-{chunk.index}-{os.getpid()}").touch()
    time.sleep(0.03)
    return pd.DataFrame({"x": list(chunk.items), "x2": [x * x for x in chunk.items]})

def slow_table(r):
    Path(sys.argv[1], f"table-{r}-{os.getpid()}").touch()
    time.sleep(0.1)
    return pd.DataFrame({"a": range(50)})

if __name__ == "__main__":
    marks, rounds = Path(sys.argv[1]), int(sys.argv[2])
    for r in range(rounds):
        (marks / f"ready-{r}-{os.getpid()}").touch()   # start each round together
        while len(list(marks.glob(f"ready-{r}-*"))) < 2:
            time.sleep(0.005)
        os.environ["OCTOLIB_DATA"] = str(marks.parent / f"data{r}")
        sw = sweep.Sweep("toy", {"n": 24}, sweep.chunked(range(24), 4, seed=r), toy, str(marks),
                         system="all")
        table = sweep.run(sw, sweep.LocalExecutor(1), progress=False)
        other = cache.frame("shared_table", {"r": r}, lambda: slow_table(r), system="all")
        digest = hashlib.sha256(table.to_csv().encode() + other.to_csv().encode()).hexdigest()
        print(r, digest, flush=True)
"""


def test_two_drivers_on_one_data_folder_both_finish_with_the_same_tables(tmp_path):
    """Two driver processes run the same toy sweep and cached table on one data folder at
    the same moment, ten times: both finish every time, with the same tables, each chunk and
    the table computed once (the second run waits on the lock, then reads), and no parts
    folder or temporary is left."""
    rounds = 10
    script = tmp_path / "driver.py"
    script.write_text(_TWO_DRIVERS)
    marks = tmp_path / "marks"
    marks.mkdir()
    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "unused")}
    procs = [
        subprocess.Popen(
            [sys.executable, str(script), str(marks), str(rounds)],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err[-3000:]
        assert "Traceback" not in err and "recomputing" not in err, err[-3000:]
    tables = [dict(line.split() for line in out.splitlines()) for out, _ in outs]
    assert len(tables[0]) == rounds and tables[0] == tables[1]
    expect = pd.DataFrame({"chunk": np.repeat(np.arange(6), 4), "x": range(24)})
    expect["x2"] = expect["x"] ** 2
    for r in range(rounds):
        data = tmp_path / f"data{r}"
        ran = list(marks.glob(f"ran-{sweep.chunk_seed(r, 0)}-0-*"))
        assert len(ran) == 1, f"round {r}: chunk 0 computed {len(ran)} times"
        assert not list(data.glob("*.parts")), f"round {r}: a parts folder was left"
        assert not [p for p in data.rglob("*") if cache._TEMPORARY.match(p.name)]
        (entry,) = data.glob("toy-*.parquet")
        pd.testing.assert_frame_equal(pd.read_parquet(entry), expect, check_dtype=False)
    assert sum(1 for _ in marks.glob("ran-*")) == 6 * rounds
    assert len(list(marks.glob("table-*"))) == rounds
    # the waiting side said so, in one line each time it waited
    waits = [line for _, err in outs for line in err.splitlines() if "waiting for it" in line]
    assert waits and all(line.startswith("octolib cache: ") for line in waits)
