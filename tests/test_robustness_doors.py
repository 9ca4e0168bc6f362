"""The doors issue 44 found open: `--only ''` ran everything; the notebooks' repair, wait and
lock messages never reached the `octolib run` terminal; runs sharing build/ showed each
other's progress; a read-only data folder was refused although everything was cached."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, cli, paths, progress, workbook


@pytest.fixture
def data(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.delenv(progress.LOG_ENV, raising=False)
    cache._healed.clear()
    return tmp_path / "data"


# ---- 2. --only with nothing in it ----------------------------------------------------------
@pytest.mark.parametrize("only", ["", ",", "  ", " , ,"])
def test_only_naming_no_notebook_is_refused(data, monkeypatch, capsys, only):
    def refuse(*a, **k):
        raise AssertionError("a notebook started despite --only naming none")

    monkeypatch.setattr(workbook, "run", refuse)
    assert cli.main(["run", "--only", only]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--only {only!r} names no notebook" in err[0]


# ---- 3. messages on the runner's terminal and in its summary -------------------------------
_DAMAGE = """
from octolib.core import cache
cache.report_damage("toy (toy-0123.parquet)", "sha256 differs")
"""


def _stub_workbook(monkeypatch, tmp_path, notebook_code: str):
    """``workbook.run`` with every notebook replaced by a process that runs
    ``notebook_code`` with the environment a kernel inherits."""
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    (nbs / "01_toy.ipynb").write_text("{}")
    monkeypatch.setenv("OCTOLIB_NOTEBOOKS", str(nbs))
    monkeypatch.setattr(workbook, "check_kernel", lambda name=None: None)
    monkeypatch.setattr(workbook, "assemble_report", lambda: None)
    from octolib.core import readme, site

    monkeypatch.setattr(readme, "update_if_published", lambda: None)
    monkeypatch.setattr(site, "build", lambda: tmp_path / "site")

    def kernel(source, profile, seed, build, progress=True, sweeps=None):
        env = {**os.environ, "PYTHONPATH": str(paths.PACKAGE_ROOT)}
        subprocess.run([sys.executable, "-c", notebook_code], env=env, check=True)
        return workbook.NotebookRun(source.stem, 0.1, build / source.name)

    monkeypatch.setattr(workbook, "run_notebook", kernel)


def test_a_repair_reaches_the_terminal_without_progress_and_the_summary(
    data, tmp_path, monkeypatch, capsys
):
    _stub_workbook(monkeypatch, tmp_path, _DAMAGE)
    build = tmp_path / "build"
    from octolib.core.report import RUN_ID_ENV

    for var in ("OCTOLIB_FIGURES", "OCTOLIB_BUILD", RUN_ID_ENV):  # run() sets them
        monkeypatch.setenv(var, str(build / "figures") if var == "OCTOLIB_FIGURES" else "x")
    monkeypatch.setenv("OCTOLIB_BUILD", str(build))
    runs = workbook.run("quick", only=["01"], build=build, progress=False)
    assert "  messages: 1 repaired" in workbook.summary(runs).splitlines()
    err = capsys.readouterr().err
    assert "01 | octolib cache: toy (toy-0123.parquet): sha256 differs" in err
    assert runs[0].messages and "sha256 differs" in runs[0].messages[0]
    lines = workbook.message_lines(runs)
    assert lines[0] == "  messages: 1 repaired" and "toy-0123" in lines[1]
    assert workbook.message_lines([runs[0].__class__("x", 0, build)])[0].startswith(
        "  messages: none"
    )


def test_runs_sharing_build_follow_logs_of_their_own(tmp_path, capsys):
    """Two runs on one build/ once both followed build/progress.log: each printed the
    other's lines, and the one that only waited said "done, 12/12 chunks"."""
    build = tmp_path / "build"
    a = progress.Follower(progress.run_log(build, "run-a"), poll_s=0.05)
    b = progress.Follower(progress.run_log(build, "run-b"), poll_s=0.05)
    assert a.log != b.log
    with open(b.log, "a") as f:
        f.write("toy sweep: done, 12/12 chunks in 82 s\n")
    a.close()
    b.close()
    err = capsys.readouterr().err
    assert err.count("12/12 chunks") == 1  # b's line, shown once, by b


_HOLDER = """
import sys, time
from pathlib import Path
import numpy as np
import pandas as pd
from octolib.core import cache

def slow():
    Path(sys.argv[1]).touch()
    time.sleep(2.0)
    return pd.DataFrame({"x": [1, 2, 3]})

cache.frame("waited_table", {"a": 1}, slow, system="all")
"""


def test_a_run_that_only_waited_says_so(data, tmp_path, capsys):
    ready = tmp_path / "ready"
    holder = subprocess.Popen(
        [sys.executable, "-c", _HOLDER, str(ready)],
        env={**os.environ, "PYTHONPATH": str(paths.PACKAGE_ROOT)},
    )
    t0 = time.time()
    while not ready.exists():
        assert time.time() - t0 < 60 and holder.poll() is None
        time.sleep(0.05)

    def compute():
        raise AssertionError("computed although the other process made it")

    table = cache.frame("waited_table", {"a": 1}, compute, system="all")
    assert holder.wait(60) == 0 and list(table.x) == [1, 2, 3]
    err = capsys.readouterr().err
    assert "waiting for it" in err
    (line,) = [ln for ln in err.splitlines() if "read after waiting" in ln]
    assert "not computed by this one" in line
    assert progress.kind_of(line) == "read after waiting"


# ---- 4. a read-only data folder ------------------------------------------------------------
def _read_only(monkeypatch, folder: Path) -> None:
    """``folder`` as a read-only one: the tests run as root, who may write anywhere, so every
    write into it fails as it would (EACCES) and :func:`cache.writable` says so."""
    real = cache.writable
    monkeypatch.setattr(
        cache, "writable", lambda f: False if Path(f) == folder else real(f), raising=True
    )


def test_a_read_only_data_folder_serves_what_is_cached(data, monkeypatch):
    calls = []

    def make():
        calls.append(1)
        return pd.DataFrame({"v": [1.0, 2.0]})

    first = cache.frame("ro_table", {"k": 1}, make, system="all")
    _read_only(monkeypatch, data)
    again = cache.frame("ro_table", {"k": 1}, make, system="all")
    assert calls == [1]
    pd.testing.assert_frame_equal(first, again)
    # something that must be computed: refused before computing, in one line naming it
    with pytest.raises(cache.ReadOnlyData, match=r"ro_table .*read-only") as err:
        cache.frame("ro_table", {"k": 2}, make, system="all")
    assert calls == [1] and "\n" not in str(err.value)


def test_a_read_only_data_folder_is_not_refused_at_the_door(data, monkeypatch, capsys):
    data.mkdir(parents=True)
    _read_only(monkeypatch, data)
    args = cli._parser().parse_args(["run", "--profile", "quick", "--only", "01"])
    cli._set_root(None)
    assert cli._check_run(args)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is read-only: cached results are read from it" in err[0]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_chmod_read_only_data_folder(data):
    cache.frame("ro_real", {"k": 1}, lambda: pd.DataFrame({"v": [1]}), system="all")
    cache._writable.clear()
    os.chmod(data, 0o555)
    try:
        assert list(cache.frame("ro_real", {"k": 1}, lambda: 1 / 0, system="all").v) == [1]
        with pytest.raises(cache.ReadOnlyData):
            cache.frame("ro_real", {"k": 2}, lambda: pd.DataFrame({"v": [2]}), system="all")
    finally:
        os.chmod(data, 0o755)


# ---- 5. every twin routes MuJoCo's log to build/ -------------------------------------------
def _twin_biped():
    from octolib.biped.twin import BipedTwin

    return BipedTwin()


def _twin_arm():
    from octolib.arm.twin import ArmTwin

    return ArmTwin()


@pytest.mark.parametrize("make", [_twin_biped, _twin_arm], ids=["biped", "arm"])
def test_every_twin_writes_mujoco_log_under_build(tmp_path, monkeypatch, make):
    import mujoco

    cwd, build = tmp_path / "cwd", tmp_path / "build"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("OCTOLIB_BUILD", str(build))
    cfg = mujoco.MjLogConfig.get()
    cfg.logfile = "MUJOCO_LOG.TXT"  # MuJoCo's default, whatever an earlier test routed
    cfg.set()
    twin = make()
    twin.data.qvel[:] = np.nan  # MuJoCo warns (bad qvel) and resets the data
    mujoco.mj_step(twin.model, twin.data)
    assert not (cwd / "MUJOCO_LOG.TXT").exists()
    assert "QVEL" in (build / "MUJOCO_LOG.TXT").read_text().upper()


# ---- 7. data/.aside/ pruned ----------------------------------------------------------------
def test_aside_keeps_the_newest_for_a_month_at_most(data):
    aside = data / ".aside"
    aside.mkdir(parents=True)
    old = aside / "x-0.parquet.20250101T000000.12.ab01"  # moved aside a year before
    old.mkdir()
    (old / "inside").write_text("x")
    for k in range(cache.ASIDE_MAX_COUNT + 5):  # today, more than are kept
        stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime(time.time() - 60 - k))
        (aside / f"e{k}.json.{stamp}.12.{k:04x}").write_text("{}")
    odd = data / "odd-0123.parquet"
    odd.mkdir()  # a directory where a cache file should be: moved aside, pruning the rest
    moved = cache.move_aside(odd)
    left = set(aside.iterdir())
    assert moved in left and not old.exists()
    assert len(left) == cache.ASIDE_MAX_COUNT  # the one just moved and the 49 newest
    kept = {p.name.split(".")[0] for p in left}
    assert kept == {"odd-0123"} | {f"e{k}" for k in range(cache.ASIDE_MAX_COUNT - 1)}


# ---- 6. stereo pairs of two poses ----------------------------------------------------------
@pytest.fixture(scope="module")
def stereo_scene():
    from octolib.arm import stereo_board, stereo_rig
    from octolib.arm import twin as arm

    tw, sc = stereo_rig.build_scene(
        arm.ArmParams(), "air", stereo_board.StereoRig(), stereo_board.Chessboard()
    )
    try:
        cal = stereo_rig.calibrate_rendered(sc, stereo_board.Chessboard(), n_views=5, seed=2)
        pulses = [2.0, 1.5, 1.0]
        res = tw.settle(pulses)
        left, right = sc.render_pair()
        rights = {}
        for name, q in (("far", [1.5, 1.5, 1.5]), ("near", [2.1, 1.5, 1.0])):
            tw.settle(q)
            rights[name] = sc.render_pair()[1]
        yield cal.calib, res.markers_mm, left, right, rights
    finally:
        sc.close()


def test_the_default_measure_pair_checks_the_chain(stereo_scene):
    """A right image of a far pose once gave five "ok" markers, the tip 72.6 mm off, unless
    the caller passed spacing_mm."""
    from octolib.arm import stereo_measure

    calib, truth, left, right, rights = stereo_scene
    assert stereo_measure.measure_pair(left, right, calib).usable
    far = stereo_measure.measure_pair(left, rights["far"], calib)
    assert not far.usable and "spacing" in far.status
    off = stereo_measure.measure_pair(
        left, rights["far"], calib, spacing_mm=None
    )  # the old default
    assert off.usable and np.linalg.norm(off.markers_mm[-1] - truth[-1]) > 50


def test_a_nearby_pose_passes_the_image_checks_and_the_prediction_catches_it(stereo_scene):
    """The limit, measured: a right image 0.1 ms away on cable 1 passes every image check
    (tip 8 mm off); the markers predicted for the commanded pulses flag it, and a true pair
    stays usable under that check."""
    from octolib.arm import stereo_measure

    calib, truth, left, right, rights = stereo_scene
    near = stereo_measure.measure_pair(left, rights["near"], calib)
    assert near.usable and np.linalg.norm(near.markers_mm[-1] - truth[-1]) > 5
    checked = stereo_measure.measure_pair(left, rights["near"], calib, expected_mm=truth)
    assert not checked.usable and "model" in checked.status
    assert stereo_measure.measure_pair(left, right, calib, expected_mm=truth).usable
    with pytest.raises(ValueError, match=r"expected_mm: got shape \(3,\)"):
        stereo_measure.measure_pair(left, right, calib, expected_mm=truth[0])
