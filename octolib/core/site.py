"""The HTML report: ``build/site/``, a summary page, one page per notebook, the executed notebooks.

:func:`build` writes, with nbconvert (no other site tool):

- ``index.html``: the papers (titles, DOIs, from ``docs/papers.csv``), what the run found
  (the headline claims of ``docs/headline.csv``, the counts by kind, the stale tables), a
  banner when the run's profile is not ``standard``, and one entry per notebook;
- ``index.html`` shows each notebook's first figures (:data:`INDEX_FIGURES`) with their
  captions; ``report.html`` is ``REPORT.md`` rendered;
- ``<notebook>.html``: the notebook's claims table with its provenance and staleness, its
  figures full width with their captions (written for each figure in its robot's plots
  module, :func:`octolib.core.plots.written_caption`, else the PNG's own),
  and links to the executed notebook, the CSV and the sidecar;
- ``notebooks/<notebook>.html``: the executed notebook, converted by nbconvert's ``lab``
  template. Its maths is rendered to inline SVG by matplotlib's mathtext and the template's
  scripts from a CDN (MathJax, require.js, the widget loader, the mermaid loader) are
  stripped, so the site works offline (:data:`CDN` finds any left); an expression
  mathtext cannot parse stays as its TeX source in ``<code>``.

Figures, GIFs, claims CSVs and sidecars are copied into the site, so the folder is
self-contained: open ``index.html`` in a browser, or run ``octolib open``. Staleness is
:func:`octolib.core.report.stale_reasons`, as in REPORT.md. :func:`missing_links` lists what
a site fails to link (the tests use it).
"""

from __future__ import annotations

import base64
import functools
import html
import io
import re
import shutil
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd

from octolib.core import paths, report
from octolib.core.report import _provenance_line, read_claims, read_provenance

_STEM = re.compile(r"^(\d\d)_[A-Za-z0-9_]+$")
MEDIA = ("*.png", "*.gif")

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5rem auto; padding: 0 1rem;
       max-width: 1100px; color: #222; line-height: 1.45; }
h1 { margin-bottom: .2rem; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: .2rem; margin-top: 2.2rem; }
nav { font-size: .85rem; margin: .5rem 0 1rem; }
.banner { background: #fff3cd; border: 1px solid #e0c36c; padding: .6rem .8rem; margin: 1rem 0; }
.card { border: 1px solid #ddd; padding: .4rem .8rem; margin: .6rem 0; }
.card h3 { margin: .3rem 0; font-size: 1.05rem; }
figure { margin: 1.5rem 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9rem; color: #333; margin-top: .3rem; }
.thumbs { display: flex; gap: 1rem; flex-wrap: wrap; }
figure.thumb { margin: .5rem 0; flex: 1 1 300px; max-width: 48%; }
figure.thumb figcaption { font-size: .8rem; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; font-size: .8rem; }
th, td { border: 1px solid #ddd; padding: .15rem .4rem; text-align: left; vertical-align: top; }
th { background: #f4f4f4; }
tr.true td.holds, tr.true td.verdict { background: #d9f2d9; }
tr.false td.holds, tr.false td.verdict { background: #f7d4d4; }
tr.na td.holds, tr.na td.verdict { background: #eee; }
.meta { font-size: .8rem; color: #555; }
.warn { color: #a00; }
"""


@dataclass(frozen=True)
class Section:
    """What the site shows for one notebook (paths relative to the site folder)."""

    stem: str
    notebook_html: str | None
    claims_csv: str | None
    provenance_json: str | None
    figures: tuple[str, ...]
    title: str = ""

    @property
    def page(self) -> str:
        return f"{self.stem}.html"


def _number(stem: str) -> str:
    return stem.split("_", 1)[0]


# ---- maths, rendered offline -------------------------------------------------------------

_MATH = re.compile(r"\$\$(.+?)\$\$|(?<![\\$])\$([^$\n]+?)\$", re.S)
_MATHJAX = re.compile(r"<!-- Load mathjax -->.*?<!-- End of mathjax configuration -->", re.S)
# the lab template's other network scripts: require.js (widget views, which executed
# notebooks do not keep) and the mermaid loader (for diagrams, which the notebooks have none of)
# (and the widget loader: an inline script that adds embed-amd.js from a CDN)
_REMOTE = re.compile(
    r'<script\b[^>]*\bsrc="(?:https?:)?//[^"]*"[^>]*>\s*</script>|<script(?: type="module")?>'
    r"(?:(?!</script>).)*https?://(?:(?!</script>).)*</script>",
    re.S,
)
# what a page of the site must never load: a script or a style sheet from another host
CDN = re.compile(r'<(?:script|link)\b[^>]*\b(?:src|href)="(?:https?:)?//', re.I)


def math_svg(tex: str, size_pt: float = 11.0) -> str | None:
    """``tex`` (without dollars) as an inline ``<img>`` of SVG by matplotlib's mathtext, or
    None when mathtext cannot parse it."""
    from matplotlib import mathtext
    from matplotlib.font_manager import FontProperties

    buf = io.BytesIO()
    try:
        mathtext.math_to_image(f"${tex}$", buf, prop=FontProperties(size=size_pt), format="svg")
    except (ValueError, RuntimeError):
        return None
    data = base64.b64encode(buf.getvalue()).decode()
    alt = html.escape(tex, quote=True)
    return (
        f'<img class="math" alt="{alt}" title="{alt}" style="vertical-align: middle" '
        f'src="data:image/svg+xml;base64,{data}">'
    )


def render_maths(markdown: str) -> str:
    """Every ``$...$`` and ``$$...$$`` of a markdown text as inline SVG (or ``<code>``)."""

    def one(m: re.Match) -> str:
        display, inline = m.group(1), m.group(2)
        tex = (display or inline).strip()
        img = math_svg(tex, 13.0 if display else 11.0)
        out = img or f"<code>{html.escape(tex)}</code>"
        return f'<div style="text-align:center">{out}</div>' if display else out

    return _MATH.sub(one, markdown)


@functools.lru_cache(maxsize=1)
def _exporter():
    """One nbconvert exporter for the process (loading the lab template is the slow part)."""
    from nbconvert import HTMLExporter

    return HTMLExporter(template_name="lab")


def _notebook_html(executed: Path, out: Path) -> None:
    import nbformat

    nb = nbformat.read(executed, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = render_maths(cell.source)
    body, _ = _exporter().from_notebook_node(nb)
    body = _MATHJAX.sub("<!-- maths rendered to SVG by octolib.core.site; no MathJax -->", body)
    body = _REMOTE.sub("<!-- network script removed: the site works offline -->", body)
    out.write_text(body, encoding="utf-8")


# ---- pieces of the pages ------------------------------------------------------------------


def _title(notebook: Path | None) -> str:
    """The first markdown heading of a notebook, without its ``#``s (empty if none)."""
    if notebook is None or not notebook.is_file():
        return ""
    import nbformat

    for cell in nbformat.read(notebook, as_version=4).cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#"):
                    return line.lstrip("#").strip()
            return ""
    return ""


def _claims_table(df: pd.DataFrame, verdict_col: str = "holds") -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in df.columns)
    rows = []
    for rec in df.to_dict("records"):
        key = rec.get("holds") or {"holds": "true", "does not hold": "false"}.get(
            rec.get("verdict", ""), ""
        )
        cls = {"true": "true", "false": "false"}.get(key, "na")
        cells = "".join(f'<td class="{c}">{html.escape(str(v))}</td>' for c, v in rec.items())
        rows.append(f'<tr class="{cls}">{cells}</tr>')
    return (
        f'<div class="scroll"><table><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table></div>"
    )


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
    return tally + _claims_table(df)


def _caption(png: Path) -> str:
    """The caption written for the figure in its plots module, else the PNG's own."""
    from octolib.core.plots import png_metadata, written_caption

    written = written_caption(png.stem)
    if written or png.suffix != ".png":
        return written or ""
    try:
        return png_metadata(png).get("Description", "")
    except OSError:
        return ""


def _figure_html(f: str, site: Path, thumb: bool = False) -> str:
    """One figure (path relative to the site) with its caption; ``thumb``: a small one."""
    name = Path(f).name
    cap = _caption(site / f)
    text = f"<b>{html.escape(name)}</b>" + (f": {html.escape(cap)}" if cap else "")
    cls = ' class="thumb"' if thumb else ""
    return (
        f'<figure{cls} id="{html.escape(Path(f).stem)}"><a href="{f}"><img src="{f}" '
        f'alt="{html.escape(cap or name)}" loading="lazy"></a>'
        f"<figcaption>{text}</figcaption></figure>"
    )


def _links(sec: Section, page: bool) -> str:
    links = [] if page else [f'<a href="{sec.page}">claims and figures</a>']
    if sec.notebook_html:
        links.append(f'<a href="{sec.notebook_html}">executed notebook</a>')
    if sec.claims_csv:
        links.append(f'<a href="{sec.claims_csv}">claims CSV</a>')
    if sec.provenance_json:
        links.append(f'<a href="{sec.provenance_json}">provenance</a>')
    return f'<p class="meta">{" · ".join(links)}</p>'


def _stale_html(stem: str, tally: report.Tally) -> str:
    reasons = tally.stale.get(stem)
    if not reasons:
        return ""
    return f'<p class="warn"><b>stale</b>: {html.escape("; ".join(reasons))}</p>'


def _page(title: str, body: list[str], banner: str | None) -> str:
    head = [
        "<!doctype html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    if banner:
        head.append(f'<div class="banner">{html.escape(banner)}</div>')
    return "\n".join(head + body + ["</body></html>"]) + "\n"


def _notebook_page(sec: Section, figures: Path, site: Path, tally: report.Tally) -> str:
    heading = sec.title or sec.stem
    body = [
        '<nav><a href="index.html">← summary</a></nav>',
        f"<h1>{html.escape(heading)}</h1>",
        f'<p class="meta">notebook <code>{html.escape(sec.stem)}</code></p>',
        _links(sec, page=True),
        "<h2>Paper vs this run</h2>",
    ]
    if sec.claims_csv:
        prov = read_provenance(figures / "claims" / f"{sec.stem}.csv")
        body.append(f'<p class="meta">{html.escape(_provenance_line(prov))}</p>')
        body.append(_stale_html(sec.stem, tally))
        body.append(_claims_html(figures / "claims" / f"{sec.stem}.csv"))
    else:
        body.append('<p class="warn">no claims table (the notebook has not written one)</p>')
    body.append("<h2>Figures</h2>")
    body += [_figure_html(f, site) for f in sec.figures]
    if not sec.figures:
        body.append('<p class="warn">no figures</p>')
    return _page(f"octolib: {heading}", body, report.profile_banner(tally.profile))


def _papers_html() -> str:
    path = paths.ROOT / "docs" / "papers.csv"
    if not path.is_file():
        return ""
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    items = [
        f"<li>{html.escape(r.authors)} ({html.escape(r.year)}), <i>{html.escape(r.title)}</i>, "
        f"{html.escape(r.journal)}, doi "
        f'<a href="https://doi.org/{html.escape(r.doi)}">{html.escape(r.doi)}</a> '
        f"(notebooks {html.escape(r.notebooks)})</li>"
        for r in df.itertuples(index=False)
    ]
    return "<h2>The papers</h2><ul>" + "".join(items) + "</ul>"


def _summary_html(tally: report.Tally, found: list) -> list[str]:
    from octolib.core import readme

    out = [
        "<h2>What this run found</h2>",
        f"<p><b>{html.escape(tally.headline())}</b>; {html.escape(tally.others())} rows do "
        "not count as holding (only <code>measured</code> rows could have come out either "
        "way).</p>",
        f'<p class="meta">newest table: {html.escape(_provenance_line(tally.reference))}</p>',
    ]
    if tally.stale:
        out.append(
            '<p class="warn"><b>stale tables</b>: '
            + html.escape("; ".join(f"{k} ({', '.join(v)})" for k, v in tally.stale.items()))
            + "</p>"
        )
    try:
        rows = readme.headline_rows(found, strict=False)
    except (OSError, ValueError):
        rows = pd.DataFrame()
    if len(rows):
        out += ["<h3>Headline claims</h3>", _claims_table(rows)]
    return out


INDEX_FIGURES = 2  # figures per notebook on the summary page (all on its own page)


def _card(sec: Section, figures: Path, tally: report.Tally, site: Path) -> list[str]:
    """The summary page's entry for one notebook, with its first figures."""
    card = [
        f'<div class="card" id="{sec.stem}">',
        f'<h3><a href="{sec.page}">{html.escape(sec.title or sec.stem)}</a></h3>',
        f'<p class="meta"><code>{html.escape(sec.stem)}</code> · {len(sec.figures)} figures</p>',
    ]
    if sec.claims_csv:
        prov = read_provenance(figures / "claims" / f"{sec.stem}.csv")
        card.append(f'<p class="meta">{html.escape(_provenance_line(prov))}</p>')
        card.append(_stale_html(sec.stem, tally))
        try:
            df = read_claims(figures / "claims" / f"{sec.stem}.csv")
            m = df[df["kind"] == "measured"]
            card.append(
                f'<p class="meta">measured claims: {int((m["holds"] == "true").sum())} '
                f"of {len(m)} hold</p>"
            )
        except ValueError as err:
            card.append(f'<p class="warn">{html.escape(str(err))}</p>')
    else:
        card.append('<p class="warn">no claims table (the notebook has not written one)</p>')
    shown = [_figure_html(f, site, thumb=True) for f in sec.figures[:INDEX_FIGURES]]
    if shown:
        card.append('<div class="thumbs">' + "".join(shown) + "</div>")
    return card + [_links(sec, page=False), "</div>"]


def _in_notebook_order(figures: list[Path], notebook: Path | None) -> list[Path]:
    """Figures in the order the notebook names them (``savefig(fig, "01_servo_pull")``),
    those it does not name (saved inside a library call) after them by name."""
    text = notebook.read_text(encoding="utf-8") if notebook and notebook.is_file() else ""

    def key(p: Path) -> tuple[int, str]:
        at = text.find(f'\\"{p.stem}\\"')  # as the notebook's JSON writes a string literal
        return (at if at >= 0 else len(text) + 1, p.name)

    return sorted(figures, key=key)


def _copy_section(
    stem: str,
    site: Path,
    executed: dict,
    tables: dict,
    media: list,
    title: str,
    source: Path | None = None,
) -> Section:
    """Convert and copy what one notebook's page shows into the site."""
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
    mine = _in_notebook_order([p for p in media if _number(p.stem) == _number(stem)], source)
    for p in mine:
        shutil.copy2(p, site / "figures" / p.name)
    return Section(stem, nb_html, csv, side_json, tuple(f"figures/{p.name}" for p in mine), title)


def _readable(tables: dict) -> list:
    """(path, table, sidecar) of the tables that read; a broken one shows its error on its
    page and stays out of the counts."""
    found = []
    for csv_path in tables.values():
        try:
            found.append((csv_path, read_claims(csv_path), read_provenance(csv_path)))
        except ValueError:
            continue
    return found


def build(build_dir: Path | None = None, figures: Path | None = None) -> Path:
    """Write ``<build>/site/`` from ``<build>/notebooks/*.ipynb`` and ``figures/``; return
    the path of ``index.html``. Notebooks come from the executed copies, the claims tables
    (a table whose notebook was not executed in this build still shows) and the figures
    (every ``NN_*.png`` shows, on the page of notebook NN)."""
    build_dir = Path(build_dir) if build_dir is not None else paths.build_dir()
    figures = Path(figures) if figures is not None else paths.figures_dir()
    site = build_dir / "site"
    if site.exists():
        shutil.rmtree(site)
    for sub in ("notebooks", "figures", "claims"):
        (site / sub).mkdir(parents=True)
    executed = {p.stem: p for p in (build_dir / "notebooks").glob("*.ipynb") if _STEM.match(p.stem)}
    tables = {p.stem: p for p in sorted((figures / "claims").glob("*.csv")) if _STEM.match(p.stem)}
    media = sorted({p for pat in MEDIA for p in figures.glob(pat) if _STEM.match(p.stem)})
    stems = set(executed) | set(tables)
    # figures left by a notebook with neither an executed copy nor a table (it failed, or
    # ran in another build) still show, under the source notebook of their number
    sources = {
        _number(p.stem): p for p in paths.notebooks_dir().glob("*.ipynb") if _STEM.match(p.stem)
    }
    for num in {_number(p.stem) for p in media} - {_number(s) for s in stems}:
        stems.add(sources[num].stem if num in sources else f"{num}_figures")
    found = _readable(tables)
    tally = report.tally(found)
    sections = []
    for stem in sorted(stems):
        source = executed.get(stem) or sources.get(_number(stem))
        title = _title(source)
        sec = _copy_section(stem, site, executed, tables, media, title, source)
        (site / sec.page).write_text(_notebook_page(sec, figures, site, tally), encoding="utf-8")
        sections.append(sec)
    extra = ""
    if (figures / "REPORT.md").exists():
        shutil.copy2(figures / "REPORT.md", site / "REPORT.md")
        (site / "report.html").write_text(
            _report_page(figures / "REPORT.md", tally), encoding="utf-8"
        )
        extra = (
            ' · all claims with provenance: <a href="report.html">the report</a> '
            '(<a href="REPORT.md">Markdown</a>)'
        )
    toc = " · ".join(f'<a href="#{s.stem}">{s.stem[:2]}</a>' for s in sections)
    body = [
        "<h1>octolib: two underwater soft-robot papers, paper vs this run</h1>",
        f"<nav>{toc}{extra}</nav>",
        _papers_html(),
        *_summary_html(tally, found),
        "<h2>Notebooks</h2>",
    ]
    if not sections:
        body.append("<p>no notebooks have run yet</p>")
    for sec in sections:
        body += _card(sec, figures, tally, site)
    index = site / "index.html"
    page = _page("octolib: paper vs this run", body, report.profile_banner(tally.profile))
    index.write_text(page, encoding="utf-8")
    return index


def _report_page(markdown: Path, tally: report.Tally) -> str:
    """``REPORT.md`` as a page of the site (mistune, which nbconvert uses too)."""
    import mistune

    to_html = mistune.create_markdown(plugins=["table"], escape=True)
    body = ['<nav><a href="index.html">← summary</a></nav>', '<div class="scroll">']
    body += [str(to_html(markdown.read_text(encoding="utf-8"))), "</div>"]
    return _page(
        "octolib: paper vs this run, every claim", body, report.profile_banner(tally.profile)
    )


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.targets: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list) -> None:
        for name, value in attrs:
            if name in ("href", "src") and value and not value.startswith(("#", "data:")):
                self.targets.add(value.split("#", 1)[0])


def _page_links(page: Path) -> set[str]:
    parser = _Links()
    parser.feed(Path(page).read_text(encoding="utf-8"))
    return parser.targets


def links(index: Path) -> set[str]:
    """Every ``href``/``src`` of the site, relative to its folder as written: of the index and
    of the site's own pages it links (``<notebook>.html`` beside it; the executed notebooks
    under ``notebooks/`` are leaves)."""
    index = Path(index)
    found = _page_links(index)
    for target in list(found):
        page = index.parent / target
        if "/" not in target and target.endswith(".html") and page.is_file():
            found |= _page_links(page)
    return found


def missing_links(index: Path, figures: Path) -> list[str]:
    """What the site at ``index`` fails to show: each figure ``figures/NN_*.png`` and each
    claims table not linked from its pages, and each link whose file is not in the site."""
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
