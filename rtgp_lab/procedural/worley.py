"""Worley's cellular noise: distances to the nearest feature points, searched cell by cell.

Every integer cell c holds one feature point, c + ½ + jitter · (u(c) − ½) with u(c) ∈ [0, 1)^d
from ``lattice.hash32`` (jitter 1: anywhere in the cell). For a point p, F1 and F2 are the
distances to the nearest and the second-nearest feature point; F2 − F1 is 0 on the Voronoi
edges. The search visits a window of cells around p:

    window k odd    cells ⌊p⌋ + {−(k−1)/2 … (k−1)/2}^d       (3: the 3 × 3 block around p)
    window k even   cells ⌊p − ½⌋ + {−(k/2 − 1) … k/2}^d     (2: the 2 × 2 cells nearest p)

A window too small misses feature points that are nearer than every point it holds, so F1
or F2 jumps where the missed cell starts to matter: seams along cell borders (2 × 2 has
them for F1, 3 × 3 rarely for F2; ``rtgp study noise`` counts them against a brute-force
k-d tree search over the same points).
Shapes: points (N, d) with d = 2 or 3; f1, f2 (N,); nearest (N, d) int, the nearest cell.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from rtgp_lab.procedural.lattice import check_points, hash32

WINDOWS: tuple[int, ...] = (2, 3, 4, 5)


@dataclass(frozen=True)
class Cells:
    """F1, F2 (N,) and the cell of the nearest feature point (N, d)."""

    f1: np.ndarray
    f2: np.ndarray
    nearest: np.ndarray

    @property
    def f2_minus_f1(self) -> np.ndarray:
        return self.f2 - self.f1


def feature_points(cells: np.ndarray, jitter: float = 1.0, seed: int = 0) -> np.ndarray:
    """(N, d) the feature point of every cell (N, d) int (module docstring)."""
    cells = np.asarray(cells, dtype=np.int64)
    d = cells.shape[1]
    u = np.stack([hash32(cells, seed + 1 + k) for k in range(d)], axis=1) / 2.0**32
    return cells + 0.5 + jitter * (u - 0.5)


def window_offsets(window: int, d: int) -> tuple[int, np.ndarray]:
    """(shift, offsets (k^d, d)): the window's cells are ⌊p − shift/2⌋ + offsets."""
    if window % 2:
        r = np.arange(-(window - 1) // 2, (window - 1) // 2 + 1)
        shift = 0
    else:
        r = np.arange(-(window // 2 - 1), window // 2 + 1)
        shift = 1
    return shift, np.array(list(itertools.product(r, repeat=d)), dtype=np.int64)


def worley(points: np.ndarray, window: int = 3, jitter: float = 1.0, seed: int = 0) -> Cells:
    """F1, F2 and the nearest cell at ``points`` searching ``window``^d cells.

    Args:
        points: (N, 2) or (N, 3) floats.
        window: cells per axis searched, one of WINDOWS (module docstring).
        jitter: 0 (feature points at cell centres: a regular grid) to 1.
        seed: selects another set of feature points.
    """
    p = check_points(points)
    if window not in WINDOWS:
        raise ValueError(f"window must be one of {', '.join(map(str, WINDOWS))}, got {window!r}")
    if not 0.0 <= jitter <= 1.0:
        raise ValueError(f"jitter must be in [0, 1], got {jitter!r}")
    d = p.shape[1]
    shift, offsets = window_offsets(window, d)
    base = np.floor(p - 0.5 * shift).astype(np.int64)
    f1 = np.full(len(p), np.inf)
    f2 = np.full(len(p), np.inf)
    nearest = base.copy()
    for off in offsets:
        cell = base + off
        delta = feature_points(cell, jitter, seed) - p
        dist = np.sqrt(np.einsum("nk,nk->n", delta, delta))
        closer = dist < f1
        f2 = np.where(closer, f1, np.minimum(f2, dist))
        f1 = np.where(closer, dist, f1)
        nearest[closer] = cell[closer]
    return Cells(f1, f2, nearest)
