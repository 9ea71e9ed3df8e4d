"""Drawing geometry into an image: line segments, dots and filled triangles, in numpy.

The framebuffer view shows the geometry stages (before any fragment exists) as wireframes:
vertices as dots at their window positions, triangles and rasterized pieces as outlines.
Window coordinates are y up with pixel centres at half-integers; images are flat, indexed
p = row·W + x with row = H − 1 − floor(y).

Shapes: segments (n, 4) float64 x0, y0, x1, y1 window; pixel lists (k,) int64 flat indices.
"""

from __future__ import annotations

import numpy as np


def _clip_segments(seg: np.ndarray, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """Liang–Barsky against the box [−1, w+1] × [−1, h+1]: clipped segments and a keep mask."""
    x0, y0, x1, y1 = seg.T
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = np.zeros(len(seg)), np.ones(len(seg))
    keep = np.isfinite(seg).all(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        for p, q in ((-dx, x0 + 1), (dx, w + 1 - x0), (-dy, y0 + 1), (dy, h + 1 - y0)):
            parallel = p == 0
            keep &= ~(parallel & (q < 0))
            r = q / p
            t0 = np.where(~parallel & (p < 0), np.maximum(t0, r), t0)
            t1 = np.where(~parallel & (p > 0), np.minimum(t1, r), t1)
    keep &= t0 <= t1
    out = np.stack([x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy], axis=1)
    return np.where(keep[:, None], out, 0.0), keep


def segment_pixels(seg: np.ndarray, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixels on each segment (a DDA with one sample per pixel step).

    Args:
        seg: (n, 4) window-space segments x0, y0, x1, y1.
        w, h: image size.

    Returns:
        (pixels, owner): flat pixel indices inside the image and the segment each belongs
        to, grouped by segment in order.
    """
    if len(seg) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    seg, keep = _clip_segments(np.asarray(seg, dtype=np.float64), w, h)
    length = np.where(keep, np.ceil(np.abs(seg[:, 2:] - seg[:, :2]).max(axis=1)) + 1, 0)
    length = length.astype(np.int64)
    owner = np.repeat(np.arange(len(seg)), length)
    start = np.cumsum(length) - length
    step = np.arange(len(owner)) - start[owner]
    t = step / np.maximum(length[owner] - 1, 1)
    s = seg[owner]
    x = np.floor(s[:, 0] + t * (s[:, 2] - s[:, 0])).astype(np.int64)
    y = np.floor(s[:, 1] + t * (s[:, 3] - s[:, 1])).astype(np.int64)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    return ((h - 1 - y) * w + x)[inside], owner[inside]


def triangle_edges(corners: np.ndarray) -> np.ndarray:
    """(n, 3, 2) window corners -> (3n, 4) segments, the three edges of each in turn."""
    a = corners
    b = np.roll(corners, -1, axis=1)
    return np.concatenate([a, b], axis=2).reshape(-1, 4)


def outlines(corners: np.ndarray, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """Outline pixels of triangles grouped per triangle: (pixels, offsets (n + 1,))."""
    pix, owner = segment_pixels(triangle_edges(corners), w, h)
    tri = owner // 3
    offsets = np.searchsorted(tri, np.arange(len(corners) + 1), side="left")
    return pix, offsets.astype(np.int64)


def point_pixels(xy: np.ndarray, w: int, h: int) -> np.ndarray:
    """(n, 2) window points -> (n,) flat pixel index, −1 outside the image or not finite."""
    with np.errstate(invalid="ignore"):
        x = np.floor(xy[:, 0])
        y = np.floor(xy[:, 1])
    ok = np.isfinite(x) & np.isfinite(y) & (x >= 0) & (x < w) & (y >= 0) & (y < h)
    xi = np.where(ok, x, 0).astype(np.int64)
    yi = np.where(ok, y, 0).astype(np.int64)
    return np.where(ok, (h - 1 - yi) * w + xi, -1)


def fill_triangles(corners: np.ndarray, w: int, h: int) -> np.ndarray:
    """Flat boolean mask of the pixel centres inside any of the (n, 3, 2) window triangles.

    Either winding counts (the overlays show culled triangles, which face away).
    """
    mask = np.zeros(w * h, dtype=bool)
    for tri in corners:
        if not np.isfinite(tri).all():
            continue
        lo = np.maximum(np.floor(tri.min(axis=0)).astype(np.int64), 0)
        hi = np.minimum(np.ceil(tri.max(axis=0)).astype(np.int64), [w - 1, h - 1])
        if (hi < lo).any():
            continue
        xs = np.arange(lo[0], hi[0] + 1) + 0.5
        ys = np.arange(lo[1], hi[1] + 1) + 0.5
        px, py = np.meshgrid(xs, ys)
        e = []
        for k in range(3):
            (ax, ay), (bx, by) = tri[k], tri[(k + 1) % 3]
            e.append((bx - ax) * (py - ay) - (by - ay) * (px - ax))
        inside = ((e[0] >= 0) & (e[1] >= 0) & (e[2] >= 0)) | (
            (e[0] <= 0) & (e[1] <= 0) & (e[2] <= 0)
        )
        yy, xx = np.nonzero(inside)
        mask[(h - 1 - (yy + lo[1])) * w + (xx + lo[0])] = True
    return mask
