"""Triangle setup: snapping, facing and culling, integer edge functions, bounding boxes.

docs/conformance.md R5–R7. Window coordinates are snapped to ``subpixel_bits`` (8) fractional bits,
relative to the pixel-centre lattice: X = round_half_even(2^8·(x_w − ½)), likewise Y, so that
pixel (i, j) tests the lattice point (2^8·i, 2^8·j). Twice the signed area

    a2 = (X1 − X0)(Y2 − Y0) − (X2 − X0)(Y1 − Y0)        (> 0: counter-clockwise = front)

decides facing; a2 = 0 draws nothing. Kept clockwise triangles are reordered to
counter-clockwise (corners 1 and 2 swapped) so the edge functions are positive inside:

    e_ab(P) = (X_b − X_a)(P_y − Y_a) − (Y_b − Y_a)(P_x − X_a) = A·P_x + B·P_y + C

Edge k is the edge opposite corner k (e0 = v1→v2, e1 = v2→v0, e2 = v0→v1). A sample is
covered when e_k + bias_k ≥ 0 for all k, with bias 0 on edges that own their samples (GL:
left edges, ΔY < 0, and bottom edges, ΔY = 0 and ΔX > 0) and −1 elsewhere (the tie rule).

Shapes (P pieces): X, Y, A, B, C, bias (P, 3) int64; bbox (P, 4) int64 inclusive pixel range
x0, y0, x1, y1 (empty when x1 < x0); window (P, 3, 3) float32 corners in setup order.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange

from rtgp_lab.pipeline.clip import Pieces, corner_value
from rtgp_lab.pipeline.rules import Rules
from rtgp_lab.pipeline.threads import for_size

#: Cull modes as per-piece codes.
CULL_CODES: dict[str, int] = {"none": 0, "back": 1, "front": 2}
SETUP_STATUS: dict[str, int] = {"raster": 0, "culled": 1, "degenerate": 2, "offscreen": 3}
SETUP_STATUS_NAMES: dict[int, str] = {v: k for k, v in SETUP_STATUS.items()}


def _extra(k: int, doc: str) -> Any:
    """Setup's property ``_extras[k]``."""
    return property(lambda self: self._extras[k], doc=doc)


@dataclass(frozen=True)
class Setup:
    """Per-piece setup data, corners in counter-clockwise (setup) order.

    X, Y, area2, cv and bary_np are made when first read (``_setup_extras``, from window,
    facing and the clipper's corners): the streaming frame reads none of them, and they
    were 152 of the 434 bytes a piece's setup wrote. With the bounding box's shifts, the
    small_triangles scene's setup (a million pieces) took 24 against 32 ms on two threads.
    """

    piece_id: np.ndarray  # (P,) int64
    prim_id: np.ndarray  # (P,) int64
    status: np.ndarray  # (P,) int8 SETUP_STATUS
    facing: np.ndarray  # (P,) int8 +1 front (counter-clockwise), -1 back, 0 degenerate
    window: np.ndarray  # (P, 3, 3) float32 window x, y, z
    inv_w: np.ndarray  # (P, 3) float64 1 / w_clip
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    bias: np.ndarray
    bbox: np.ndarray
    bary: np.ndarray  # (P, 3, 3) perspective barycentrics of each corner vs the original
    pieces: Pieces  # the clipper's (its corners' polygon-vertex ids and barycentrics)
    subpixel_bits: int

    @functools.cached_property
    def _extras(self) -> tuple[np.ndarray, ...]:
        p = len(self.piece_id)
        out = (np.empty((p, 3), np.int64), np.empty((p, 3), np.int64), np.empty(p, np.int64),
               np.empty((p, 3), np.int64), np.empty((p, 3, 3), np.float64))  # fmt: skip
        _setup_extras(self.window, self.facing, self.pieces.cv, self.pieces.corner_bary_np,
                      np.int64(self.subpixel_bits), *out)  # fmt: skip
        return out

    X = _extra(0, "(P, 3) int64 snapped window x (R6)")
    Y = _extra(1, "(P, 3) int64 snapped window y")
    area2 = _extra(2, "(P,) int64 twice the snapped area's magnitude, in 2^-2b pixel units")
    cv = _extra(3, "(P, 3) int64 polygon-vertex ids (-1 for unclipped triangles)")
    bary_np = _extra(4, "(P, 3, 3) screen-space barycentrics of each corner vs the original")


#: Tie rules as kernel codes.
TIE_RULES: dict[str, int] = {"none": 0, "gl": 1, "d3d": 2}


@njit(cache=True, error_model="numpy", inline="always")
def snap(coord, scale):  # pragma: no cover - numba
    """X = round_half_even(2^b·(x_w − ½)) (R6): ``coord`` float32 window x or y, scale 2^b
    as float32; a non-finite coordinate snaps as x_w = 0 (its piece is degenerate anyway)."""
    if not np.isfinite(coord):
        coord = np.float32(0.0)
    return np.int64(np.rint((coord - np.float32(0.5)) * scale))


@njit(cache=True, error_model="numpy", inline="always")
def owns_ties(dx, dy, tie_rule):  # pragma: no cover - numba
    """True when the edge (dx, dy) owns the samples exactly on it (R7): GL's left and bottom
    edges of a counter-clockwise y-up triangle, or D3D's top-left rule in the same terms."""
    if tie_rule == 0:
        return True
    if tie_rule == 1:
        return dy < 0 or (dy == 0 and dx > 0)
    return dy < 0 or (dy == 0 and dx < 0)


@njit(cache=True, error_model="numpy", inline="always")
def _ceil_div(a, s):  # pragma: no cover - numba
    return -((-a) // s)


@njit(cache=True, error_model="numpy", inline="always")
def window_corner(clip, k, i, half_w, half_h, scale):  # pragma: no cover - numba
    """Corner i of piece k: perspective divide and viewport transform in float32 (R4), then
    the snap (R6). Returns (x_w, y_w, z_w, X, Y, has a window position)."""
    w = clip[k, i, 3]
    r = np.float32(1.0) / w
    wx = clip[k, i, 0] * r * half_w + half_w
    wy = clip[k, i, 1] * r * half_h + half_h
    wz = clip[k, i, 2] * r * np.float32(0.5) + np.float32(0.5)
    ok = np.isfinite(wx) and np.isfinite(wy) and np.isfinite(wz) and w > 0
    return wx, wy, wz, snap(wx, scale), snap(wy, scale), ok


@njit(cache=True, error_model="numpy", inline="always")
def _source(f, i):  # pragma: no cover - numba
    """The clip-order corner that is setup-order corner i of a piece facing f: clockwise
    pieces (f < 0) have corners 1 and 2 swapped."""
    return i if f >= 0 or i == 0 else 3 - i


@njit(cache=True, parallel=True, error_model="numpy")
def _setup_extras(  # pragma: no cover - numba
    window, facing, cv_in, corner_bary_np, bits, X, Y, area2, cv, bary_np
):  # fmt: skip
    """The setup values the streaming frame does not read (``Setup``), as ``_setup_pieces``
    had them: the snaps of the stored window corners (the same float32 values it snapped),
    |a2| (the swap of two corners only flips its sign), the corners' ids and screen-space
    barycentrics in setup order."""
    scale = np.float32(1 << bits)
    for k in prange(window.shape[0]):
        for i in range(3):
            X[k, i] = snap(window[k, i, 0], scale)
            Y[k, i] = snap(window[k, i, 1], scale)
            src = _source(facing[k], i)
            c = cv_in[k, src]
            cv[k, i] = c
            for j in range(3):
                bary_np[k, i, j] = corner_value(c, src, j, corner_bary_np)
        a2 = (X[k, 1] - X[k, 0]) * (Y[k, 2] - Y[k, 0]) - (X[k, 2] - X[k, 0]) * (Y[k, 1] - Y[k, 0])
        area2[k] = abs(a2)


@njit(cache=True, parallel=True, error_model="numpy")
def _setup_pieces(  # pragma: no cover - numba
    clip, cv_in, corner_bary, cull, half_w, half_h, bits, tie_rule, rect, status, facing,
    window, inv_w, A, B, C, bias, bbox, bary,
):  # fmt: skip
    """The equations of the module docstring for every piece, in one readable loop.

    Pieces are independent, so they are split between the threads. (On fresh output pages
    the first touches serialized across threads and made this slower than one thread; the
    frame's pages are its predecessor's now, pipeline/allocator.py: on a million pieces 38
    against 66 ms on two threads.)"""
    scale = np.float32(1 << bits)
    for k in prange(clip.shape[0]):
        c0 = window_corner(clip, k, 0, half_w, half_h, scale)
        c1 = window_corner(clip, k, 1, half_w, half_h, scale)
        c2 = window_corner(clip, k, 2, half_w, half_h, scale)
        a2 = (c1[3] - c0[3]) * (c2[4] - c0[4]) - (c2[3] - c0[3]) * (c1[4] - c0[4])
        f = 1 if a2 > 0 else (-1 if a2 < 0 else 0)
        facing[k] = f
        st = 0
        if (cull[k] == 1 and f < 0) or (cull[k] == 2 and f > 0):
            st = 1
        # Zero snapped area, or a corner at w <= 0 (the eye point survives every clip
        # plane) with no window position: degenerate.
        if a2 == 0 or not (c0[5] and c1[5] and c2[5]):
            st = 2
        # Reorder clockwise corners to counter-clockwise: swap corners 1 and 2.
        corners = (c0, c2, c1) if f < 0 else (c0, c1, c2)
        for i in range(3):
            c, src = corners[i], _source(f, i)
            window[k, i, 0], window[k, i, 1], window[k, i, 2] = c[0], c[1], c[2]
            inv_w[k, i] = 1.0 / np.float64(clip[k, src, 3])
            for j in range(3):
                bary[k, i, j] = corner_value(cv_in[k, src], src, j, corner_bary)
        xs = (corners[0][3], corners[1][3], corners[2][3])
        ys = (corners[0][4], corners[1][4], corners[2][4])
        # Edge e is opposite corner e: from corner a = e+1 to corner b = e+2.
        for e in range(3):
            a, b = (e + 1) % 3, (e + 2) % 3
            dx = xs[b] - xs[a]
            dy = ys[b] - ys[a]
            A[k, e] = -dy
            B[k, e] = dx
            C[k, e] = dy * xs[a] - dx * ys[a]
            bias[k, e] = 0 if owns_ties(dx, dy, tie_rule) else -1
        # Bounding box of the lattice points 2^b·i inside [min X, max X], clipped to the
        # viewport (or the scissor). (Floor and ceiling of X / 2^b as shifts, not four
        # integer divisions a piece.)
        x0 = max(-((-min(xs[0], xs[1], xs[2])) >> bits), rect[0])
        y0 = max(-((-min(ys[0], ys[1], ys[2])) >> bits), rect[1])
        x1 = min(max(xs[0], xs[1], xs[2]) >> bits, rect[2])
        y1 = min(max(ys[0], ys[1], ys[2]) >> bits, rect[3])
        bbox[k, 0], bbox[k, 1], bbox[k, 2], bbox[k, 3] = x0, y0, x1, y1
        if st == 0 and (x1 < x0 or y1 < y0):
            st = 3
        status[k] = st


def setup(
    pieces: Pieces,
    width: int,
    height: int,
    cull: np.ndarray,
    rules: Rules,
    scissor: tuple[int, int, int, int] | None = None,
) -> Setup:
    """Snap, cull and build the edge functions of every piece.

    Args:
        pieces: the clipper's output, clip positions (P, 3, 4) float32.
        width, height: viewport size in pixels.
        cull: (P,) int8 CULL_CODES of each piece's draw (window-space test; all 0 when the
            eye-space test already decided).
        rules: rasterization rules (sub-pixel bits, tie rule).
        scissor: optional inclusive pixel rectangle (x0, y0, x1, y1), window y up, limiting
            the bounding boxes (replay uses it to recompute one pixel exactly).
    """
    p = len(pieces.piece_id)
    rect = np.array(scissor if scissor is not None else (0, 0, width - 1, height - 1))
    rect = np.array([max(rect[0], 0), max(rect[1], 0), min(rect[2], width - 1),
                     min(rect[3], height - 1)], dtype=np.int64)  # fmt: skip
    out = Setup(
        piece_id=pieces.piece_id,
        prim_id=pieces.prim_id,
        status=np.empty(p, np.int8),
        facing=np.empty(p, np.int8),
        window=np.empty((p, 3, 3), np.float32),
        inv_w=np.empty((p, 3), np.float64),
        A=np.empty((p, 3), np.int64),
        B=np.empty((p, 3), np.int64),
        C=np.empty((p, 3), np.int64),
        bias=np.empty((p, 3), np.int64),
        bbox=np.empty((p, 4), np.int64),
        bary=np.empty((p, 3, 3), np.float64),
        pieces=pieces,
        subpixel_bits=rules.subpixel_bits,
    )
    with for_size(p):
        _setup_pieces(
            pieces.clip, pieces.cv, pieces.corner_bary, np.ascontiguousarray(cull, np.int8),
            np.float32(width / 2), np.float32(height / 2), np.int64(rules.subpixel_bits),
            TIE_RULES[rules.tie_rule], rect, out.status, out.facing, out.window, out.inv_w,
            out.A, out.B, out.C, out.bias, out.bbox, out.bary,
        )  # fmt: skip
    return out
