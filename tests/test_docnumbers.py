"""No number in docs/findings.md (arm and biped parts), docs/running.md or the README
contradicts the claims tables or the other sources it comes from (octolib.core.docnumbers)."""

from __future__ import annotations

import shutil

from octolib.core import docnumbers, paths


def test_the_docs_numbers_agree_with_their_sources():
    assert docnumbers.contradictions(docnumbers.STATEMENTS) == []


def test_a_contradicted_or_vanished_number_is_named(tmp_path):
    root = tmp_path
    (root / "docs").mkdir()
    shutil.copytree(paths.PACKAGE_ROOT / "figures" / "claims", root / "figures" / "claims")
    (root / "docs" / "findings.md").write_text(
        "RMS reprojection 0.12 px, and the MLP reaches a test\nRMSE of 0.26 mm (tip ...)"
    )
    found = docnumbers.contradictions(docnumbers.STATEMENTS[:7], root=root)
    assert (
        "docs/findings.md: stereo RMS reprojection (px): states 0.12, the source says" in (found[0])
    )
    assert not any("MLP test RMSE" in line for line in found)  # agrees, across a line break
    assert any("focal length error (%): the sentence is gone" in line for line in found)


def test_a_stated_number_agrees_at_its_own_digits():
    assert docnumbers.agrees("0.09", 0.09043) and docnumbers.agrees("1,047", 1047)
    assert docnumbers.agrees("0.9", 0.9195) and docnumbers.agrees("-0.13", -0.127)
    assert not docnumbers.agrees("24", 23) and not docnumbers.agrees("0.92", 0.9149)
