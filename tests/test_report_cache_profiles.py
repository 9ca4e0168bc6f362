import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, profiles, report


@pytest.fixture
def tmp_dirs(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "fig"))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    return tmp_path


def test_claims_csv_has_exact_columns_kind_and_holds_text(tmp_dirs):
    c = report.Claims("07_demo", profile="quick", seed=2, executor="local")
    c.add("a", 1, 1.00001, "mm", kind="measured", holds=True)
    c.add("b", 2, np.float64(3.5), "", kind="check", holds=False, note="note")
    c.add("c", "x", "y", kind="not-comparable", note="our task differs")
    c.write()
    df = report.read_claims(tmp_dirs / "fig" / "claims" / "07_demo.csv")
    assert list(df.columns) == ["claim", "paper", "ours", "unit", "kind", "holds", "note"]
    assert list(df["holds"]) == ["true", "false", "n/a"]
    assert list(df["kind"]) == ["measured", "check", "not-comparable"]
    assert df["ours"][1] == "3.5"
    prov = report.read_provenance(tmp_dirs / "fig" / "claims" / "07_demo.csv")
    assert prov["profile"] == "quick" and prov["seed"] == 2 and prov["executor"] == "local"
    assert {"commit", "dirty", "written_utc", "cache_keys", "run_id"} <= set(prov)


def test_claims_reject_bad_holds_kind_nan_and_empty(tmp_dirs):
    c = report.Claims("07_demo")
    with pytest.raises(TypeError, match="holds"):
        c.add("a", 1, 1, kind="measured", holds="yes")
    with pytest.raises(ValueError, match="kind 'measure'"):
        c.add("a", 1, 1, kind="measure", holds=True)
    with pytest.raises(ValueError, match="not-comparable row takes holds=None"):
        c.add("a", 1, 1, kind="not-comparable", holds=True, note="why")
    with pytest.raises(ValueError, match="not-comparable row takes holds=None"):
        c.add("a", 1, 1, kind="not-comparable")
    with pytest.raises(ValueError, match="NaN"):
        c.add("a", 1, float("nan"), kind="measured", holds=False)
    with pytest.raises(TypeError):
        c.add("a", 1, 1, "mm", True)  # kind is keyword-only: an old positional call fails
    with pytest.raises(ValueError, match="recorded no claims"):
        c.write()


def test_read_claims_names_bad_columns_and_kinds(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("claim,paper,ours\na,1,2\n")
    with pytest.raises(ValueError, match="expected"):
        report.read_claims(p)
    p.write_text("claim,paper,ours,unit,kind,holds,note\na,1,2,,guess,true,\n")
    with pytest.raises(ValueError, match="column 'kind'"):
        report.read_claims(p)


def _table(nb, profile, run_id, rows, monkeypatch):
    monkeypatch.setenv(report.RUN_ID_ENV, run_id)
    c = report.Claims(nb, profile=profile, seed=0)
    for kind, holds in rows:
        c.add(
            f"{kind} {holds}",
            1,
            1,
            kind=kind,
            holds=holds,
            note="differs" if kind == "not-comparable" else "",
        )
    c.write()


def test_report_counts_measured_holds_only_and_shows_each_tables_provenance(tmp_dirs, monkeypatch):
    _table(
        "01_a",
        "standard",
        "run1",
        [("measured", True), ("measured", False), ("by-construction", True), ("check", True)],
        monkeypatch,
    )
    _table("02_b", "standard", "run1", [("measured", True), ("not-comparable", None)], monkeypatch)
    text = report.assemble_report().read_text()
    assert "## 01_a" in text and "## 02_b" in text and "mujoco" in text
    assert "measured claims: **2 of 3 hold**, 1 do not" in text
    assert "1 by-construction, 1 check, 1 not-comparable" in text
    assert text.count("profile `standard`, seed `0`") == 3  # the newest run and both tables
    assert "stale" not in text


def test_report_marks_tables_of_another_profile_seed_or_code_stale_not_an_earlier_run(
    tmp_dirs, monkeypatch
):
    import json
    import time

    _table("01_a", "standard", "run1", [("measured", True)], monkeypatch)
    _table("02_b", "standard", "run1", [("measured", True)], monkeypatch)
    _table("03_c", "standard", "run1", [("measured", True)], monkeypatch)
    time.sleep(1.1)
    _table("01_a", "quick", "run2", [("measured", False)], monkeypatch)
    _table("03_c", "quick", "run3", [("measured", False)], monkeypatch)  # an earlier run
    text = report.assemble_report().read_text()
    assert "Profile `quick`: not the reproduction" in text  # the banner
    assert "stale tables: 02_b (" in text
    b = text[text.index("## 02_b") : text.index("## 03_c")]
    assert "**stale**: profile standard (newest table: quick)" in b
    for stem in ("01_a", "03_c"):  # same profile, seed and code: not stale
        section = text[text.index(f"## {stem}") :].split("\n## ")[0]
        assert "stale" not in section
    # a cached result computed by code that has since changed makes its table stale
    side = tmp_dirs / "fig" / "claims" / "03_c.json"
    prov = json.loads(side.read_text())
    prov["cache_keys"] = {"snake_grid-0123456789ab": "000000000000"}
    side.write_text(json.dumps(prov))
    t = report.tally(report.tables())
    assert t.stale["03_c"] == ["the code behind its cached results (snake_grid) has changed since"]
    prov["seed"] = 3
    prov["written_utc"] = (
        "2000-01-01T00:00:00Z"  # not the newest (run2 and run3 may share a second)
    )
    side.write_text(json.dumps(prov))
    assert "seed 3 (newest table: 0)" in report.tally(report.tables()).stale["03_c"]
    side.unlink()
    assert "it has no provenance sidecar" in report.assemble_report().read_text()


def test_a_standard_report_has_no_banner(tmp_dirs, monkeypatch):
    _table("01_a", "standard", "run1", [("measured", True)], monkeypatch)
    assert "not the reproduction" not in report.assemble_report().read_text()


def test_cache_reuses_same_config_and_recomputes_other(tmp_dirs):
    calls = []

    def compute():
        calls.append(1)
        return pd.DataFrame({"v": [len(calls)]})

    a = cache.frame("demo", {"n": 3}, compute)
    b = cache.frame("demo", {"n": 3}, compute)
    c = cache.frame("demo", {"n": 4}, compute)
    assert len(calls) == 2
    assert a.equals(b) and c["v"][0] == 2
    e = cache.entry("demo", {"n": 3}, "parquet")
    meta = e.provenance()
    assert meta["config"] == {"n": 3} and meta["hash"] == e.key and "versions" in meta


def test_cache_arrays_round_trip(tmp_dirs):
    out = cache.arrays("arr", {"k": 1}, lambda: {"x": np.arange(4)})
    again = cache.arrays("arr", {"k": 1}, lambda: pytest.fail("recomputed"))
    np.testing.assert_array_equal(out["x"], again["x"])


def test_config_hash_is_order_independent_and_rejects_objects():
    assert cache.config_hash({"a": 1, "b": [1, 2]}) == cache.config_hash({"b": [1, 2], "a": 1})
    assert cache.config_hash({"a": 1}) != cache.config_hash({"a": 2})
    with pytest.raises(TypeError, match="cannot be hashed"):
        cache.config_hash({"a": object()})


def test_profiles_table():
    assert set(profiles.PROFILES) == {"quick", "standard", "paper"}
    assert profiles.get("quick").name == "quick"
    with pytest.raises(ValueError, match="expected one of quick, standard, paper"):
        profiles.get("fast")


def test_cache_key_includes_the_computing_code(tmp_dirs, monkeypatch):
    e = cache.entry("demo", {"n": 3}, "parquet", system="snake")
    assert e.system == "snake" and cache.entry("demo", {"n": 3}, "parquet").system == "all"
    before = e.key
    monkeypatch.setitem(cache._versions, "snake", "0" * 12)  # as if snake's source changed
    assert cache.entry("demo", {"n": 3}, "parquet", system="snake").key != before
    with pytest.raises(ValueError, match="unknown system"):
        cache.entry("demo", {}, "parquet", system="fish")


# how the code version follows the sources and skips presentation, and how a result's system
# is found: tests/test_robots_and_keys.py


def test_rewritten_figures_do_not_make_a_claims_table_dirty(tmp_path, monkeypatch):
    import subprocess

    repo = tmp_path / "repo"
    (repo / "figures").mkdir(parents=True)
    (repo / "octolib").mkdir()
    for f in ("figures/a.png", "octolib/x.py"):
        (repo / f).write_text("v1\n")

    def run(*a):
        return subprocess.run(["git", *a], cwd=repo, check=True, capture_output=True)

    run("init", "-q")
    run("-c", "user.name=t", "-c", "user.email=t@t", "add", "-A")
    run("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x")
    monkeypatch.setattr(report.paths, "ROOT", repo)
    assert report.source_dirty() is False
    (repo / "figures" / "a.png").write_text("v2\n")  # what a run does to its figures
    assert report.source_dirty() is False
    (repo / "octolib" / "x.py").write_text("v2\n")  # an edit to the code
    assert report.source_dirty() is True


def test_a_sweep_is_keyed_on_the_system_of_its_chunk_function():
    import pandas as pd

    from octolib.snake import grid as snake_grid

    gaits = pd.DataFrame({"omega": [1.6], "amplitude": [0.3], "phi_deg": [54.0]})
    s = snake_grid.grid_sweep("x", "rigid", snake_grid.twin.SnakeParams(), gaits, 10)
    # the system of its chunk function: the scope the snake manifest declares for the grid
    assert s.entry.system == "snake:grid"
    assert cache.module_system("octolib.biped.speed_trials") == "biped"
    assert cache.module_system("octolib.core.sweep") is None
    assert cache.module_system("functools") is None


def test_a_report_rebuilt_from_the_same_tables_is_not_rewritten(tmp_dirs, monkeypatch):
    import os

    _table("01_a", "standard", "run1", [("measured", True)], monkeypatch)
    out = report.assemble_report()
    text = out.read_text()
    os.utime(out, (0, 0))  # an old file: a rewrite would change its mtime
    # another minute: only the "report written" line would differ
    stamped = text.replace("- report written 20", "- report written 19", 1)
    assert stamped != text
    out.write_text(stamped)
    os.utime(out, (0, 0))
    assert report.assemble_report().read_text() == stamped
    assert out.stat().st_mtime == 0
    _table("02_b", "standard", "run1", [("measured", False)], monkeypatch)
    assert "## 02_b" in report.assemble_report().read_text()  # new content is written
