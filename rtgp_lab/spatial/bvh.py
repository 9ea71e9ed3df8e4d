"""Bounding volume hierarchies over boxes or triangles (notes: "Bounding Volume Hierarchies").

    bvh = BVH.build(lo, hi)                              top-down, SAH, 4 per leaf
    bvh = BVH.build(lo, hi, method="bottom-up")          agglomerative, nearest pairs
    bvh = BVH.from_triangles(tris)                       boxes of the triangles
    hits = bvh.ray_cast(origins, directions)             nearest hit and all hits, with work
    bvh.overlap(lo, hi); bvh.overlap_bvh(other); bvh.nearest(p)
    bvh_pairs(a, b, transform_b_to_a)                    (k, 2) primitive pairs (narrow phase)

Shapes: lo, hi (n, 3) primitive boxes; triangles (n, 3, 3). The nodes are the box-tree arrays
of ``boxtree`` in the notes' terms: ``node_lo``, ``node_hi``, ``left``, ``right`` (−1 in a
leaf; right = left + 1), ``start``, ``count`` (a leaf's primitives are
``items[start : start + count]``). Parents precede their children; node 0 is the root.

Top-down: split the primitives of a node in two by their centroids, on the axis and at the
position that minimise the surface area heuristic (SAH: cost ∝ A_L·N_L + A_R·N_R, the
expected number of primitive tests for a random ray), or at the median of the longest axis;
recurse until at most ``leaf_size`` remain. Bottom-up: start with one cluster per primitive
and repeatedly merge the pair whose union box has the smallest surface area, then cut the
tree into leaves of at most ``leaf_size``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.overlaps import aabb_aabb
from rtgp_lab.spatial import _kernels as k
from rtgp_lab.spatial.boxtree import BoxTree, PairHits, scene_pad

METHODS = ("top-down", "bottom-up")
SPLITS = ("sah", "median")


def surface_area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """2(xy + yz + zx) of boxes (..., 3)."""
    e = hi - lo
    return 2.0 * (e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0])


def transform_boxes(
    a_from_b: ArrayLike, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """AABBs in space a of boxes given in space b (Arvo 1990): centre c' = M c + t, half size
    h' = |M| h (entrywise absolute value of the linear part M), for an affine a_from_b."""
    m = np.asarray(a_from_b, dtype=np.float64)
    c, h = (lo + hi) / 2, (hi - lo) / 2
    c2 = c @ m[:3, :3].T + m[:3, 3]
    h2 = h @ np.abs(m[:3, :3]).T
    return c2 - h2, c2 + h2


def _split(cent: np.ndarray, lo: np.ndarray, hi: np.ndarray, split: str) -> tuple[np.ndarray, int]:
    """A permutation of a node's primitives and the size of the left part."""
    m = len(cent)
    if split == "median":
        axis = int(np.argmax(cent.max(axis=0) - cent.min(axis=0)))
        return np.argsort(cent[:, axis], kind="stable"), m // 2
    best: tuple[float, float, int, np.ndarray] | None = None
    for axis in range(3):
        perm = np.argsort(cent[:, axis], kind="stable")
        lo_s, hi_s = lo[perm], hi[perm]
        # Boxes of the first i+1 and of the last m−i−1 primitives, for every cut i.
        left = surface_area(np.minimum.accumulate(lo_s), np.maximum.accumulate(hi_s))
        right = surface_area(
            np.minimum.accumulate(lo_s[::-1])[::-1], np.maximum.accumulate(hi_s[::-1])[::-1]
        )
        n_left = np.arange(1, m)
        cost = left[:-1] * n_left + right[1:] * (m - n_left)
        # Among (nearly) equal costs take the cut nearest the middle: flat or point-like
        # primitives have zero areas, and the first cut would make the tree a list.
        tie = cost <= cost.min() * (1 + 1e-12)
        i = int(np.argmin(np.where(tie, np.abs(n_left - m / 2), np.inf)))
        key = (float(cost[i]), float(abs(n_left[i] - m / 2)))
        if best is None or key < best[:2]:
            best = (*key, i + 1, perm)
    assert best is not None
    return best[3], best[2]


def _top_down(lo: np.ndarray, hi: np.ndarray, leaf_size: int, split: str) -> dict[str, np.ndarray]:
    n = len(lo)
    cent = (lo + hi) / 2
    order = np.arange(n, dtype=np.int64)
    nodes: list[list[int]] = [[0, 0, 0, 0]]  # child_first, child_count, item_start, item_count
    bounds: list[tuple[np.ndarray, np.ndarray]] = [(np.zeros(3), np.zeros(3))]
    work = [(0, 0, n)]
    while work:
        node, s, e = work.pop()
        idx = order[s:e]
        bounds[node] = (lo[idx].min(axis=0), hi[idx].max(axis=0))
        if e - s <= leaf_size:
            nodes[node] = [-1, 0, s, e - s]
            continue
        perm, mid = _split(cent[idx], lo[idx], hi[idx], split)
        order[s:e] = idx[perm]
        left = len(nodes)
        nodes += [[0, 0, 0, 0], [0, 0, 0, 0]]
        bounds += [bounds[0], bounds[0]]
        nodes[node] = [left, 2, 0, 0]
        work += [(left + 1, s + mid, e), (left, s, s + mid)]
    return _arrays(nodes, bounds, order)


def _arrays(
    nodes: list[list[int]], bounds: list[tuple[np.ndarray, np.ndarray]], order: np.ndarray
) -> dict[str, np.ndarray]:
    table = np.array(nodes, dtype=np.int64).reshape(-1, 4)
    return {
        "node_lo": np.array([b[0] for b in bounds], dtype=np.float64).reshape(-1, 3),
        "node_hi": np.array([b[1] for b in bounds], dtype=np.float64).reshape(-1, 3),
        "child_first": np.ascontiguousarray(table[:, 0]),
        "child_count": np.ascontiguousarray(table[:, 1]),
        "item_start": np.ascontiguousarray(table[:, 2]),
        "item_count": np.ascontiguousarray(table[:, 3]),
        "items": np.asarray(order, dtype=np.int64),
    }


def _bottom_up(lo: np.ndarray, hi: np.ndarray, leaf_size: int) -> dict[str, np.ndarray]:
    """Greedy agglomerative clustering: merge the cheapest pair (smallest union surface area)
    until one cluster is left. Each cluster keeps its best partner and that cost, so a merge
    recomputes only the merged cluster's row and the rows that pointed at the merged pair;
    O(n²) time and O(n) memory."""
    n = len(lo)
    c_lo, c_hi = lo.copy(), hi.copy()
    linked = list(range(n))  # linked-tree node of each cluster; leaves 0..n−1 are primitives
    children: list[tuple[int, int]] = []  # of linked nodes n, n+1, ...
    link_bounds: list[tuple[np.ndarray, np.ndarray]] = []
    active = np.ones(n, dtype=bool)

    def row(i: int) -> np.ndarray:
        cost = surface_area(np.minimum(c_lo, c_lo[i]), np.maximum(c_hi, c_hi[i]))
        cost[~active] = np.inf
        cost[i] = np.inf
        return cost

    best_j = np.zeros(n, dtype=np.int64)
    best_c = np.full(n, np.inf)
    for i in range(n):
        r = row(i)
        best_j[i], best_c[i] = int(np.argmin(r)), float(r.min())
    for _ in range(n - 1):
        i = int(np.argmin(best_c))
        j = int(best_j[i])
        # Merge j into i.
        children.append((linked[i], linked[j]))
        c_lo[i], c_hi[i] = np.minimum(c_lo[i], c_lo[j]), np.maximum(c_hi[i], c_hi[j])
        link_bounds.append((c_lo[i].copy(), c_hi[i].copy()))
        linked[i] = n + len(children) - 1
        active[j], best_c[j] = False, np.inf
        r = row(i)
        best_j[i], best_c[i] = int(np.argmin(r)), float(r.min())
        # The merged cluster may now be the best partner of others; pointers to i or j are stale.
        cost_to_i = r
        better = active & (cost_to_i < best_c)
        best_j[better], best_c[better] = i, cost_to_i[better]
        for s in np.flatnonzero(active & ((best_j == j) | (best_j == i)) & ~better):
            if s == i:
                continue
            rs = row(int(s))
            best_j[s], best_c[s] = int(np.argmin(rs)), float(rs.min())
    root = linked[int(np.flatnonzero(active)[0])] if n else 0
    return _flatten(n, children, link_bounds, root, lo, hi, leaf_size)


def _flatten(
    n: int,
    children: list[tuple[int, int]],
    link_bounds: list[tuple[np.ndarray, np.ndarray]],
    root: int,
    lo: np.ndarray,
    hi: np.ndarray,
    leaf_size: int,
) -> dict[str, np.ndarray]:
    """Linked tree -> box-tree arrays, breadth first (siblings consecutive), cutting every
    subtree of at most ``leaf_size`` primitives into one leaf."""
    size = [1] * n + [0] * len(children)
    for node, (a, b) in enumerate(children, start=n):  # children precede parents
        size[node] = size[a] + size[b]

    def prims_under(node: int) -> list[int]:
        out, stack = [], [node]
        while stack:
            x = stack.pop()
            if x < n:
                out.append(x)
            else:
                stack += [children[x - n][1], children[x - n][0]]
        return out

    def box(node: int) -> tuple[np.ndarray, np.ndarray]:
        return (lo[node], hi[node]) if node < n else link_bounds[node - n]

    nodes: list[list[int]] = [[0, 0, 0, 0]]
    bounds = [box(root)]
    order: list[int] = []
    queue = deque([(root, 0)])
    while queue:
        linked, idx = queue.popleft()
        if linked < n or size[linked] <= leaf_size:
            prims = prims_under(linked)
            nodes[idx] = [-1, 0, len(order), len(prims)]
            order += prims
            continue
        a, b = children[linked - n]
        first = len(nodes)
        nodes += [[0, 0, 0, 0], [0, 0, 0, 0]]
        bounds += [box(a), box(b)]
        nodes[idx] = [first, 2, 0, 0]
        queue += [(a, first), (b, first + 1)]
    return _arrays(nodes, bounds, np.array(order, dtype=np.int64))


def prim_boxes_in(a_from_b: ArrayLike, tree: BoxTree) -> tuple[np.ndarray, np.ndarray]:
    """The primitive boxes of ``tree`` (built in space b) as AABBs in space a: the boxes of the
    transformed triangles when it has triangles (tighter), else ``transform_boxes``."""
    m = np.asarray(a_from_b, dtype=np.float64)
    if tree.triangles is None:
        return transform_boxes(m, tree.prim_lo, tree.prim_hi)
    moved = tree.triangles @ m[:3, :3].T + m[:3, 3]
    return moved.min(axis=1), moved.max(axis=1)


@dataclass(frozen=True, eq=False)
class BVH(BoxTree):
    """A binary BVH in the box-tree layout; build with ``BVH.build`` or ``from_triangles``."""

    method: str = "top-down"

    @classmethod
    def build(
        cls,
        lo: ArrayLike,
        hi: ArrayLike,
        method: str = "top-down",
        leaf_size: int = 4,
        split: str = "sah",
        triangles: ArrayLike | None = None,
    ) -> BVH:
        """Build over primitive boxes.

        Args:
            lo, hi: (n, 3) primitive boxes.
            method: "top-down" or "bottom-up" (module docstring).
            leaf_size: at most this many primitives per leaf (≥ 1).
            split: top-down split rule, "sah" or "median".
            triangles: (n, 3, 3) when the primitives are triangles (ray casts and nearest
                then test the triangles, not their boxes).
        """
        lo_ = np.ascontiguousarray(np.asarray(lo, dtype=np.float64).reshape(-1, 3))
        hi_ = np.ascontiguousarray(np.asarray(hi, dtype=np.float64).reshape(-1, 3))
        if lo_.shape != hi_.shape or np.any(lo_ > hi_) or not np.all(np.isfinite(lo_ + hi_)):
            raise ValueError("BVH.build: lo and hi must be finite (n, 3) boxes with lo <= hi")
        if method not in METHODS or split not in SPLITS or leaf_size < 1:
            raise ValueError(
                f"BVH.build: method in {METHODS}, split in {SPLITS}, leaf_size >= 1; got "
                f"{method!r}, {split!r}, {leaf_size}"
            )
        tris = None if triangles is None else np.asarray(triangles, dtype=np.float64)
        if len(lo_) == 0:
            arrays = _arrays([[-1, 0, 0, 0]], [(np.zeros(3), np.zeros(3))], np.zeros(0))
        elif method == "top-down":
            arrays = _top_down(lo_, hi_, leaf_size, split)
        else:
            arrays = _bottom_up(lo_, hi_, leaf_size)
        return cls(
            **arrays,
            prim_lo=lo_,
            prim_hi=hi_,
            triangles=tris,
            pad=scene_pad(lo_, hi_),
            method=method,
        )

    @classmethod
    def from_triangles(
        cls,
        triangles: ArrayLike,
        method: str = "top-down",
        leaf_size: int = 4,
        split: str = "sah",
    ) -> BVH:
        """Build over the boxes of triangles (n, 3, 3)."""
        tris = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
        return cls.build(tris.min(axis=1), tris.max(axis=1), method, leaf_size, split, tris)

    @property
    def left(self) -> np.ndarray:
        """(N,) index of the left child, −1 for a leaf."""
        return np.where(self.child_count > 0, self.child_first, -1)

    @property
    def right(self) -> np.ndarray:
        """(N,) index of the right child (left + 1), −1 for a leaf."""
        return np.where(self.child_count > 0, self.child_first + 1, -1)

    @property
    def start(self) -> np.ndarray:
        """(N,) first item of a leaf."""
        return self.item_start

    @property
    def count(self) -> np.ndarray:
        """(N,) number of primitives of a leaf (0 for an inner node)."""
        return self.item_count

    def overlap_bvh(self, other: BVH, transform_b_to_a: ArrayLike | None = None) -> PairHits:
        """All (i, j), i a primitive of self and j of ``other``, whose boxes overlap.

        Both trees are descended together from their roots (``_kernels``); only pairs of
        leaves with overlapping boxes are tested primitive by primitive.

        Args:
            other: the second hierarchy, built in its own space b.
            transform_b_to_a: (4, 4) affine a_from_b placing ``other`` in self's space (None:
                the same space). Boxes of b are re-boxed in a's space (``transform_boxes``;
                primitives by ``prim_boxes_in``), which is conservative: a rotated box's
                AABB is larger than the box.
        """
        b_lo, b_hi = other.node_lo, other.node_hi
        pb_lo, pb_hi = other.prim_lo, other.prim_hi
        pad = self.pad + other.pad
        if transform_b_to_a is not None:
            m = np.asarray(transform_b_to_a, dtype=np.float64)
            b_lo, b_hi = transform_boxes(m, b_lo, b_hi)
            pb_lo, pb_hi = prim_boxes_in(m, other)
            pad = self.pad + other.pad * float(np.abs(m[:3, :3]).sum(axis=1).max())
        if self.n_prims == 0 or other.n_prims == 0:
            return PairHits(np.zeros((0, 2), dtype=np.int64), 0, 0)
        ia, ib, node_tests = k.tree_tree_candidates(
            self.node_lo,
            self.node_hi,
            self.child_first,
            self.child_count,
            self.item_start,
            self.item_count,
            self.items,
            np.ascontiguousarray(b_lo),
            np.ascontiguousarray(b_hi),
            other.child_first,
            other.child_count,
            other.item_start,
            other.item_count,
            other.items,
            pad,
        )
        keep = aabb_aabb(self.prim_lo[ia], self.prim_hi[ia], pb_lo[ib], pb_hi[ib])
        pairs = np.stack([ia[keep], ib[keep]], axis=1)
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        return PairHits(pairs.astype(np.int64), int(node_tests), len(ia))


def bvh_pairs(a: BVH, b: BVH, transform_b_to_a: ArrayLike | None = None) -> np.ndarray:
    """The mid phase of mesh/mesh collision: (k, 2) int64 pairs (i, j) of a primitive i of
    ``a`` and j of ``b`` whose boxes overlap, sorted by i then j.

    ``a`` and ``b`` are built in their own model spaces (``BVH.from_triangles``);
    ``transform_b_to_a`` is the (4, 4) affine a_from_b (= inverse(world_from_a) @
    world_from_b), None when both are in one space. Every pair whose boxes overlap in a's
    space is returned (a superset of the triangle pairs that touch); run ``tri_tri`` on them
    for the narrow phase. Work counts: ``a.overlap_bvh(b, m).node_tests`` / ``.prim_tests``.
    """
    return a.overlap_bvh(b, transform_b_to_a).pairs
