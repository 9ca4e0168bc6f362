"""The HTML report (octolib.core.site) built from a small crafted build."""

from __future__ import annotations

import matplotlib.pyplot as plt
import nbformat
import pytest

from octolib.core import plots, report, site


@pytest.fixture
def crafted(tmp_path, monkeypatch):
    figures, build = tmp_path / "figures", tmp_path / "build"
    monkeypatch.setenv("OCTOLIB_FIGURES", str(figures))
    monkeypatch.setenv("OCTOLIB_BUILD", str(build))
    (build / "notebooks").mkdir(parents=True)
    for stem in ("01_first", "02_second"):
        nb = nbformat.v4.new_notebook()
        code = nbformat.v4.new_code_cell("print('hello from %s')" % stem)
        code.outputs = [
            nbformat.v4.new_output("stream", name="stdout", text=f"hello from {stem}\n")
        ]
        nb.cells = [nbformat.v4.new_markdown_cell(f"# {stem}"), code]
        nbformat.write(nb, build / "notebooks" / f"{stem}.ipynb")
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot([0, 1], [0, 1])
        plots.savefig(fig, f"{stem[:2]}_line")
        plt.close(fig)
    plots.savefig(plt.figure(figsize=(1, 1)), "01_more")
    report.Claims("01_first", profile="quick", seed=0).extend(
        [report.row("a <b> claim", 1, 2, "mm", kind="measured", holds=False)]
    ).write()
    report.Claims("02_second", profile="quick", seed=0).extend(
        [report.row("another", 1, 1, "mm", kind="check", holds=True)]
    ).write()
    report.assemble_report()
    return figures, build


def test_site_has_a_summary_and_a_page_per_notebook_with_its_claims_and_figures(crafted):
    figures, build = crafted
    index = site.build()
    assert index == build / "site" / "index.html"
    assert site.missing_links(index, figures) == []
    found = site.links(index)
    assert {
        "01_first.html",
        "figures/01_line.png",
        "figures/01_more.png",
        "figures/02_line.png",
        "claims/01_first.csv",
        "claims/01_first.json",
        "notebooks/01_first.html",
        "notebooks/02_second.html",
    } <= found
    text = index.read_text()
    assert "10.3389/frobt.2022.815435" in text and "10.3389/frobt.2023.1102854" in text
    assert "Bipedal walking of underwater soft robot" in text  # the papers, with titles
    assert "measured claims: 0 of 1 hold" in text  # the run's counts
    assert "Profile `quick`: not the reproduction" in text  # the banner of a quick run
    first = text.split('id="01_first"')[1].split('id="02_second"')[0]
    assert "01_first.html" in first and "profile `quick`" in first  # with its provenance
    page = (build / "site" / "01_first.html").read_text()
    assert "a &lt;b&gt; claim" in page  # the table is on the notebook's page, escaped
    assert "01_line.png" in page and "02_line.png" not in page
    assert "<figcaption><b>01_line.png</b>" in page
    assert "hello from 01_first" in (build / "site" / "notebooks" / "01_first.html").read_text()


def test_figures_are_captioned_from_their_titles(crafted):
    figures, build = crafted
    fig, ax = plt.subplots()
    ax.set_title("Cable pull against servo pulse")
    plots.savefig(fig, "01_titled")
    plt.close(fig)
    site.build()
    page = (build / "site" / "01_first.html").read_text()
    assert "<b>01_titled.png</b>: Cable pull against servo pulse</figcaption>" in page


def test_executed_notebooks_render_maths_offline(crafted):
    import nbformat

    figures, build = crafted
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(r"# 01 m\nthe angle $\theta = -\frac{\pi}{2}x$ here")]
    nbformat.write(nb, build / "notebooks" / "01_first.ipynb")
    site.build()
    out = (build / "site" / "notebooks" / "01_first.html").read_text()
    assert "cdnjs" not in out and '<script src="http' not in out  # no CDN script
    assert 'class="math"' in out and "data:image/svg+xml;base64," in out
    assert site.render_maths(r"$\notacommand{x}$").startswith("<code>")  # kept as source


def test_staleness_shows_on_the_site_as_in_the_report(crafted, monkeypatch):
    import time

    figures, build = crafted
    time.sleep(1.1)  # sidecars are timed to the second
    report.Claims("02_second", profile="standard", seed=0).extend(
        [report.row("another", 1, 1, "mm", kind="check", holds=True)]
    ).write()
    index = site.build()
    reasons = report.tally(report.tables()).stale
    assert (
        "01_first" in reasons and "profile quick (newest table: standard)" in reasons["01_first"][0]
    )
    assert (
        "stale" in index.read_text()
        and "profile quick (newest table: standard)"
        in (build / "site" / "01_first.html").read_text()
    )
    assert "not the reproduction" not in index.read_text()  # the newest table is standard


def test_missing_links_names_an_unlinked_figure_and_a_dead_link(crafted):
    figures, build = crafted
    index = site.build()
    plots.savefig(plt.figure(figsize=(1, 1)), "02_late")
    (build / "site" / "figures" / "01_line.png").unlink()
    missing = site.missing_links(index, figures)
    assert "figure 02_late.png is not linked" in missing
    assert "link to figures/01_line.png (no such file)" in missing


def test_an_old_claims_table_shows_its_error_instead_of_failing(crafted):
    figures, _ = crafted
    (figures / "claims" / "01_first.csv").write_text(
        "claim,paper,ours,unit,holds,note\nx,1,1,,true,\n"
    )
    text = site.build().read_text()
    assert "columns" in text and "expected" in text


def test_a_table_without_sidecar_links_no_provenance(crafted):
    figures, _ = crafted
    (figures / "claims" / "02_second.json").unlink()
    index = site.build()
    assert site.missing_links(index, figures) == []
    assert "claims/02_second.json" not in site.links(index)
    assert "no provenance sidecar" in index.read_text()


def test_figures_of_a_notebook_without_table_or_executed_copy_still_show(crafted):
    figures, _ = crafted
    plots.savefig(plt.figure(figsize=(1, 1)), "07_orphan")
    index = site.build()
    assert site.missing_links(index, figures) == []
    assert 'id="07_figures"' in index.read_text()
    assert "07_orphan.png" in (index.parent / "07_figures.html").read_text()
