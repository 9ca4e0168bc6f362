"""Write a workbook notebook from a plain-text cell list (used to scaffold notebooks).

Usage: python scripts/new_notebook.py SPEC.py OUT.ipynb, where SPEC.py defines ``CELLS``, a
list of ("md" | "code" | "parameters", source) pairs. The result has no outputs, a
``parameters``-tagged cell and the project's ``octolib`` kernel, as the workbook's conventions ask.
"""

import runpy
import sys

import nbformat


def build(cells):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "octolib",
        "display_name": "octolib (.venv)",
        "language": "python",
    }
    nb.metadata["language_info"] = {"name": "python"}
    for kind, src in cells:
        src = src.strip("\n")
        if kind == "md":
            nb.cells.append(nbformat.v4.new_markdown_cell(src))
        else:
            cell = nbformat.v4.new_code_cell(src)
            if kind == "parameters":
                cell.metadata["tags"] = ["parameters"]
            nb.cells.append(cell)
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"c{i:02d}"
    return nb


if __name__ == "__main__":
    spec, out = sys.argv[1], sys.argv[2]
    nbformat.write(build(runpy.run_path(spec)["CELLS"]), out)
