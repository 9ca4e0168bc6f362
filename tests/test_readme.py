"""The README cannot drift: its generated blocks are what octolib.core.readme generates now
from the committed results, and its and docs/'s links resolve."""

from __future__ import annotations

import re

import pytest

from octolib.core import paths, readme

README = paths.ROOT / "README.md"
PAGES = [README, *sorted((paths.ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("name", sorted(readme.BLOCKS))
def test_generated_block_matches_what_octolib_report_would_write(name):
    found = readme.blocks(README.read_text(encoding="utf-8"))
    assert name in found, f"README.md has no generated {name!r} block"
    assert found[name] == readme.BLOCKS[name](), (
        f"README's {name!r} block is stale: run `octolib report` (or "
        f"python -c 'from octolib.core import readme; readme.update()')"
    )


def test_findings_come_first_and_every_headline_claim_is_in_a_table():
    lines = README.read_text(encoding="utf-8").splitlines()
    start = readme.markers("findings")[0]
    assert start in lines[:40], "the findings table must be on the README's first screen"
    table = readme.findings_block(paths.ROOT / "figures")  # raises on a renamed claim
    assert table.count("\n| 0") == len(readme.headline_claims())


def test_update_rewrites_only_between_the_markers(tmp_path):
    start, end = readme.markers("findings")
    page = tmp_path / "README.md"
    page.write_text(f"# title\n\n{start}\nold text\n{end}\n\ntail\n")
    assert readme.update(page, ["findings"]) == ["findings"]
    text = page.read_text()
    assert text.startswith("# title\n\n" + start + "\nFrom the `")
    assert text.endswith(f"\n{end}\n\ntail\n") and "old text" not in text


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_relative_links_resolve(page):
    text = page.read_text(encoding="utf-8")
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name}: link to {target} (no such file)"


def test_no_known_stale_statement():
    text = "\n".join(p.read_text(encoding="utf-8") for p in PAGES)
    assert "mujoco-core` is not\npublished" not in text and "24 of 62 hold" not in text
