"""The integer lattice every noise is built on: hashing cells, blending corners.

Shapes: points (N, d) float64 with d = 2 or 3; cells (N, d) int64; one value per point (N,).

    PERMUTATION        Ken Perlin's 256-entry permutation (the table of his 2002 reference
                       "Improved Noise"); P512 is it twice, so that p[p[X] + Y] never wraps
    lattice_hash       h = P[... P[P[X] + Y] + Z ...] of the cell's coordinates mod 256:
                       Perlin's hash, one table lookup per axis, period 256 on every axis
    hash32             a 32-bit integer hash of integer coordinates (no period in practice),
                       for the Worley feature points
    blend_corners      n(p) = Σ_c w_c(f) · n_c(f − c) over the 2^d corners c ∈ {0, 1}^d of
                       the cell of p, w_c = Π_k (c_k ? s(f_k) : 1 − s(f_k)) with s the fade
                       curve, f = p − ⌊p⌋; and its gradient
                       ∇n = Σ_c ∇w_c · n_c + w_c · ∇n_c (the chain rule, exact)
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

#: Ken Perlin's permutation of 0..255 (the improved-noise reference, 2002).
PERMUTATION = np.array([
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30,
    69, 142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94,
    252, 219, 203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171,
    168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122,
    60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161,
    1, 216, 80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159,
    86, 164, 100, 109, 198, 173, 186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147,
    118, 126, 255, 82, 85, 212, 207, 206, 59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183,
    170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153, 101, 155, 167, 43, 172, 9, 129,
    22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246, 97, 228,
    251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239,
    107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115, 121, 50, 45, 127, 4,
    150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195, 78, 66, 215,
    61, 156, 180,
], dtype=np.int64)  # fmt: skip
PERMUTATION.setflags(write=False)
P512 = np.concatenate([PERMUTATION, PERMUTATION])
P512.setflags(write=False)

Fade = Callable[[np.ndarray], np.ndarray]
#: corner(c (d,) int offsets, cells (N, d), f − c (N, d)) -> (values (N,), gradients (N, d)).
Corner = Callable[[tuple[int, ...], np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def check_points(
    points: np.ndarray, name: str = "points", dims: tuple[int, ...] = (2, 3)
) -> np.ndarray:
    """``points`` as (N, d) float64, or a ValueError naming ``name`` and what was expected."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in dims:
        shapes = " or ".join(f"(N, {d})" for d in dims)
        raise ValueError(f"{name} must be an array of shape {shapes}, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite, got NaN or infinity")
    return p


def lattice_hash(cells: np.ndarray, extra: tuple[int, ...] = ()) -> np.ndarray:
    """(N,) int64 in 0..255: Perlin's hash P[... P[P[X] + Y] + Z ...] of cells (N, d).

    ``extra`` continues the chain with constant coordinates: ``extra=(0,)`` on 2-D cells is
    the hash of the 3-D cell (X, Y, 0).
    """
    h = np.zeros(len(cells), dtype=np.int64)
    for k in range(cells.shape[1]):
        h = P512[h + (cells[:, k] & 255)]
    for c in extra:
        h = P512[h + (c & 255)]
    return h


def hash32(cells: np.ndarray, seed: int = 0) -> np.ndarray:
    """(N,) uint32: a well-mixed hash of integer cells (N, d) (xor-shift-multiply rounds)."""
    h = np.full(len(cells), seed & 0xFFFFFFFF, dtype=np.uint32)
    for k in range(cells.shape[1]):
        h = h ^ cells[:, k].astype(np.uint32)  # two's complement: negative cells hash too
        h ^= h >> np.uint32(16)
        h *= np.uint32(0x7FEB352D)
        h ^= h >> np.uint32(15)
        h *= np.uint32(0x846CA68B)
        h ^= h >> np.uint32(16)
    return h


def blend_corners(
    points: np.ndarray, fade: Fade, dfade: Fade, corner: Corner, gradient: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Σ_c w_c n_c over the cell's 2^d corners and its exact gradient (module docstring).

    Returns:
        (values (N,), gradients (N, d), or None unless ``gradient``).
    """
    base = np.floor(points)
    cells = base.astype(np.int64)
    f = points - base
    s = fade(f)
    ds = dfade(f) if gradient else None
    value = np.zeros(len(points))
    grad = np.zeros_like(points) if gradient else None
    d = points.shape[1]
    for c in itertools.product((0, 1), repeat=d):
        # w_c = Π_k (c_k ? s_k : 1 − s_k); ∂w_c/∂x_k replaces factor k by ±s'_k.
        factors = [s[:, k] if c[k] else 1.0 - s[:, k] for k in range(d)]
        n_c, g_c = corner(c, cells + np.array(c), f - np.array(c, dtype=np.float64))
        w = np.prod(factors, axis=0)
        value += w * n_c
        if grad is None or ds is None:
            continue
        for k in range(d):
            others = np.prod([factors[j] for j in range(d) if j != k], axis=0)
            dfactor = ds[:, k] if c[k] else -ds[:, k]
            grad[:, k] += dfactor * others * n_c + w * g_c[:, k]
    return value, grad


def quintic(t: np.ndarray) -> np.ndarray:
    """Perlin's 2002 fade 6t⁵ − 15t⁴ + 10t³: s' and s'' vanish at 0 and 1 (C²)."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def dquintic(t: np.ndarray) -> np.ndarray:
    """30t⁴ − 60t³ + 30t² = 30 t² (1 − t)²."""
    return 30.0 * t * t * (1.0 - t) ** 2


def cubic(t: np.ndarray) -> np.ndarray:
    """Perlin's 1985 fade 3t² − 2t³: s' vanishes at 0 and 1 but s''(0) = 6, s''(1) = −6 (C¹)."""
    return t * t * (3.0 - 2.0 * t)


def dcubic(t: np.ndarray) -> np.ndarray:
    """6t − 6t² = 6 t (1 − t)."""
    return 6.0 * t * (1.0 - t)
