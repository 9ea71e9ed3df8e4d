"""The command line every lesson script shares: ``--out DIR`` or ``--no-figures``."""

from __future__ import annotations

import argparse
import pathlib
from collections.abc import Callable, Sequence


def lesson_main(
    number: str,
    doc: str | None,
    run: Callable[[pathlib.Path | None], dict[str, float]],
    argv: Sequence[str] | None = None,
) -> int:
    """Parse the lesson's arguments and run it.

    Args:
        number: the lesson's two-digit number (its figures go to ``./out/lesson_NN``).
        doc: the lesson module's docstring (its first line is the description).
        run: the lesson's ``run(out)``; ``out`` is None with ``--no-figures``.
        argv: arguments (default: the process's).
    """
    default = pathlib.Path(f"out/lesson_{number}")
    parser = argparse.ArgumentParser(description=(doc or "").splitlines()[0] if doc else None)
    parser.add_argument("--out", type=pathlib.Path, default=default,
                        help=f"folder for the figures (default: ./{default})")  # fmt: skip
    parser.add_argument("--no-figures", action="store_true", help="print only, write no files")
    args = parser.parse_args(argv)
    run(None if args.no_figures else args.out)
    return 0
