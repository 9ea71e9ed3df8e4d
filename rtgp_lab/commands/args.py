"""Argument checks shared by every ``rtgp`` command (a leaf: it imports no other module of
the package, so ``cli.py`` and the command modules can all import it).

Each check raises :class:`UsageError` with one line naming the option, the value and what
was expected; ``cli.main`` prints it and exits with status 2.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


class UsageError(ValueError):
    """A command-line value that is not what the command expects."""


def interactive() -> bool:
    """Whether stdin and stdout are a terminal (the screens need one)."""
    return sys.stdin.isatty() and sys.stdout.isatty()


def need_terminal(screen: str, instead: str = "") -> None:
    """Refuse to open ``screen`` without a terminal: "the SCREEN needs a terminal", then
    ``instead`` (what the command can do without one) after a semicolon.

    Raises:
        UsageError: stdin or stdout is not a terminal.
    """
    if not interactive():
        raise UsageError(f"the {screen} needs a terminal" + (f"; {instead}" if instead else ""))


def parse_size(text: str, option: str = "--size", maximum: int | None = None) -> tuple[int, int]:
    """``640x480`` -> (640, 480).

    Args:
        text: the option's value.
        option: the option's name, for the message.
        maximum: the largest width and height accepted (None: no limit).
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise UsageError(f"{option} {text!r}: expected WIDTHxHEIGHT, for example 640x480")
    w, h = (int(p) for p in parts)
    if w < 1 or h < 1:
        raise UsageError(f"{option} {text!r}: width and height must be at least 1")
    if maximum is not None and max(w, h) > maximum:
        raise UsageError(f"{option} {text!r}: width and height must be at most {maximum} pixels")
    return w, h


def parse_samples(text: str, option: str = "--samples") -> int:
    """``4`` -> 4, one of the pipeline's sample counts (pipeline/multisample.py)."""
    from rtgp_lab.pipeline.multisample import SAMPLE_POSITIONS

    counts = ", ".join(map(str, SAMPLE_POSITIONS))
    if not text.strip().isdigit() or int(text) not in SAMPLE_POSITIONS:
        raise UsageError(f"{option} {text!r}: expected one of {counts} samples per pixel")
    return int(text)


def parse_ints(text: str, n: int | None, what: str) -> tuple[int, ...]:
    """``1,2,3`` -> (1, 2, 3), checking the count when ``n`` is given."""
    try:
        values = tuple(int(p) for p in text.split(","))
    except ValueError:
        raise UsageError(f"{what} {text!r}: expected comma-separated integers") from None
    if n is not None and len(values) != n:
        raise UsageError(
            f"{what} {text!r}: expected {n} comma-separated integers, got {len(values)}"
        )
    return values


def out_folder(text: str, option: str = "--out") -> Path:
    """The output folder ``text``, checked before any work is done.

    It must be a folder or not exist yet; when it does not exist, its nearest existing parent
    must be a folder the user may create entries in (it is created when the files are
    written). A folder that exists must be writable.

    Raises:
        UsageError: it is an existing file, lies under a file, or cannot be written.
    """
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {out}: exists and is not a folder")
    existing = out
    while not existing.exists():
        parent = existing.parent
        if parent == existing:
            break
        existing = parent
    if not existing.is_dir():
        raise UsageError(f"{option} {out}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        where = "" if existing == out else f" (its parent {existing} is not writable)"
        raise UsageError(f"{option} {out}: cannot write there{where}")
    return out
