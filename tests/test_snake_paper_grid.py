"""The paper-size grid record: written with provenance, read back, damage refused."""

import pandas as pd
import pytest

from octolib.snake import paper_grid


def test_record_roundtrip_and_damage(tmp_path):
    gaits = pd.DataFrame({"omega": [1.6, 2.1], "amplitude": [0.3, 0.5], "phi_deg": [54.0, 90.0]})
    path = paper_grid.record(progress=False, out_dir=tmp_path, gaits=gaits, control_steps=20)
    rec = paper_grid.load(tmp_path)
    assert rec is not None and rec.current
    assert len(rec.table) == 4 and set(rec.table.robot) == {"soft", "rigid"}
    assert rec.meta["gaits_per_robot"] == 2 and rec.meta["control_steps"] == 20
    assert rec.meta["twin_version"] == paper_grid.twin_version()
    assert "2 gaits x 20 control steps" in rec.describe()
    # another twin's parameters: still readable, marked stale
    other = paper_grid.load(tmp_path, params=paper_grid.twin.SnakeParams(armature_kgm2=1e-7))
    assert not other.current and "NOT this checkout's twin" in other.describe()
    # a damaged file is refused, naming it
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(ValueError, match="snake_table1.parquet"):
        paper_grid.load(tmp_path)


def test_no_record_is_none(tmp_path):
    assert paper_grid.load(tmp_path) is None


def test_the_committed_record_is_found_whatever_the_project_folder(tmp_path, monkeypatch):
    """`octolib --root DIR run` once made notebook 06 say "not recorded" with no warning."""
    from octolib.core import paths

    if not (paths.PACKAGE_ROOT / "data" / "paper" / "snake_table1.parquet").exists():
        pytest.skip("this checkout has no data/paper record")
    monkeypatch.setenv(paths.ROOT_ENV, str(tmp_path))  # what `octolib --root DIR` sets
    monkeypatch.chdir(tmp_path)
    rec = paper_grid.load()
    assert rec is not None and len(rec.table) == 2 * rec.meta["gaits_per_robot"]


def test_a_record_that_should_be_there_but_is_not_is_an_error(tmp_path, monkeypatch):
    from octolib.core import paths

    checkout = tmp_path / "checkout"
    (checkout / "data" / "paper").mkdir(parents=True)
    (checkout / ".git").write_text("gitdir: elsewhere\n")  # a git checkout (a worktree)
    monkeypatch.setattr(paths, "PACKAGE_ROOT", checkout)
    with pytest.raises(FileNotFoundError, match="snake_table1.parquet: the paper-grid record"):
        paper_grid.load()
    # half a record is an error wherever it lies
    (tmp_path / "snake_table1.parquet").write_bytes(b"x")
    with pytest.raises(FileNotFoundError, match="snake_table1.json"):
        paper_grid.load(tmp_path)


def test_the_sub_grid_is_read_from_a_current_record_and_equals_the_swum_one(tmp_path, monkeypatch):
    """Notebook 06 takes its sub-grid's rows from the record only when they are the same
    simulations: same twin, parameters and run length; they then equal a fresh run's."""
    from dataclasses import dataclass

    from octolib.snake import grid as snake_grid

    @dataclass(frozen=True)
    class Sizes:  # every 18th/20th/10th value: the first and last of each axis, 8 gaits
        omega_every: int = 17
        amplitude_every: int = 19
        phi_every: int = 9
        control_steps: int = 20
        chunk_gaits: int = 4

    sizes = Sizes()
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    paper_grid.record(
        progress=False,
        out_dir=tmp_path / "rec",
        gaits=snake_grid.table1_gaits(1, 19, 9),  # more gaits than the sub-grid
        control_steps=20,
    )
    read = paper_grid.robot_grids(sizes, folder=tmp_path / "rec")
    assert read.from_record and "rows read from the record" in read.source
    assert len(read.table) == 2 * len(snake_grid.gaits_for(sizes)) == 16
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "fresh"))
    swum = paper_grid.robot_grids(sizes, folder=tmp_path / "none")
    assert not swum.from_record and "swum now (no record)" in swum.source
    pd.testing.assert_frame_equal(read.table, swum.table, check_exact=False, rtol=1e-12)
    # another run length (or twin): swum, not read
    longer = paper_grid.robot_grids(Sizes(control_steps=30), folder=tmp_path / "rec")
    assert not longer.from_record and "not this run's" in longer.source
