"""The one tolerance record of the spatial package."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SpatialTolerances:
    """Thresholds used by ``rtgp_lab.spatial``.

    Attributes:
        pad: traversal is made conservative by growing every node box (BVH), cell (octree,
            kd-tree) and primitive registration (grid, octree, kd-tree) by this times the
            scene's extent (its largest side, at least 1). A ray/box slab test in float64
            errs by a few ulps of the coordinates (~1e-16 of the extent), and a triangle test
            may accept a ray that passes up to as far outside its edge; 1e-9 covers both with
            six orders of margin and costs no visible extra work. The final primitive tests
            use the exact boxes, so query results equal brute force.
        welzl_contain: a point is on or inside a sphere in Welzl's algorithm when
            |p − c| ≤ r·(1 + this) + this: without it round-off makes the recursion add
            points that are already on the boundary.
    """

    pad: float = 1e-9
    welzl_contain: float = 1e-10


SPATIAL = SpatialTolerances()
