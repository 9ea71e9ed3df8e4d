"""``rtgp study NAME [--out DIR | --no-figures]``: run a speed-versus-accuracy study.

The studies are those of ``rtgp_lab.study.registry.STUDIES``; charts go to ``DIR`` (default
``./out/study_NAME``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rtgp_lab.cli import UsageError
from rtgp_lab.study.registry import STUDIES


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the ``study`` subcommand on the ``rtgp`` parser."""
    s = sub.add_parser("study", help="run a speed-versus-accuracy study (see --list)")
    s.add_argument("name", nargs="?", help=f"one of: {', '.join(STUDIES)}")
    s.add_argument("--out", help="folder for the charts (default ./out/study_NAME)")
    s.add_argument("--no-figures", action="store_true", help="print only, write no files")
    s.add_argument("--list", action="store_true", help="list the studies")


def cmd_study(args: argparse.Namespace) -> int:
    """Run ``rtgp study``."""
    if args.list or args.name is None:
        print("\n".join(STUDIES))
        return 0
    if args.name not in STUDIES:
        raise UsageError(f"study {args.name!r}: expected one of {', '.join(STUDIES)}")
    out = None if args.no_figures else Path(args.out or f"out/study_{args.name}")
    if out is not None and out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    STUDIES[args.name](out)
    return 0
