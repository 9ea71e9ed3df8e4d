"""``rtgp bench [--scene NAME ...] [--size WxH] [--json] [--repeats N]``: frame times.

Measures our pipeline at every trace level and llvmpipe on the same scenes in this process
(study/bench.py), and prints a table, or with ``--json`` one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from rtgp_lab.commands.args import UsageError, parse_size
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.reference.gl import GLUnavailable
from rtgp_lab.study.bench import BenchSettings, run_bench, scene_names
from rtgp_lab.trace.schema import LEVELS


def add_arguments(b: argparse.ArgumentParser) -> None:
    """The ``bench`` command's arguments."""
    b.add_argument(
        "--scene",
        action="extend",
        nargs="+",
        help="scenes to measure (default: icosphere layers near_plane default)",
    )
    b.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    b.add_argument("--repeats", default="5", help="timed warm runs per measurement (default 5)")
    b.add_argument("--json", action="store_true", help="print one JSON object")


def cmd_bench(args: argparse.Namespace) -> int:
    """Run ``rtgp bench``."""
    width, height = parse_size(args.size)
    try:
        repeats = int(args.repeats)
    except ValueError:
        raise UsageError(f"--repeats {args.repeats!r}: expected a whole number") from None
    if repeats < 1:
        raise UsageError(f"--repeats {args.repeats!r}: expected at least 1")
    settings = BenchSettings(scene_names(args.scene), width, height, repeats)
    try:
        with compile_notice():
            result = run_bench(settings)
    except GLUnavailable as exc:
        print(f"rtgp bench: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(format_bench(result))
    return 0


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:9.2f}"


def _rate(value: float | None) -> str:
    return f"{value:9.3g}" if value else f"{'-':>9}"


def format_bench(result: dict[str, Any]) -> str:
    """The benchmark as a readable table (times in ms, medians of warm runs)."""
    env = result["environment"]
    w, h = result["size"]
    threads = env["lp_num_threads"] or "unset (llvmpipe: one thread per core)"
    lines = [
        f"rtgp bench {w}x{h}, median of {result['repeats']} warm runs after one warm-up",
        f"OpenGL {env['gl_renderer']} ({env['gl_version']}); LP_NUM_THREADS {threads}; "
        f"{env['cpus']} CPUs ({env['cpus_available']} available); our pipeline is "
        "single-threaded",
        f"first call incl. JIT/cache load ({result['first_call']['scene']}): "
        f"{result['first_call']['seconds'] * 1000:.1f} ms; first OpenGL frame incl. context: "
        f"{result['first_call_gl']['seconds'] * 1000:.1f} ms",
        f"llvmpipe time: {result['llvmpipe_includes']}",
        "",
        f"{'scene':<12} {'what':<16} {'median ms':>9} {'min ms':>9} {'x llvmpipe':>10} "
        f"{'frag/s':>9} {'tri/s':>9}",
    ]
    for s in result["scenes"]:
        lines.append(
            f"{s['scene']:<12} {s['triangles']} triangles, {s['fragments']} fragments, "
            f"{s['fragments_written']} written, {s['pixels_covered']} pixels covered"
        )
        gl = s["llvmpipe"]
        rows = [(f"ours {lv}", s["ours"][lv]) for lv in LEVELS] + [("llvmpipe", gl)]
        for what, t in rows:
            ratio = f"{t['ratio_to_llvmpipe']:10.1f}" if "ratio_to_llvmpipe" in t else " " * 10
            lines.append(
                f"{'':<12} {what:<16} {_ms(t['median_s'])} {_ms(t['min_s'])} {ratio} "
                f"{_rate(t['fragments_per_s'])} {_rate(t['triangles_per_s'])}"
            )
        r = s["replay_pixel_history"]
        lines.append(
            f"{'':<12} {'replay':<16} {_ms(r['median_s'])} {_ms(r['min_s'])} "
            f"  pixel_history{tuple(r['pixel'])} on a counters trace: {r['events']} events"
        )
    return "\n".join(lines)
