"""Records in data/paper/ that cannot be edited silently (issue 44, item 1): every sidecar is
covered by its own checksum and its fields are checked against its table; a damaged or
edited sidecar is named in one line and the record treated as absent (the sub-grid swum
now, the whole grid refused with the fix, a PPO run left out)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest

from octolib.core import cache, paths, profiles, sidecar
from octolib.snake import grid as snake_grid
from octolib.snake import metrics, paper_grid, ppo_record


def _grid_record(folder: Path, signed: bool = True) -> Path:
    """A small hand-made Table 1 record (2 gaits per robot, 1000 control steps)."""
    folder.mkdir(parents=True, exist_ok=True)
    gaits = snake_grid.table1_gaits(17, 19, 9).head(2)
    rows = [
        {**g, "robot": k, "speed_m_s": 0.01, "power_w": 1e-4, "power_seg_w": 2e-5}
        | {c: 1e-4 for c in metrics.POWER_COLUMNS if c not in ("power_w", "power_seg_w")}
        | {"reactive_share": 0.1, "net_speed_m_s": 0.01, "speed_cv": 0.1, "unstable": False}
        for k in ("soft", "rigid")
        for g in gaits.to_dict("records")
    ]
    table = pd.DataFrame(rows)[paper_grid.COLUMNS]
    path = folder / f"{paper_grid.NAME}.parquet"
    table.to_parquet(path, index=False)
    meta = {
        "name": paper_grid.NAME,
        "rows": len(table),
        "gaits_per_robot": 2,
        "control_steps": 1000,
        "params": paper_grid.twin.SnakeParams().as_dict(),
        "twin_version": "0" * 12,
        "commit": "abcdef0",
        "dirty": False,
        "sha256": cache.sha256_file(path),
        "finished_utc": "2026-12-24T00:00:00Z",
    }
    text = sidecar.text(meta) if signed else json.dumps(meta, indent=1)
    path.with_suffix(".json").write_text(text)
    return path.with_suffix(".json")


def _edit(side: Path, **fields) -> None:
    meta = json.loads(side.read_text())
    meta.update(fields)
    side.write_text(json.dumps(meta, indent=1))


def test_an_edited_control_steps_is_named_and_refused(tmp_path):
    """control_steps 1000 -> 250 once made the quick sub-grid read 1,000-step rows."""
    side = _grid_record(tmp_path)
    assert paper_grid.load(tmp_path).meta["control_steps"] == 1000
    _edit(side, control_steps=250)
    with pytest.raises(sidecar.DamagedRecord, match=r"snake_table1\.json: its sidecar_sha256"):
        paper_grid.load(tmp_path)


def test_a_sidecar_that_is_not_json_is_one_line_naming_it(tmp_path):
    side = _grid_record(tmp_path)
    side.write_text('{"rows": 4, "control_steps": 10')
    with pytest.raises(ValueError, match=r"snake_table1\.json: not JSON") as err:
        paper_grid.load(tmp_path)
    assert "\n" not in str(err.value) and "git checkout" in str(err.value)
    side.write_text("[1, 2]")
    with pytest.raises(sidecar.DamagedRecord, match="not a record's sidecar"):
        paper_grid.load(tmp_path)


def test_an_unsigned_sidecar_is_read_with_a_warning_checked_and_resigned(tmp_path, capsys):
    side = _grid_record(tmp_path, signed=False)
    assert paper_grid.load(tmp_path) is not None
    assert "has no sidecar_sha256" in capsys.readouterr().err
    # unsigned, its fields are still checked against the table
    _edit(side, gaits_per_robot=3)
    with pytest.raises(sidecar.DamagedRecord, match="gaits per robot"):
        paper_grid.load(tmp_path)
    _edit(side, gaits_per_robot=2)
    paper_grid.resign(tmp_path)
    assert sidecar.FIELD in json.loads(side.read_text())
    capsys.readouterr()
    paper_grid.load(tmp_path)
    assert "has no" not in capsys.readouterr().err
    _edit(side, control_steps=250)
    with pytest.raises(sidecar.DamagedRecord):
        paper_grid.resign(tmp_path)  # an edited sidecar is not blessed by --resign


def test_a_damaged_record_is_absent_for_a_sub_grid_and_refused_for_the_whole(
    tmp_path, monkeypatch, capsys
):
    @dataclass(frozen=True)
    class Sizes:
        omega_every: int = 17
        amplitude_every: int = 19
        phi_every: int = 9
        control_steps: int = 250
        chunk_gaits: int = 4

    side = _grid_record(tmp_path)
    _edit(side, control_steps=250)
    swum = []

    def swim(sizes, params):
        swum.append(sizes)
        gaits = snake_grid.gaits_for(sizes)
        return pd.concat([gaits.assign(robot=k) for k in ("soft", "rigid")]).reindex(
            columns=paper_grid.COLUMNS
        )

    monkeypatch.setattr(snake_grid, "robot_grids", swim)
    sub = paper_grid.robot_grids(Sizes(), folder=tmp_path)
    assert not sub.from_record and swum and "damaged" in sub.source
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "snake_table1.json" in err[0] and "swum now" in err[0]
    swum.clear()
    with pytest.raises(sidecar.DamagedRecord, match="git checkout -- data/paper"):
        paper_grid.robot_grids(profiles.get("paper").snake, folder=tmp_path)
    assert not swum


def _ppo_record(folder: Path) -> Path:
    """A hand-made PPO record of one run (3 iterations)."""
    folder.mkdir(parents=True)
    pd.DataFrame({"iteration": [1, 2, 3], "mean_return": [1.0, 2.0, 3.0]}).to_parquet(
        folder / "curve.parquet", index=False
    )
    (folder / "policy.pt").write_bytes(b"tensors")
    meta = {
        "run": {"robot": "soft", "reward": "R1", "seed": 0},
        "status": "partial",
        "timesteps": 3,
        "iterations": 3,
        "test": {"speed_m_s": 0.005},
        "rollout_env_steps_per_s": float("nan"),
        "sha256": {n: cache.sha256_file(folder / n) for n in ("curve.parquet", "policy.pt")},
    }
    sidecar.write(folder / "record.json", meta)
    return folder / "record.json"


def test_an_edited_ppo_test_speed_is_named_and_the_run_left_out(tmp_path, capsys):
    side = _ppo_record(tmp_path / "soft_R1_s0")
    other = _ppo_record(tmp_path / "rigid_R1_s0")
    assert len(ppo_record.load(tmp_path)) == 2
    _edit(side, test={"speed_m_s": 0.5})
    (rec,) = ppo_record.load(tmp_path)
    assert rec.folder.name == "rigid_R1_s0"
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "soft_R1_s0/record.json" in err[0] and "absent" in err[0]
    other.write_text("not json")
    assert ppo_record.load(tmp_path) == []
    assert "rigid_R1_s0/record.json: not JSON" in capsys.readouterr().err


def test_ppo_iterations_checked_against_the_curve_and_resign(tmp_path, capsys):
    side = _ppo_record(tmp_path / "soft_R1_s0")
    meta = json.loads(side.read_text())
    del meta[sidecar.FIELD]
    side.write_text(json.dumps(meta))
    (rec,) = ppo_record.load(tmp_path)
    assert "has no sidecar_sha256" in capsys.readouterr().err
    ppo_record.resign(tmp_path)
    assert sidecar.FIELD in json.loads(side.read_text())
    _edit(side, iterations=500, **{sidecar.FIELD: None})  # unsigned again, and edited
    assert ppo_record.load(tmp_path) == []
    assert "iterations 500, its curve has 3 rows" in capsys.readouterr().err


def test_the_committed_records_are_signed_and_whole(capsys):
    paper = paths.PACKAGE_ROOT / "data" / "paper"
    if not (paper / f"{paper_grid.NAME}.json").exists():
        pytest.skip("this checkout has no data/paper record")
    assert sidecar.FIELD in json.loads((paper / f"{paper_grid.NAME}.json").read_text())
    assert paper_grid.load() is not None
    runs = ppo_record.load()
    assert len(runs) == len(list((paper / "snake_ppo").glob("*/record.json")))
    for side in (paper / "snake_ppo").glob("*/record.json"):
        assert sidecar.FIELD in json.loads(side.read_text())
    assert "octolib record" not in capsys.readouterr().err
