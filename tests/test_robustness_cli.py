"""Arguments at the door: `octolib run|report|strip` check every argument before any
notebook starts, answer in one line on stderr with exit code 2; outputs go under the project
folder; papermill's TCP warning is not shown."""

from __future__ import annotations

import os
import subprocess
import sys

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
