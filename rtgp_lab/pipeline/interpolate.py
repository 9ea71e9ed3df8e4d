"""Interpolation: barycentrics, depth and varyings of every fragment.

CONFORMANCE R8. At the pixel centre P = (x + ½, y + ½) the screen-space barycentrics of the
piece are λ_k = E_k(P) / Σ E_k(P), with E_k the float edge function opposite corner k of the
float32 window corners (the snapped coordinates decide coverage only). Then

    z_w = Σ λ_k z_k                                    (window depth is linear on screen)
    ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j)               (perspective-correct weights)

and, against the ORIGINAL triangle's corners (a clipped piece's corners carry their own
barycentrics β_k): perspective p = Σ_k ω_k β_k, screen-space b = Σ_k λ_k β^np_k. A smooth
varying is f = Σ_i p_i f_i; ``flat`` takes the provoking (last) corner.

Shapes (F fragments): lam, b, p (F, 3) float64; z (F,) float32; varyings (F, k) float64.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.pipeline.setup import Setup


@dataclass(frozen=True)
class Fragments:
    """Rasterized, interpolated fragments in primitive order; ``frag_id`` is the row index."""

    frag_id: np.ndarray  # (F,) int64
    piece: np.ndarray  # (F,) int64 index into the setup batch
    prim_id: np.ndarray  # (F,) int64
    x: np.ndarray  # (F,) int32 window pixel x
    y: np.ndarray  # (F,) int32 window pixel y (up)
    z: np.ndarray  # (F,) float32 window depth
    lam: np.ndarray  # (F, 3) screen-space barycentrics inside the piece
    b: np.ndarray  # (F, 3) screen-space barycentrics against the original triangle
    p: np.ndarray  # (F, 3) perspective-correct barycentrics against the original triangle


@njit(cache=True, error_model="numpy")
def edge_planes(window, k):  # pragma: no cover - numba
    """The float edge functions of piece k, E_e(P) = a_e·P_x + b_e·P_y + c_e, from its float32
    window corners (edge e opposite corner e, from corner e+1 to corner e+2).

    Returns (a0, b0, c0, a1, b1, c1, 1 / (2·area)) and ``exact``: True when the float area
    vanished although the snapped one did not (then ``screen_weights`` uses the integer
    edge functions instead).
    """
    x0, y0 = np.float64(window[k, 0, 0]), np.float64(window[k, 0, 1])
    x1, y1 = np.float64(window[k, 1, 0]), np.float64(window[k, 1, 1])
    x2, y2 = np.float64(window[k, 2, 0]), np.float64(window[k, 2, 1])
    a0, b0 = -(y2 - y1), x2 - x1
    c0 = (y2 - y1) * x1 - (x2 - x1) * y1
    a1, b1 = -(y0 - y2), x0 - x2
    c1 = (y0 - y2) * x2 - (x0 - x2) * y2
    # 2·area: the sum of the three edge functions at any point (corner 0 here).
    total = a0 * x0 + b0 * y0 + c0
    exact = total == 0.0
    inv_total = 1.0 / total if not exact else 0.0
    return (a0, b0, c0, a1, b1, c1, inv_total), exact


@njit(cache=True, error_model="numpy")
def screen_weights(plane, exact, A, B, C, s, k, x, y):  # pragma: no cover - numba
    """λ_k = E_k(P) / (2·area) at the centre P = (x + ½, y + ½) of window pixel (x, y)."""
    if not exact:
        a0, b0, c0, a1, b1, c1, inv_total = plane
        px = x + 0.5
        py = y + 0.5
        l0 = (a0 * px + b0 * py + c0) * inv_total
        l1 = (a1 * px + b1 * py + c1) * inv_total
        return l0, l1, 1.0 - l0 - l1
    e0 = np.float64(A[k, 0] * s * x + B[k, 0] * s * y + C[k, 0])
    e1 = np.float64(A[k, 1] * s * x + B[k, 1] * s * y + C[k, 1])
    e2 = np.float64(A[k, 2] * s * x + B[k, 2] * s * y + C[k, 2])
    t = e0 + e1 + e2
    return e0 / t, e1 / t, e2 / t


@njit(cache=True, error_model="numpy")
def window_depth(l0, l1, l2, window, k):  # pragma: no cover - numba
    """z_w = Σ λ_k z_k, rounded to float32 (window depth is linear on screen)."""
    return np.float32(l0 * window[k, 0, 2] + l1 * window[k, 1, 2] + l2 * window[k, 2, 2])


@njit(cache=True, error_model="numpy")
def perspective_weights(l0, l1, l2, inv_w, k, perspective):  # pragma: no cover - numba
    """ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j); the screen weights themselves when affine."""
    if not perspective:
        return l0, l1, l2
    q0, q1, q2 = l0 * inv_w[k, 0], l1 * inv_w[k, 1], l2 * inv_w[k, 2]
    qs = q0 + q1 + q2
    return q0 / qs, q1 / qs, q2 / qs


@njit(cache=True, error_model="numpy")
def against_original(w0, w1, w2, bary, k, j):  # pragma: no cover - numba
    """Component j of Σ_k w_k β_k: a piece's weights against the ORIGINAL triangle."""
    return w0 * bary[k, 0, j] + w1 * bary[k, 1, j] + w2 * bary[k, 2, j]


@njit(cache=True, error_model="numpy")
def _barycentrics(  # pragma: no cover - numba
    piece, x, y, window, inv_w, bary, bary_np, A, B, C, s, perspective, z, lam, b, p
):
    """Fill z, lam, b, p for every fragment (the equations of the module docstring); the
    planes are set up once per piece (fragments of a piece are consecutive)."""
    plane, exact = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), True
    last = -1
    for f in range(piece.shape[0]):
        k = piece[f]
        if k != last:
            last = k
            plane, exact = edge_planes(window, k)
        l0, l1, l2 = screen_weights(plane, exact, A, B, C, s, k, x[f], y[f])
        lam[f, 0], lam[f, 1], lam[f, 2] = l0, l1, l2
        z[f] = window_depth(l0, l1, l2, window, k)
        w0, w1, w2 = perspective_weights(l0, l1, l2, inv_w, k, perspective)
        for j in range(3):
            p[f, j] = against_original(w0, w1, w2, bary, k, j)
            b[f, j] = against_original(l0, l1, l2, bary_np, k, j)


def interpolate(
    setup: Setup,
    piece: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    perspective: bool,
    subpixel_bits: int,
) -> Fragments:
    """Barycentrics and depth at every fragment's pixel centre.

    Args:
        setup: setup batch (float32 window corners, 1/w, corner barycentrics).
        piece: (F,) piece index of each fragment.
        x, y: (F,) window pixel coordinates.
        perspective: False uses screen-space weights for every attribute (affine rule).
        subpixel_bits: fixed-point bits of the snapped coordinates.
    """
    n = len(piece)
    z = np.empty(n, dtype=np.float32)
    lam, b, p = (np.empty((n, 3)) for _ in range(3))
    _barycentrics(
        piece, x, y, setup.window, setup.inv_w, setup.bary, setup.bary_np,
        setup.A, setup.B, setup.C, np.int64(1 << subpixel_bits), perspective, z, lam, b, p,
    )  # fmt: skip
    return Fragments(
        frag_id=np.arange(n, dtype=np.int64),
        piece=piece,
        prim_id=setup.prim_id[piece],
        x=x,
        y=y,
        z=z,
        lam=lam,
        b=b,
        p=p,
    )


@njit(cache=True)
def _interpolate_varying(values, vertex_ids, prim, weights, out):  # pragma: no cover - numba
    for f in range(prim.shape[0]):
        c0, c1, c2 = vertex_ids[prim[f], 0], vertex_ids[prim[f], 1], vertex_ids[prim[f], 2]
        for j in range(values.shape[1]):
            out[f, j] = (
                weights[f, 0] * values[c0, j]
                + weights[f, 1] * values[c1, j]
                + weights[f, 2] * values[c2, j]
            )


def interpolate_varying(
    values: np.ndarray, vertex_ids: np.ndarray, prim: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """f = Σ_i w_i f_i over each fragment's original corners.

    Args:
        values: (N, k) the varying at every vertex.
        vertex_ids: (M, 3) corner vertex ids of every primitive.
        prim: (F,) each fragment's primitive.
        weights: (F, 3) barycentric weights (perspective-correct or screen-space).

    Returns:
        (F, k) float64.
    """
    out = np.empty((len(prim), values.shape[1]))
    _interpolate_varying(
        np.ascontiguousarray(values, dtype=np.float64), np.ascontiguousarray(vertex_ids),
        np.ascontiguousarray(prim), np.ascontiguousarray(weights), out,
    )  # fmt: skip
    return out
