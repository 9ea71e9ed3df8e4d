"""``rtgp compare SCENE [--size WxH] [--out DIR] [--rules NAME] [--samples N]``: our frame
against OpenGL.

Prints the differences (reference/compare.py) with the GL renderer string, writes ours.png,
opengl.png and diff.png when ``--out`` is given, and exits 0 when the frame is within the
tolerances of docs/conformance.md, 1 when it is not, 2 on bad arguments or without OpenGL.
"""

from __future__ import annotations

import argparse
import sys

from rtgp_lab.commands.args import UsageError, out_folder, parse_samples, parse_size
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.pipeline.rules import RULES
from rtgp_lab.reference.compare import (
    DIFF_COLORS,
    DIM,
    Comparison,
    Mismatch,
    Where,
    compare,
    write_images,
)
from rtgp_lab.reference.gl import GL_SAMPLE_COUNTS, GLUnavailable
from rtgp_lab.reference.scenes import resolve_scene


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The ``compare`` command's arguments."""
    c.add_argument("scene", help="a built-in scene, `lattice` (for the rules) or a .toml file")
    c.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    c.add_argument("--out", help="folder for ours.png, opengl.png and diff.png")
    c.add_argument("--rules", default="gl", help="our rasterization rules (default gl)")
    c.add_argument(
        "--centroid",
        action="store_true",
        help="multisampled: interpolate at the centroid of the surviving samples",
    )
    c.add_argument("--samples", default="1",
                   help="samples per pixel: 1 or 4, llvmpipe's counts (default 1)")  # fmt: skip


def cmd_compare(args: argparse.Namespace) -> int:
    """Run ``rtgp compare``; the exit status says whether the frame is within tolerance."""
    width, height = parse_size(args.size)
    if args.rules not in RULES:
        raise UsageError(f"--rules {args.rules!r}: expected one of {', '.join(RULES)}")
    samples = parse_samples(args.samples)
    if samples not in GL_SAMPLE_COUNTS:
        raise UsageError(
            f"--samples {samples}: OpenGL here (llvmpipe) draws "
            f"{' or '.join(map(str, GL_SAMPLE_COUNTS))} samples per pixel; "
            f"`rtgp render --samples {samples}` draws ours alone"
        )
    if args.centroid and samples == 1:
        raise UsageError("--centroid needs --samples 4 (one sample is always at the centre)")
    out = out_folder(args.out) if args.out else None  # checked before anything is drawn
    scene = resolve_scene(args.scene, width, height)
    try:
        with compile_notice():
            cmp = compare(scene, width, height, RULES[args.rules], samples=samples,
                          centroid=args.centroid)  # fmt: skip
    except GLUnavailable as exc:
        print(f"rtgp compare: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # what OpenGL cannot draw: too many lights or primitives
        raise UsageError(f"{args.scene}: {exc}") from None
    print(format_comparison(cmp))
    if out is not None:
        paths = write_images(cmp, out)
        print(f"wrote {', '.join(str(p) for p in paths)}")
    return 0 if cmp.within_tolerance else 1


def _at(w: Where) -> str:
    return f"at ({w.x}, {w.y})" if w.value > 0 else "anywhere"


def _pixels(examples: tuple[Mismatch, ...], total: int) -> list[str]:
    if not examples:
        return []
    cells = [f"({m.x},{m.y}) {m.prim_ours}/{m.prim_gl}" for m in examples]
    lines = ["    " + "  ".join(cells[i : i + 5]) for i in range(0, len(cells), 5)]
    more = f" (first {len(examples)} of {total})" if total > len(examples) else ""
    return [f"    x,y from the top, prim ours/OpenGL{more}:", *lines]


def _samples_line(cmp: Comparison) -> list[str]:
    if cmp.samples == 1:
        return []
    return [
        f"              coverage and prim ids at each of the {cmp.samples} samples (a pixel "
        "counts when one differs), colour after the resolve; depth and barycentrics are "
        "compared single-sampled only"
    ]


def _textured_line(cmp: Comparison) -> list[str]:
    if not cmp.textured_pixels:
        return []
    t = cmp.tolerances
    share = cmp.textured_over / cmp.textured_pixels
    return [
        f"textured      {cmp.textured_over} of {cmp.textured_pixels} textured pixels beyond "
        f"{t.texture_color} LSB ({share:.2%}; at most {1 - t.texture_quantile:.0%} may be)"
    ]


def format_comparison(cmp: Comparison) -> str:
    """The comparison as readable text (locations x from the left, y from the top)."""
    t = cmp.tolerances
    r, g, b, a = cmp.color_max
    lines = [
        f"compare {cmp.scene} {cmp.width}x{cmp.height}, rules {cmp.rules}, "
        f"{cmp.samples} sample{'s' if cmp.samples > 1 else ''} per pixel, "
        f"against OpenGL {cmp.renderer}",
        *_samples_line(cmp),
        f"coverage      {cmp.coverage_mismatches} mismatches (ours {cmp.covered_ours} px, "
        f"OpenGL {cmp.covered_gl} px; only ours {cmp.only_ours}, only OpenGL {cmp.only_gl})",
        *_pixels(cmp.coverage_examples, cmp.coverage_mismatches),
        f"prim ids      {cmp.prim_mismatches} mismatches among {cmp.both_cover} pixels both cover",
        *_pixels(cmp.prim_examples, cmp.prim_mismatches),
        f"stencil       {cmp.stencil_mismatches} pixels with a different stencil value",
        *_pixels(cmp.stencil_examples, cmp.stencil_mismatches),
        f"colour        max |diff| r {r.value:.0f} {_at(r)}, g {g.value:.0f} {_at(g)}, "
        f"b {b.value:.0f} {_at(b)}, a {a.value:.0f} {_at(a)}",
        f"              {cmp.color_pixels} pixels differ, {cmp.color_over} untextured ones "
        f"by more than {t.color} LSB",
        *_textured_line(cmp),
        f"depth         max {cmp.depth_max.value:.3g} {_at(cmp.depth_max)} "
        f"({cmp.depth_steps} D24 steps), 99.9th pct {cmp.depth_p999:.3g}; "
        f"{cmp.depth_pixels} pixels differ (tolerance {t.depth:g})",
        f"depth clipped max {cmp.depth_clipped_max.value:.3g} {_at(cmp.depth_clipped_max)} "
        f"({cmp.depth_clipped_steps} D24 steps), 99.9th pct {cmp.depth_clipped_p999:.3g} "
        f"(tolerance {t.clipped:g} at the 99.9th pct)",
        f"bary persp    max {cmp.bary_persp_max.value:.3g} {_at(cmp.bary_persp_max)}, "
        f"99.9th pct {cmp.bary_persp_p999:.3g} (tolerance {t.bary_persp:g} "
        f"+ GL's float32 error on thin triangles, x{t.conditioning:g})",
        f"bary screen   max {cmp.bary_screen_max.value:.3g} {_at(cmp.bary_screen_max)}, "
        f"99.9th pct {cmp.bary_screen_p999:.3g} (tolerance {t.bary_screen:g} + the same)",
        f"bary clipped  max {cmp.bary_clipped_max.value:.3g} {_at(cmp.bary_clipped_max)}, "
        f"99.9th pct {cmp.bary_clipped_p999:.3g} (tolerance {t.clipped:g}, perspective)",
        f"              (depth and barycentrics over the {cmp.compared} pixels both cover "
        f"with the same primitive: {cmp.compared - cmp.clipped} of unclipped, "
        f"{cmp.clipped} of clipped triangles)",
    ]
    if cmp.within_tolerance:
        lines.append("result        within tolerance")
    else:
        lines.append("result        BEYOND tolerance:")
        lines.extend(f"              {f}" for f in cmp.failures)
    legend = ", ".join(f"{name} {colour}" for name, (colour, _) in DIFF_COLORS.items())
    lines.append(
        f"diff.png      {legend}; colour differences in grey (log scale: 1 LSB dim, 255 white); "
        f"elsewhere ours x{DIM}"
    )
    return "\n".join(lines)
