"""Arguments at the door: `octolib run|report|strip` check every argument before any
notebook starts, answer in one line on stderr with exit code 2; outputs go under the project
folder; papermill's TCP warning is not shown."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from octolib.core import cli, paths, workbook


@pytest.fixture
def no_notebook_runs(monkeypatch, tmp_path):
    def refuse(*a, **k):
        raise AssertionError("a notebook started despite a bad argument")

    monkeypatch.setattr(workbook, "run", refuse)
    monkeypatch.setattr(workbook, "run_notebook", refuse)
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.delenv(paths.ROOT_ENV, raising=False)


def _one_line(capsys, *needles):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for n in needles:
        assert n in lines[0], lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["run", "--seed", "-1"], ["octolib run: --seed -1: expected an integer >= 0"]),
        (["run", "--seed", "abc"], ["octolib run:", "invalid int value: 'abc'"]),
        (["run", "--workers", "-2"], ["--workers -2"]),
        (["run", "--figures", "/proc/nope"], ["--figures /proc/nope: not a writable folder"]),
        (["run", "--build", "/proc/nope/b"], ["--build /proc/nope/b: not a writable folder"]),
        (["run", "--only", "99"], ["--only '99' matches no notebook"]),
        (["run", "--profile", "huge"], ["invalid choice: 'huge'"]),
        (["run", "--executor", "local", "--ray-address", "1.2.3.4:6379"], ["needs --executor ray"]),
        (["--root", "/nope/nowhere", "run"], ["--root /nope/nowhere: no such folder"]),
        (["report", "--profile", "quick"], ["unrecognized arguments: --profile quick"]),
        (["strip", "nope.ipynb"], ["octolib strip: nope.ipynb: no such notebook file"]),
        (["nothing"], ["invalid choice: 'nothing'"]),
    ],
)
def test_bad_arguments_exit_2_in_one_line_before_any_notebook(
    no_notebook_runs, capsys, argv, needles
):
    assert cli.main(argv) == 2
    _one_line(capsys, *needles)


def test_strip_refuses_a_file_that_is_not_a_notebook(no_notebook_runs, capsys, tmp_path):
    bad = tmp_path / "x.ipynb"
    bad.write_text("{not json")
    assert cli.main(["strip", str(bad)]) == 2
    _one_line(capsys, f"{bad}: not a readable notebook")
    txt = tmp_path / "x.txt"
    txt.write_text("hi")
    assert cli.main(["strip", str(txt)]) == 2
    _one_line(capsys, "not a notebook (expected a .ipynb file)")


def test_the_command_line_exits_2_without_a_traceback(tmp_path):
    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "d")}
    out = subprocess.run(
        [sys.executable, "-m", "octolib.core.cli", "run", "--seed", "-1"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert out.returncode == 2 and out.stderr.strip().splitlines() == [
        "octolib run: --seed -1: expected an integer >= 0"
    ]


def test_outputs_go_under_the_project_folder(tmp_path, monkeypatch):
    for var in (
        "OCTOLIB_DATA",
        "OCTOLIB_FIGURES",
        "OCTOLIB_BUILD",
        "OCTOLIB_NOTEBOOKS",
        paths.ROOT_ENV,
    ):
        monkeypatch.delenv(var, raising=False)
    project = tmp_path / "myproject"
    (project / "notebooks").mkdir(parents=True)
    monkeypatch.chdir(project / "notebooks")  # as JupyterLab runs a notebook
    assert paths.project_root() == project.resolve()
    assert paths.data_dir() == project.resolve() / "data"
    assert paths.figures_dir().parent == project.resolve()
    elsewhere = tmp_path / "plain"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # no notebooks/ above: this folder
    assert paths.build_dir() == elsewhere.resolve() / "build"
    assert paths.notebooks_dir() == paths.PACKAGE_ROOT / "notebooks"
    monkeypatch.setenv(paths.ROOT_ENV, str(project))  # what `octolib --root` sets
    assert paths.data_dir() == project.resolve() / "data"
    monkeypatch.delenv(paths.ROOT_ENV)
    monkeypatch.chdir(paths.PACKAGE_ROOT)  # run in the checkout: the checkout
    assert paths.project_root() == paths.PACKAGE_ROOT


def test_root_option_sets_the_project_folder_for_kernels(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv(paths.ROOT_ENV, raising=False)
    monkeypatch.setattr(workbook, "run", lambda *a, **k: [])
    for var in ("OCTOLIB_DATA", "OCTOLIB_FIGURES", "OCTOLIB_BUILD"):
        monkeypatch.delenv(var, raising=False)
    assert cli.main(["--root", str(tmp_path), "run", "--only", "01", "--no-progress"]) == 0
    assert os.environ[paths.ROOT_ENV] == str(tmp_path.resolve())
    assert (tmp_path / "figures").is_dir() and (tmp_path / "build").is_dir()
    monkeypatch.delenv(paths.ROOT_ENV)


def test_papermill_tcp_warning_is_not_shown(tmp_path, capfd):
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("profile = 'quick'\nseed = 0", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("x = seed + 1"),
    ]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "language": "python",
        "display_name": "Python 3",
    }
    src = tmp_path / "01_tiny.ipynb"
    nbformat.write(nb, src)
    (tmp_path / "out").mkdir()
    workbook.run_notebook(src, "quick", 0, tmp_path / "out", progress=False)
    err = capfd.readouterr().err
    assert "without encryption" not in err


# ---- empty paths and one-line failures (issue 29) ---------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--figures", ""],
        ["run", "--build", " "],
        ["--root", "", "run"],
        ["strip", ""],
    ],
)
def test_an_empty_path_option_is_refused_in_one_line(no_notebook_runs, capsys, argv):
    assert cli.main(argv) == 2
    _one_line(capsys, "an empty path; give a folder or leave the option out")


@pytest.mark.parametrize("var", ["OCTOLIB_FIGURES", "OCTOLIB_BUILD", "OCTOLIB_DATA"])
def test_an_empty_location_variable_is_refused_in_one_line(
    no_notebook_runs, capsys, monkeypatch, var
):
    monkeypatch.setenv(var, "")
    assert cli.main(["run", "--only", "01"]) == 2
    _one_line(capsys, f"${var} is set but empty")


_SWEEP_FAILED = (
    "SweepFailed: sweep 'arm_dataset': 1 of 4 chunks failed; 3 finished chunks are kept in "
    "data/arm_dataset-0123.parts\n  chunk 2 (first item 7): a worker process died while "
    "computing this chunk, also when it ran alone\nfirst traceback:\nTraceback (most recent "
    "call last):\n  File ...\nBrokenProcessPool: A process in the process pool was terminated"
)


def _log_of(line: str) -> Path:
    assert "(full traceback: " in line, line
    return Path(line.rsplit("(full traceback: ", 1)[1].rstrip(")"))


def test_a_lost_worker_in_a_notebook_ends_in_one_line_with_a_log(monkeypatch, tmp_path, capsys):
    def fail(*a, **k):
        raise workbook.NotebookFailed(
            "02_arm_model", (4, 12, "data = dataset.measured(sizes)"), _SWEEP_FAILED, tmp_path
        )

    monkeypatch.setattr(workbook, "run", fail)
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    assert cli.main(["run", "--only", "01", "--build", str(tmp_path / "b")]) == 1
    err = capsys.readouterr().err
    (line,) = err.strip().splitlines()
    assert line.startswith("octolib run: notebook 02_arm_model failed in cell 4 of 12")
    assert "SweepFailed: sweep 'arm_dataset': 1 of 4 chunks failed" in line
    log = _log_of(line)
    assert log.parent == (tmp_path / "b" / "logs").resolve() and "Traceback" not in err
    assert "BrokenProcessPool: A process in the process pool" in log.read_text()


def test_a_ray_that_does_not_start_ends_in_one_line_with_a_log(monkeypatch, tmp_path, capsys):
    """A local Ray that times out at start-up under load printed 26 lines."""
    ray = pytest.importorskip("ray")

    def slow_start(*a, **k):
        raise TimeoutError(
            "Timed out after 60 seconds waiting for the GCS to start.\n"
            + "\n".join(f"  raylet log line {i}" for i in range(20))
        )

    monkeypatch.setattr(ray, "init", slow_start)
    monkeypatch.setattr(workbook, "check_kernel", lambda *a: None)
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "f"))
    argv = ["run", "--only", "01", "--executor", "ray", "--build", str(tmp_path / "b")]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    start, line = err.strip().splitlines()  # the run's start line, then the failure in one
    assert start.startswith("octolib run: standard: about")
    assert line.startswith("octolib run: Ray did not start or was lost (TimeoutError: Timed out")
    assert "raylet log line 19" in _log_of(line).read_text()


def _notebook(path: Path, code: str) -> None:
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("profile = 'quick'\nseed = 0", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell(code),
    ]
    nb.metadata["kernelspec"] = {
        "name": workbook.KERNEL,
        "language": "python",
        "display_name": "octolib",
    }
    nbformat.write(nb, path)


def test_a_kernel_that_dies_ends_in_one_line_with_a_log(monkeypatch, tmp_path, capsys):
    """A notebook that kills its own kernel once gave a 37-line DeadKernelError traceback."""
    try:
        workbook.check_kernel()
    except ValueError as err:
        pytest.skip(str(err))
    books = tmp_path / "notebooks"
    books.mkdir()
    _notebook(books / "01_dies.ipynb", "import os, signal\nos.kill(os.getpid(), signal.SIGKILL)")
    monkeypatch.setenv("OCTOLIB_NOTEBOOKS", str(books))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "f"))
    argv = ["run", "--only", "01", "--no-progress", "--build", str(tmp_path / "b")]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    lines = err.strip().splitlines()  # papermill's own log lines go to the log file too
    assert len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert lines[0].startswith("octolib run: notebook 01_dies: its kernel died (DeadKernelError")
    assert "DeadKernelError" in _log_of(lines[0]).read_text()


def test_an_empty_data_variable_is_refused_outside_the_cli_too(monkeypatch):
    from octolib.core import paths

    monkeypatch.setenv("OCTOLIB_DATA", "  ")
    with pytest.raises(ValueError, match=r"\$OCTOLIB_DATA is set but empty"):
        paths.data_dir()
