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

import pytest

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
    sw = sweep.Sweep("orphans", {{}}, sweep.chunked(range(4), 1), slow, shared=sys.argv[1])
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
    driver = subprocess.Popen([sys.executable, str(script), str(pids)], env=env,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(list(pids.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = {int(p.stem) for p in pids.glob("*.pid")}
        assert len(workers) == 2, "the workers did not start"
        helpers = _children(driver.pid)          # the workers and the resource tracker
        assert workers <= helpers
        os.kill(driver.pid, signal.SIGKILL)      # the driver alone, not its process group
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
    script.write_text(textwrap.dedent("""
        import pandas as pd
        from octolib.core import sweep

        def square(chunk, shared, threads):
            return pd.DataFrame({"x": [x * x for x in chunk.items]})

        sw = sweep.Sweep("noguard", {}, sweep.chunked(range(4), 1), square)
        print(sweep.run(sw, sweep.LocalExecutor(2), progress=False))
    """))
    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "data")}
    start = time.monotonic()
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode != 0
    assert "has no `if __name__ == \"__main__\":` guard" in out.stderr, out.stderr[-2000:]
    assert "MissingMainGuard" in out.stderr
    assert time.monotonic() - start < 60
    # with the guard, the same script runs
    guarded = tmp_path / "guarded.py"
    body = script.read_text().replace("\nsw = ", "\nif __name__ == '__main__':\n    sw = ") \
        .replace("\nprint(", "\n    print(")
    guarded.write_text(body)
    ok = subprocess.run([sys.executable, str(guarded)], env=env, capture_output=True,
                        text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr[-2000:]
