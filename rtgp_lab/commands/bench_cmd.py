"""``rtgp bench [SCENE ...] [--size WxH] [--repeats N] [--levels L,...] [--json]``.

Measures our pipeline at each trace level and llvmpipe on the same scenes in this process
(study/bench.py): llvmpipe both as an OpenGL program times a frame (the fair figure, which
the ratios divide by) and end to end through the reference ``render_gl``. Prints a table,
or with ``--json`` one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from typing import Any

from rtgp_lab.commands.args import UsageError, parse_size
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.reference.gl import GLUnavailable
from rtgp_lab.study.bench import BenchSettings, run_bench, scene_names
from rtgp_lab.trace.schema import LEVELS


def add_arguments(b: argparse.ArgumentParser) -> None:
    """The ``bench`` command's arguments."""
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


def parse_levels(text: str) -> tuple[str, ...]:
    """``off,counters`` -> ("off", "counters"), each a trace level, none repeated."""
    levels = tuple(p.strip() for p in text.split(","))
    bad = [lv for lv in levels if lv not in LEVELS]
    if bad or not text.strip():
        raise UsageError(
            f"--levels {text!r}: expected comma-separated trace levels from {', '.join(LEVELS)}"
        )
    return tuple(dict.fromkeys(levels))


def cmd_bench(args: argparse.Namespace) -> int:
    """Run ``rtgp bench``."""
    width, height = parse_size(args.size)
    try:
        repeats = int(args.repeats)
    except ValueError:
        raise UsageError(f"--repeats {args.repeats!r}: expected a whole number") from None
    if repeats < 1:
        raise UsageError(f"--repeats {args.repeats!r}: expected at least 1")
    levels = parse_levels(args.levels)
    names = [*(args.scenes or []), *(args.scene or [])]
    settings = BenchSettings(scene_names(names), width, height, repeats, levels)
    try:
        with compile_notice():
            result = run_bench(settings)
    except (GLUnavailable, ValueError) as exc:  # ValueError: a size llvmpipe cannot draw
        print(f"rtgp bench: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(format_bench(result))
    return 0


def _ms(seconds: float, width: int = 9) -> str:
    return f"{seconds * 1000:{width}.2f}"


def _rate(value: float | None, width: int = 8) -> str:
    return f"{value:{width}.3g}" if value else f"{'-':>{width}}"


def _wrap(label: str, text: str) -> list[str]:
    return textwrap.wrap(
        text, width=100, initial_indent=label, subsequent_indent="    ", break_on_hyphens=False
    )


def format_bench(result: dict[str, Any]) -> str:
    """The benchmark as readable tables (times in ms, medians of warm runs)."""
    env = result["environment"]
    w, h = result["size"]
    levels: list[str] = result["levels"]
    warm = result["warmups"]
    threads = env["lp_num_threads"] or "unset (llvmpipe: one thread per core)"
    lines = [
        f"rtgp bench {w}x{h}: medians of {result['repeats']} timed runs, after "
        f"{warm['ours']} warm-up run for ours, {warm['llvmpipe_fair']} for llvmpipe fair and "
        f"{warm['llvmpipe_end_to_end']} for llvmpipe end to end; timed in rounds, every "
        "measurement once per round",
        f"OpenGL {env['gl_renderer']} ({env['gl_version']}); LP_NUM_THREADS {threads}; "
        f"{env['cpus']} CPUs ({env['cpus_available']} available)",
        f"first call incl. JIT/cache load ({result['first_call']['scene']}): "
        f"{result['first_call']['seconds'] * 1000:.1f} ms; first OpenGL frame incl. context: "
        f"{result['first_call_gl']['seconds'] * 1000:.1f} ms",
        "",
    ]
    # Table 1: frame times and ratios.
    base = levels[0]
    ours_head = "".join(f"{lv:>11}" for lv in levels)
    lines.append(
        f"{'':<16} {'':>9} {'':>9} {'ours ms':^{11 * len(levels)}}"
        f" {'llvmpipe ms':^22} {'ours ' + base + ' / llvmpipe':^20}"
    )
    lines.append(
        f"{'scene':<16} {'triangles':>9} {'fragments':>9}{ours_head}"
        f" {'fair':>10} {'end-to-end':>11} {'fair':>9} {'end-to-end':>11}"
    )
    for s in result["scenes"]:
        gl = s["llvmpipe"]
        ours = "".join(_ms(s["ours"][lv]["median_s"], 11) for lv in levels)
        lines.append(
            f"{s['scene']:<16} {s['triangles']:>9} {s['fragments']:>9}{ours}"
            f" {_ms(gl['fair']['median_s'], 10)} {_ms(gl['end_to_end']['median_s'], 11)}"
            f" {s['ours'][base]['ratio_to_llvmpipe']:>9.1f}"
            f" {s['ours'][base]['ratio_to_llvmpipe_end_to_end']:>11.1f}"
        )
    # Table 2: minima, rates, set-up and replay.
    lines += [
        "",
        f"{'':<16} {'ours ' + base:^26} {'llvmpipe fair':^35} {'replay':^10}",
        f"{'scene':<16} {'min ms':>8} {'Mfrag/s':>8} {'Mtri/s':>8} {'min ms':>8} {'Mfrag/s':>8}"
        f" {'Mtri/s':>8} {'setup ms':>9} {'median ms':>10}  pixel_history on a counters trace",
    ]
    for s in result["scenes"]:
        o, f, r = s["ours"][base], s["llvmpipe"]["fair"], s["replay_pixel_history"]
        lines.append(
            f"{s['scene']:<16} {_ms(o['min_s'], 8)} {_rate(o['mfragments_per_s'])}"
            f" {_rate(o['mtriangles_per_s'])} {_ms(f['min_s'], 8)}"
            f" {_rate(f['mfragments_per_s'])} {_rate(f['mtriangles_per_s'])}"
            f" {_ms(f['setup_s'], 9)} {_ms(r['median_s'], 10)}  "
            f"pixel {tuple(r['pixel'])}: {r['events']} events"
        )
    inc = result["includes"]
    lines += ["", "what each figure contains:"]
    lines += _wrap("  ours: ", inc["ours"])
    lines += _wrap("  llvmpipe fair: ", inc["llvmpipe_fair"])
    lines += _wrap("  llvmpipe end-to-end: ", inc["llvmpipe_end_to_end"])
    return "\n".join(lines)
