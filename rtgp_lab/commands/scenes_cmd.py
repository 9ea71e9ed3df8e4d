"""``rtgp scenes``: the names of the built-in scenes, one a line (no scene is built)."""

from __future__ import annotations

import argparse

from rtgp_lab.scene.catalog import builtin_names


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``scenes`` takes no arguments."""


def cmd_scenes(args: argparse.Namespace) -> int:
    """Run ``rtgp scenes``."""
    print("\n".join(builtin_names()))
    return 0
