"""``rtgp render SCENE --size WxH --out DIR [--trace LEVEL] [--roi ...] [--prims ...]
[--samples N] [--ssaa N --grid NAME] [--filter NAME]
[--deferred]``.

``--samples`` multisamples (pipeline/multisample.py); ``--ssaa`` supersamples and
``--filter`` post-filters the colour image (rtgp_lab/antialias/).

Renders headless and writes ``DIR/color.png``, ``DIR/depth.npy`` and, at a trace level other
than ``off``, ``DIR/trace.npz``: all of them or none (``rtgp_lab.files.write_files``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from rtgp_lab.commands.args import UsageError, out_folder, parse_ints, parse_samples, parse_size
from rtgp_lab.files import Writer, write_files
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.png import encode_png
from rtgp_lab.trace.schema import LEVELS


def add_arguments(r: argparse.ArgumentParser) -> None:
    """The ``render`` command's arguments."""
    r.add_argument("scene", help="a scene file (.toml) or a built-in name (see `rtgp scenes`)")
    r.add_argument("--size", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    r.add_argument("--out", default="out", help="output folder (default ./out)")
    r.add_argument("--trace", default="off", choices=LEVELS, help="trace level (default off)")
    r.add_argument("--roi", help="X0,Y0,X1,Y1 image pixels (y from the top, half-open)")
    r.add_argument("--prims", help="comma-separated primitive ids to trace")
    r.add_argument("--rules", default="gl", help="rasterization rules (default gl)")
    r.add_argument("--ssaa", help="supersample: draw N frames at the grid's positions, average")
    r.add_argument(
        "--grid",
        default="ordered",
        help="supersampling grid: ordered, rotated, jittered, sparse (default ordered)",
    )
    r.add_argument(
        "--filter",
        default="none",
        help="post-process filter of the colour image: none, fxaa, mlaa (default none)",
    )
    r.add_argument(
        "--centroid",
        action="store_true",
        help="multisampled: interpolate at the centroid of the surviving samples",
    )
    r.add_argument("--samples", default="1",
                   help="samples per pixel: 1, 2, 4, 8 or 16 (default 1)")  # fmt: skip

    r.add_argument("--deferred", action="store_true",
                   help="shade BRDF materials in a lighting pass over a G-buffer "
                   "(opaque scenes)")  # fmt: skip

    r.add_argument("--cull", default="none",
                   choices=("none", "flat", "hierarchical", "occlusion", "portals"),
                   help="view-frustum culling of whole meshes before the vertex stage "
                        "(default none; the image is the same)")  # fmt: skip


def _check_ssaa(args: argparse.Namespace, samples: int) -> int | None:
    """The --ssaa factor (None: off), checked with --grid against --samples and --trace."""
    from rtgp_lab.antialias.supersample import GRIDS, MAX_FACTOR

    if args.grid not in GRIDS:
        raise UsageError(f"--grid {args.grid!r}: expected one of {', '.join(GRIDS)}")
    if args.ssaa is None:
        return None
    if not args.ssaa.strip().isdigit() or not 1 <= int(args.ssaa) <= MAX_FACTOR:
        raise UsageError(f"--ssaa {args.ssaa!r}: expected a whole number of frames, 1 to "
                         f"{MAX_FACTOR}")  # fmt: skip
    if samples > 1 or args.trace != "off":
        raise UsageError("--ssaa draws untraced single-sampled frames: leave out --samples "
                         "and --trace")  # fmt: skip
    return int(args.ssaa)


def cmd_render(args: argparse.Namespace) -> int:
    """Run ``rtgp render``."""
    from rtgp_lab.antialias.filters import FILTERS
    from rtgp_lab.antialias.supersample import supersample
    from rtgp_lab.pipeline.frame import render, warm_up
    from rtgp_lab.pipeline.rules import RULES
    from rtgp_lab.scene.load import load_scene

    width, height = parse_size(args.size)
    roi = parse_ints(args.roi, 4, "--roi") if args.roi else None
    prims = parse_ints(args.prims, None, "--prims") if args.prims else None
    if args.rules not in RULES:
        raise UsageError(f"--rules {args.rules!r}: expected one of {', '.join(RULES)}")
    samples = parse_samples(args.samples)
    if args.filter not in FILTERS:
        raise UsageError(f"--filter {args.filter!r}: expected one of {', '.join(FILTERS)}")
    ssaa = _check_ssaa(args, samples)
    if args.centroid and samples == 1:
        raise UsageError("--centroid needs --samples 2 or more (one sample is always at the "
                         "centre)")  # fmt: skip
    out = out_folder(args.out)
    scene = load_scene(args.scene)
    with compile_notice():
        jit = warm_up()
    start = time.perf_counter()
    frame = render(
        scene,
        width,
        height,
        trace=args.trace,
        roi=roi,  # type: ignore[arg-type]
        prims=prims,
        rules=RULES[args.rules],
        samples=samples,
        centroid=args.centroid,
        deferred=args.deferred,
        cull=args.cull,
    )
    color = frame.color
    if ssaa is not None:
        color = supersample(scene, width, height, ssaa, args.grid, rules=RULES[args.rules]).color
    color = FILTERS[args.filter](color)
    elapsed = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, Writer] = {
        "color.png": lambda p: encode_png(color, p),
        "depth.npy": lambda p: np.save(p, frame.depth),
    }
    if frame.trace is not None:
        files["trace.npz"] = frame.trace.save
    paths = write_files(out, files)
    c = frame.counters
    print(
        f"{scene.name}: {width}x{height} in {elapsed * 1000:.1f} ms at trace level {args.trace} "
        f"({c['triangles']:.0f} triangles, {c['fragments']:.0f} fragments, "
        f"{c['fragments_written']:.0f} written; kernels compiled or loaded first in "
        f"{jit * 1000:.0f} ms)"
    )
    if args.deferred:
        print(f"deferred: {c.get('brdf_evaluations', 0):.0f} BRDF evaluations (pixels × light "
              f"samples); forward would take {c['brdf_evaluations_forward']:.0f} (fragments × "
              "light samples)")  # fmt: skip
    if args.cull != "none":
        print(f"culling ({args.cull}): {c['objects_culled']:.0f} of {c['objects']:.0f} meshes "
              f"culled, {c['triangles_not_submitted']:.0f} triangles not submitted, "
              f"{c['cull_plane_tests']:.0f} plane tests")  # fmt: skip
    if args.cull == "portals":
        print(f"portals: {c['objects_portal_culled']:.0f} meshes culled through "
              f"{c['cells_reached']:.0f} cells reached")  # fmt: skip
    print(f"wrote {', '.join(str(p) for p in paths)}")
    return 0
