"""`octolib --help` and `octolib run --help` explain every option and show its default."""

from __future__ import annotations

import argparse

from octolib.core import cli


def _subparsers(parser):
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


def test_every_option_has_help_and_run_shows_its_defaults():
    parser = cli._parser()
    for p in [parser, *_subparsers(parser).values()]:
        for action in p._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            assert action.help, f"{p.prog} {action.dest}: no help text"
    text = _subparsers(parser)["run"].format_help()
    for default in ("(default: standard)", "(default: 0)", "(default: local)", "(default: all)"):
        assert default in text
    assert "--publish" in text and "build/<profile>" in text
