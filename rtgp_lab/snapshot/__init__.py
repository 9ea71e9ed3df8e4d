"""3D snapshots: pyvista off-screen pictures of a frame's scene, frustum and clip volume.

    from rtgp_lab.snapshot import snapshot, save_png
    image = snapshot(trace, view="world", prim=12)     # (H, W, 3) uint8
    save_png(image, "world.png")

Views: ``world`` (meshes, camera frustum, the selection) and ``ndc`` (the canonical view
volume with a triangle before and after clipping). pyvista is imported only when a picture
is made.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from rtgp_lab.png import write_png

if TYPE_CHECKING:
    from rtgp_lab.trace.trace import Trace

SNAPSHOT_VIEWS: tuple[str, ...] = ("world", "ndc")


def snapshot(
    trace: Trace,
    view: str = "world",
    prim: int | None = None,
    vertex: int | None = None,
    size: tuple[int, int] = (800, 600),
) -> np.ndarray:
    """A picture of ``trace``'s frame (level ``primitives`` or more).

    Args:
        trace: the frame.
        view: ``world`` or ``ndc``.
        prim: the triangle to highlight (default: the first clipped one, else 0).
        vertex: a vertex to mark (world view).
        size: (width, height) in pixels.
    """
    from rtgp_lab.snapshot.pictures import ndc_picture, world_picture

    if view == "world":
        return world_picture(trace, prim, vertex, size)
    if view == "ndc":
        return ndc_picture(trace, prim, size)
    raise ValueError(f"snapshot view {view!r}: expected one of {', '.join(SNAPSHOT_VIEWS)}")


def save_png(image: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write an (H, W, 3) uint8 image as PNG, atomically (``rtgp_lab.files``)."""
    write_png(image, path)


__all__ = ["SNAPSHOT_VIEWS", "save_png", "snapshot"]
