"""Caches that heal: a damaged cached file or sweep part is reported in one line and
recomputed, never returned and never fatal; parts that do not belong where they lie are
rejected."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, sweep, sweep_model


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


def _directory_as(part: Path) -> None:
    part.unlink()
    part.mkdir()


def _part_of_another_configuration(part: Path) -> None:
    other = sweep.Sweep("heal", {"n": 12, "v": 2}, sweep.chunked(range(12), 3), _chunk)
    with pytest.raises(sweep.SweepInterrupted):
        sweep.run(other, sweep.LocalExecutor(1), progress=False, stop_after=2)
    for ext in (".parquet", ".json"):
        shutil.copy(other.part_path(1).with_suffix(ext), part.with_suffix(ext))


_MIXUPS = {
    "a directory as part 1": _directory_as,
    "the same chunk of another configuration": _part_of_another_configuration,
}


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
    elif how in _MIXUPS:
        _MIXUPS[how](p1)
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
        "the same chunk of another configuration",
        "a directory as part 1",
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
    assert sweep_model.items_digest(a) == sweep_model.items_digest(b)  # no memory addresses
    assert sweep_model.items_digest(sweep.Chunk(0, 1, (1, 2))) != sweep_model.items_digest(
        sweep.Chunk(0, 1, (1, 3))
    )
    assert sweep_model.items_digest(sweep.Chunk(0, 1, (1, 2))) != sweep_model.items_digest(
        sweep.Chunk(0, 2, (1, 2))
    )


# ---- entries that know their key (issue 29) -------------------------------------------------
def _cache_lines(capsys) -> list[str]:
    err = capsys.readouterr().err.splitlines()
    return [line for line in err if line.startswith("octolib cache:")]


TRAINING = pd.DataFrame({"i": np.arange(149), "v": np.linspace(0, 1, 149)})
FRESH = pd.DataFrame({"i": np.arange(16), "v": np.linspace(1, 2, 16)})


@pytest.mark.parametrize("other", ["another name", "same name, another configuration"])
def test_a_swapped_file_and_sidecar_pair_is_refused_and_recomputed(data, capsys, other):
    """The 16-row fresh-target table and its sidecar put in place of the 149-row training set:
    both are whole, but the sidecar is another entry's."""
    compute, calls = _counting(lambda: TRAINING.copy())
    cache.frame("posture_training", {"n": 149}, compute)
    name, config = (
        ("fresh_targets", {"n": 149})
        if other == "another name"
        else (
            "posture_training",
            {"n": 16},
        )
    )
    cache.frame(name, config, lambda: FRESH.copy())
    mine, theirs = (
        cache.entry("posture_training", {"n": 149}, "parquet"),
        cache.entry(name, config, "parquet"),
    )
    shutil.copy(theirs.path, mine.path)
    shutil.copy(theirs.sidecar, mine.sidecar)
    capsys.readouterr()
    again = cache.frame("posture_training", {"n": 149}, compute)
    pd.testing.assert_frame_equal(again, TRAINING)
    assert len(calls) == 2
    (line,) = _cache_lines(capsys)
    assert f"its sidecar is entry {theirs.path.stem}.parquet's, not this one's" in line
    assert line.endswith("recomputing it")
    pd.testing.assert_frame_equal(cache.frame("posture_training", {"n": 149}, compute), TRAINING)
    assert len(calls) == 2  # healed


def test_a_sidecar_whose_configuration_was_edited_is_refused(data, capsys):
    cache.frame("t", {"k": 1}, lambda: TABLE)
    e = cache.entry("t", {"k": 1}, "parquet")
    meta = json.loads(e.sidecar.read_text())
    meta["config"] = {"k": 2}
    e.sidecar.write_text(json.dumps(meta))
    compute, calls = _counting(lambda: TABLE.copy())
    cache.frame("t", {"k": 1}, compute)
    assert len(calls) == 1
    assert "configuration or code version is not this entry's" in _cache_lines(capsys)[0]


def test_another_entrys_file_under_this_entrys_sidecar_is_refused(data, capsys):
    cache.frame("t", {"k": 1}, lambda: TABLE)
    cache.frame("t", {"k": 2}, lambda: TABLE.head(999))
    a, b = cache.entry("t", {"k": 1}, "parquet"), cache.entry("t", {"k": 2}, "parquet")
    shutil.copy(b.path, a.path)  # the sidecar stays a's
    compute, calls = _counting(lambda: TABLE.copy())
    assert len(cache.frame("t", {"k": 1}, compute)) == 1000 and len(calls) == 1
    (line,) = _cache_lines(capsys)
    assert "the sidecar says" in line


def test_what_the_checks_do_not_guarantee_crafted_content_with_a_consistent_sidecar(
    data, tmp_path, capsys
):
    """Documented limit: the checks catch damage and mix-ups, they do not authenticate. A
    whole, readable table written into data/ with a sidecar recomputed to fit (name, key,
    configuration, sha256, rows) is used. What does hold: a crafted pickle with a consistent
    sidecar still runs no code (the reader refuses it) and is recomputed."""
    cache.frame("t", {"k": 1}, lambda: TABLE)
    e = cache.entry("t", {"k": 1}, "parquet")
    crafted = TABLE.assign(b=-1.0)
    crafted.to_parquet(e.path, index=False)
    meta = json.loads(e.sidecar.read_text())
    meta.update(cache.describe_file(e.path))
    e.sidecar.write_text(json.dumps(meta))
    pd.testing.assert_frame_equal(cache.frame("t", {"k": 1}, lambda: TABLE), crafted)
    assert _cache_lines(capsys) == []

    import pickle

    import torch

    marker = tmp_path / "code_ran"

    class Evil:
        def __reduce__(self):
            return (Path.touch, (marker,))

    m = cache.entry("model", {"k": 1}, "pt")
    m.commit(lambda p: torch.save({"w": torch.ones(3)}, p))
    m.path.write_bytes(pickle.dumps(Evil()))
    meta = json.loads(m.sidecar.read_text())
    meta.update(cache.describe_file(m.path))
    m.sidecar.write_text(json.dumps(meta))
    assert m.load(lambda p: torch.load(p, weights_only=True)) is None
    assert not marker.exists()
    (line,) = _cache_lines(capsys)
    assert "cannot be read (UnpicklingError" in line


def _fifo(p: Path) -> None:
    os.mkfifo(p)


@pytest.mark.parametrize("what", ["directory", "link", "dangling link", "fifo"])
@pytest.mark.parametrize("where", ["path", "sidecar"])
def test_a_directory_link_or_special_file_in_place_of_an_entry_is_moved_aside(
    data, capsys, what, where
):
    """posture_closed_loop.parquet as a folder once made notebook 03 fail on every run."""
    compute, calls = _counting(lambda: TABLE.copy())
    e = cache.entry("posture_closed_loop", {"k": 1}, "parquet")
    if where == "sidecar":
        cache.frame("posture_closed_loop", {"k": 1}, compute)
        e.sidecar.unlink()
    data.mkdir(parents=True, exist_ok=True)
    target = getattr(e, where)
    target.unlink(missing_ok=True)
    if what == "directory":
        target.mkdir()
        (target / "inside.txt").write_text("kept")
    elif what == "link":
        other = data / "elsewhere.parquet"
        TABLE.to_parquet(other, index=False)
        target.symlink_to(other)
    elif what == "dangling link":
        target.symlink_to(data / "nothing-here")
    else:
        _fifo(target)
    capsys.readouterr()
    out = cache.frame("posture_closed_loop", {"k": 1}, compute)  # never hangs on the FIFO
    pd.testing.assert_frame_equal(out, TABLE)
    (line,) = _cache_lines(capsys)
    kind = {"directory": "a directory", "fifo": "a special file"}.get(what, "a symbolic link")
    assert f"{target.name} is {kind}" in line
    assert "moved aside to" in line and line.endswith("recomputing it")
    assert e.path.is_file() and e.sidecar.is_file() and not e.path.is_symlink()
    moved = list((data / ".aside").iterdir())
    assert len(moved) == 1 and moved[0].name.startswith(target.name)
    if what == "directory":
        assert (moved[0] / "inside.txt").read_text() == "kept"  # moved, not deleted
    n = len(calls)
    pd.testing.assert_frame_equal(cache.frame("posture_closed_loop", {"k": 1}, compute), TABLE)
    assert len(calls) == n and _cache_lines(capsys) == []


def test_commit_over_a_directory_moves_it_aside(data, capsys):
    e = cache.entry("m", {"k": 1}, "pt")
    e.path.parent.mkdir(parents=True, exist_ok=True)
    e.path.mkdir()
    e.commit(lambda p: p.write_bytes(b"x" * 10))
    assert e.path.read_bytes() == b"x" * 10 and e.check() is None
    assert "moved aside to" in _cache_lines(capsys)[0]


# ---- temporaries ---------------------------------------------------------------------------
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_temporaries_have_unique_names_and_stale_ones_are_cleaned(tmp_path):
    names = {cache.temporary_name(tmp_path / "x.parquet") for _ in range(100)}
    assert len(names) == 100
    assert all(n.name.startswith(".x.parquet.") and n.name.endswith(".tmp") for n in names)
    host = cache._host()
    dead, alive = _dead_pid(), os.getpid()
    stale = tmp_path / f".a.parquet.{host}.{dead}.0123abcd.tmp"
    old_style = tmp_path / f"b.parquet.tmp{dead}"
    running = tmp_path / f".c.parquet.{host}.{alive}.0123abcd.tmp"
    remote_young = tmp_path / f".d.parquet.otherhost.{dead}.0123abcd.tmp"
    remote_old = tmp_path / f".e.parquet.otherhost.{dead}.0123abcd.tmp"
    entry = tmp_path / "f.parquet"
    for f in (stale, old_style, running, remote_young, remote_old, entry):
        f.write_bytes(b"x")
    week = 7 * 24 * 3600
    os.utime(remote_old, (os.path.getmtime(remote_old) - week,) * 2)
    assert set(cache.clean_temporaries(tmp_path)) == {stale, old_style, remote_old}
    assert {p.name for p in tmp_path.iterdir()} == {running.name, remote_young.name, entry.name}


def test_a_stale_temporary_in_the_data_folder_is_cleaned_when_a_process_starts(tmp_path):
    """Another process (a fresh interpreter) removes a temporary whose writer died."""
    folder = tmp_path / "data"
    folder.mkdir()
    stale = folder / f".t-0123.parquet.{cache._host()}.{_dead_pid()}.0123abcd.tmp"
    stale.write_bytes(b"half a table")
    code = (
        "import pandas as pd\nfrom octolib.core import cache\n"
        "cache.frame('t', {'k': 1}, lambda: pd.DataFrame({'a': [1]}), system='all')\n"
    )
    env = {**os.environ, "OCTOLIB_DATA": str(folder)}
    subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=120)
    assert not stale.exists()


def test_a_planted_ppo_incoming_file_never_replaces_a_cached_policy(data, capsys):
    """A file dropped into data/ under the name a worker's policy arrives by is reported and
    removed; the cached policy stays. The policy the training's rows name is committed."""
    from octolib.snake import ppo_sweep as rl
    from octolib.snake import twin

    run, shared = ("soft", "R1", 0), (twin.SnakeParams(), 64, 16, 16)
    good = b"the policy of this training"
    rows = pd.DataFrame({"robot": ["soft"], "reward": ["R1"], "seed": [0]}).assign(
        model_sha256=__import__("hashlib").sha256(good).hexdigest()
    )
    incoming = data / f"{rl.model_file_stem(run, shared)}.incoming"
    e = rl.model_entry(run, shared)
    data.mkdir(parents=True, exist_ok=True)
    incoming.write_bytes(good)
    rl._commit_models([run], shared, rows)
    assert e.path.read_bytes() == good and e.check() is None and not incoming.exists()
    assert _cache_lines(capsys) == []
    incoming.write_bytes(b"a planted policy")  # with the cached table and policy in place
    rl._commit_models([run], shared, rows)
    assert e.path.read_bytes() == good and not incoming.exists()
    (line,) = _cache_lines(capsys)
    assert incoming.name in line and "not the policy this training returned" in line
    assert line.endswith("removed, not used")
    e.path.unlink()  # even where the policy is missing, a planted file does not fill it in
    incoming.write_bytes(b"a planted policy")
    rl._commit_models([run], shared, rows)
    assert not e.path.exists() and not incoming.exists()
