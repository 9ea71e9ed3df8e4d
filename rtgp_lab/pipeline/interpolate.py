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
    win = setup.window[piece].astype(np.float64)  # (F, 3, 3)
    px = x.astype(np.float64) + 0.5
    py = y.astype(np.float64) + 0.5
    a_idx, b_idx = [1, 2, 0], [2, 0, 1]
    xa, ya = win[:, a_idx, 0], win[:, a_idx, 1]
    xb, yb = win[:, b_idx, 0], win[:, b_idx, 1]
    edge = (xb - xa) * (py[:, None] - ya) - (yb - ya) * (px[:, None] - xa)
    total = edge.sum(axis=1, keepdims=True)
    # A piece whose float area vanished although its snapped area did not: use the snapped
    # edge functions (exact integers at the lattice point) instead.
    bad = total[:, 0] == 0
    if bad.any():
        s = np.int64(1 << subpixel_bits)
        pb = piece[bad]
        e_int = (
            setup.A[pb] * s * x[bad, None].astype(np.int64)
            + setup.B[pb] * s * y[bad, None].astype(np.int64)
            + setup.C[pb]
        )
        edge[bad] = e_int.astype(np.float64)
        total[bad] = edge[bad].sum(axis=1, keepdims=True)
    lam = edge / total
    z = np.einsum("fk,fk->f", lam, win[:, :, 2]).astype(np.float32)
    if perspective:
        q = lam * setup.inv_w[piece]
        omega = q / q.sum(axis=1, keepdims=True)
    else:
        omega = lam
    p = np.einsum("fk,fkj->fj", omega, setup.bary[piece])
    b = np.einsum("fk,fkj->fj", lam, setup.bary_np[piece])
    return Fragments(
        frag_id=np.arange(len(piece), dtype=np.int64),
        piece=piece,
        prim_id=setup.prim_id[piece],
        x=x,
        y=y,
        z=z,
        lam=lam,
        b=b,
        p=p,
    )


def interpolate_varying(
    values: np.ndarray, corner_ids: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """f = Σ_i w_i f_i over the original corners: values (N, k), corner_ids (F, 3) -> (F, k)."""
    return np.einsum("fi,fik->fk", weights, values[corner_ids])
