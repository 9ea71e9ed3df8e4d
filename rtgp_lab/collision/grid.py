"""The hashed uniform grid as a broad phase (notes: "Broad phase : Grids").

Space is divided into cubic cells of edge c; each box is registered in every cell its closed
extent touches, and only boxes sharing a cell are tested against each other. The grid itself
(cells hashed into buckets, Teschner et al. 2003, so that only occupied cells cost memory: the
notes' "efficient memory management") is ``rtgp_lab.spatial.HashGrid``; this module adds the
all-pairs query a broad phase needs.

Cell size (the notes: "I can use the greater AABB to determine the dimension of the grid"):
by default c is the largest edge of any box, so each box touches at most 2 × 2 × 2 cells.
One huge box then makes every cell huge and the grid degrades towards brute force; pass
``cell_size`` to choose otherwise (any c > 0 gives the same pairs, only the cost changes).

Two entries of one bucket are tested only when their cells are the same (a hash collision
costs an integer comparison, no box test). Each overlapping pair shares several cells when
both boxes straddle cell borders; it is reported once, from the cell holding the minimum
corner of the two boxes' intersection, max(lo_a, lo_b), which both boxes touch.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from rtgp_lab.collision.boxes import (
    BroadPhaseResult,
    boxes_overlap,
    check_boxes,
    push_pair,
    sort_pairs,
)
from rtgp_lab.spatial import HashGrid


def default_cell_size(lo: np.ndarray, hi: np.ndarray) -> float:
    """The notes' heuristic: the largest box edge (1.0 when all boxes are points)."""
    if lo.shape[0] == 0:
        return 1.0
    edge = float(np.max(hi - lo))
    return edge if edge > 0.0 else 1.0


@njit(cache=True)
def grid_pairs_kernel(
    bucket_start, entry_cell, entry_prim, lo, hi, origin, cell, counters
):  # pragma: no cover
    """Pairs of boxes sharing a cell, each from its reference cell; counters[0] += tests."""
    n = lo.shape[0]
    buf = np.empty((max(16, n), 2), np.int64)
    npairs = 0
    tests = 0
    for h in range(bucket_start.shape[0] - 1):
        for s in range(bucket_start[h], bucket_start[h + 1]):
            for t in range(s + 1, bucket_start[h + 1]):
                if (
                    entry_cell[s, 0] != entry_cell[t, 0]
                    or entry_cell[s, 1] != entry_cell[t, 1]
                    or entry_cell[s, 2] != entry_cell[t, 2]
                ):
                    continue  # a hash collision: another cell in the same bucket
                a = entry_prim[s]
                b = entry_prim[t]
                tests += 1
                if not boxes_overlap(lo, hi, a, b):
                    continue
                ref = True
                for ax in range(3):
                    corner = max(lo[a, ax], lo[b, ax])
                    if np.int64(math.floor((corner - origin[ax]) / cell)) != entry_cell[s, ax]:
                        ref = False
                if ref:
                    buf = push_pair(buf, npairs, a, b)
                    npairs += 1
    counters[0] += tests
    return buf[:npairs]


def hashed_grid(lo: ArrayLike, hi: ArrayLike, cell_size: float | None = None) -> BroadPhaseResult:
    """All overlapping pairs through a hashed uniform grid.

    Args:
        lo: (n, 3) world-space minimum corners.
        hi: (n, 3) world-space maximum corners.
        cell_size: cell edge in metres (default: the largest box edge).

    Returns:
        BroadPhaseResult with the box tests made inside cells and the cell size used.
    """
    lo_a, hi_a = check_boxes(lo, hi, "hashed_grid")
    cell = default_cell_size(lo_a, hi_a) if cell_size is None else float(cell_size)
    if not (math.isfinite(cell) and cell > 0.0):
        raise ValueError(f"hashed_grid: cell_size must be finite and > 0, got {cell_size!r}")
    counters = np.zeros(1, np.int64)
    if lo_a.shape[0] < 2:
        return BroadPhaseResult(np.zeros((0, 2), np.int64), 0, 0, "grid", cell)
    grid = HashGrid.build(lo_a, hi_a, cell_size=cell)
    pairs = grid_pairs_kernel(
        grid.bucket_start,
        grid.entry_cell,
        grid.entry_prim,
        lo_a,
        hi_a,
        np.ascontiguousarray(grid.origin, dtype=np.float64),
        float(grid.cell_size),
        counters,
    )
    return BroadPhaseResult(sort_pairs(pairs), int(counters[0]), 0, "grid", float(grid.cell_size))
