"""Axis-aligned boxes for the broad phase: the closed overlap test, the pair list, brute force.

Shapes (n boxes, k pairs):
    lo, hi: (n, 3) float64 world-space corners, lo <= hi componentwise.
    pairs: (k, 2) int64 box indices, i < j in each row, rows sorted lexicographically.

Intervals are closed: two boxes that only touch (hi_i = lo_j on some axis) overlap. A contact
that starts this step is then seen this step, and every broad-phase method agrees with brute
force on exactly touching boxes (the tests pin it).

Brute force (notes: "Collision Detection", the brute-force count) tests every pair:
n(n − 1)/2 box tests for n moving objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class BroadPhaseResult:
    """The potential colliders of one frame and what finding them cost.

    Attributes:
        pairs: (k, 2) int64, i < j, sorted lexicographically: the boxes that overlap.
        tests: number of box–box overlap tests made (the n_v share of the broad phase).
        swaps: endpoint swaps made by sweep-and-prune's insertion sort this frame
            (0 for brute force and the grid).
        method: "brute", "sap" or "grid".
        cell_size: the grid's cell edge in metres (NaN for the other methods).
    """

    pairs: np.ndarray
    tests: int
    swaps: int
    method: str
    cell_size: float = float("nan")


def check_boxes(lo: ArrayLike, hi: ArrayLike, func: str) -> tuple[np.ndarray, np.ndarray]:
    """``lo``, ``hi`` as contiguous (n, 3) float64 arrays, or ValueError naming the problem."""
    lo_a = np.ascontiguousarray(lo, dtype=np.float64)
    hi_a = np.ascontiguousarray(hi, dtype=np.float64)
    if lo_a.ndim != 2 or lo_a.shape[1:] != (3,) or hi_a.shape != lo_a.shape:
        raise ValueError(
            f"{func}: lo and hi must both have shape (n, 3), got {lo_a.shape} and {hi_a.shape}"
        )
    if not (np.all(np.isfinite(lo_a)) and np.all(np.isfinite(hi_a))):
        raise ValueError(f"{func}: box corners must be finite")
    bad = np.flatnonzero(np.any(lo_a > hi_a, axis=1))
    if bad.size:
        raise ValueError(f"{func}: box {int(bad[0])} has lo > hi ({lo_a[bad[0]]} > {hi_a[bad[0]]})")
    return lo_a, hi_a


def sort_pairs(pairs: np.ndarray) -> np.ndarray:
    """(k, 2) int64 pairs with i < j, rows in lexicographic order."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    pairs = np.sort(pairs, axis=1)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    return np.ascontiguousarray(pairs[order])


@njit(cache=True)
def boxes_overlap(lo, hi, i, j):  # pragma: no cover
    """Closed-interval overlap on all three axes: lo_i ≤ hi_j and lo_j ≤ hi_i per axis."""
    for a in range(3):
        if lo[i, a] > hi[j, a] or lo[j, a] > hi[i, a]:
            return False
    return True


@njit(cache=True)
def push_pair(buf, k, i, j):  # pragma: no cover
    """Write pair (min, max) at row k of ``buf``, doubling the buffer when it is full."""
    if k == buf.shape[0]:
        bigger = np.empty((2 * buf.shape[0], 2), np.int64)
        bigger[:k] = buf[:k]
        buf = bigger
    if i < j:
        buf[k, 0] = i
        buf[k, 1] = j
    else:
        buf[k, 0] = j
        buf[k, 1] = i
    return buf


@njit(cache=True)
def brute_kernel(lo, hi, counters):  # pragma: no cover
    """Every pair i < j once; counters[0] += box tests made. Returns (k, 2) pairs."""
    n = lo.shape[0]
    buf = np.empty((max(16, n), 2), np.int64)
    k = 0
    tests = 0
    for i in range(n):
        for j in range(i + 1, n):
            tests += 1
            if boxes_overlap(lo, hi, i, j):
                buf = push_pair(buf, k, i, j)
                k += 1
    counters[0] += tests
    return buf[:k]


def brute_force(lo: ArrayLike, hi: ArrayLike) -> BroadPhaseResult:
    """All overlapping pairs by testing every pair: n(n − 1)/2 tests.

    Args:
        lo: (n, 3) world-space minimum corners.
        hi: (n, 3) world-space maximum corners.

    Returns:
        BroadPhaseResult with ``tests = n(n − 1)/2``.
    """
    lo_a, hi_a = check_boxes(lo, hi, "brute_force")
    counters = np.zeros(1, np.int64)
    pairs = brute_kernel(lo_a, hi_a, counters)
    return BroadPhaseResult(np.ascontiguousarray(pairs), int(counters[0]), 0, "brute")
