"""The ``rtgp`` command.

    rtgp render SCENE --size WxH --out DIR [--trace LEVEL] [--roi X0,Y0,X1,Y1] [--prims N,...]
    rtgp trace TRACE (--summary | --pixel X,Y | --prim N | --vertex N) [--json]
    rtgp compare SCENE [--size WxH] [--out DIR] [--rules NAME]
    rtgp bench [SCENE ...] [--size WxH] [--repeats N] [--levels L,...] [--json]
    rtgp lesson NN [lesson arguments]
    rtgp study NAME [--out DIR | --no-figures] [--list]
    rtgp scenes
    rtgp [tui [SCENE|TRACE] [--size WxH] [--stage KEY]]
    rtgp snapshot SCENE|TRACE --out FILE.png [--view world|ndc] [--prim N] [--vertex N]
    rtgp collide [WORLD|TRACE] [--steps N] [--dt S] [--broad M] [--out DIR] [--list]

Every error is one line naming the file, argument or value and what was expected, with exit
status 2; nothing is written unless the whole command succeeds.
"""

from __future__ import annotations

import argparse
import json
import os
import runpy
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.trace.schema import LEVELS


class UsageError(ValueError):
    """A command-line value that is not what the command expects."""


def parse_size(text: str) -> tuple[int, int]:
    """``640x480`` -> (640, 480)."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise UsageError(f"--size {text!r}: expected WIDTHxHEIGHT, for example 640x480")
    w, h = (int(p) for p in parts)
    if w < 1 or h < 1:
        raise UsageError(f"--size {text!r}: width and height must be at least 1")
    return w, h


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


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rtgp", description="rtgp_lab: watch the real-time graphics pipeline at work."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    r = sub.add_parser("render", help="render a scene headless: color.png, depth.npy, trace.npz")
    r.add_argument("scene", help="a scene file (.toml) or a built-in name (see `rtgp scenes`)")
    r.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    r.add_argument("--out", default="out", help="output folder (default ./out)")
    r.add_argument("--trace", default="off", choices=LEVELS, help="trace level (default off)")
    r.add_argument("--roi", help="X0,Y0,X1,Y1 image pixels (y from the top, half-open)")
    r.add_argument("--prims", help="comma-separated primitive ids to trace")
    r.add_argument("--rules", default="gl", help="rasterization rules (default gl)")

    t = sub.add_parser("trace", help="query a saved trace")
    t.add_argument("trace", help="a trace.npz written by `rtgp render --trace ...`")
    g = t.add_mutually_exclusive_group(required=True)
    g.add_argument("--summary", action="store_true", help="sizes, level and counters")
    g.add_argument("--pixel", help="X,Y image pixel (y from the top): its history")
    g.add_argument("--prim", type=int, help="a triangle's journey")
    g.add_argument("--vertex", type=int, help="a vertex's journey through the spaces")
    t.add_argument("--json", action="store_true", help="print JSON")

    c = sub.add_parser("compare", help="draw a scene with our pipeline and OpenGL, compare")
    c.add_argument("scene", help="a built-in scene, `lattice` (for the rules) or a .toml file")
    c.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    c.add_argument("--out", help="folder for ours.png, opengl.png and diff.png")
    c.add_argument("--rules", default="gl", help="our rasterization rules (default gl)")

    b = sub.add_parser("bench", help="frame times of our pipeline and of llvmpipe")
    b.add_argument(
        "scenes",
        nargs="*",
        metavar="SCENE",
        help="scenes to measure (default: icosphere layers near_plane default textured "
        "small_triangles)",
    )
    b.add_argument(
        "--scene",
        "--scenes",
        dest="scene",
        action="extend",
        nargs="+",
        metavar="SCENE",
        help="more scenes to measure, after the positional ones",
    )
    b.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    b.add_argument("--repeats", default="5", help="timed warm runs per measurement (default 5)")
    b.add_argument(
        "--levels",
        default=",".join(LEVELS),
        help=f"our trace levels to time, comma-separated (default {','.join(LEVELS)})",
    )
    b.add_argument("--json", action="store_true", help="print one JSON object")

    lesson = sub.add_parser("lesson", help="run a lesson script (lessons/NN_*.py)")
    lesson.add_argument("number", help="lesson number, e.g. 07")
    lesson.add_argument("args", nargs=argparse.REMAINDER, help="arguments for the lesson")

    from rtgp_lab.commands.study_cmd import add_parser as add_study_parser

    add_study_parser(sub)

    from rtgp_lab.snapshot.command import add_parser as add_snapshot_parser
    from rtgp_lab.tui.command import add_parser as add_tui_parser

    add_tui_parser(sub)
    add_snapshot_parser(sub)

    from rtgp_lab.commands.collide_cmd import add_parser as add_collide_parser

    add_collide_parser(sub)

    sub.add_parser("scenes", help="list the built-in scenes")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        from rtgp_lab.tui.command import interactive

        if not interactive():
            parser.print_help()
            return 0
        args = parser.parse_args(["tui"])  # bare `rtgp` opens the debugger on `default`
    from rtgp_lab.pipeline.frame import RenderError
    from rtgp_lab.scene import SceneError
    from rtgp_lab.trace.store import TraceError

    try:
        if args.command == "render":
            return cmd_render(args)
        if args.command == "trace":
            return cmd_trace(args)
        if args.command == "compare":
            from rtgp_lab.commands.compare_cmd import cmd_compare

            return cmd_compare(args)
        if args.command == "bench":
            from rtgp_lab.commands.bench_cmd import cmd_bench

            return cmd_bench(args)
        if args.command == "lesson":
            return cmd_lesson(args)
        if args.command == "study":
            from rtgp_lab.commands.study_cmd import cmd_study

            return cmd_study(args)
        if args.command == "tui":
            from rtgp_lab.tui.command import cmd_tui

            return cmd_tui(args)
        if args.command == "snapshot":
            from rtgp_lab.snapshot.command import cmd_snapshot

            return cmd_snapshot(args)
        if args.command == "collide":
            from rtgp_lab.commands.collide_cmd import cmd_collide

            return cmd_collide(args)
        if args.command == "scenes":
            from rtgp_lab.scene import builtin_names

            print("\n".join(builtin_names()))
            return 0
    except (UsageError, SceneError, TraceError, RenderError) as exc:
        print(f"rtgp {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyError as exc:
        print(f"rtgp {args.command}: error: {exc.args[0]}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(
            f"rtgp {args.command}: error: {exc.filename or ''}: {exc.strerror or exc}",
            file=sys.stderr,
        )
        return 2
    parser.error(f"unknown command {args.command!r}")
    return 2


def cmd_render(args: argparse.Namespace) -> int:
    import rtgp_lab
    from rtgp_lab.pipeline.rules import RULES

    width, height = parse_size(args.size)
    roi = parse_ints(args.roi, 4, "--roi") if args.roi else None
    prims = parse_ints(args.prims, None, "--prims") if args.prims else None
    if args.rules not in RULES:
        raise UsageError(f"--rules {args.rules!r}: expected one of {', '.join(RULES)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    scene = rtgp_lab.load_scene(args.scene)
    from rtgp_lab.pipeline.frame import warm_up

    jit = warm_up()
    start = time.perf_counter()
    frame = rtgp_lab.render(
        scene,
        width,
        height,
        trace=args.trace,
        roi=roi,  # type: ignore[arg-type]
        prims=prims,
        rules=RULES[args.rules],
    )
    elapsed = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "color.png": lambda p: _save_png(frame.color, p),
        "depth.npy": lambda p: np.save(p, frame.depth),
    }
    if frame.trace is not None:
        files["trace.npz"] = frame.trace.save
    _write_all(out, files)
    c = frame.counters
    print(
        f"{scene.name}: {width}x{height} in {elapsed * 1000:.1f} ms at trace level {args.trace} "
        f"({c['triangles']:.0f} triangles, {c['fragments']:.0f} fragments, "
        f"{c['fragments_written']:.0f} written; kernels compiled or loaded first in "
        f"{jit * 1000:.0f} ms)"
    )
    print(f"wrote {', '.join(str(out / name) for name in files)}")
    return 0


def _save_png(color: np.ndarray, path: str) -> None:
    from PIL import Image

    Image.fromarray(color, mode="RGBA").save(path, format="PNG")


def _write_all(out: Path, files: dict[str, Any]) -> None:
    """Write every file under a temporary name first; rename only when all succeeded."""
    temps: list[tuple[Path, Path]] = []
    try:
        for name, write in files.items():
            fd, tmp_name = tempfile.mkstemp(prefix=".tmp-", suffix=f"-{name}", dir=out)
            os.close(fd)
            temps.append((Path(tmp_name), out / name))
            write(tmp_name)
        for tmp, final in temps:
            os.replace(tmp, final)
    finally:
        for tmp, _ in temps:
            tmp.unlink(missing_ok=True)


def cmd_trace(args: argparse.Namespace) -> int:
    from rtgp_lab.trace import Trace

    trace = Trace.load(args.trace)
    result: Any
    if args.summary:
        result = trace.summary()
    elif args.pixel:
        x, y = parse_ints(args.pixel, 2, "--pixel")
        result = [e.__dict__ for e in trace.pixel_history(x, y)]
    elif args.prim is not None:
        result = trace.triangle_journey(args.prim)
    else:
        result = trace.vertex_journey(args.vertex)
    if args.json:
        print(json.dumps(result, indent=1, default=_json_default))
    else:
        print(_format(result, args))
    return 0


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def _format(result: Any, args: argparse.Namespace) -> str:
    """Readable text for the terminal."""
    if args.pixel:
        if not result:
            return f"pixel {args.pixel}: no fragments (the clear value stands)"
        head = (
            f"{'piece':>6} {'prim':>6} {'draw':>4} {'depth':>10} {'before':>10} "
            f"{'test':>5} {'src rgba':>18} {'before rgba':>18} {'after rgba':>18}"
        )
        lines = [
            f"history of pixel {args.pixel} (x from the left, y from the top), in draw order",
            head,
        ]
        for e in result:
            lines.append(
                f"{e['piece_id']:>6} {e['prim_id']:>6} {e['draw_id']:>4} {e['depth']:>10.7f} "
                f"{e['depth_before']:>10.7f} {'pass' if e['depth_pass'] else 'fail':>5} "
                f"{_rgba(e['src']):>18} {_rgba(e['color_before']):>18} "
                f"{_rgba(e['color_after']):>18}"
            )
        return "\n".join(lines)
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines.append(f"{key}:")
            lines.extend(f"  {k:<24} {_num(v)}" for k, v in value.items())
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            lines.append(f"{key}:")
            lines.extend(
                f"  {', '.join(f'{k}={_num(v)}' for k, v in row.items())}" for row in value
            )
        else:
            lines.append(f"{key:<26} {_num(value)}")
    return "\n".join(lines)


def _num(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return str(v)


def _rgba(c: Sequence[int]) -> str:
    return ",".join(f"{v:3d}" for v in c)


def lessons_dir() -> Path:
    """The lessons folder of a source checkout (beside the package)."""
    return Path(__file__).resolve().parent.parent / "lessons"


def cmd_lesson(args: argparse.Namespace) -> int:
    folder = lessons_dir()
    number = args.number.zfill(2)
    matches = sorted(folder.glob(f"{number}_*.py")) if folder.is_dir() else []
    if not matches:
        have = sorted(p.stem for p in folder.glob("[0-9][0-9]_*.py")) if folder.is_dir() else []
        raise UsageError(
            f"lesson {args.number!r}: no lessons/{number}_*.py; lessons are "
            f"{', '.join(have) or 'not installed (run from a source checkout)'}"
        )
    namespace = runpy.run_path(str(matches[0]), run_name="rtgp_lesson")
    return int(namespace["main"](args.args))


if __name__ == "__main__":
    # Run the imported module's main, so that `python -m rtgp_lab.cli` raises and catches
    # the same UsageError class as the command modules (which import rtgp_lab.cli).
    from rtgp_lab.cli import main as _main

    raise SystemExit(_main())
