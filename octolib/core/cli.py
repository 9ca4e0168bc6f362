"""``octolib`` command line: run the workbook, rebuild the report, strip notebook outputs.

Every argument is checked before any notebook starts (seed and workers >= 0, known profile
and executor, notebooks that exist, output folders that can be written, no empty path); a
bad one is reported in one line on stderr with exit code 2. Outputs go under the project
folder (``--root``, default: see :func:`octolib.core.paths.project_root`).

Every failure after that (a notebook's cell raising, a kernel that dies, a Ray that does not
start, a lost worker) is also one line on stderr, exit code 1: what failed, where, the first
line of the error and the path of a log file under ``build/logs/`` that holds the full
traceback (and, for a notebook, the failing cell's own traceback).
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import os
import re
import sys
import tempfile
import time
import traceback
from pathlib import Path

from octolib.core import paths, profiles, timings


class UsageError(ValueError):
    """A bad argument: printed in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) and exit code 2."""

    def error(self, message: str):
        raise UsageError(message)


def _path(text: str) -> Path:
    """An argparse ``type``: a path, refusing an empty one (``--figures ""`` would otherwise
    mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give a folder or leave the option out")
    return Path(text)


PATH_ENV = ("OCTOLIB_DATA", "OCTOLIB_FIGURES", "OCTOLIB_BUILD", "OCTOLIB_NOTEBOOKS")


def _check_env() -> None:
    """A location variable that is set but empty would mean the current folder: refused."""
    for var in (*PATH_ENV, paths.ROOT_ENV):
        if var in os.environ and not os.environ[var].strip():
            raise UsageError(f"${var} is set but empty: unset it or give it a folder")


class _Help(argparse.HelpFormatter):
    """Adds ``(default: X)`` to an option's help unless the help already says its default
    or there is none to say (a flag, or None)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or any(action.default is v for v in (None, False, argparse.SUPPRESS)):
            return text
        return f"{text} (default: {action.default})"


def _only(text: str | None) -> list[str] | None:
    """The notebooks of ``--only`` (None: the option was left out, every notebook). Given but
    naming none (``''``, ``,``, blanks) is a :class:`UsageError`, not "all of them"."""
    if text is None:
        return None
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise UsageError(
            f"--only {text!r} names no notebook: give numbers or stems such as 01,06, "
            "or leave the option out to run every notebook"
        )
    return names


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
    _check_data(Path(os.environ.get("OCTOLIB_DATA", paths.project_root() / "data")))
    return chosen


def _check_data(folder: Path) -> None:
    """A data folder that exists but is read-only is used: every cached result is read from
    it, and a result that must be computed stops the run in one line
    (:class:`octolib.core.cache.ReadOnlyData`); one line here says so. A folder that cannot
    even be made is a :class:`UsageError`."""
    from octolib.core import cache

    folder = Path(folder).expanduser()
    if folder.is_dir() and not cache.writable(folder):
        print(
            f"octolib run: data folder {folder} is read-only: cached results are read from it; "
            "a result that must be computed stops the run with one line",
            file=sys.stderr,
        )
        return
    _writable_dir("data folder", folder)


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
        type=_path,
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
        help="sizes of every sweep and training run: quick (tests; "
        f"{timings.profile_help('quick')}), standard (every claim testable; "
        f"{timings.profile_help('standard')}; what a bare `octolib run` runs), paper (the "
        "papers' full sizes, hours; not run as a whole). Times: docs/timings.json",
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
        type=_path,
        help="write figures, claims and REPORT.md here (default: build/<profile>/figures, "
        "or figures/ with --publish)",
    )
    run.add_argument(
        "--build",
        type=_path,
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
        description="Assemble figures/REPORT.md from figures/claims/*.csv and their .json "
        "provenance sidecars, without running any notebook. The file is rewritten only when "
        "its content changes (not for its timestamp alone). When the newest table is of "
        "profile standard and the figures folder is the checkout's own, the README's "
        "generated blocks are rewritten too.",
        formatter_class=_Help,
    )

    sub.add_parser(
        "open",
        help="rebuild build/site/ (executed notebooks, claims beside "
        "figures) and open its index.html in a browser",
        description="Rebuild the HTML report build/site/ from build/notebooks/ and figures/ "
        "(no notebook is run) and open its index.html in a browser; without a browser it "
        "prints the file:// address (serve it with `python -m http.server -d build/site`).",
        formatter_class=_Help,
    )

    strip = sub.add_parser(
        "strip",
        help="remove outputs and execution counts from notebooks",
        description="Remove outputs, execution counts and output metadata from notebooks, in "
        "place (cell ids kept), as the nbstripout git filter does on commit. Prints each file "
        "it changed.",
        formatter_class=_Help,
    )
    strip.add_argument(
        "notebooks", nargs="*", type=_path, help="notebook files (default: every notebooks/*.ipynb)"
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
        _check_env()
        _set_root(args.root)
        if args.command == "run":
            args.chosen = _check_run(args)
        elif args.command == "strip":
            from octolib.core.notebooks import discover_sources

            args.files = _check_notebooks(args.notebooks or discover_sources())
        else:
            _writable_dir(
                "figures folder",
                Path(os.environ.get("OCTOLIB_FIGURES", paths.project_root() / "figures")),
            )
    except UsageError as err:
        print(f"{command}: {err}", file=sys.stderr)
        return 2
    try:
        return _COMMANDS[args.command](args)
    except KeyboardInterrupt:
        print(f"{command}: interrupted; finished work is kept in data/", file=sys.stderr)
        return 130
    except Exception as err:
        # a bad setting found before any notebook ran (no kernel, unknown profile): usage
        usage = isinstance(err, (ValueError, ImportError)) and _before_notebooks(err)
        code = 2 if args.command == "run" and usage else 1
        print(failure_line(command, err, getattr(args, "build", None)), file=sys.stderr)
        return code


class _Held(logging.Handler):
    """Keeps papermill's log records (``Kernel died while waiting...``, unknown parameters)
    for the log file instead of letting Python print them on stderr."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(f"{record.levelname} {record.name}: {record.getMessage()}")


_HELD = _Held()


def _run(args) -> int:
    from octolib.core import workbook

    logger = logging.getLogger("papermill")
    if _HELD not in logger.handlers:
        logger.addHandler(_HELD)
    runs = workbook.run(
        args.profile,
        args.seed,
        [p.stem for p in args.chosen],
        args.figures,
        args.build,
        progress=not args.no_progress,
        executor=args.executor,
        workers=args.workers,
        ray_address=args.ray_address,
        publish=args.publish,
    )
    print(workbook.summary(runs))
    return 0


def _report(args) -> int:
    from octolib.core.readme import update_if_published
    from octolib.core.report import assemble_report

    print(assemble_report())
    update_if_published()  # the README's generated blocks, from a standard run
    return 0


def _open(args) -> int:
    import webbrowser

    from octolib.core import site

    uri = site.build().as_uri()
    print(f"HTML report: {uri}")
    webbrowser.open(uri)  # no browser here (a server): open the printed address elsewhere
    return 0


def _strip(args) -> int:
    from octolib.core.notebooks import strip_outputs

    for nb in args.files:
        if strip_outputs(nb):
            print(f"stripped {nb}")
    return 0


_COMMANDS = {"run": _run, "report": _report, "open": _open, "strip": _strip}


# ---- failures in one line ------------------------------------------------------------------
def _frames(err: BaseException | None):
    """Every frame of ``err``'s traceback and of the exceptions it was raised from."""
    seen = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        tb = err.__traceback__
        while tb is not None:
            yield tb.tb_frame
            tb = tb.tb_next
        err = err.__cause__ or err.__context__


def _before_notebooks(err: BaseException) -> bool:
    """Whether ``err`` came from the checks before any notebook ran (a missing kernel, an
    unknown profile), not from running one."""
    return not any(f.f_code.co_name == "run_notebook" for f in _frames(err))


def _notebook_frame(err: BaseException):
    """The frame of :func:`octolib.core.workbook.run_notebook` that ``err`` came through."""
    return next((f for f in _frames(err) if f.f_code.co_name == "run_notebook"), None)


def _where(err: BaseException) -> str:
    """What was running: ``notebook NN_name``, ``Ray``, or ''."""
    frame = _notebook_frame(err)
    if frame is not None and frame.f_locals.get("source") is not None:
        return f"notebook {Path(frame.f_locals['source']).stem}"
    if any(
        frame.f_globals.get("__name__", "").startswith(("ray", "octolib.core.executor_ray"))
        for frame in _frames(err)
    ):
        return "Ray"
    return ""


_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _first_line(text: str, limit: int = 240) -> str:
    line = next((ln.strip() for ln in _ANSI.sub("", text).splitlines() if ln.strip()), "")
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _summary(err: BaseException) -> str:
    """What failed, where, and the first line of the error."""
    from octolib.core import workbook

    if isinstance(err, workbook.NotebookFailed):
        return f"{_first_line(str(err), 400)} (executed copy: {err.executed})"
    name = type(err).__name__
    where = _where(err)
    if name == "DeadKernelError":
        frame = _notebook_frame(err)
        executed = frame.f_locals.get("executed") if frame is not None else None
        copy = f"; executed copy: {executed}" if executed and Path(executed).exists() else ""
        return (
            f"{where or 'a notebook'}: its kernel died ({name}: {_first_line(str(err))}); "
            f"out of memory, a crash in native code or a kill{copy}"
        )
    if where == "Ray":
        return f"Ray did not start or was lost ({name}: {_first_line(str(err))})"
    return f"{where + ': ' if where else ''}{name}: {_first_line(str(err))}"


def _log_text(command: str, err: BaseException) -> str:
    from octolib.core import workbook

    parts = [f"{command} failed at {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}\n"]
    if isinstance(err, workbook.NotebookFailed):
        parts.append(f"\n{err}\n")
        parts += [f"\nthe cell's traceback:\n{tb}\n" for tb in _cell_tracebacks(err.executed)]
    parts.append("\n" + "".join(traceback.format_exception(type(err), err, err.__traceback__)))
    if _HELD.lines:
        parts.append("\npapermill's log:\n" + "\n".join(_HELD.lines) + "\n")
    return "".join(parts)


def _cell_tracebacks(executed: Path) -> list[str]:
    """The error outputs' tracebacks of an executed notebook (ANSI colours removed)."""
    import nbformat

    try:
        nb = nbformat.read(executed, as_version=4)
    except Exception:
        return []
    return [
        _ANSI.sub("", "\n".join(out.get("traceback", [])))
        for cell in nb.cells
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]


def failure_line(command: str, err: BaseException, build: Path | None = None) -> str:
    """One line for a failed command: what failed and the first line of the error, and the
    log file under ``build/logs/`` where the full traceback was written."""
    line = f"{command}: {_summary(err)}"
    try:
        folder = Path(build) if build else paths.build_dir()
        log = (
            folder
            / "logs"
            / f"{command.split()[-1]}-{time.strftime('%Y%m%dT%H%M%S')}-{os.getpid()}.log"
        )
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text(_log_text(command, err))
    except Exception as log_err:
        return f"{line} (no log file: {type(log_err).__name__}: {_first_line(str(log_err))})"
    return f"{line} (full traceback: {log})"


if __name__ == "__main__":
    sys.exit(main())
