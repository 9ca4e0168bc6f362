
import numpy as np
import pandas as pd
import pytest

from octolib.core import cache, profiles, report


@pytest.fixture
def tmp_dirs(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path / "fig"))
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / "data"))
    return tmp_path


def test_claims_csv_has_exact_columns_and_holds_text(tmp_dirs):
    c = report.Claims("07_demo")
    c.add("a", 1, 1.00001, "mm", True)
    c.add("b", 2, np.float64(3.5), "", False, "note")
    c.add("c", "x", "y", holds=None)
    c.write()
    df = report.read_claims(tmp_dirs / "fig" / "claims" / "07_demo.csv")
    assert list(df.columns) == ["claim", "paper", "ours", "unit", "holds", "note"]
    assert list(df["holds"]) == ["true", "false", "n/a"]
    assert df["ours"][1] == "3.5"


def test_claims_reject_bad_holds_and_empty(tmp_dirs):
    c = report.Claims("07_demo")
    with pytest.raises(TypeError, match="holds"):
        c.add("a", 1, 1, holds="yes")
    with pytest.raises(ValueError, match="recorded no claims"):
        c.write()


def test_read_claims_names_bad_columns(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("claim,paper,ours\na,1,2\n")
    with pytest.raises(ValueError, match="expected"):
        report.read_claims(p)


def test_report_has_one_table_per_notebook(tmp_dirs):
    for nb in ("01_a", "02_b"):
        c = report.Claims(nb)
        c.add("x", 1, 1, holds=True)
        c.write()
    text = report.assemble_report("quick", 3).read_text()
    assert "## 01_a" in text and "## 02_b" in text
    assert "profile: `quick`, seed: `3`" in text and "mujoco" in text
    assert "2 hold, 0 do not" in text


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
