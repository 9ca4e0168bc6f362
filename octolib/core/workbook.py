"""Run the workbook: every ``notebooks/NN_*.ipynb`` in paper order through papermill.

Each notebook gets ``profile`` and ``seed`` injected into its ``parameters`` cell. Where a run
writes (:func:`outputs`): only the standard reproduction (``make reproduce``, or
``octolib run --profile standard --publish``) writes the committed ``figures/`` (figures,
claims, ``REPORT.md``) with its executed notebooks in ``build/notebooks/`` and the HTML report
in ``build/site/``; every other run writes all of that under ``build/<profile>/``, so a quick
run leaves the checkout as it was. A failing cell stops the run with a :class:`NotebookFailed`
that names the notebook, the cell and the exception, and points to the executed copy.

On stderr the run says what it is doing: each notebook with the time it took at this profile
the last time on this machine (:mod:`octolib.core.timings`, kept in ``data/``), the labelled
progress lines of its sweeps and training loops (:mod:`octolib.core.progress`), the
notebooks' messages (a damaged entry repaired, a wait on another process, a record set
aside; shown even with ``--no-progress``), and at the end a summary (:func:`summary`) that
counts and repeats those messages. Each run follows a progress log of its own, so two runs
sharing ``build/`` never show each other's lines.
"""

from __future__ import annotations

import os
import re
import time
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import nbformat

from octolib.core import paths, profiles, timings
from octolib.core.progress import LOG_ENV, Follower, kind_of, run_log, write_line
from octolib.core.report import RUN_ID_ENV, assemble_report

_STEM = re.compile(r"^(\d\d)_[A-Za-z0-9_]+$")
KERNEL = "octolib"  # the kernel `make venv` installs and every notebook names


def check_kernel(name: str = KERNEL) -> None:
    """Raise a ValueError that says how to install the kernel if ``name`` is not installed."""
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        KernelSpecManager().get_kernel_spec(name)
    except NoSuchKernel:
        raise ValueError(
            f"Jupyter kernel {name!r} is not installed: run `make venv`, or "
            f"`python -m ipykernel install --sys-prefix --name {name}`"
        ) from None


class NotebookFailed(RuntimeError):
    """A notebook's cell raised; ``notebook``, ``cell`` (counted from 1) and ``executed``
    say where."""

    def __init__(
        self, notebook: str, cell: tuple[int, int, str] | None, exception: str, executed: Path
    ):
        self.notebook, self.exception, self.executed = notebook, exception, executed
        self.cell = cell[0] if cell else None
        where = f"cell {cell[0]} of {cell[1]} (`{cell[2][:60]}`)" if cell else "an unknown cell"
        super().__init__(
            f"notebook {notebook} failed in {where}: {exception}\n  executed copy: {executed}"
        )


@dataclass(frozen=True)
class NotebookRun:
    """One executed notebook: its time and the messages it sent the runner (one line each:
    repairs, waits, records set aside)."""

    notebook: str
    seconds: float
    executed: Path
    messages: tuple[str, ...] = ()


def no_notebooks_message() -> str:
    """What ``octolib run`` says where it finds no notebooks (run outside a clone)."""
    return (
        f"no notebooks (NN_name.ipynb) in {paths.notebooks_dir()}: `octolib run` executes "
        "the notebooks of a clone of the project; run it inside the clone (it looks for "
        "notebooks/ at or above the current folder), or pass --root CLONE "
        "(or set OCTOLIB_NOTEBOOKS to the folder of the notebooks)"
    )


def discover(directory: Path | None = None) -> list[Path]:
    """The workbook's notebooks, ``NN_name.ipynb``, sorted by their number."""
    directory = directory or paths.notebooks_dir()
    found = [p for p in directory.glob("*.ipynb") if _STEM.match(p.stem)]
    return sorted(found, key=lambda p: p.stem)


def select(notebooks: list[Path], only: list[str] | None) -> list[Path]:
    """Keep the notebooks whose number (``01``) or stem is in ``only``; error on unknown ones."""
    if not only:
        return notebooks
    chosen = []
    for want in only:
        hits = [p for p in notebooks if p.stem == want or p.stem.split("_")[0] == want.zfill(2)]
        if not hits:
            known = ", ".join(p.stem for p in notebooks)
            raise ValueError(f"--only {want!r} matches no notebook; known: {known}")
        chosen += [h for h in hits if h not in chosen]
    return sorted(chosen, key=lambda p: p.stem)


def _failed_cell(executed: Path) -> tuple[int, int, str] | None:
    """(position counted from 1 in the source notebook, cell count, first source line) of the
    first cell with an error output; cells papermill adds (parameters, error banner) skipped."""
    nb = nbformat.read(executed, as_version=4)
    added = {"injected-parameters", "papermill-error-cell-tag"}
    own = [c for c in nb.cells if not added & set(c.get("metadata", {}).get("tags", []))]
    for i, cell in enumerate(own):
        if any(out.get("output_type") == "error" for out in cell.get("outputs", [])):
            first = next((ln for ln in cell.source.splitlines() if ln.strip()), "")
            return i + 1, len(own), first
    return None


def run_notebook(
    source: Path,
    profile: str,
    seed: int,
    build: Path,
    progress: bool = True,
    sweeps: dict | None = None,
) -> NotebookRun:
    """Execute one notebook with papermill; raise :class:`NotebookFailed` on error.
    ``sweeps`` (``executor``, ``workers``, ``ray_address``) is injected beside the profile
    and seed."""
    import papermill as pm

    executed = build / source.name
    start = time.perf_counter()
    try:
        pm.execute_notebook(
            str(source),
            str(executed),
            parameters={"profile": profile, "seed": seed, **(sweeps or {})},
            kernel_name=KERNEL,
            cwd=str(source.parent),
            progress_bar=progress,
            request_save_on_cell_execute=True,
            # the kernel's "running over TCP without encryption" warning is for remote
            # kernels; ours listens on loopback with a signed connection file
            extra_arguments=["--IPKernelApp.log_level=ERROR"],
        )
    except pm.PapermillExecutionError as err:
        cell = _failed_cell(executed)
        raise NotebookFailed(source.stem, cell, f"{err.ename}: {err.evalue}", executed) from None
    return NotebookRun(source.stem, time.perf_counter() - start, executed)


PUBLISHED = "standard"  # the one profile whose run may write the committed figures/


def outputs(
    profile: str, publish: bool = False, figures: Path | None = None, build: Path | None = None
) -> tuple[Path, Path]:
    """(figures folder, build folder) of a run. ``publish`` (standard only) writes the
    project's ``figures/`` and ``build/``; any other run ``build/<profile>/figures`` and
    ``build/<profile>/``. ``figures``/``build`` given explicitly win; then
    ``$OCTOLIB_FIGURES``/``$OCTOLIB_BUILD``."""
    if publish and profile != PUBLISHED:
        raise ValueError(
            f"--publish writes the committed figures/ and REPORT.md: it takes --profile "
            f"{PUBLISHED}, not {profile!r}"
        )
    root = paths.project_root()
    if build is None:
        env = os.environ.get("OCTOLIB_BUILD")
        build = Path(env) if env else root / "build" / ("" if publish else profile)
    if figures is None:
        env = os.environ.get("OCTOLIB_FIGURES")
        figures = Path(env) if env else (root / "figures" if publish else Path(build) / "figures")
    return Path(figures).resolve(), Path(build).resolve()


def run(
    profile: str = "standard",
    seed: int = 0,
    only: list[str] | None = None,
    figures: Path | None = None,
    build: Path | None = None,
    progress: bool = True,
    executor: str = "local",
    workers: int = 0,
    ray_address: str | None = None,
    publish: bool = False,
) -> list[NotebookRun]:
    """Run the selected notebooks in order, then assemble ``figures/REPORT.md`` and the
    HTML report ``build/site/`` (:mod:`octolib.core.site`).

    ``executor``/``workers``/``ray_address`` choose where the notebooks' sweeps run (see
    :mod:`octolib.core.sweep`). For ``ray`` without an address, one local Ray is started here
    and every notebook joins it, instead of each starting its own."""
    from octolib.core import sweep

    profiles.get(profile)  # fail before any work on an unknown profile
    sweep.make(executor, workers, ray_address)  # and on a bad executor
    check_kernel()
    figures, build = outputs(profile, publish, figures, build)
    os.environ["OCTOLIB_FIGURES"], os.environ["OCTOLIB_BUILD"] = str(figures), str(build)
    notebooks = select(discover(), only)
    if not notebooks:
        raise ValueError(no_notebooks_message())
    out = paths.build_dir() / "notebooks"
    out.mkdir(parents=True, exist_ok=True)
    if progress:
        write_line(f"octolib run: {timings.run_estimate([nb.stem for nb in notebooks], profile)}")
    # every notebook of this run writes the same run id into its claims sidecar
    run_id = f"{time.strftime('%Y%m%dT%H%M%S', time.gmtime())}-{os.getpid()}"
    os.environ[RUN_ID_ENV] = run_id
    # always followed: the messages reach the terminal even without progress lines
    follower = Follower(run_log(paths.build_dir(), f"{run_id}-{os.urandom(2).hex()}"))
    follower.progress = progress
    os.environ[LOG_ENV] = str(follower.log)
    address = ray_address or os.environ.get("RAY_ADDRESS") or ""
    head = None
    if executor == "ray" and not address:
        head = sweep.RayExecutor(workers)
        address = head.start_local()
    runs = []
    try:
        for i, nb in enumerate(notebooks, 1):
            if follower is not None:
                follower.prefix = f"  {nb.stem[:2]} | "  # the kernel's lines, by notebook
            if progress:
                write_line(
                    f"octolib run [{i}/{len(notebooks)}] {nb.stem}, profile `{profile}`: "
                    f"expected {timings.describe(nb.stem, profile)}"
                )
            done = run_notebook(
                nb,
                profile,
                seed,
                out,
                progress=progress,
                sweeps={"executor": executor, "workers": workers, "ray_address": address},
            )
            # the standard reproduction's times (publish) are the ones the docs quote
            timings.record(
                nb.stem, profile, done.seconds, publish, executor=executor, workers=workers
            )
            done = replace(done, messages=tuple(follower.take_messages()))
            runs.append(done)
            if progress:
                minutes = done.seconds / 60
                write_line(f"octolib run [{i}/{len(notebooks)}] {nb.stem}: {minutes:.1f} min")
    finally:
        if head is not None:
            head.close()
        follower.close()
        os.environ.pop(LOG_ENV, None)
    assemble_report()
    from octolib.core import readme, site

    readme.update_if_published()  # the README's findings, after the standard reproduction

    site.build()  # build/site/index.html: claims beside figures, notebooks as HTML
    return runs


def summary(runs: list[NotebookRun]) -> str:
    """The closing lines of a run: each notebook's time, the claims held by kind, the stale
    tables and where the report and the site are (figures and build of this process)."""
    from octolib.core import report

    t = report.tally(report.tables())
    total = sum(r.seconds for r in runs)
    count = f"{len(runs)} notebook{'' if len(runs) == 1 else 's'}"
    lines = [f"octolib run: {count} in {total / 60:.1f} min"]
    lines += [f"  {r.notebook}: {r.seconds / 60:.1f} min -> {r.executed}" for r in runs]
    banner = report.profile_banner(t.profile)
    lines += [
        f"  {t.headline()}; {t.others()} rows do not count as holding",
        f"  rows that hold, by kind: {t.by_kind_line()}",
        "  stale tables: "
        + ("; ".join(f"{k} ({', '.join(v)})" for k, v in t.stale.items()) or "none"),
        f"  report: {paths.figures_dir() / 'REPORT.md'}",
        f"  site: {paths.build_dir() / 'site' / 'index.html'}",
    ]
    lines += message_lines(runs)
    if banner:
        lines.append(f"  note: {banner}")
    return "\n".join(lines)


def message_lines(runs: list[NotebookRun], limit: int = 20) -> list[str]:
    """The summary's account of the notebooks' messages: how many of each kind (repaired,
    waited, read after waiting, read-only), then the first ``limit`` of them."""
    found = [m for r in runs for m in r.messages]
    if not found:
        return ["  messages: none (nothing repaired, no wait on another process)"]
    counts = Counter(kind_of(m) for m in found)
    out = ["  messages: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))]
    out += [f"    {m}" for m in found[:limit]]
    if len(found) > limit:
        out.append(f"    ... and {len(found) - limit} more (the executed notebooks hold them)")
    return out
