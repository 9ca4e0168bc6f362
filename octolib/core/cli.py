"""``octolib`` command line: run the workbook, rebuild the report, strip notebook outputs.

Every argument is checked before any notebook starts (seed and workers >= 0, known profile
and executor, notebooks that exist, output folders that can be written); a bad one is
reported in one line on stderr with exit code 2. Outputs go under the project folder
(``--root``, default: see :func:`octolib.core.paths.project_root`).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

from octolib.core import paths, profiles


class UsageError(ValueError):
    """A bad argument: printed in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) and exit code 2."""

    def error(self, message: str):
        raise UsageError(message)


class _Help(argparse.HelpFormatter):
    """Adds ``(default: X)`` to an option's help unless the help already says its default
    or there is none to say (a flag, or None)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or any(action.default is v for v in (None, False, argparse.SUPPRESS)):
            return text
        return f"{text} (default: {action.default})"


def _only(text: str | None) -> list[str] | None:
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def _writable_dir(option: str, folder: Path) -> Path:
    """``folder`` created if needed and proven writable, else :class:`UsageError`."""
    folder = Path(folder).expanduser()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".octolib-write-test-"):
            pass
    except OSError as err:
        raise UsageError(
            f"{option} {folder}: not a writable folder ({err.strerror or type(err).__name__})"
        ) from None
    return folder.resolve()


def _check_run(args) -> list[Path]:
    """Validate ``octolib run``'s arguments; returns the notebooks it will run."""
    from octolib.core import sweep, workbook

    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: expected an integer >= 0")
    if args.workers < 0:
        raise UsageError(f"--workers {args.workers}: expected 0 (all cores) or a positive count")
    if args.executor == "local" and args.ray_address:
        raise UsageError(f"--ray-address {args.ray_address} needs --executor ray")
    if args.executor == "ray" and importlib.util.find_spec("ray") is None:
        raise UsageError(
            "--executor ray: Ray is not installed (pip install -r environment-ray.txt)"
        )
    try:
        sweep.make(args.executor, args.workers, args.ray_address)
    except ValueError as err:
        raise UsageError(str(err)) from None
    found = workbook.discover()
    if not found:
        raise UsageError(workbook.no_notebooks_message())
    try:
        chosen = workbook.select(found, _only(args.only))
    except ValueError as err:
        raise UsageError(str(err)) from None
    try:
        figures, build = workbook.outputs(args.profile, args.publish, args.figures, args.build)
    except ValueError as err:
        raise UsageError(str(err)) from None
    args.build = _writable_dir("--build", build)  # first: the figures default to under it
    args.figures = _writable_dir("--figures", figures)
    _writable_dir(
        "data folder", Path(os.environ.get("OCTOLIB_DATA", paths.project_root() / "data"))
    )
    return chosen


def _check_notebooks(files: list[Path]) -> list[Path]:
    import nbformat

    for nb in files:
        if not nb.is_file():
            raise UsageError(f"{nb}: no such notebook file")
        if nb.suffix != ".ipynb":
            raise UsageError(f"{nb}: not a notebook (expected a .ipynb file)")
        try:
            nbformat.read(nb, as_version=4)
        except Exception as err:
            raise UsageError(f"{nb}: not a readable notebook ({type(err).__name__})") from None
        if not os.access(nb, os.W_OK):
            raise UsageError(f"{nb}: not writable")
    return files


def _parser() -> _Parser:
    parser = _Parser(prog="octolib", description=__doc__.splitlines()[0], formatter_class=_Help)
    parser.add_argument(
        "--root",
        type=Path,
        default=None,
        help="project folder for data/, figures/ and build/ (default: the "
        "nearest folder with a notebooks/ folder at or above the current "
        "one, else the current folder)",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser(
        "run",
        help="execute the notebooks in paper order with papermill",
        description="Execute the notebooks in paper order with papermill. Only "
        "`--profile standard --publish` (what `make reproduce` runs) writes the committed "
        "figures/ and REPORT.md; every other run writes under build/<profile>/.",
        formatter_class=_Help,
    )
    run.add_argument(
        "--profile",
        default="standard",
        choices=list(profiles.PROFILES),
        help="sizes of every sweep and training run: quick (tests, < 10 min), standard "
        "(every claim testable, < 45 min), paper (the papers' full sizes)",
    )
    run.add_argument(
        "--only", help="comma-separated notebook numbers or stems, e.g. 01,06 (default: all)"
    )
    run.add_argument(
        "--seed", type=int, default=0, help="seed of every random draw in the notebooks (>= 0)"
    )
    run.add_argument(
        "--publish",
        action="store_true",
        help="write the committed figures/, figures/REPORT.md and build/site/ (profile "
        "standard only); without it a run writes under build/<profile>/",
    )
    run.add_argument(
        "--figures",
        type=Path,
        help="write figures, claims and REPORT.md here (default: build/<profile>/figures, "
        "or figures/ with --publish)",
    )
    run.add_argument(
        "--build",
        type=Path,
        help="write executed notebooks and the site under here (default: build/<profile>, "
        "or build/ with --publish)",
    )
    run.add_argument(
        "--no-progress", action="store_true", help="no progress bars or progress lines"
    )
    run.add_argument(
        "--executor",
        default="local",
        choices=["local", "ray"],
        help="where sweeps run: local worker processes or Ray tasks",
    )
    run.add_argument(
        "--workers",
        type=int,
        default=0,
        help="parallel chunks (0: all cores, or all CPUs of the Ray cluster)",
    )
    run.add_argument(
        "--ray-address",
        default=None,
        help="join this Ray cluster (default: $RAY_ADDRESS, else start a local Ray)",
    )

    sub.add_parser(
        "report",
        help="assemble figures/REPORT.md from the claims CSVs and their provenance sidecars "
        "(and, from a standard run, the README's findings block)",
    )

    sub.add_parser(
        "open",
        help="rebuild build/site/ (executed notebooks, claims beside "
        "figures) and open its index.html in a browser",
    )

    strip = sub.add_parser("strip", help="remove outputs and execution counts from notebooks")
    strip.add_argument(
        "notebooks", nargs="*", type=Path, help="notebook files (default: every notebooks/*.ipynb)"
    )
    return parser


def _set_root(root: Path | None) -> None:
    """Fix the project folder for this process, its notebook kernels and sweep workers."""
    if root is not None:
        root = root.expanduser()
        if not root.is_dir():
            raise UsageError(f"--root {root}: no such folder")
    os.environ[paths.ROOT_ENV] = str((root or paths.project_root()).resolve())


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    sub = next((a for a in argv if a in ("run", "report", "open", "strip")), None)
    command = f"octolib {sub}" if sub else "octolib"
    try:
        args = _parser().parse_args(argv)
        command = f"octolib {args.command}"
        _set_root(args.root)
        if args.command == "run":
            chosen = _check_run(args)
        elif args.command == "strip":
            from octolib.core.notebooks import discover_sources

            files = _check_notebooks(args.notebooks or discover_sources())
        else:
            _writable_dir(
                "figures folder",
                Path(os.environ.get("OCTOLIB_FIGURES", paths.project_root() / "figures")),
            )
    except UsageError as err:
        print(f"{command}: {err}", file=sys.stderr)
        return 2

    if args.command == "run":
        return _run(args, chosen)
    if args.command == "report":
        return _report()
    if args.command == "open":
        return _open()
    return _strip(files)


def _run(args: argparse.Namespace, chosen: list[Path]) -> int:
    from octolib.core import workbook

    try:
        runs = workbook.run(
            args.profile,
            args.seed,
            [p.stem for p in chosen],
            args.figures,
            args.build,
            progress=not args.no_progress,
            executor=args.executor,
            workers=args.workers,
            ray_address=args.ray_address,
            publish=args.publish,
        )
    except workbook.NotebookFailed as err:
        print(f"octolib run: {err}", file=sys.stderr)
        return 1
    except (ValueError, ImportError) as err:
        print(f"octolib run: {err}", file=sys.stderr)
        return 2
    print(workbook.summary(runs))
    return 0


def _report() -> int:
    from octolib.core.readme import update_if_published
    from octolib.core.report import assemble_report

    try:
        print(assemble_report())
        update_if_published()  # the README's generated blocks, from a standard run
    except (ValueError, OSError) as err:
        print(f"octolib report: {err}", file=sys.stderr)
        return 1
    return 0


def _open() -> int:
    import webbrowser

    from octolib.core import site

    uri = site.build().as_uri()
    print(f"HTML report: {uri}")
    webbrowser.open(uri)  # no browser here (a server): open the printed address elsewhere
    return 0


def _strip(files: list[Path]) -> int:
    from octolib.core.notebooks import strip_outputs

    for nb in files:
        if strip_outputs(nb):
            print(f"stripped {nb}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
