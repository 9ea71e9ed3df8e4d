"""Sweep-and-prune (notes: "Broad phase : Sweep-and-prune").

Each box projects to an interval [lo_a, hi_a] on every axis a. Two boxes overlap exactly when
their intervals overlap on all three axes, so one 3D test becomes three 1D tests. The class
keeps, per axis it may sweep (the fixed sweep axis, or all three when it picks the axis each
frame), the 2n interval endpoints in sorted order between frames:

    values[a]: (2n,) float64 endpoint coordinates, ascending;
    codes[a]:  (2n,) int64 endpoint codes: box b's minimum is b, its maximum is n + b.

Endpoints sort by (value, code): at equal values minima come before maxima, which makes the
intervals closed (touching boxes overlap), and ties are broken by box index, so the order is a
total order and an incrementally maintained list equals a freshly sorted one exactly.

Each frame:
  1. refresh the endpoint values from the new boxes, in the old order;
  2. re-sort each list by insertion sort. Objects move little between frames (temporal
     coherence), so the list is nearly sorted and insertion sort costs O(n + swaps); a
     teleport frame costs up to O(n²) swaps. The swaps are counted;
  3. sweep one axis: walk its endpoints keeping the set of open intervals; at the minimum of
     box i, test i against every open box on the two other axes (one box test each) and
     report the pairs that overlap there too; at a maximum, close the box.

The sweep makes k₁ box tests, k₁ the number of pairs overlapping on the sweep axis: O(n + k₁)
(the notes' O(n log n + k) with the sort made O(n) by coherence). When every box overlaps
every other on the sweep axis (a clustered scene), k₁ = n(n − 1)/2: as bad as brute force.
Choosing the axis with the largest variance of box centres (``axis=None``, Ericson,
Real-Time Collision Detection §7.5.2) avoids that case when another axis spreads the boxes.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from rtgp_lab.collision.boxes import BroadPhaseResult, check_boxes, push_pair, sort_pairs


@njit(cache=True)
def refresh_values(values, codes, lo, hi, axis):  # pragma: no cover
    """Step 1: values[e] = the current coordinate of endpoint codes[e], order unchanged."""
    n = lo.shape[0]
    for e in range(codes.shape[0]):
        c = codes[e]
        if c < n:
            values[e] = lo[c, axis]
        else:
            values[e] = hi[c - n, axis]


@njit(cache=True)
def insertion_sort(values, codes):  # pragma: no cover
    """Step 2: sort (values, codes) in place by (value, code); return the number of swaps."""
    swaps = 0
    for i in range(1, values.shape[0]):
        v = values[i]
        c = codes[i]
        j = i - 1
        # Shift every endpoint that should come after (v, c) one place to the right.
        while j >= 0 and (values[j] > v or (values[j] == v and codes[j] > c)):
            values[j + 1] = values[j]
            codes[j + 1] = codes[j]
            j -= 1
            swaps += 1
        values[j + 1] = v
        codes[j + 1] = c
    return swaps


@njit(cache=True)
def sweep(codes, lo, hi, axis, counters):  # pragma: no cover
    """Step 3: the pairs overlapping on all axes; counters[0] += box tests. Returns (k, 2)."""
    n = lo.shape[0]
    other1 = (axis + 1) % 3
    other2 = (axis + 2) % 3
    active = np.empty(n, np.int64)  # the open intervals, in no particular order
    where = np.empty(n, np.int64)  # where[b]: position of box b in ``active``
    m = 0
    buf = np.empty((max(16, n), 2), np.int64)
    k = 0
    tests = 0
    for e in range(codes.shape[0]):
        c = codes[e]
        if c < n:
            # Minimum of box c: it overlaps every open box on this axis; test the other two.
            for t in range(m):
                b = active[t]
                tests += 1
                if (
                    lo[c, other1] <= hi[b, other1]
                    and lo[b, other1] <= hi[c, other1]
                    and lo[c, other2] <= hi[b, other2]
                    and lo[b, other2] <= hi[c, other2]
                ):
                    buf = push_pair(buf, k, b, c)
                    k += 1
            active[m] = c
            where[c] = m
            m += 1
        else:
            # Maximum of box c - n: close it (swap-remove from the open set).
            b = c - n
            t = where[b]
            m -= 1
            last = active[m]
            active[t] = last
            where[last] = t
    counters[0] += tests
    return buf[:k]


def largest_variance_axis(lo: np.ndarray, hi: np.ndarray) -> int:
    """The axis along which the box centres spread most (0 for fewer than two boxes)."""
    if lo.shape[0] < 2:
        return 0
    return int(np.argmax(np.var(0.5 * (lo + hi), axis=0)))


class SweepAndPrune:
    """Sweep-and-prune with endpoint lists kept sorted between frames.

    Args:
        axis: the sweep axis (0, 1, 2), or None to pick each frame the axis with the largest
            variance of box centres. With None all three lists are kept sorted, so the axis
            can change from frame to frame without a fresh sort; with a fixed axis only its
            list is (sorting the others would be wasted swaps).

    Attributes:
        values, codes: axis -> (2n,) sorted endpoint values and codes (module docstring).

    Use ``update(lo, hi)`` once per frame. The first call (or a call with a different number
    of boxes) sorts from scratch with a library sort and reports 0 swaps; later calls re-sort
    the previous order by insertion sort and report its swaps.
    """

    def __init__(self, axis: int | None = 0) -> None:
        if axis is not None and axis not in (0, 1, 2):
            raise ValueError(f"SweepAndPrune: axis must be 0, 1, 2 or None, got {axis!r}")
        self.axis = axis
        self.axes: tuple[int, ...] = (0, 1, 2) if axis is None else (axis,)
        self.values: dict[int, np.ndarray] = {}
        self.codes: dict[int, np.ndarray] = {}
        self.frames = 0

    @property
    def n(self) -> int:
        """Number of boxes in the lists (0 before the first update)."""
        return self.codes[self.axes[0]].shape[0] // 2 if self.codes else 0

    def _initialize(self, lo: np.ndarray, hi: np.ndarray) -> None:
        n = lo.shape[0]
        codes = np.arange(2 * n, dtype=np.int64)
        for a in self.axes:
            values = np.concatenate([lo[:, a], hi[:, a]])
            order = np.lexsort((codes, values))  # by value, then code
            self.values[a] = np.ascontiguousarray(values[order])
            self.codes[a] = np.ascontiguousarray(codes[order])

    def update(self, lo: ArrayLike, hi: ArrayLike) -> BroadPhaseResult:
        """Re-sort the endpoint lists for this frame's boxes and sweep.

        Args:
            lo: (n, 3) world-space minimum corners, box b in row b every frame.
            hi: (n, 3) world-space maximum corners.

        Returns:
            BroadPhaseResult: the overlapping pairs, the sweep's box tests, the swaps.
        """
        lo_a, hi_a = check_boxes(lo, hi, "SweepAndPrune.update")
        swaps = 0
        if self.frames == 0 or lo_a.shape[0] != self.n:
            self._initialize(lo_a, hi_a)
        else:
            for a in self.axes:
                refresh_values(self.values[a], self.codes[a], lo_a, hi_a, a)
                swaps += int(insertion_sort(self.values[a], self.codes[a]))
        self.frames += 1
        axis = largest_variance_axis(lo_a, hi_a) if self.axis is None else self.axis
        counters = np.zeros(1, np.int64)
        pairs = sweep(self.codes[axis], lo_a, hi_a, axis, counters)
        return BroadPhaseResult(sort_pairs(pairs), int(counters[0]), swaps, "sap")
