"""Times come from one source: docs/timings.json feeds the README's first screen, docs/running.md,
`octolib run --help`, the start line of a run and the manifests' estimates."""

from __future__ import annotations

import json
import re

import pytest

from octolib.core import cli, paths, readme, robots, timings

ROOT = paths.PACKAGE_ROOT


def test_the_readme_first_screen_gives_the_measured_times():
    text = (ROOT / "README.md").read_text()
    block = readme.blocks(text)["times"]
    assert block == timings.times_block()
    assert text.index("generated: times") < text.index("## What we found")  # first screen
    for needle in ("`make reproduce`", "`make test`", "PROFILE=quick"):
        assert needle in block


def test_running_md_states_the_recorded_standard_times():
    text = (ROOT / "docs" / "running.md").read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| `standard`"))
    stated = dict(re.findall(r"\b(0[1-6]): (?:about )?(\d+\.\d)", row))
    measured = {s[:2]: m for s, m in timings.measured_minutes("standard").items()}
    assert stated.keys() == measured.keys()
    for nb, minutes in stated.items():
        assert float(minutes) == round(measured[nb], 1), nb
    total = re.search(r"about (\d+) min in sum", row)
    assert total and int(total.group(1)) == round(timings.profile_minutes("standard"))


def test_run_help_quotes_the_record_not_old_targets():
    (sub,) = [a for a in cli._parser()._actions if a.dest == "command"]
    text = " ".join(sub.choices["run"].format_help().split())
    assert "< 45 min" not in text and "< 10 min" not in text
    for profile in ("quick", "standard"):
        assert " ".join(timings.profile_help(profile).split()) in text


def test_the_manifests_estimates_are_the_measured_times_where_measured():
    minutes = timings.estimates("standard")
    measured = timings.measured_minutes("standard")
    assert measured
    for stem, m in measured.items():
        assert minutes[stem] == m
    assert minutes["02_data_model"] == measured["02_data_model"] != 0.8  # the manifest says 0.8
    assert robots.notebook_minutes()["standard"]["02"] == 0.8  # the manifest alone
    assert timings.manifest_minutes("quick")["02_data_model"] == 4.2


def test_run_estimate_prefers_this_machine_then_the_record(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    # the record as it stood on 2026-12-17 for these two (9.2 and 20.9 min)
    record = {"standard": {"notebooks": {"01_calibration": {"seconds": 552},
                                         "02_data_model": {"seconds": 1254}}}}  # fmt: skip
    monkeypatch.setattr(timings, "read_record", lambda path=None: record)
    stems = ["01_calibration", "02_data_model"]
    line = timings.run_estimate(stems, "standard")
    assert line.startswith("standard: about 30 min on this machine (0 of 2")  # 9.2 + 20.9
    timings.record("01_calibration", "standard", 60.0)
    assert timings.run_estimate(stems, "standard").startswith("standard: about 22 min")
    assert "about 21 min (measured on 2 cores" in timings.describe("02_data_model", "standard")


def test_save_copies_this_machines_times_into_the_record(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    record = tmp_path / "timings-record.json"
    record.write_text(json.dumps({"quick": {"total_seconds": 776, "notebooks": {"01_a": None}}}))
    assert timings.profile_minutes("quick", json.loads(record.read_text())) == 776 / 60
    timings.record("01_a", "quick", 90.4)
    saved = timings.save("quick", record)
    assert saved["quick"]["notebooks"]["01_a"]["seconds"] == 90
    assert timings.profile_minutes("quick", saved) == 1.5  # its own notebooks' sum now
    assert timings.profile_help("paper", saved) == "not measured as a whole"


def test_the_run_summary_counts_one_notebook_in_the_singular(tmp_path, monkeypatch):
    from octolib.core import workbook

    monkeypatch.setenv("OCTOLIB_FIGURES", str(tmp_path))
    one = workbook.NotebookRun("01_a", 60.0, tmp_path / "01_a.ipynb")
    assert workbook.summary([one]).startswith("octolib run: 1 notebook in 1.0 min")
    assert workbook.summary([one, one]).startswith("octolib run: 2 notebooks in 2.0 min")


def test_a_measured_total_scales_the_manifests_estimates_of_the_notebooks(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    # a record with only the whole workbook's time (as the 2026-12-17 one: 776 s)
    record = {"quick": {"total_seconds": 776, "notebooks": {}}}
    monkeypatch.setattr(timings, "read_record", lambda path=None: record)
    quick = timings.estimates("quick")
    assert not timings.measured_minutes("quick")  # only the whole workbook was timed
    assert round(sum(quick.values()), 1) == round(timings.profile_minutes("quick"), 1) == 12.9
    stems = sorted(quick)
    line = timings.run_estimate(stems, "quick")
    assert line.startswith(f"quick: about {timings.profile_minutes('quick'):.0f} min")
    manifest = timings.manifest_minutes("quick")
    assert quick["04_gait_design"] / quick["02_data_model"] == pytest.approx(
        manifest["04_gait_design"] / manifest["02_data_model"]
    )
