"""The broad phase: which pairs of bodies are close enough to test further.

    result = broad_phase(lo, hi, method="sap")   # BroadPhaseResult(pairs, tests, swaps, ...)

Shapes: lo, hi (n, 3) float64 world-space AABB corners; pairs (k, 2) int64, i < j, sorted
lexicographically. Intervals are closed (touching boxes overlap). All methods return exactly
the same pairs; they differ in the box tests they make (notes: "Collision Detection"):

    brute   n(n − 1)/2 tests, always (boxes.py);
    sap     sweep-and-prune, O(n + k₁) with k₁ the pairs overlapping on the sweep axis
            (sap.py); the function form sorts from scratch, a ``SweepAndPrune`` kept between
            frames re-sorts by insertion sort;
    grid    hashed uniform grid, tests only boxes sharing a cell (grid.py).
"""

from __future__ import annotations

from typing import Literal

from numpy.typing import ArrayLike

from rtgp_lab.collision.boxes import BroadPhaseResult, brute_force
from rtgp_lab.collision.grid import hashed_grid
from rtgp_lab.collision.sap import SweepAndPrune

BroadPhaseMethod = Literal["brute", "sap", "grid"]

#: The broad-phase methods, in the order lessons and studies list them.
METHODS: tuple[str, ...] = ("brute", "sap", "grid")


def broad_phase(
    lo: ArrayLike,
    hi: ArrayLike,
    method: BroadPhaseMethod = "brute",
    cell_size: float | None = None,
) -> BroadPhaseResult:
    """The overlapping pairs of n boxes.

    Args:
        lo: (n, 3) world-space minimum corners.
        hi: (n, 3) world-space maximum corners, hi >= lo.
        method: "brute", "sap" (a fresh SweepAndPrune sweeping x) or "grid".
        cell_size: the grid's cell edge in metres (grid only; default the largest box edge).

    Returns:
        BroadPhaseResult(pairs, tests, swaps, method, cell_size).
    """
    if method == "brute":
        return brute_force(lo, hi)
    if method == "sap":
        return SweepAndPrune(axis=0).update(lo, hi)
    if method == "grid":
        return hashed_grid(lo, hi, cell_size)
    raise ValueError(f"broad_phase: method must be one of {', '.join(METHODS)}, got {method!r}")
