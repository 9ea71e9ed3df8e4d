"""``rtgp snapshot SCENE|TRACE --out FILE.png [--view world|ndc]``: a 3D picture, headless.

The scene is rendered at ``--frame-size`` (trace level primitives); a saved trace is used
as it is (replayed at level primitives if it holds less). ``--prim`` / ``--vertex`` choose
the highlighted triangle / vertex (default: none in world space, the first clipped triangle
in NDC). The PNG is written to a temporary name first and renamed when complete.
"""

from __future__ import annotations

import argparse
import zipfile
from pathlib import Path

from rtgp_lab.commands.args import UsageError, parse_size
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.limits import check_picture_memory
from rtgp_lab.snapshot import SNAPSHOT_VIEWS


def add_arguments(s: argparse.ArgumentParser) -> None:
    """The ``snapshot`` command's arguments."""
    s.add_argument("scene", help="a scene file (.toml), a built-in name or a trace (.npz)")
    s.add_argument("--out", required=True, help="the PNG file to write")
    s.add_argument(
        "--view",
        default="world",
        choices=SNAPSHOT_VIEWS,
        help="world: meshes and frustum; ndc: view volume and clipping",
    )
    s.add_argument("--size", default="800x600", help="picture size WIDTHxHEIGHT (default 800x600)")
    s.add_argument(
        "--frame-size", default="640x480", help="size the scene is rendered at (default 640x480)"
    )
    s.add_argument("--prim", type=int, help="triangle to highlight")
    s.add_argument("--vertex", type=int, help="vertex to mark (world view)")


def _is_trace(text: str) -> bool:
    """A saved trace (an ``.npz`` or another existing zip file), not a scene."""
    path = Path(text)
    return path.suffix == ".npz" or (path.is_file() and zipfile.is_zipfile(path))


def cmd_snapshot(args: argparse.Namespace) -> int:
    """Run ``rtgp snapshot``."""
    from rtgp_lab.pipeline.frame import MAX_SIZE, load_trace
    from rtgp_lab.snapshot import save_png, snapshot
    from rtgp_lab.trace.schema import level_index

    size = parse_size(args.size, maximum=MAX_SIZE)
    check_picture_memory(*size)
    frame_size = parse_size(args.frame_size, "--frame-size")
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise UsageError(f"--out {out}: expected a .png file name")
    if not (out.parent if str(out.parent) else Path(".")).is_dir():
        raise UsageError(f"--out {out}: the folder {out.parent} does not exist")
    if _is_trace(args.scene):
        trace = load_trace(args.scene)
        if level_index(trace.level) < level_index("primitives") or trace.meta.get("prims"):
            with compile_notice():
                trace = trace.replay(level="primitives")
    else:
        from rtgp_lab.pipeline.frame import render
        from rtgp_lab.scene.load import load_scene

        scene = load_scene(args.scene)
        with compile_notice():
            trace = render(scene, *frame_size, trace="primitives").trace
    n_prims = len(trace.table("primitives")["prim_id"])
    n_vertices = len(trace.table("vertices")["vertex_id"])
    if args.prim is not None and not 0 <= args.prim < n_prims:
        raise UsageError(f"--prim {args.prim}: the frame has triangles 0..{n_prims - 1}")
    if args.vertex is not None and not 0 <= args.vertex < n_vertices:
        raise UsageError(f"--vertex {args.vertex}: the frame has vertices 0..{n_vertices - 1}")
    image = snapshot(trace, args.view, prim=args.prim, vertex=args.vertex, size=size)
    save_png(image, out)
    print(f"wrote {out} ({args.view} view, {size[0]}x{size[1]})")
    return 0
