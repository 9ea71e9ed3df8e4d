"""The ``rtgp`` command.

    rtgp render SCENE --size WxH --out DIR [--trace LEVEL] [--roi X0,Y0,X1,Y1] [--prims N,...]
    rtgp trace TRACE (--summary | --pixel X,Y | --prim N | --vertex N) [--json]
    rtgp compare SCENE [--size WxH] [--out DIR] [--rules NAME]
    rtgp bench [--scene NAME ...] [--size WxH] [--json] [--repeats N]
    rtgp lesson NN [lesson arguments]
    rtgp study NAME [--out DIR | --no-figures] [--list]
    rtgp scenes
    rtgp [tui [SCENE|TRACE] [--size WxH] [--stage KEY]]
    rtgp snapshot SCENE|TRACE --out FILE.png [--view world|ndc] [--prim N] [--vertex N]
    rtgp collide [WORLD|TRACE] [--steps N] [--dt S] [--broad M] [--out DIR] [--list]
    rtgp physics [WORLD|TRACE|FILE.json] [--method M] [--solver S] [--iterations N]
                 [--substeps N] [--out DIR] [--list]
    rtgp simplify MESH|FILE --target N|P% [--list]

Every error is one line naming the file, argument or value and what was expected, with exit
status 2 (130 on Ctrl+C); nothing is written unless the whole command succeeds.

Each command lives in its own module with ``add_arguments(parser)`` and ``cmd_NAME(args)``;
only the module of the command being run is imported, so ``rtgp --help`` and ``rtgp scenes``
start without numba, trimesh, scipy, VTK or Textual.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from rtgp_lab.commands.args import UsageError
from rtgp_lab.limits import LimitError
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.trace.store import TraceError

#: Every command and its line in ``rtgp --help``, in that order.
COMMANDS: dict[str, str] = {
    "render": "render a scene headless: color.png, depth.npy, trace.npz",
    "trace": "query a saved trace",
    "compare": "draw a scene with our pipeline and OpenGL, compare",
    "bench": "frame times of our pipeline and of llvmpipe",
    "lesson": "run a lesson script (lessons/NN_*.py)",
    "study": "run a speed-versus-accuracy study (see --list)",
    "tui": "the step-through debugger (also: rtgp with no arguments)",
    "snapshot": "a 3D picture (pyvista, off-screen) of a scene or trace",
    "collide": "a collision world step by step (screen or --out DIR)",
    "physics": "rigid bodies, springs and joints step by step (screen or --out DIR)",
    "simplify": "a mesh simplified collapse by collapse, forward and back (screen)",
    "scenes": "list the built-in scenes",
}

AddArguments = Callable[[argparse.ArgumentParser], None]
Command = Callable[[argparse.Namespace], int]


def _command(name: str) -> tuple[AddArguments, Command]:
    """``name``'s argument builder and its function; imports that command's module only."""
    if name == "render":
        from rtgp_lab.commands import render_cmd

        return render_cmd.add_arguments, render_cmd.cmd_render
    if name == "trace":
        from rtgp_lab.commands import trace_cmd

        return trace_cmd.add_arguments, trace_cmd.cmd_trace
    if name == "compare":
        from rtgp_lab.commands import compare_cmd

        return compare_cmd.add_arguments, compare_cmd.cmd_compare
    if name == "bench":
        from rtgp_lab.commands import bench_cmd

        return bench_cmd.add_arguments, bench_cmd.cmd_bench
    if name == "lesson":
        from rtgp_lab.commands import lesson_cmd

        return lesson_cmd.add_arguments, lesson_cmd.cmd_lesson
    if name == "study":
        from rtgp_lab.commands import study_cmd

        return study_cmd.add_arguments, study_cmd.cmd_study
    if name == "tui":
        from rtgp_lab.tui import command as tui_cmd

        return tui_cmd.add_arguments, tui_cmd.cmd_tui
    if name == "snapshot":
        from rtgp_lab.snapshot import command as snapshot_cmd

        return snapshot_cmd.add_arguments, snapshot_cmd.cmd_snapshot
    if name == "collide":
        from rtgp_lab.commands import collide_cmd

        return collide_cmd.add_arguments, collide_cmd.cmd_collide
    if name == "physics":
        from rtgp_lab.commands import physics_cmd

        return physics_cmd.add_arguments, physics_cmd.cmd_physics
    if name == "simplify":
        from rtgp_lab.commands import simplify_cmd

        return simplify_cmd.add_arguments, simplify_cmd.cmd_simplify
    if name == "scenes":
        from rtgp_lab.commands import scenes_cmd

        return scenes_cmd.add_arguments, scenes_cmd.cmd_scenes
    raise KeyError(name)


def _build_parser(command: str | None) -> argparse.ArgumentParser:
    """The parser, with the arguments of ``command`` only (the others are listed in the help
    but not imported)."""
    parser = argparse.ArgumentParser(
        prog="rtgp", description="rtgp_lab: watch the real-time graphics pipeline at work."
    )
    from rtgp_lab import __version__

    parser.add_argument("--version", action="version", version=f"rtgp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, text in COMMANDS.items():
        p = sub.add_parser(name, help=text)
        if name == command:
            add_arguments, run = _command(name)
            add_arguments(p)
            p.set_defaults(run=run)
    return parser


def _command_name(argv: Sequence[str]) -> str | None:
    """The command in ``argv``: its first word that is not an option (``rtgp`` has no
    options of its own besides --help and --version)."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in COMMANDS else None


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``rtgp`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _build_parser(_command_name(argv))
    args = parser.parse_args(argv)
    if args.command is None:
        from rtgp_lab.commands.args import interactive

        if not interactive():
            parser.print_help()
            return 0
        args = _build_parser("tui").parse_args(["tui"])  # bare `rtgp` opens the debugger
    try:
        return int(args.run(args))
    except KeyboardInterrupt:
        print(f"rtgp {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        message = _user_error(exc)
        if message is None:
            raise
        print(f"rtgp {args.command}: error: {message}", file=sys.stderr)
        return 2


def _user_error(exc: Exception) -> str | None:
    """The one-line message of an error that is the user's to fix, None for a bug."""
    expected: tuple[type[Exception], ...] = (UsageError, SceneError, TraceError, LimitError)
    # RenderError lives with the frame runner, which imports numba: a command that never
    # imported it cannot have raised it, and importing it here would slow every command.
    frame = sys.modules.get("rtgp_lab.pipeline.frame")
    if frame is not None:
        expected += (frame.RenderError,)
    if isinstance(exc, expected):
        return str(exc)
    if isinstance(exc, KeyError):
        return str(exc.args[0])
    if isinstance(exc, OSError):
        return f"{exc.filename or ''}: {exc.strerror or exc}"
    return None


if __name__ == "__main__":
    raise SystemExit(main())
