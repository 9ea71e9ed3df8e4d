"""The box tree every hierarchy is stored as, its queries, and the query results.

A box tree over n primitives, each given by its AABB (and optionally a triangle):
    node_lo, node_hi: (N, 3) float64 node boxes (BVH: bounds of the contents; octree and
        kd-tree: the cells); node 0 is the root
    child_first, child_count: (N,) int64 children child_first .. child_first + child_count − 1
        (consecutive); child_count = 0 marks a leaf
    item_start, item_count: (N,) int64 a leaf's primitives are items[item_start : + count]
    items: (K,) int64 primitive indices (K > n when a subdivision stores a primitive in
        several leaves)
    prim_lo, prim_hi: (n, 3) float64 primitive boxes; triangles: (n, 3, 3) or None

Queries find candidates by traversal (``_kernels``) and run the exact primitive test with the
``rtgp_lab.geometry`` function brute force would use, so their answers equal brute force's;
every result carries the work done: nodes (or cells) visited and primitive tests made.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.overlaps import aabb_aabb, aabb_distance2, closest_point_triangle
from rtgp_lab.geometry.rays import dot, ray_aabb, ray_triangle_watertight
from rtgp_lab.spatial import _kernels as k
from rtgp_lab.spatial.tolerances import SPATIAL


@dataclass(frozen=True, eq=False)
class RayHits:
    """What a batch of n rays hit.

    Attributes:
        prim: (n,) int64 nearest primitive per ray, −1 for none (ties: lowest index).
        t: (n,) float64 its ray parameter, inf for none.
        barycentrics: (n, 3) at the nearest triangle hit (NaN for none or box primitives).
        pairs: (k, 2) int64 every (ray, primitive) hit in [t_min, t_max], sorted.
        pair_t: (k,) float64 t of each of those hits.
        nodes_visited: (n,) int64 node boxes (or grid cells) tested per ray.
        prim_tests: (n,) int64 exact primitive tests made per ray.
    """

    prim: np.ndarray
    t: np.ndarray
    barycentrics: np.ndarray
    pairs: np.ndarray
    pair_t: np.ndarray
    nodes_visited: np.ndarray
    prim_tests: np.ndarray

    @property
    def tests(self) -> int:
        """All tests made: node boxes plus primitives, over all rays."""
        return int(self.nodes_visited.sum() + self.prim_tests.sum())


@dataclass(frozen=True, eq=False)
class BoxHits:
    """Primitives whose boxes overlap a query box: ``prims`` (k,) sorted; work done."""

    prims: np.ndarray
    nodes_visited: int
    prim_tests: int


@dataclass(frozen=True, eq=False)
class PairHits:
    """(k, 2) pairs (i in a, j in b) whose primitive boxes overlap, sorted; work done."""

    pairs: np.ndarray
    node_tests: int
    prim_tests: int


@dataclass(frozen=True, eq=False)
class NearestHit:
    """The primitive nearest to a point: index (−1 if none), distance, closest point, work."""

    prim: int
    distance: float
    point: np.ndarray
    nodes_visited: int
    prim_tests: int


def prim_ray_test(
    origins: np.ndarray,
    directions: np.ndarray,
    prim_lo: np.ndarray,
    prim_hi: np.ndarray,
    triangles: np.ndarray | None,
    t_min: float,
    t_max: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The exact primitive test on aligned rows: ray/triangle (watertight) when there are
    triangles, else ray/AABB. Returns t (k,) (inf: miss) and barycentrics (k, 3)."""
    if triangles is not None:
        return ray_triangle_watertight(origins, directions, triangles, t_min, t_max)
    t = ray_aabb(origins, directions, prim_lo, prim_hi, t_min, t_max)
    return t, np.full((len(t), 3), np.nan)


def no_ray_hits(n_rays: int) -> RayHits:
    """RayHits of ``n_rays`` rays against an empty structure (nothing visited or tested)."""
    empty = np.zeros(0, dtype=np.int64)
    return collect_ray_hits(
        n_rays, empty, empty, np.zeros(0), np.zeros((0, 3)), np.zeros(n_rays, dtype=np.int64)
    )


def collect_ray_hits(
    n_rays: int,
    ray_ids: np.ndarray,
    prim_ids: np.ndarray,
    t: np.ndarray,
    bary: np.ndarray,
    nodes_visited: np.ndarray,
) -> RayHits:
    """Tested candidates -> RayHits: keep the hits, then the nearest per ray (lowest index
    among equal t)."""
    prim_tests = np.bincount(ray_ids, minlength=n_rays).astype(np.int64)
    hit = np.isfinite(t)
    r, p, th, b = ray_ids[hit], prim_ids[hit], t[hit], bary[hit]
    order = np.lexsort((p, r))
    r, p, th, b = r[order], p[order], th[order], b[order]
    nearest = np.lexsort((p, th, r))
    first = nearest[np.r_[True, r[nearest][1:] != r[nearest][:-1]]] if len(r) else nearest
    prim = np.full(n_rays, -1, dtype=np.int64)
    t_out = np.full(n_rays, np.inf)
    bary_out = np.full((n_rays, 3), np.nan)
    prim[r[first]], t_out[r[first]], bary_out[r[first]] = p[first], th[first], b[first]
    pairs = np.stack([r, p], axis=1).astype(np.int64)
    return RayHits(prim, t_out, bary_out, pairs, th, nodes_visited, prim_tests)


def _rays(origins: ArrayLike, directions: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    o = np.ascontiguousarray(np.asarray(origins, dtype=np.float64).reshape(-1, 3))
    d = np.ascontiguousarray(np.asarray(directions, dtype=np.float64).reshape(-1, 3))
    o, d = np.broadcast_arrays(o, d)
    return np.ascontiguousarray(o), np.ascontiguousarray(d)


def scene_pad(lo: np.ndarray, hi: np.ndarray) -> float:
    """The conservative padding ``SPATIAL.pad`` × the scene's extent (at least 1)."""
    if len(lo) == 0:
        return 0.0
    extent = float(max(np.max(hi.max(axis=0) - lo.min(axis=0)), np.abs(np.r_[lo, hi]).max(), 1))
    return SPATIAL.pad * extent


@dataclass(frozen=True, eq=False)
class BoxTree:
    """A hierarchy in the box-tree layout (module docstring) with its queries."""

    node_lo: np.ndarray
    node_hi: np.ndarray
    child_first: np.ndarray
    child_count: np.ndarray
    item_start: np.ndarray
    item_count: np.ndarray
    items: np.ndarray
    prim_lo: np.ndarray
    prim_hi: np.ndarray
    triangles: np.ndarray | None
    pad: float

    @property
    def n_nodes(self) -> int:
        return len(self.node_lo)

    @property
    def n_prims(self) -> int:
        return len(self.prim_lo)

    def depth(self) -> int:
        """Number of levels (1 for a root leaf)."""
        depth = np.zeros(self.n_nodes, dtype=np.int64)
        depth[0] = 1
        for node in range(self.n_nodes):  # parents come before their children
            first, count = self.child_first[node], self.child_count[node]
            depth[first : first + count] = depth[node] + 1
        return int(depth.max()) if self.n_nodes else 0

    def ray_cast(
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        t_min: float = 0.0,
        t_max: float = np.inf,
    ) -> RayHits:
        """Every primitive each ray hits, and the nearest: ray/triangle (watertight) when the
        tree has triangles, ray/AABB on the primitive boxes otherwise.

        Args:
            origins, directions: (n, 3) or (3,) rays (broadcast against each other).
            t_min, t_max: the ray segment searched.
        """
        o, d = _rays(origins, directions)
        if self.n_prims == 0:
            return no_ray_hits(len(o))
        ray_ids, prim_ids, visited = k.tree_ray_candidates(
            self.node_lo,
            self.node_hi,
            self.child_first,
            self.child_count,
            self.item_start,
            self.item_count,
            self.items,
            self.n_prims,
            o,
            d,
            t_min,
            t_max,
            self.pad,
        )
        tris = None if self.triangles is None else self.triangles[prim_ids]
        t, bary = prim_ray_test(
            o[ray_ids],
            d[ray_ids],
            self.prim_lo[prim_ids],
            self.prim_hi[prim_ids],
            tris,
            t_min,
            t_max,
        )
        return collect_ray_hits(len(o), ray_ids, prim_ids, t, bary, visited)

    def overlap(self, lo: ArrayLike, hi: ArrayLike) -> BoxHits:
        """Primitives whose boxes overlap the closed box [lo, hi] (touching counts)."""
        q_lo = np.asarray(lo, dtype=np.float64).reshape(3)
        q_hi = np.asarray(hi, dtype=np.float64).reshape(3)
        if self.n_prims == 0:
            return BoxHits(np.zeros(0, dtype=np.int64), 0, 0)
        cand, visited = k.tree_box_candidates(
            self.node_lo,
            self.node_hi,
            self.child_first,
            self.child_count,
            self.item_start,
            self.item_count,
            self.items,
            self.n_prims,
            q_lo,
            q_hi,
            self.pad,
        )
        keep = aabb_aabb(self.prim_lo[cand], self.prim_hi[cand], q_lo, q_hi)
        return BoxHits(np.sort(cand[keep]), int(visited), len(cand))

    def nearest(self, point: ArrayLike) -> NearestHit:
        """The primitive nearest to ``point``: its box, or its triangle when the tree has
        triangles (lowest index among equal distances).

        Best-first branch and bound: nodes wait in a priority queue keyed by the distance to
        their box, which bounds the distance to anything inside; a node farther than the best
        primitive found so far is never opened.
        """
        p = np.asarray(point, dtype=np.float64).reshape(3)
        best = (np.inf, -1)
        best_point = np.full(3, np.nan)
        visited = tests = 0
        queue = [(0.0, 0)] if self.n_prims else []
        while queue:
            bound, node = heapq.heappop(queue)
            if bound > best[0]:
                break  # every remaining node is farther
            first, count = int(self.child_first[node]), int(self.child_count[node])
            if count:
                lo = self.node_lo[first : first + count] - self.pad
                hi = self.node_hi[first : first + count] + self.pad
                visited += count
                for c, d2 in enumerate(aabb_distance2(p, lo, hi)):
                    if d2 <= best[0]:
                        heapq.heappush(queue, (float(d2), first + c))
                continue
            start = int(self.item_start[node])
            prims = self.items[start : start + int(self.item_count[node])]
            tests += len(prims)
            d2s, closest = self.prim_distance2(p, prims)
            for prim, d2, q in zip(prims.tolist(), d2s.tolist(), closest, strict=True):
                if (d2, prim) < best:
                    best, best_point = (d2, prim), q
        return NearestHit(best[1], float(np.sqrt(best[0])), best_point, visited + 1, tests)

    def prim_distance2(self, p: np.ndarray, prims: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Squared distances (k,) from p to primitives ``prims`` and the closest points (k, 3)."""
        if self.triangles is not None:
            q = closest_point_triangle(p, self.triangles[prims])
            return dot(q - p, q - p), q
        lo, hi = self.prim_lo[prims], self.prim_hi[prims]
        return aabb_distance2(p, lo, hi), np.clip(p, lo, hi)


def brute_distance2(
    p: np.ndarray, prim_lo: np.ndarray, prim_hi: np.ndarray, triangles: np.ndarray | None
) -> np.ndarray:
    """Squared distance from p to every primitive, the oracle of ``nearest``."""
    if triangles is not None:
        q = closest_point_triangle(p, triangles)
        return dot(q - p, q - p)
    return aabb_distance2(p, prim_lo, prim_hi)
