"""Notebook hygiene: committed notebooks carry no outputs or execution counts."""
from __future__ import annotations

from pathlib import Path

import nbformat

from octolib.core import paths


def discover_sources() -> list[Path]:
    return sorted(paths.notebooks_dir().glob("*.ipynb"))


def has_outputs(nb_path: Path) -> bool:
    nb = nbformat.read(nb_path, as_version=4)
    return any(c.get("outputs") or c.get("execution_count")
               for c in nb.cells if c.cell_type == "code")


def strip_outputs(nb_path: Path) -> bool:
    """Remove outputs and execution counts in place; True if the file changed."""
    nb = nbformat.read(nb_path, as_version=4)
    changed = False
    for cell in nb.cells:
        if cell.cell_type == "code" and (cell.outputs or cell.execution_count is not None):
            cell.outputs, cell.execution_count, changed = [], None, True
    if changed:
        nbformat.write(nb, nb_path)
    return changed
