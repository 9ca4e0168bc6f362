"""Notebook hygiene: committed notebooks carry no outputs or execution counts."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat

from octolib.core import paths, timings


def discover_sources() -> list[Path]:
    return sorted(paths.notebooks_dir().glob("*.ipynb"))


def has_outputs(nb_path: Path) -> bool:
    nb = nbformat.read(nb_path, as_version=4)
    return any(
        c.get("outputs") or c.get("execution_count") for c in nb.cells if c.cell_type == "code"
    )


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


INTERACTIVE_PROFILE = "quick"  # what a parameters cell says when nobody passes a profile


def cached_from_last_run(stem: str, profile: str) -> tuple[list[str], list[str]] | None:
    """(cache entries still in ``data/``, those gone) among those that the last run of
    ``stem`` at ``profile`` used, by its claims sidecar; None if no such run is recorded."""
    from octolib.core.report import read_provenance

    prov = read_provenance(paths.claims_dir() / f"{stem}.csv")
    if not prov or prov.get("profile") != profile:
        return None
    keys = sorted(prov.get("cache_keys") or {})
    data = paths.data_dir()
    here = [k for k in keys if any(data.glob(f"{k}.*"))]
    return here, [k for k in keys if k not in here]


def announcement(stem: str, profile: str, passed: bool) -> str:
    """The line a notebook prints first: which profile runs and why, the expected time and
    what ``data/`` has cached for it."""
    if passed:
        why = "passed in by the runner (octolib run / papermill)"
    elif profile == INTERACTIVE_PROFILE:
        why = (
            "the default of an interactive run; `make reproduce` or `octolib run` pass "
            "`standard`, where every claim is testable"
        )
    else:
        why = "set in the parameters cell"
    expect = timings.describe(stem, profile)
    found = cached_from_last_run(stem, profile)
    if found is None:
        cached = (
            f"no earlier `{profile}` run of this notebook is recorded in "
            f"{paths.claims_dir()}; what it computes is cached in {paths.data_dir()}"
        )
    elif not found[0] and not found[1]:
        cached = f"its last `{profile}` run read or wrote no cached results"
    else:
        here, gone = found
        cached = (
            f"{len(here)} of {len(here) + len(gone)} results of its last `{profile}` run "
            f"are cached in {paths.data_dir()} and are reused if the code is unchanged"
            + (f" ({', '.join(k.rsplit('-', 1)[0] for k in here)})" if here else "")
        )
    return (
        f"{stem}: profile `{profile}`, {why}. Expected time: {expect}. Cache: {cached}. "
        f"Figures and claims go to {paths.figures_dir()}."
    )


def keep_committed_results() -> None:
    """Point this kernel's figures and build folders at ``build/<profile>/`` unless a runner
    chose them: only ``octolib run --publish`` (``make reproduce``) writes ``figures/``."""
    from IPython import get_ipython

    ip = get_ipython()
    profile = str(ip.user_ns.get("profile")) if ip is not None else "interactive"
    if not os.environ.get("OCTOLIB_BUILD"):
        os.environ["OCTOLIB_BUILD"] = str(paths.project_root() / "build" / profile)
    if not os.environ.get("OCTOLIB_FIGURES"):
        os.environ["OCTOLIB_FIGURES"] = str(Path(os.environ["OCTOLIB_BUILD"]) / "figures")


def announce(stem: str) -> None:
    """Call last in a notebook's ``parameters`` cell: the run's first output then says which
    profile runs, the expected time (:mod:`octolib.core.timings`), what is cached and where
    figures go; a notebook run by hand writes under ``build/<profile>/``
    (:func:`keep_committed_results`), never into the committed ``figures/``.

    The values are read when the next cell starts, from the kernel's namespace, so that a
    profile papermill injects (its cell after this one) is the one announced: after that
    injected cell when there is one, else at the top of the next cell's output. It also sets
    the workbook's figure style (:func:`octolib.core.plots.use_style`) for the notebook."""
    from IPython import get_ipython

    from octolib.core.plots import use_style

    use_style()

    ip = get_ipython()
    if ip is None:  # plain Python: nothing will inject a profile
        return

    def say(passed: bool) -> None:
        keep_committed_results()
        print(announcement(stem, str(ip.user_ns.get("profile")), passed))

    def after_injected(_result) -> None:
        ip.events.unregister("post_run_cell", after_injected)
        say(True)

    def before_next(info) -> None:
        ip.events.unregister("pre_run_cell", before_next)
        source = (getattr(info, "raw_cell", "") or "").lstrip()
        if "announce(" in source:  # the parameters cell again: it announces itself
            return
        if source.startswith("# Parameters"):
            ip.events.register("post_run_cell", after_injected)  # papermill's injected cell
        else:
            say(False)

    for old in _pending:  # the parameters cell run again before any other cell
        if old in ip.events.callbacks["pre_run_cell"]:
            ip.events.unregister("pre_run_cell", old)
    _pending[:] = [before_next]
    ip.events.register("pre_run_cell", before_next)


_pending: list = []
