"""Caches that heal: a damaged cached file or sweep part is reported in one line and
recomputed, never returned and never fatal; parts that do not belong where they lie are
rejected."""

from __future__ import annotations

import json
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, sweep


@pytest.fixture
def data(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    cache._healed.clear()
    return tmp_path / "data"


def _truncate(path: Path, keep: float = 0.5) -> None:
    raw = path.read_bytes()
    path.write_bytes(raw[: int(len(raw) * keep)])


def _counting(make):
    calls = []

    def compute():
        calls.append(1)
        return make()

    return compute, calls


TABLE = pd.DataFrame({"a": np.arange(1000), "b": np.linspace(0, 1, 1000)})


@pytest.mark.parametrize("damage", ["truncate", "empty", "garbage_sidecar", "no_sidecar"])
def test_a_damaged_parquet_entry_is_reported_and_recomputed(data, capsys, damage):
    compute, calls = _counting(lambda: TABLE.copy())
    first = cache.frame("t", {"k": 1}, compute)
    e = cache.entry("t", {"k": 1}, "parquet")
    if damage == "truncate":
        _truncate(e.path)
    elif damage == "empty":
        e.path.write_bytes(b"")
    elif damage == "garbage_sidecar":
        e.sidecar.write_text("{not json")
    else:
        e.sidecar.unlink()
    capsys.readouterr()
    again = cache.frame("t", {"k": 1}, compute)
    pd.testing.assert_frame_equal(again, first)
    assert len(calls) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"octolib cache: t ({e.path.name}): ")
    assert err[0].endswith("recomputing it")
    # healed: the third call reads the cache again
    pd.testing.assert_frame_equal(cache.frame("t", {"k": 1}, compute), first)
    assert len(calls) == 2


def test_a_valid_table_with_other_rows_is_not_returned(data, capsys):
    compute, calls = _counting(lambda: TABLE.copy())
    cache.frame("t", {"k": 1}, compute)
    e = cache.entry("t", {"k": 1}, "parquet")
    TABLE.head(10).to_parquet(e.path, index=False)  # a whole file, 10 rows instead of 1000
    assert len(cache.frame("t", {"k": 1}, compute)) == 1000 and len(calls) == 2
    assert "sidecar says" in capsys.readouterr().err
    # even with a sidecar whose checksum was made to fit, the row count catches it
    TABLE.head(10).to_parquet(e.path, index=False)
    meta = json.loads(e.sidecar.read_text())
    meta.update(sha256=cache.sha256_file(e.path), bytes=e.path.stat().st_size)
    e.sidecar.write_text(json.dumps(meta))
    assert len(cache.frame("t", {"k": 1}, compute)) == 1000 and len(calls) == 3
    assert "10 rows, the sidecar says 1000" in capsys.readouterr().err


def test_a_damaged_npz_entry_is_recomputed(data, capsys):
    compute, calls = _counting(lambda: {"x": np.arange(5000.0), "y": np.eye(30)})
    first = cache.arrays("a", {"k": 1}, compute)
    _truncate(cache.entry("a", {"k": 1}, "npz").path)
    again = cache.arrays("a", {"k": 1}, compute)
    assert len(calls) == 2 and all(np.array_equal(first[k], again[k]) for k in first)
    assert "octolib cache: a (" in capsys.readouterr().err


def test_a_damaged_pt_and_zip_entry_are_recomputed(data, capsys):
    import torch

    def make_pt(p):
        torch.save({"w": torch.arange(4000.0)}, p)

    def make_zip(p):
        with zipfile.ZipFile(p, "w") as z:
            z.writestr("policy.bin", bytes(range(256)) * 64)

    readers = {
        "pt": lambda p: torch.load(p, weights_only=True)["w"].sum().item(),
        "zip": lambda p: len(zipfile.ZipFile(p).read("policy.bin")),
    }
    for ext, make in (("pt", make_pt), ("zip", make_zip)):
        e = cache.entry(f"m_{ext}", {"k": 1}, ext)
        e.commit(make)
        good = e.load(readers[ext])
        _truncate(e.path)
        assert e.load(readers[ext]) is None  # reported, never returned
        assert not e.path.exists()
        e.commit(make)  # the caller recomputes
        assert e.load(readers[ext]) == good
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("bytes, the sidecar says" in line for line in err)


def test_a_file_that_passes_its_checksum_but_cannot_be_read_is_recomputed(data, capsys):
    e = cache.entry("m", {"k": 1}, "pt")
    e.commit(lambda p: p.write_bytes(b"not a torch file"))
    import torch

    assert e.load(lambda p: torch.load(p, weights_only=True)) is None
    assert "cannot be read" in capsys.readouterr().err and not e.path.exists()


def test_the_sidecar_records_sha256_and_rows(data):
    cache.frame("t", {"k": 1}, lambda: TABLE)
    meta = cache.entry("t", {"k": 1}, "parquet").provenance()
    assert meta["rows"] == 1000 and len(meta["sha256"]) == 64 and meta["bytes"] > 0


def test_write_atomic_leaves_no_temporary_file_on_error(tmp_path):
    def bad(p):
        p.write_bytes(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        cache.write_atomic(tmp_path / "x.bin", bad)
    assert list(tmp_path.iterdir()) == []


# ---- sweep parts ---------------------------------------------------------------------------
def _chunk(chunk: sweep.Chunk, shared, threads: int) -> pd.DataFrame:
    return pd.DataFrame(
        {"x": list(chunk.items), "x2": [x * x for x in chunk.items], "seed": chunk.seed}
    )


def _sweep() -> sweep.Sweep:
    return sweep.Sweep("heal", {"n": 12}, sweep.chunked(range(12), 3), _chunk)


def _damage(sw: sweep.Sweep, how: str) -> None:
    p0, p1 = sw.part_path(0), sw.part_path(1)
    if how == "truncated":
        _truncate(p1)
    elif how == "empty":
        p1.write_bytes(b"")
    elif how == "no sidecar":
        p1.with_suffix(".json").unlink()
    elif how == "copy of part 0 as part 1":
        shutil.copy(p0, p1)
        shutil.copy(p0.with_suffix(".json"), p1.with_suffix(".json"))
    elif how == "copy of part 0 as part 1, sidecar kept":
        shutil.copy(p0, p1)
    elif how == "part of another sweep":
        (sw.parts_dir / "part-00007.parquet").write_bytes(p0.read_bytes())
        (sw.parts_dir / "part-00007.json").write_text(p0.with_suffix(".json").read_text())
    elif how == "sidecar of other items":
        meta = json.loads(p1.with_suffix(".json").read_text())
        meta["items"] = "0123456789ab"
        p1.with_suffix(".json").write_text(json.dumps(meta))


@pytest.mark.parametrize(
    "how",
    [
        "truncated",
        "empty",
        "no sidecar",
        "copy of part 0 as part 1",
        "copy of part 0 as part 1, sidecar kept",
        "part of another sweep",
        "sidecar of other items",
    ],
)
def test_damaged_or_misplaced_parts_are_recomputed_at_resume(data, capsys, how):
    full = sweep.run(_sweep(), sweep.LocalExecutor(1), progress=False)
    shutil.rmtree(data)
    sw = _sweep()
    with pytest.raises(sweep.SweepInterrupted):
        sweep.run(sw, sweep.LocalExecutor(1), progress=False, stop_after=3)
    assert sw.done() == {0, 1, 2}
    _damage(sw, how)
    capsys.readouterr()
    out = sweep.run(_sweep(), sweep.LocalExecutor(1), progress=False)
    pd.testing.assert_frame_equal(out, full)
    assert out["x"].tolist() == list(range(12))  # no duplicate rows
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("octolib cache:")]
    assert len(err) == 1 and "sweep 'heal' part-0000" in err[0]


def test_a_damaged_merged_sweep_table_is_recomputed(data, capsys):
    full = sweep.run(_sweep(), sweep.LocalExecutor(1), progress=False)
    _truncate(_sweep().entry.path)
    pd.testing.assert_frame_equal(sweep.run(_sweep(), sweep.LocalExecutor(1), progress=False), full)
    assert "octolib cache: heal (" in capsys.readouterr().err


def test_a_parts_damaged_extra_file_is_recomputed(data, capsys):
    def with_file(chunk, shared, threads):
        return sweep.Part(_chunk(chunk, shared, threads), {f"f{chunk.index}.bin": b"x" * 100})

    sw = sweep.Sweep("files", {"n": 6}, sweep.chunked(range(6), 2), with_file)
    with pytest.raises(sweep.SweepInterrupted):
        sweep.run(sw, sweep.LocalExecutor(1), progress=False, stop_after=2)
    _truncate(data / "f1.bin")
    out = sweep.run(sw, sweep.LocalExecutor(1), progress=False)
    assert out["x"].tolist() == list(range(6)) and (data / "f1.bin").read_bytes() == b"x" * 100
    assert "its file f1.bin is missing or damaged" in capsys.readouterr().err


@pytest.mark.parametrize("damage", ["truncate", "crafted pickle"])
def test_a_damaged_forward_model_file_is_retrained_and_never_unpickled(
    data, tmp_path, capsys, damage
):
    import pickle

    from octolib.arm import forward_model as fm

    rng = np.random.default_rng(0)
    x = rng.uniform(0.5, 2.5, (60, 3))
    y = np.tile(x, 5) * 10
    cfg = fm.MLPConfig(depth=1, width=4, epochs=2, batch_size=16)
    first = fm.load_or_train(x, y, cfg, "h0", progress=False)
    e = cache.entry("forward_model", {"data": "h0", "mlp": fm.asdict(cfg)}, "pt", system="arm")
    assert e.path.exists()
    marker = tmp_path / "code_ran"

    class Evil:
        def __reduce__(self):
            return (Path.touch, (marker,))

    if damage == "truncate":
        _truncate(e.path)
    else:
        e.path.write_bytes(pickle.dumps(Evil()))
    again = fm.load_or_train(x, y, cfg, "h0", progress=False)
    assert not marker.exists()
    np.testing.assert_allclose(again.predict(x[:3]), first.predict(x[:3]), rtol=1e-5)
    assert "octolib cache: forward_model (" in capsys.readouterr().err


@pytest.mark.parametrize("ext", ["zip", "pt"])
def test_a_crafted_pickle_in_place_of_a_cached_file_never_reaches_a_reader(
    data, tmp_path, capsys, ext
):
    import pickle

    marker = tmp_path / "code_ran"

    class Evil:
        def __reduce__(self):
            return (Path.touch, (marker,))

    e = cache.entry(f"model_{ext}", {"k": 1}, ext)
    e.commit(lambda p: p.write_bytes(b"PK\x05\x06" + bytes(18)))
    e.path.write_bytes(pickle.dumps(Evil()))  # dropped into data/ by someone else
    read = []
    assert e.load(lambda p: read.append(pickle.loads(p.read_bytes()))) is None
    assert read == [] and not marker.exists()
    assert f"octolib cache: model_{ext} (" in capsys.readouterr().err and not e.path.exists()


def test_items_digest_is_stable_for_any_items():
    class Opaque:
        pass

    a = sweep.Chunk(0, 1, (Opaque(),))
    b = sweep.Chunk(0, 1, (Opaque(),))
    assert sweep.items_digest(a) == sweep.items_digest(b)  # no memory addresses
    assert sweep.items_digest(sweep.Chunk(0, 1, (1, 2))) != sweep.items_digest(
        sweep.Chunk(0, 1, (1, 3))
    )
    assert sweep.items_digest(sweep.Chunk(0, 1, (1, 2))) != sweep.items_digest(
        sweep.Chunk(0, 2, (1, 2))
    )
