"""``rtgp lesson NN [lesson arguments]``: run a lesson script, ``lessons/NN_*.py`` of a source
checkout, with the arguments after its number."""

from __future__ import annotations

import argparse
import runpy
from pathlib import Path

from rtgp_lab.commands.args import UsageError
from rtgp_lab.jit_notice import compile_notice


def add_arguments(lesson: argparse.ArgumentParser) -> None:
    """The ``lesson`` command's arguments."""
    lesson.add_argument("number", help="lesson number, e.g. 07")
    lesson.add_argument("args", nargs=argparse.REMAINDER, help="arguments for the lesson")


def lessons_dir() -> Path:
    """The lessons folder of a source checkout (beside the package)."""
    return Path(__file__).resolve().parent.parent.parent / "lessons"


def cmd_lesson(args: argparse.Namespace) -> int:
    """Run ``rtgp lesson``."""
    folder = lessons_dir()
    number = args.number.zfill(2)
    matches = sorted(folder.glob(f"{number}_*.py")) if folder.is_dir() else []
    if not matches:
        have = sorted(p.stem for p in folder.glob("[0-9][0-9]_*.py")) if folder.is_dir() else []
        raise UsageError(
            f"lesson {args.number!r}: no lessons/{number}_*.py; lessons are "
            f"{', '.join(have) or 'not installed (run from a source checkout)'}"
        )
    with compile_notice():
        namespace = runpy.run_path(str(matches[0]), run_name="rtgp_lesson")
        return int(namespace["main"](args.args))
