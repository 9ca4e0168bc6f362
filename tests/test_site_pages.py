"""The site reads well: captioned figures on the index and on each notebook's page (captions
written in the plots modules), REPORT.md as a page, and nothing loaded from a CDN."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import nbformat
import pytest

from octolib.arm import plots as arm_plots
from octolib.biped import plots as biped_plots
from octolib.core import paths, plots, report, site


@pytest.fixture
def built(tmp_path, monkeypatch):
    figures, build = tmp_path / "figures", tmp_path / "build"
    monkeypatch.setenv("OCTOLIB_FIGURES", str(figures))
    monkeypatch.setenv("OCTOLIB_BUILD", str(build))
    (build / "notebooks").mkdir(parents=True)
    nb = nbformat.v4.new_notebook()
    code = nbformat.v4.new_code_cell("slider")
    code.outputs = [
        nbformat.v4.new_output(
            "display_data",
            data={
                "application/vnd.jupyter.widget-view+json": {
                    "model_id": "abc",
                    "version_major": 2,
                    "version_minor": 0,
                },
                "text/plain": "IntSlider(value=1)",
            },
        )
    ]
    nb.cells = [nbformat.v4.new_markdown_cell("# 01 calibration"), code]
    nb.metadata["widgets"] = {
        "application/vnd.jupyter.widget-state+json": {
            "state": {},
            "version_major": 2,
            "version_minor": 0,
        }
    }
    nbformat.write(nb, build / "notebooks" / "01_calibration.ipynb")
    for name in ("01_servo_pull", "01_arm_sections", "01_stereo_depth"):
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.set_title("x3 = 0.50 ms")  # a subplot title is not a caption
        plots.savefig(fig, name)
        plt.close(fig)
    report.Claims("01_calibration", profile="standard", seed=0).extend(
        [report.row("a claim", 1, 2, "mm", kind="measured", holds=False)]
    ).write()
    report.assemble_report()
    return figures, build, site.build()


def test_figures_on_the_index_and_the_page_carry_their_written_captions(built):
    figures, build, index = built
    written = arm_plots.CAPTIONS["01_servo_pull"]
    text = index.read_text()
    assert 'class="thumb"' in text and "figures/01_servo_pull.png" in text
    assert written.split(":")[0] in text  # the caption, on the summary page
    assert text.count('class="thumb"') == site.INDEX_FIGURES
    page = (build / "site" / "01_calibration.html").read_text()
    for name in ("01_servo_pull", "01_arm_sections", "01_stereo_depth"):
        assert f"<b>{name}.png</b>: {arm_plots.CAPTIONS[name]}" in page.replace("&#x27;", "'")
    assert "x3 = 0.50 ms" not in page
    assert site.missing_links(index, figures) == []


def test_the_report_is_a_page_of_the_site(built):
    figures, build, index = built
    assert 'href="report.html"' in index.read_text()
    page = (build / "site" / "report.html").read_text()
    assert "<table>" in page and "<h1>Paper vs this run</h1>" in page and "a claim" in page


def test_nothing_in_the_built_site_loads_from_a_cdn(built):
    _, build, _ = built
    pages = sorted((build / "site").rglob("*.html"))
    assert (build / "site" / "notebooks" / "01_calibration.html") in pages
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert not site.CDN.search(text), page
        for host in ("cdn.jsdelivr", "unpkg.com", "cdnjs"):
            assert host not in text, (page, host)


def test_the_widget_loader_is_a_cdn_script_the_filter_removes():
    loader = (
        '<script src="https://cdn.jsdelivr.net/npm/@jupyter-widgets/html-manager@*/dist/'
        'embed-amd.js" crossorigin="anonymous"></script>'
    )
    assert site.CDN.search(loader) and not site._REMOTE.sub("", loader)


def test_every_arm_and_biped_figure_has_a_caption_written_for_it():
    captions = arm_plots.CAPTIONS | biped_plots.CAPTIONS
    committed = {p.stem for p in (paths.PACKAGE_ROOT / "figures").glob("0[1-5]_*.png")}
    assert committed and committed <= set(captions), sorted(committed - set(captions))
    assert plots.written_caption("01_servo_pull") == captions["01_servo_pull"]
    assert plots.written_caption("09_nothing") is None


def test_the_cite_lines_authors_are_the_papers_own():
    """CITATION.cff's authors of each paper appear as authors in the paper's stored text."""
    import yaml

    papers = Path("/work/shared/papers")
    if not papers.is_dir():
        pytest.skip("the papers' texts are not on this machine")
    cff = yaml.safe_load((paths.PACKAGE_ROOT / "CITATION.cff").read_text())
    wu, li = cff["references"]
    head = (papers / "000_62f31c522599f720.txt").read_text()[:2000]  # the author line
    for a in wu["authors"]:
        assert a["family-names"] in head and a["given-names"].split()[0] in head, a
    text = (papers / "001_c9f7195bddac4797.txt").read_text()
    # no author line in this text: its own self-citation names the same group
    own = "Li, G., Shintake, J., and Hayashibe, M."
    assert own in text
    for a in li["authors"]:
        assert f"{a['family-names']}, {a['given-names']}" in own, a


def test_the_sites_cite_line_names_the_citation_files_authors():
    import pandas as pd
    import yaml

    cff = yaml.safe_load((paths.PACKAGE_ROOT / "CITATION.cff").read_text())
    papers = pd.read_csv(paths.PACKAGE_ROOT / "docs" / "papers.csv", dtype=str)
    for (_, row), ref in zip(papers.iterrows(), cff["references"], strict=True):
        assert row["doi"] == str(ref["doi"])
        names = [a["family-names"] for a in ref["authors"]]
        line = row["authors"]
        assert line.split(",")[0].split()[0] == names[0]
        if "et al." not in line:  # every author named: exactly the file's
            assert [w for w in line.replace(",", " ").split() if w != "and"] == names
