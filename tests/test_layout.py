"""The package's layout: one shared core and one subpackage per robot, layered without circles."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

import octolib
from octolib.core import robots

PKG = Path(octolib.__file__).parent
SYSTEMS = robots.names()  # found from their manifests, not listed
# what each subpackage may import besides itself: core nothing, a robot core and what its
# manifest says it depends on
ALLOWED = {"core": set(), **{r.name: {"core", *r.depends} for r in robots.discover().values()}}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts).removesuffix(".__init__")
        out[name] = path
    return out


def _imports(name: str, path: Path) -> set[str]:
    """The octolib modules ``name`` imports (at any depth of the file)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("octolib")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("octolib"):
            for a in node.names:
                full = f"{node.module}.{a.name}"
                found.add(full if full in _modules() else node.module)
    return found - {name}


def test_subpackages_import_and_at_most_two_modules_stay_on_top():
    import octolib.arm  # noqa: F401,E401

    top = sorted(p.name for p in PKG.glob("*.py"))
    assert top == ["__init__.py", "envs.py"], top
    assert {p.name for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").exists()} == {
        "core",
        *SYSTEMS,
    }


@pytest.mark.parametrize("pkg", sorted(ALLOWED))
def test_subpackage_imports_only_what_its_layer_allows(pkg):
    mods = _modules()
    for name, path in mods.items():
        if name.split(".")[1:2] != [pkg]:
            continue
        for imp in _imports(name, path):
            parts = imp.split(".")
            other = parts[1] if len(parts) > 1 else "octolib"
            if other == "octolib":  # `import octolib` / `from octolib import __version__`
                continue
            assert other == pkg or other in ALLOWED[pkg], f"{name} imports {imp}"


def test_no_import_circle():
    mods = _modules()
    graph = {
        n: {i for i in _imports(n, p) if i in mods and not mods[i].name == "__init__.py"}
        for n, p in mods.items()
    }
    state: dict[str, int] = {}

    def visit(n: str, trail: list[str]) -> None:
        state[n] = 1
        for m in graph.get(n, ()):
            if state.get(m) == 1:
                raise AssertionError("import circle: " + " -> ".join(trail + [n, m]))
            if not state.get(m):
                visit(m, trail + [n])
        state[n] = 2

    for n in graph:
        if not state.get(n):
            visit(n, [])


@pytest.mark.parametrize(
    "nb", sorted((PKG.parent / "notebooks").glob("[0-9][0-9]_*.ipynb")), ids=lambda p: p.stem
)
def test_claims_cell_is_a_few_calls_into_a_claims_module(nb):
    cells = [c for c in json.loads(nb.read_text())["cells"] if c["cell_type"] == "code"]
    src = "".join(cells[-1]["source"])
    lines = [ln for ln in src.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    assert "Claims(" in src and ".write()" in src, "the last code cell writes the claims"
    assert len(lines) <= 12, f"claims cell of {nb.stem} has {len(lines)} lines"
    assert "claims." in src or "_claims." in src, "the rows come from a claims module"


def _private_uses(source: str) -> list[str]:
    """``obj._name`` attributes (not dunders) a notebook cell reaches for."""
    tree = ast.parse(source)
    return sorted(
        {
            ast.unparse(node)
            for node in ast.walk(tree)
            if isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not (node.attr.startswith("__") and node.attr.endswith("__"))
        }
    )


@pytest.mark.parametrize(
    "nb", sorted((PKG.parent / "notebooks").glob("[0-9][0-9]_*.ipynb")), ids=lambda p: p.stem
)
def test_notebook_calls_public_functions_only(nb):
    cells = [c for c in json.loads(nb.read_text())["cells"] if c["cell_type"] == "code"]
    found = {i: _private_uses("".join(c["source"])) for i, c in enumerate(cells)}
    assert not any(found.values()), (
        f"{nb.stem} uses private names: { {i: f for i, f in found.items() if f} }"
    )


def test_the_private_name_check_finds_one():
    assert _private_uses("rl = stereo._rectified_points(c, a, b)\nx.__class__") == [
        "stereo._rectified_points"
    ]


def test_the_layout_table_names_every_module():
    """docs/developing.md's layout table names every module of every subpackage (in backticks),
    so a new module cannot go unlisted."""
    import re

    text = (PKG.parent / "docs" / "developing.md").read_text()
    rows = {
        m.group(1): m.group(2)
        for m in re.finditer(r"^  \| `octolib/(\w+)/` \| (.*?) \|", text, re.M)
    }
    assert set(rows) >= {p.name for p in PKG.iterdir() if (p / "__init__.py").is_file()}
    missing = {
        pkg: sorted(
            m.stem
            for m in (PKG / pkg).glob("*.py")
            if m.stem != "__init__" and f"`{m.stem}`" not in row
        )
        for pkg, row in rows.items()
    }
    assert not any(missing.values()), missing


def _code_lines(src: str) -> int:
    return len([ln for ln in src.splitlines() if ln.strip() and not ln.strip().startswith("#")])


@pytest.mark.parametrize(
    "nb", sorted((PKG.parent / "notebooks").glob("[0-9][0-9]_*.ipynb")), ids=lambda p: p.stem
)
def test_notebooks_stay_thin(nb):
    """A notebook is markdown, a parameters cell and public calls: at most about 170 code lines
    (logic past that belongs in a tested library function)."""
    cells = [c for c in json.loads(nb.read_text())["cells"] if c["cell_type"] == "code"]
    n = sum(_code_lines("".join(c["source"])) for c in cells)
    assert n <= 170, f"{nb.stem} has {n} code lines; move its logic behind library functions"


def test_long_modules_state_why_they_stay_one():
    """Modules of one job: over 600 lines only with the reason in the module's docstring."""
    for path in sorted(PKG.rglob("*.py")):
        src = path.read_text()
        if len(src.splitlines()) > 600:
            doc = ast.get_docstring(ast.parse(src)) or ""
            assert "on purpose" in doc, f"{path.relative_to(PKG.parent)}: over 600 lines, no reason"
