"""Triangle setup: snapping, facing and culling, integer edge functions, bounding boxes.

CONFORMANCE R5–R7. Window coordinates are snapped to ``subpixel_bits`` (8) fractional bits,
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

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.clip import Pieces
from rtgp_lab.pipeline.rules import Rules
from rtgp_lab.pipeline.screen import perspective_divide, viewport_transform

#: Cull modes as per-piece codes.
CULL_CODES: dict[str, int] = {"none": 0, "back": 1, "front": 2}
SETUP_STATUS: dict[str, int] = {"raster": 0, "culled": 1, "degenerate": 2, "offscreen": 3}
SETUP_STATUS_NAMES: dict[int, str] = {v: k for k, v in SETUP_STATUS.items()}


@dataclass(frozen=True)
class Setup:
    """Per-piece setup data, corners in counter-clockwise (setup) order."""

    piece_id: np.ndarray  # (P,) int64
    prim_id: np.ndarray  # (P,) int64
    status: np.ndarray  # (P,) int8 SETUP_STATUS
    facing: np.ndarray  # (P,) int8 +1 front (counter-clockwise), -1 back, 0 degenerate
    area2: np.ndarray  # (P,) int64 twice the snapped signed area, in 2^-2b pixel units
    window: np.ndarray  # (P, 3, 3) float32 window x, y, z
    inv_w: np.ndarray  # (P, 3) float64 1 / w_clip
    X: np.ndarray
    Y: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    bias: np.ndarray
    bbox: np.ndarray
    bary: np.ndarray  # (P, 3, 3) perspective barycentrics of each corner vs the original
    bary_np: np.ndarray  # (P, 3, 3) screen-space barycentrics of each corner vs the original
    cv: np.ndarray  # (P, 3) polygon-vertex ids (-1 for unclipped triangles)


def snap(coord: np.ndarray, subpixel_bits: int) -> np.ndarray:
    """X = round_half_even(2^b·(x_w − ½)) as int64 (R6); coord is float32 window x or y."""
    scale = np.float32(1 << subpixel_bits)
    shifted = (np.asarray(coord, dtype=np.float32) - np.float32(0.5)) * scale
    return np.rint(shifted).astype(np.int64)


def tie_bias(dx: np.ndarray, dy: np.ndarray, tie_rule: str) -> np.ndarray:
    """bias = 0 on edges that own the samples exactly on them, −1 elsewhere (R7)."""
    if tie_rule == "none":
        return np.zeros_like(dx)
    if tie_rule == "gl":  # left or bottom edges of a counter-clockwise y-up triangle
        owns = (dy < 0) | ((dy == 0) & (dx > 0))
    else:  # d3d top-left rule, expressed in GL's y-up window coordinates
        owns = (dy < 0) | ((dy == 0) & (dx < 0))
    return np.where(owns, 0, -1).astype(np.int64)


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
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        window = viewport_transform(perspective_divide(pieces.clip), width, height)
    with np.errstate(divide="ignore"):
        inv_w = 1.0 / pieces.clip[:, :, 3].astype(np.float64)
    finite = np.isfinite(window[:, :, :2])
    X = snap(np.where(finite[:, :, 0], window[:, :, 0], 0), rules.subpixel_bits)
    Y = snap(np.where(finite[:, :, 1], window[:, :, 1], 0), rules.subpixel_bits)
    area2 = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    facing = np.sign(area2).astype(np.int8)
    status = np.full(p, SETUP_STATUS["raster"], dtype=np.int8)
    status[((cull == CULL_CODES["back"]) & (facing < 0))
           | ((cull == CULL_CODES["front"]) & (facing > 0))] = SETUP_STATUS["culled"]  # fmt: skip
    status[area2 == 0] = SETUP_STATUS["degenerate"]
    # A corner at w = 0 (the eye point itself survives every clip plane) has no window
    # position: the piece is degenerate.
    status[~(np.isfinite(window).all(axis=(1, 2)) & (pieces.clip[:, :, 3] > 0).all(axis=1))] = (
        SETUP_STATUS["degenerate"]
    )
    # Reorder clockwise corners to counter-clockwise: swap corners 1 and 2.
    order = np.where((facing < 0)[:, None], [0, 2, 1], [0, 1, 2])
    rows = np.arange(p)[:, None]
    X, Y, window, inv_w = X[rows, order], Y[rows, order], window[rows, order], inv_w[rows, order]
    bary, bary_np, cv = (
        pieces.bary[rows, order],
        pieces.bary_np[rows, order],
        pieces.cv[rows, order],
    )
    area2 = np.abs(area2)
    # Edge k is opposite corner k: from corner a = k+1 to corner b = k+2.
    a_idx, b_idx = np.array([1, 2, 0]), np.array([2, 0, 1])
    dx = X[:, b_idx] - X[:, a_idx]
    dy = Y[:, b_idx] - Y[:, a_idx]
    A, B = -dy, dx
    C = -A * X[:, a_idx] - B * Y[:, a_idx]
    bias = tie_bias(dx, dy, rules.tie_rule)
    # Bounding box of the lattice points 2^b·i inside [min X, max X], clipped to the viewport.
    s = 1 << rules.subpixel_bits
    x0 = -((-X.min(axis=1)) // s)
    y0 = -((-Y.min(axis=1)) // s)
    x1 = X.max(axis=1) // s
    y1 = Y.max(axis=1) // s
    sx0, sy0, sx1, sy1 = scissor if scissor is not None else (0, 0, width - 1, height - 1)
    bbox = np.stack(
        [
            np.maximum(x0, max(sx0, 0)),
            np.maximum(y0, max(sy0, 0)),
            np.minimum(x1, min(sx1, width - 1)),
            np.minimum(y1, min(sy1, height - 1)),
        ],
        axis=1,
    ).astype(np.int64)
    empty = (bbox[:, 2] < bbox[:, 0]) | (bbox[:, 3] < bbox[:, 1])
    status[empty & (status == SETUP_STATUS["raster"])] = SETUP_STATUS["offscreen"]
    return Setup(
        piece_id=pieces.piece_id,
        prim_id=pieces.prim_id,
        status=status,
        facing=facing,
        area2=area2,
        window=window,
        inv_w=inv_w,
        X=X,
        Y=Y,
        A=A,
        B=B,
        C=C,
        bias=bias,
        bbox=bbox,
        bary=bary,
        bary_np=bary_np,
        cv=cv,
    )
