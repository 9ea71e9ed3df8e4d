"""``rtgp study NAME [--out DIR | --plot DIR | --no-figures]``: run a speed-versus-accuracy
study.

The studies are those of ``rtgp_lab.study.registry.STUDIES``; each prints its table and its
charts drawn in characters, and writes the PNGs to ``DIR`` (default ``./out/study_NAME``).
"""

from __future__ import annotations

import argparse

from rtgp_lab.commands.args import UsageError, out_folder
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.study.registry import STUDIES


def add_arguments(s: argparse.ArgumentParser) -> None:
    """The ``study`` command's arguments."""
    s.add_argument("name", nargs="?", help=f"one of: {', '.join(STUDIES)}")
    s.add_argument("--out", "--plot", dest="out", metavar="DIR",
                   help="folder for the PNG charts (default ./out/study_NAME); the same charts "
                   "are drawn in the terminal either way")  # fmt: skip
    s.add_argument("--no-figures", action="store_true", help="print only, write no files")
    s.add_argument("--list", action="store_true", help="list the studies")


def cmd_study(args: argparse.Namespace) -> int:
    """Run ``rtgp study``."""
    if args.list or args.name is None:
        print("\n".join(STUDIES))
        return 0
    if args.name not in STUDIES:
        raise UsageError(f"study {args.name!r}: expected one of {', '.join(STUDIES)}")
    out = None if args.no_figures else out_folder(args.out or f"out/study_{args.name}")
    with compile_notice():
        STUDIES[args.name](out)
    return 0
