"""Texture-coordinate derivatives from 2 × 2 pixel quads, with helper pixels (R9).

Fragments are shaded in quads: pixels (2a, 2b), (2a+1, 2b), (2a, 2b+1), (2a+1, 2b+1) in
window coordinates (y up). A quad member that its triangle does not cover is still
evaluated, as a **helper pixel**: its uv is the triangle's (perspective-correct) plane
equations extrapolated to that pixel centre, so the derivatives exist at edges.

    llvmpipe ("coarse", measured bit-exact on λ):  with o = (2a, 2b) the quad's lower-left
        pixel, for all four members
            ∂uv/∂x = uv(o + (1, 0)) − uv(o),   ∂uv/∂y = uv(o + (0, 1)) − uv(o)
        (llvmpipe's quad "top-left" element is the lowest window y in an FBO, so these are
        the bottom row's right − left and the left column's upper − lower).
    fine (GLSL dFdxFine): ∂/∂x from the fragment's own row, ∂/∂y from its own column.

Shapes: F fragments; x, y, piece (F,) int; result (F, 4) du/dx, dv/dx, du/dy, dv/dy in uv
units per pixel. ``uv_at(piece, px, py)`` evaluates uv (n, 2) at pixel centres px, py (n,)
float64 for the given pieces; ``perspective_uv`` builds one from setup data.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numba import njit

from rtgp_lab.texture.kernel import uv_at_one

UvAt = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def quad_derivatives(
    x: np.ndarray,
    y: np.ndarray,
    piece: np.ndarray,
    uv_at: UvAt,
    mode: Literal["llvmpipe", "fine"] = "llvmpipe",
) -> tuple[np.ndarray, np.ndarray]:
    """Per-fragment uv derivatives computed per quad, helpers included (module docstring).

    Args:
        x, y: (F,) window pixel coordinates (y up).
        piece: (F,) id of the primitive (piece) each fragment belongs to; a quad is shared
            only by fragments of the same piece.
        uv_at: uv at pixel centres for given pieces (see module docstring).
        mode: ``llvmpipe`` (one derivative pair per quad) or ``fine``.

    Returns:
        (derivs (F, 4), helpers (F,) int: how many members of the fragment's quad are
        helper pixels, i.e. not among the fragments given).
    """
    x = np.asarray(x, dtype=np.int64)
    y = np.asarray(y, dtype=np.int64)
    piece = np.asarray(piece, dtype=np.int64)
    n = len(x)
    if n == 0:
        return np.zeros((0, 4)), np.zeros(0, dtype=np.int64)
    qx, qy = x & ~1, y & ~1
    cx = qx - qx.min()  # (≥ 0 and even)
    first, inverse, ordered = _quads_in_order(cx, qy, piece)
    if not ordered:
        # One integer key per (piece, quad): a 1-D unique sorts 20x faster than rows would.
        span_x = int(cx.max()) // 2 + 1
        span_y = int(qy.max() - qy.min()) // 2 + 1
        keys = (piece * span_y + (qy - qy.min()) // 2) * span_x + cx // 2
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
    qp, ox, oy = piece[first], qx[first], qy[first]
    # Evaluate the members of every quad once: index m = dx + 2·dy (llvmpipe's derivatives
    # read three: its upper right one is evaluated only for ``fine``).
    members = [
        uv_at(qp, (ox + dx) + 0.5, (oy + dy) + 0.5)
        for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1))[: 3 if mode == "llvmpipe" else 4]
    ]
    uv = np.stack(members, axis=1)  # (Q, 3 or 4, 2)
    counts = np.bincount(inverse, minlength=len(first))
    helpers = (4 - counts)[inverse]
    if mode == "llvmpipe":
        ddx = uv[:, 1] - uv[:, 0]
        ddy = uv[:, 2] - uv[:, 0]
        d = np.concatenate([ddx, ddy], axis=1)[inverse]
        return d, helpers
    row = (y - qy).astype(np.int64)
    col = (x - qx).astype(np.int64)
    q = inverse
    ddx = uv[q, 2 * row + 1] - uv[q, 2 * row]
    ddy = uv[q, 2 + col] - uv[q, col]
    return np.concatenate([ddx, ddy], axis=1), helpers


@njit(cache=True, error_model="numpy")
def _quads_in_order(qx, qy, piece):  # pragma: no cover - numba
    """The quads of fragments in raster order (each piece's, and in it each row pair's,
    consecutive, as the rasterizer emits them): (first fragment of each quad, each
    fragment's quad, True), in one pass without sorting; (.., .., False) when the order
    does not hold. ``qx`` ≥ 0 and even, ``qy`` even."""
    n = qx.shape[0]
    first, inverse = np.empty(n, np.int64), np.empty(n, np.int64)
    n_cols = qx.max() // 2 + 1
    block_of, quad_of = np.full(n_cols, -1, np.int64), np.empty(n_cols, np.int64)
    n_quads = block = 0
    for f in range(n):
        if f > 0 and (piece[f] != piece[f - 1] or qy[f] != qy[f - 1]):
            if piece[f] < piece[f - 1] or (piece[f] == piece[f - 1] and qy[f] < qy[f - 1]):
                return first[:0], inverse, False  # (a row pair seen before: not in order)
            block += 1
        c = qx[f] // 2
        if block_of[c] != block:
            block_of[c], quad_of[c] = block, n_quads
            first[n_quads] = f
            n_quads += 1
        inverse[f] = quad_of[c]
    return first[:n_quads], inverse, True


def perspective_uv(
    window: np.ndarray,
    inv_w: np.ndarray,
    bary: np.ndarray,
    corner_uv: np.ndarray,
    perspective: bool = True,
) -> UvAt:
    """uv_at for pieces given by their setup data (the equations of pipeline/interpolate.py).

    Args:
        window: (P, 3, 3) float32 window corners of every piece (setup order).
        inv_w: (P, 3) 1/w_clip of the corners.
        bary: (P, 3, 3) each corner's perspective barycentrics against the original triangle.
        corner_uv: (P, 3, 2) uv at the ORIGINAL triangle's three corners, per piece.
        perspective: False interpolates in screen space (the affine rule).

    Returns:
        uv_at(piece, px, py): at P = (px, py) the screen weights λ_k = E_k(P) / Σ E_k(P),
        ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j), p = Σ_k ω_k β_k, uv = Σ_i p_i uv_i (float64;
        ``texture/kernel.py``'s ``uv_at_one``).
    """
    corners = np.asarray(window, dtype=np.float64).reshape(-1, 9)
    win = np.ascontiguousarray(corners[:, [0, 1, 3, 4, 6, 7]])  # x, y of the three corners
    iw = np.ascontiguousarray(inv_w, dtype=np.float64)
    bary = np.ascontiguousarray(np.asarray(bary, dtype=np.float64).reshape(-1, 9))
    cuv = np.ascontiguousarray(np.asarray(corner_uv, dtype=np.float64).reshape(-1, 6))

    def uv_at(piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        piece = np.ascontiguousarray(piece, dtype=np.int64)
        out = np.empty((len(piece), 2))
        _uv_at_all(win, iw, bary, cuv, piece, np.ascontiguousarray(px, dtype=np.float64),
                   np.ascontiguousarray(py, dtype=np.float64), perspective, out)  # fmt: skip
        return out

    return uv_at


@njit(cache=True, error_model="numpy")
def _uv_at_all(win, iw, bary, cuv, piece, px, py, perspective, out):  # pragma: no cover
    for n in range(piece.shape[0]):
        k = piece[n]
        w = (win[k, 0], win[k, 1], win[k, 2], win[k, 3], win[k, 4], win[k, 5])
        b = (bary[k, 0], bary[k, 1], bary[k, 2], bary[k, 3], bary[k, 4], bary[k, 5],
             bary[k, 6], bary[k, 7], bary[k, 8])  # fmt: skip
        c = (cuv[k, 0], cuv[k, 1], cuv[k, 2], cuv[k, 3], cuv[k, 4], cuv[k, 5])
        out[n, 0], out[n, 1] = uv_at_one(w, (iw[k, 0], iw[k, 1], iw[k, 2]), b, c, px[n], py[n],
                                         perspective)  # fmt: skip
