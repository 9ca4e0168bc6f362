"""The HTML report: ``build/site/`` with every executed notebook and one index page.

:func:`build` converts each executed notebook (``build/notebooks/NN_*.ipynb``) to HTML with
nbconvert and writes ``index.html``: per notebook, its claims table
(``figures/claims/<notebook>.csv``, with the provenance of its sidecar) beside its figures
(``figures/NN_*.png``). Figures, GIFs, claims CSVs and sidecars are copied into the site, so
the folder is self-contained: open ``build/site/index.html`` in a browser, or run
``octolib open``. :func:`missing_links` lists what a site fails to link (the tests use it).
"""

from __future__ import annotations

import html
import re
import shutil
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

from octolib.core import paths
from octolib.core.report import _provenance_line, read_claims, read_provenance

_STEM = re.compile(r"^(\d\d)_[A-Za-z0-9_]+$")
MEDIA = ("*.png", "*.gif")

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5rem auto; padding: 0 1rem;
       max-width: 1500px; color: #222; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: .2rem; margin-top: 2.5rem; }
.nb { display: flex; gap: 1.5rem; align-items: flex-start; flex-wrap: wrap; }
.claims { flex: 1 1 640px; overflow-x: auto; }
.figures { flex: 1 1 480px; display: grid; gap: .6rem;
           grid-template-columns: repeat(auto-fill, minmax(230px, 1fr)); }
.figures figure { margin: 0; }
.figures img { width: 100%; border: 1px solid #ddd; }
.figures figcaption { font-size: .75rem; color: #555; }
table { border-collapse: collapse; font-size: .8rem; }
th, td { border: 1px solid #ddd; padding: .15rem .4rem; text-align: left; vertical-align: top; }
th { background: #f4f4f4; }
tr.true td.holds { background: #d9f2d9; }
tr.false td.holds { background: #f7d4d4; }
tr.na td.holds { background: #eee; }
.meta { font-size: .8rem; color: #555; }
.warn { color: #a00; }
"""


@dataclass(frozen=True)
class Section:
    """What the index shows for one notebook (paths relative to the site folder)."""

    stem: str
    notebook_html: str | None
    claims_csv: str | None
    provenance_json: str | None
    figures: tuple[str, ...]


def _number(stem: str) -> str:
    return stem.split("_", 1)[0]


def _notebook_html(executed: Path, out: Path) -> None:
    import nbformat
    from nbconvert import HTMLExporter

    body, _ = HTMLExporter(template_name="lab").from_notebook_node(
        nbformat.read(executed, as_version=4)
    )
    out.write_text(body, encoding="utf-8")


def _claims_html(csv_path: Path) -> str:
    try:
        df = read_claims(csv_path)
    except ValueError as err:  # an old or broken table: say so instead of failing the site
        return f'<p class="warn">{html.escape(str(err))}</p>'
    measured = df[df["kind"] == "measured"]
    tally = (
        f'<p class="meta">measured claims: {int((measured["holds"] == "true").sum())} of '
        f"{len(measured)} hold; {len(df) - len(measured)} other rows "
        "(by-construction, check, not-comparable) do not count</p>"
    )
    head = "".join(f"<th>{html.escape(c)}</th>" for c in df.columns)
    rows = []
    for rec in df.itertuples(index=False):
        cls = {"true": "true", "false": "false"}.get(rec.holds, "na")
        cells = "".join(
            f'<td class="{c}">{html.escape(str(v))}</td>'
            for c, v in zip(df.columns, rec, strict=False)
        )
        rows.append(f'<tr class="{cls}">{cells}</tr>')
    return f"{tally}<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _section_html(sec: Section, figures: Path) -> str:
    links = []
    if sec.notebook_html:
        links.append(f'<a href="{sec.notebook_html}">executed notebook</a>')
    if sec.claims_csv:
        links.append(f'<a href="{sec.claims_csv}">claims CSV</a>')
    if sec.provenance_json:
        links.append(f'<a href="{sec.provenance_json}">provenance</a>')
    parts = [
        f'<h2 id="{sec.stem}">{html.escape(sec.stem)}</h2>',
        f'<p class="meta">{" · ".join(links)}</p>',
    ]
    if sec.claims_csv:
        prov = read_provenance(figures / "claims" / f"{sec.stem}.csv")
        parts.append(f'<p class="meta">{html.escape(_provenance_line(prov))}</p>')
        claims = _claims_html(figures / "claims" / f"{sec.stem}.csv")
    else:
        claims = '<p class="warn">no claims table (the notebook has not written one)</p>'
    figs = (
        "".join(
            f'<figure><a href="{f}"><img src="{f}" alt="{Path(f).stem}" loading="lazy">'
            f"</a><figcaption>{html.escape(Path(f).name)}</figcaption></figure>"
            for f in sec.figures
        )
        or '<p class="warn">no figures</p>'
    )
    parts.append(
        f'<div class="nb"><div class="claims">{claims}</div><div class="figures">{figs}</div></div>'
    )
    return "\n".join(parts)


def build(build_dir: Path | None = None, figures: Path | None = None) -> Path:
    """Write ``<build>/site/`` from ``<build>/notebooks/*.ipynb`` and ``figures/``; return
    the path of ``index.html``. Notebooks come from the executed copies, the claims tables
    (a table whose notebook was not executed in this build still shows) and the figures
    (every ``NN_*.png`` shows, under notebook NN)."""
    build_dir = Path(build_dir) if build_dir is not None else paths.build_dir()
    figures = Path(figures) if figures is not None else paths.figures_dir()
    site = build_dir / "site"
    if site.exists():
        shutil.rmtree(site)
    for sub in ("notebooks", "figures", "claims"):
        (site / sub).mkdir(parents=True)
    executed = {p.stem: p for p in (build_dir / "notebooks").glob("*.ipynb") if _STEM.match(p.stem)}
    tables = {p.stem: p for p in (figures / "claims").glob("*.csv") if _STEM.match(p.stem)}
    media = sorted({p for pat in MEDIA for p in figures.glob(pat) if _STEM.match(p.stem)})
    stems = set(executed) | set(tables)
    # figures left by a notebook with neither an executed copy nor a table (it failed, or
    # ran in another build) still show, under the source notebook of their number
    sources = {
        _number(p.stem): p.stem
        for p in paths.notebooks_dir().glob("*.ipynb")
        if _STEM.match(p.stem)
    }
    for num in {_number(p.stem) for p in media} - {_number(s) for s in stems}:
        stems.add(sources.get(num, f"{num}_figures"))
    sections = []
    for stem in sorted(stems):
        nb_html = None
        if stem in executed:
            _notebook_html(executed[stem], site / "notebooks" / f"{stem}.html")
            nb_html = f"notebooks/{stem}.html"
        csv = side_json = None
        if stem in tables:
            shutil.copy2(tables[stem], site / "claims" / tables[stem].name)
            csv = f"claims/{stem}.csv"
            side = tables[stem].with_suffix(".json")
            if side.exists():
                shutil.copy2(side, site / "claims" / side.name)
                side_json = f"claims/{side.name}"
        mine = [p for p in media if _number(p.stem) == _number(stem)]
        for p in mine:
            shutil.copy2(p, site / "figures" / p.name)
        sections.append(
            Section(stem, nb_html, csv, side_json, tuple(f"figures/{p.name}" for p in mine))
        )
    report = figures / "REPORT.md"
    extra = ""
    if report.exists():
        shutil.copy2(report, site / "REPORT.md")
        extra = ' · <a href="REPORT.md">REPORT.md</a>'
    toc = " · ".join(f'<a href="#{s.stem}">{html.escape(s.stem)}</a>' for s in sections)
    page = [
        "<!doctype html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>octolib: paper vs this run</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>octolib: paper vs this run</h1>",
        f'<p class="meta">{toc or "no notebooks have run yet"}{extra}</p>',
    ]
    page += [_section_html(s, figures) for s in sections]
    page.append("</body></html>")
    index = site / "index.html"
    index.write_text("\n".join(page) + "\n", encoding="utf-8")
    return index


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.targets: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list) -> None:
        for name, value in attrs:
            if name in ("href", "src") and value and not value.startswith("#"):
                self.targets.add(value)


def links(index: Path) -> set[str]:
    """Every ``href``/``src`` of the page, relative as written."""
    parser = _Links()
    parser.feed(Path(index).read_text(encoding="utf-8"))
    return parser.targets


def missing_links(index: Path, figures: Path) -> list[str]:
    """What the site at ``index`` fails to show: each figure ``figures/NN_*.png`` and each
    claims table not linked from the index, and each link whose file is not in the site."""
    index = Path(index)
    found = links(index)
    missing = [
        f"link to {t} (no such file)"
        for t in sorted(found)
        if "://" not in t and not (index.parent / t).exists()
    ]
    for p in sorted(Path(figures).glob("*.png")):
        if _STEM.match(p.stem) and f"figures/{p.name}" not in found:
            missing.append(f"figure {p.name} is not linked")
    for p in sorted((Path(figures) / "claims").glob("*.csv")):
        if f"claims/{p.name}" not in found:
            missing.append(f"claims table {p.name} is not linked")
    return missing
