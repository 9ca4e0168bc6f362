"""``octolib`` command line: run the workbook, rebuild the report, strip notebook outputs."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from octolib.core import profiles


def _only(text: str | None) -> list[str] | None:
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="octolib", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="execute the notebooks in paper order with papermill")
    run.add_argument("--profile", default="standard", choices=list(profiles.PROFILES))
    run.add_argument("--only", help="comma-separated notebook numbers or stems, e.g. 01,06")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--figures", type=Path, help="write figures/claims/REPORT.md here instead")
    run.add_argument("--build", type=Path, help="write executed notebooks under here instead")
    run.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    run.add_argument("--executor", default="local", choices=["local", "ray"],
                     help="where sweeps run: local worker processes (default) or Ray tasks")
    run.add_argument("--workers", type=int, default=0,
                     help="parallel chunks (0: all cores, or all CPUs of the Ray cluster)")
    run.add_argument("--ray-address", default=None,
                     help="join this Ray cluster (default: $RAY_ADDRESS, else start a local Ray)")

    sub.add_parser("report", help="assemble figures/REPORT.md from the claims CSVs and their "
                   "provenance sidecars")

    sub.add_parser("open", help="rebuild build/site/ (executed notebooks, claims beside "
                   "figures) and open its index.html in a browser")

    strip = sub.add_parser("strip", help="remove outputs and execution counts from notebooks")
    strip.add_argument("notebooks", nargs="*", type=Path)

    args = parser.parse_args(argv)
    if args.command == "run":
        from octolib.core import workbook

        try:
            runs = workbook.run(args.profile, args.seed, _only(args.only), args.figures,
                                args.build, progress=not args.no_progress,
                                executor=args.executor, workers=args.workers,
                                ray_address=args.ray_address)
        except workbook.NotebookFailed as err:
            print(f"octolib run: {err}", file=sys.stderr)
            return 1
        except (ValueError, ImportError) as err:
            print(f"octolib run: {err}", file=sys.stderr)
            return 2
        for r in runs:
            print(f"{r.notebook}: {r.seconds:.1f} s -> {r.executed}")
        return 0
    if args.command == "report":
        from octolib.core.report import assemble_report

        print(assemble_report())
        return 0
    if args.command == "open":
        import webbrowser

        from octolib.core import site

        uri = site.build().as_uri()
        print(f"HTML report: {uri}")
        webbrowser.open(uri)  # no browser here (a server): open the printed address elsewhere
        return 0
    if args.command == "strip":
        from octolib.core.notebooks import strip_outputs, discover_sources

        for nb in args.notebooks or discover_sources():
            if strip_outputs(nb):
                print(f"stripped {nb}")
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
