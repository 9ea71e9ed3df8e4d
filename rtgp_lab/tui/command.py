"""``rtgp tui [SCENE|TRACE] [--size WxH] [--stage KEY] [--cull MODE]`` (and bare ``rtgp``): the
debugger."""

from __future__ import annotations

import argparse

from rtgp_lab.commands.args import need_terminal, parse_size
from rtgp_lab.tui.stages import STAGE_KEYS


def add_arguments(t: argparse.ArgumentParser) -> None:
    """The ``tui`` command's arguments."""
    t.add_argument(
        "source",
        nargs="?",
        default="default",
        help="a scene file (.toml), a built-in scene name or a saved trace (.npz); "
        "default: the built-in scene 'default'",
    )
    t.add_argument("--size", default="640x480", help="frame size WIDTHxHEIGHT (default 640x480)")
    t.add_argument("--stage", choices=STAGE_KEYS, help="the stage to show first")
    t.add_argument("--cull", default="none",
                   choices=("none", "flat", "hierarchical", "occlusion", "portals"),
                   help="cull whole meshes before the vertex stage (default none)")  # fmt: skip


def cmd_tui(args: argparse.Namespace) -> int:
    """Run ``rtgp tui``; a bad scene or trace shows on screen and exits with status 1."""
    from rtgp_lab.tui import run

    size = parse_size(args.size)
    need_terminal("debugger")
    return run(args.source, size, getattr(args, "stage", None), getattr(args, "cull", "none"))
