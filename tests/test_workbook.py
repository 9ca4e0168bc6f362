"""The workbook as a whole: every notebook runs at quick, writes its claims, carries no outputs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pandas as pd
import pytest

from octolib.core import notebooks, report, workbook

SOURCES = workbook.discover()


def test_notebooks_exist_in_paper_order():
    stems = [p.stem for p in SOURCES]
    assert stems, "no notebooks found"
    assert stems == sorted(stems)
    assert stems[0] == "01_calibration"


@pytest.mark.parametrize("nb", SOURCES, ids=lambda p: p.stem)
def test_notebook_is_committed_without_outputs(nb):
    assert not notebooks.has_outputs(nb), f"{nb.name} has outputs: run `make strip`"


@pytest.mark.parametrize("nb", SOURCES, ids=lambda p: p.stem)
def test_notebook_conventions(nb):
    cells = nbformat.read(nb, as_version=4).cells
    assert cells[0].cell_type == "markdown" and "Paper" in cells[0].source, (
        "first cell must be markdown naming the paper section"
    )
    tagged = [c for c in cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters'"
    assert "profile" in tagged[0].source and "seed" in tagged[0].source
    for name in ("executor", "workers", "ray_address"):  # injected by `octolib run`
        assert f"\n{name} = " in tagged[0].source, f"parameters cell lacks {name!r}"
    assert any("sweep.use(executor, workers, ray_address" in c.source for c in cells), (
        "the notebook must hand its executor parameters to octolib.core.sweep.use"
    )
    assert any("claims.write()" in c.source for c in cells), "the notebook must write its claims"


@pytest.mark.workbook
def test_every_notebook_runs_at_quick_and_writes_claims(quick_workbook):
    ran = {r.notebook for r in quick_workbook["runs"]}
    assert ran == {p.stem for p in SOURCES}
    for stem in ran:
        csv = quick_workbook["figures"] / "claims" / f"{stem}.csv"
        df = report.read_claims(csv)  # checks the exact columns and holds values
        assert len(df) > 0
        assert (quick_workbook["build"] / "notebooks" / f"{stem}.ipynb").exists()
    text = (quick_workbook["figures"] / "REPORT.md").read_text()
    assert "newest table: profile `quick`" in text and "stale" not in text
    for stem in ran:
        assert f"## {stem}" in text


@pytest.mark.workbook
def test_quick_workbook_writes_figures(quick_workbook):
    pngs = list(quick_workbook["figures"].glob("*.png"))
    prefixes = {p.name[:2] for p in pngs}
    for nb in SOURCES:
        assert nb.stem[:2] in prefixes, f"{nb.stem} saved no figure"


@pytest.mark.workbook
def test_quick_workbook_builds_the_html_site(quick_workbook):
    """`octolib run` writes build/site/: every notebook as HTML, and an index that links
    every figure and every claims table (and no link points at a missing file)."""
    from octolib.core import site

    index = quick_workbook["build"] / "site" / "index.html"
    assert index.exists(), "octolib run wrote no build/site/index.html"
    assert site.missing_links(index, quick_workbook["figures"]) == []
    found = site.links(index)
    for nb in SOURCES:
        assert f"notebooks/{nb.stem}.html" in found
        assert f"claims/{nb.stem}.csv" in found
    assert any(t.startswith("figures/") for t in found)


@pytest.mark.slow  # over 20 s on 2 cores
def test_failing_notebook_is_named_with_cell(tmp_path):
    nbdir = tmp_path / "notebooks"
    nbdir.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [
        nbformat.v4.new_markdown_cell("# 99 broken\n**Paper:** none"),
        nbformat.v4.new_code_cell('profile = "quick"\nseed = 0', metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("x = 1"),
        nbformat.v4.new_code_cell("raise ZeroDivisionError('boom in cell three')"),
    ]
    nbformat.write(nb, nbdir / "99_broken.ipynb")
    env = {**__import__("os").environ, "OCTOLIB_NOTEBOOKS": str(nbdir)}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "octolib.core.cli",
            "run",
            "--profile",
            "quick",
            "--figures",
            str(tmp_path / "fig"),
            "--build",
            str(tmp_path / "b"),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert proc.returncode == 1
    assert "99_broken" in proc.stderr
    assert "cell 4 of 4" in proc.stderr  # counted from 1, markdown included
    assert "ZeroDivisionError: boom in cell three" in proc.stderr
    assert str(tmp_path / "b" / "notebooks" / "99_broken.ipynb") in proc.stderr


def test_unknown_profile_and_notebook_are_clear_errors():
    with pytest.raises(ValueError, match="unknown profile 'huge'"):
        workbook.run("huge")
    with pytest.raises(ValueError, match="matches no notebook"):
        workbook.select(SOURCES, ["42"])
    with pytest.raises(ValueError, match="workers=-1: use 0 for all cores"):
        workbook.run("quick", executor="local", workers=-1)
    with pytest.raises(ValueError, match="executor 'dask': expected one of local, ray"):
        workbook.run("quick", executor="dask")


def test_select_by_number_and_stem():
    assert [p.stem for p in workbook.select(SOURCES, ["1"])] == ["01_calibration"]
    assert [p.stem for p in workbook.select(SOURCES, ["01_calibration"])] == ["01_calibration"]


@pytest.mark.workbook
@pytest.mark.ray
def test_a_notebook_on_ray_gives_the_claims_of_the_local_run(quick_workbook, tmp_path):
    """`octolib run --executor ray` injects the executor into the notebook, its sweep runs as
    Ray tasks (from an empty data/), and the claims are those of the local quick run. The
    notebook is 01, the cheapest with a sweep (the arm's stereo measurements, rendered in the
    Ray workers)."""
    import json

    env = {**os.environ, "OCTOLIB_DATA": str(tmp_path / "data"), "RAY_USAGE_STATS_ENABLED": "0"}
    env.pop("RAY_ADDRESS", None)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "octolib.core.cli",
            "run",
            "--profile",
            "quick",
            "--only",
            "01",
            "--executor",
            "ray",
            "--workers",
            "2",
            "--figures",
            str(tmp_path / "figures"),
            "--build",
            str(tmp_path / "build"),
            "--no-progress",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    stem = "01_calibration"
    on_ray = report.read_claims(tmp_path / "figures" / "claims" / f"{stem}.csv")
    local = report.read_claims(quick_workbook["figures"] / "claims" / f"{stem}.csv")
    pd.testing.assert_frame_equal(on_ray, local)
    (meta,) = [json.loads(p.read_text()) for p in (tmp_path / "data").glob("arm_dataset-*.json")]
    assert meta["executor"] == "ray" and meta["workers"] == 2


def test_git_strips_notebook_outputs_on_commit(tmp_path):
    """`make venv` defines the nbstripout filter that .gitattributes names; a notebook saved
    with outputs (as Lab's autosave does) is committed without them and keeps its cell ids."""
    from octolib.core import paths

    attrs = (paths.ROOT / ".gitattributes").read_text()
    assert "*.ipynb filter=nbstripout" in attrs.replace(" diff=ipynb", "")
    make = (paths.ROOT / "Makefile").read_text()
    assert "git config filter.nbstripout.clean" in make and "-m nbstripout --keep-id" in make
    pins = (paths.ROOT / "environment.txt").read_text().splitlines()
    assert any(p.startswith("nbstripout==") for p in pins), "nbstripout is not pinned"

    repo = tmp_path / "repo"
    repo.mkdir()

    def git(*a):
        return subprocess.run(
            ["git", "-C", str(repo), *a], check=True, capture_output=True, text=True
        ).stdout

    git("init", "-q")
    git("config", "user.email", "t@example.org"), git("config", "user.name", "t")
    git("config", "filter.nbstripout.clean", f"'{sys.executable}' -m nbstripout --keep-id")
    git("config", "filter.nbstripout.smudge", "cat")
    git("config", "filter.nbstripout.required", "true")
    (repo / ".gitattributes").write_text(attrs)
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("print(1)")
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    cell.execution_count = 7
    nb.cells = [cell]
    nbformat.write(nb, repo / "n.ipynb")
    git("add", "."), git("commit", "-qm", "saved from Lab")
    committed = nbformat.reads(git("show", "HEAD:n.ipynb"), as_version=4)
    assert committed.cells[0].outputs == [] and committed.cells[0].execution_count is None
    assert committed.cells[0].id == cell.id
    assert committed.cells[0].source == "print(1)"


@pytest.mark.parametrize("nb", SOURCES, ids=lambda p: p.stem)
def test_notebook_names_the_project_kernel_and_defaults_to_quick(nb):
    book = nbformat.read(nb, as_version=4)
    assert book.metadata["kernelspec"]["name"] == workbook.KERNEL
    (params,) = [c for c in book.cells if "parameters" in c.metadata.get("tags", [])]
    assert '\nprofile = "quick"' in "\n" + params.source
    assert f'announce("{nb.stem}")' in params.source


def test_announce_names_the_profile_papermill_injects_or_the_interactive_default(
    tmp_path, monkeypatch, capsys
):
    from IPython.core.interactiveshell import InteractiveShell

    from octolib.core import timings

    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "figures"))
    monkeypatch.setenv("OCTOLIB_BUILD", str(tmp_path / "build"))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    timings.record("06_x", "standard", 600.0)  # its last standard run here took 10 min
    shell = InteractiveShell.instance()
    try:
        params = 'profile = "quick"\nfrom octolib.core.notebooks import announce\nannounce("06_x")'
        shell.run_cell(params)
        shell.run_cell('# Parameters\nprofile = "standard"\n')  # what papermill injects
        out = capsys.readouterr().out
        assert "06_x: profile `standard`, passed in by the runner" in out
        assert "about 10.0 min (its last `standard` run on this machine" in out
        assert "no earlier `standard` run" in out
        shell.run_cell(params)
        shell.run_cell(params)  # run twice: still one line
        shell.run_cell("x = 1")
        out = capsys.readouterr().out
        assert out.count("06_x: profile `quick`, the default of an interactive run") == 1
        assert "not known yet (no `quick` run of it is recorded on this machine)" in out
        shell.run_cell("x = 2")
        assert capsys.readouterr().out == ""  # once only
    finally:
        InteractiveShell.clear_instance()


def test_announcement_says_what_the_last_run_left_cached(tmp_path, monkeypatch):
    import json

    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "figures"))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    from octolib.core import paths

    side = {"profile": "quick", "cache_keys": {"snake_grid-aaa": "v", "snake_ppo-bbb": "v"}}
    (paths.claims_dir() / "06_x.json").write_text(json.dumps(side))
    (paths.data_dir() / "snake_grid-aaa.parquet").write_bytes(b"")
    text = notebooks.announcement("06_x", "quick", passed=False)
    assert "1 of 2 results of its last `quick` run are cached" in text and "(snake_grid)" in text
    assert "no earlier `standard` run" in notebooks.announcement("06_x", "standard", passed=True)


def _texts(cell) -> str:
    out = []
    for o in cell.get("outputs", []):
        if o.get("output_type") == "stream":
            out.append(o.get("text", ""))
        out.append(str(o.get("data", {}).get("text/plain", "")))
    return "".join(out)


@pytest.mark.workbook
def test_executed_notebooks_read_well(quick_workbook):
    """In the executed copies: the first output names the profile the runner passed; each
    explorer leaves its static figure once and no widget or stray value; sweep progress
    is plain text, not a widget frozen at 0 %."""
    for nb in SOURCES:
        book = nbformat.read(quick_workbook["build"] / "notebooks" / nb.name, as_version=4)
        code = [c for c in book.cells if c.cell_type == "code"]
        first = next(_texts(c) for c in code if c.get("outputs"))
        assert f"{nb.stem}: profile `quick`, passed in by the runner" in first, first[:300]
        for cell in code:
            kinds = {k for o in cell.get("outputs", []) for k in o.get("data", {})}
            text = _texts(cell)
            if "explorer.show(" in cell.source:
                assert "application/vnd.jupyter.widget-view+json" not in kinds
                assert "PosixPath" not in text and "VBox" not in text
                pngs = [o for o in cell.outputs if "image/png" in o.get("data", {})]
                assert len(pngs) == 1, f"{nb.stem}: explorer figure shown {len(pngs)} times"
            for line in text.splitlines():
                if " chunks" in line and ": " in line:  # a sweep's status line
                    assert "%|" not in line, line


def test_a_missing_kernel_is_a_clear_error():
    workbook.check_kernel()  # `make venv` installed it
    with pytest.raises(
        ValueError, match="kernel 'no_such_kernel' is not installed: run `make venv`"
    ):
        workbook.check_kernel("no_such_kernel")


def _tiny_project(root):
    """A project folder with one notebook that saves a figure, reports progress and writes
    its claims, as the workbook's notebooks do."""
    (root / "notebooks").mkdir(parents=True)
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [
        nbformat.v4.new_markdown_cell("# 01 tiny\n**Paper:** none"),
        nbformat.v4.new_code_cell(
            'profile = "quick"\nseed = 0\nfrom octolib.core.notebooks import announce\n'
            'announce("01_tiny")',
            metadata={"tags": ["parameters"]},
        ),
        nbformat.v4.new_code_cell(
            "import matplotlib.pyplot as plt\nfrom octolib.core import plots, progress, report\n"
            "bar = progress.bar(3, unit='chunk', desc='tiny sweep')\nbar.update(3)\nbar.close()\n"
            "fig, ax = plt.subplots()\nax.plot([0, 1])\nplots.savefig(fig, '01_tiny_line')\n"
            "report.Claims('01_tiny', profile=profile, seed=seed).extend("
            "[report.row('one', 1, 1, kind='check', holds=True)]).write()"
        ),
    ]
    nbformat.write(nb, root / "notebooks" / "01_tiny.ipynb")


@pytest.mark.slow
def test_a_run_that_does_not_publish_leaves_the_committed_results_alone(tmp_path):
    """Without --publish (standard only) a run writes figures, claims, REPORT.md, executed
    notebooks and the site under build/<profile>/, prints its notebooks' progress lines on
    stderr and closes with a summary that names the site."""
    _tiny_project(tmp_path)
    env = {k: v for k, v in os.environ.items() if k not in ("OCTOLIB_FIGURES", "OCTOLIB_BUILD")}
    cmd = [sys.executable, "-m", "octolib.core.cli", "--root", str(tmp_path), "run"]
    proc = subprocess.run(
        [*cmd, "--profile", "quick"], capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = tmp_path / "build" / "quick"
    assert (out / "figures" / "01_tiny_line.png").exists()
    assert (out / "figures" / "claims" / "01_tiny.csv").exists()
    assert "Profile `quick`: not the reproduction" in (out / "figures" / "REPORT.md").read_text()
    assert (out / "notebooks" / "01_tiny.ipynb").exists()
    assert (out / "site" / "index.html").exists()
    assert not (tmp_path / "figures").exists()
    assert "octolib run [1/1] 01_tiny, profile `quick`: expected not known yet" in proc.stderr
    assert "  01 | tiny sweep: 3 chunks, running" in proc.stderr  # the kernel's, on stderr
    assert "  01 | tiny sweep: done, 3/3 chunks" in proc.stderr
    assert "measured claims: 0 of 0 hold" in proc.stdout
    assert "rows that hold, by kind: measured 0 of 0, by-construction 0 of 0, check 1 of 1" in (
        proc.stdout
    )
    assert f"site: {out / 'site' / 'index.html'}" in proc.stdout
    # the time it took is what the next run announces
    assert "01_tiny" in (Path(os.environ["OCTOLIB_DATA"]) / "timings.json").read_text()
    bad = subprocess.run(
        [*cmd, "--profile", "quick", "--publish"], capture_output=True, text=True, env=env
    )
    assert bad.returncode == 2 and "--publish writes the committed figures/" in bad.stderr


def test_only_a_standard_publish_writes_the_project_figures(tmp_path, monkeypatch):
    monkeypatch.delenv("OCTOLIB_FIGURES", raising=False)
    monkeypatch.delenv("OCTOLIB_BUILD", raising=False)
    monkeypatch.setenv("OCTOLIB_ROOT", str(tmp_path))
    root = tmp_path.resolve()
    assert workbook.outputs("standard", publish=True) == (root / "figures", root / "build")
    assert workbook.outputs("standard") == (
        root / "build" / "standard" / "figures",
        root / "build" / "standard",
    )
    assert workbook.outputs("quick", build=tmp_path / "b") == (root / "b" / "figures", root / "b")
    with pytest.raises(ValueError, match="it takes --profile standard, not 'paper'"):
        workbook.outputs("paper", publish=True)


def test_outside_a_clone_run_says_where_the_notebooks_are_expected(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "OCTOLIB_NOTEBOOKS"}
    env["OCTOLIB_NOTEBOOKS"] = str(tmp_path / "none")
    proc = subprocess.run(
        [sys.executable, "-m", "octolib.core.cli", "--root", str(tmp_path), "run"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert proc.returncode == 2
    assert "executes the notebooks of a clone" in proc.stderr and "--root CLONE" in proc.stderr
