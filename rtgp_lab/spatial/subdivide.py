"""Space subdivisions: the octree and the kd-tree / axis-aligned BSP (notes: "Octrees",
"Binary Space Partitioning Trees", "Axis-Aligned BSP").

Both cut space into cells, not the primitives into groups (a BVH's way): a primitive that a
cutting plane crosses goes to both sides (the notes' "assign that to both nodes"), so it may
sit in several leaves; the queries report it once (mailboxing, see ``_kernels``). Stored as
box trees (``boxtree``) whose node boxes are the cells.

    octree = Octree.build(lo, hi, max_items=8, max_depth=8)
    kd = KdTree.build(lo, hi, split="sah")          or split="middle"

Octree: a cube around the scene, split into its 8 octants wherever a cell holds more than
``max_items`` primitives (up to ``max_depth``, and unless its primitives would land in more
than ``MAX_OCTANTS_PER_PRIM`` octants each on average). Kd-tree: one axis-aligned plane per node, on
the axis and at the position chosen by the SAH (cost C_t + C_i (A_L N_L + A_R N_R)/A, with
the empty-space bonus that makes it cut off empty space "just at the beginning of the group
of triangles") or at the middle of the cell's longest axis.

Assignment at a plane x_a = s is by the primitive's (padded) box: left when lo_a < s, right
when hi_a > s, and a box flat on the plane (lo_a = hi_a = s) left. Every point of a primitive
inside a node's cell is then inside one of the children it was given to, so a query touching
the primitive reaches a leaf that holds it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.spatial.boxtree import BoxTree, scene_pad

KD_SPLITS = ("sah", "middle")
#: An octree cell is split only if its primitives then land in at most this many octants
#: each on average; beyond that they span the cell (large or overlapping primitives), and
#: splitting would copy them into every child down to the maximum depth (8^depth nodes).
MAX_OCTANTS_PER_PRIM = 4


def _boxes(lo: ArrayLike, hi: ArrayLike, func: str) -> tuple[np.ndarray, np.ndarray]:
    lo_ = np.ascontiguousarray(np.asarray(lo, dtype=np.float64).reshape(-1, 3))
    hi_ = np.ascontiguousarray(np.asarray(hi, dtype=np.float64).reshape(-1, 3))
    if lo_.shape != hi_.shape or np.any(lo_ > hi_) or not np.all(np.isfinite(lo_ + hi_)):
        raise ValueError(f"{func}: lo and hi must be finite (n, 3) boxes with lo <= hi")
    return lo_, hi_


def sides(plo: np.ndarray, phi: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Which primitives (boxes [plo, phi] on one axis) go below and above the plane at s."""
    below = (plo < s) | ((plo == s) & (phi == s))
    return below, phi > s


class _Builder:
    """Nodes appended as they are created: parents before children, siblings consecutive."""

    def __init__(self) -> None:
        self.table: list[list[int]] = []  # child_first, child_count, item_start, item_count
        self.cells: list[tuple[np.ndarray, np.ndarray]] = []
        self.items: list[int] = []

    def new(self, count: int) -> int:
        first = len(self.table)
        self.table += [[-1, 0, 0, 0] for _ in range(count)]
        self.cells += [(np.zeros(3), np.zeros(3))] * count
        return first

    def leaf(self, node: int, prims: np.ndarray) -> None:
        self.table[node] = [-1, 0, len(self.items), len(prims)]
        self.items += prims.tolist()

    def arrays(self) -> dict[str, np.ndarray]:
        t = np.array(self.table, dtype=np.int64).reshape(-1, 4)
        return {
            "node_lo": np.array([c[0] for c in self.cells]).reshape(-1, 3),
            "node_hi": np.array([c[1] for c in self.cells]).reshape(-1, 3),
            "child_first": np.ascontiguousarray(t[:, 0]),
            "child_count": np.ascontiguousarray(t[:, 1]),
            "item_start": np.ascontiguousarray(t[:, 2]),
            "item_count": np.ascontiguousarray(t[:, 3]),
            "items": np.array(self.items, dtype=np.int64),
        }


@dataclass(frozen=True, eq=False)
class Octree(BoxTree):
    """An octree over primitive boxes; node boxes are the (cubic) cells."""

    max_items: int = 8
    max_depth: int = 8

    @classmethod
    def build(
        cls,
        lo: ArrayLike,
        hi: ArrayLike,
        max_items: int = 8,
        max_depth: int = 8,
        triangles: ArrayLike | None = None,
    ) -> Octree:
        """Build over (n, 3) boxes; ``triangles`` (n, 3, 3) makes queries test triangles."""
        lo_, hi_ = _boxes(lo, hi, "Octree.build")
        pad = scene_pad(lo_, hi_)
        plo, phi = lo_ - pad, hi_ + pad
        b = _Builder()
        root = b.new(1)
        if len(lo_):
            centre = (plo.min(axis=0) + phi.max(axis=0)) / 2
            half = max(float((phi.max(axis=0) - plo.min(axis=0)).max()) / 2, pad)
            work = [(root, centre - half, centre + half, np.arange(len(lo_)), 0)]
        else:
            b.cells[root] = (np.zeros(3), np.zeros(3))
            work = []
        bits = (np.arange(8)[:, None] >> np.arange(3)) & 1  # child k: high half on axis a
        while work:
            node, c_lo, c_hi, prims, depth = work.pop()
            b.cells[node] = (c_lo, c_hi)
            if len(prims) <= max_items or depth >= max_depth:
                b.leaf(node, prims)
                continue
            mid = (c_lo + c_hi) / 2
            below, above = zip(
                *(sides(plo[prims, a], phi[prims, a], mid[a]) for a in range(3)), strict=True
            )
            groups = []
            for k in range(8):
                mask = np.ones(len(prims), dtype=bool)
                for a in range(3):
                    mask &= above[a] if bits[k, a] else below[a]
                groups.append(prims[mask])
            if sum(len(g) for g in groups) > MAX_OCTANTS_PER_PRIM * len(prims):
                b.leaf(node, prims)  # the primitives span the cell: splitting only copies them
                continue
            first = b.new(8)
            b.table[node] = [first, 8, 0, 0]
            for k in range(8):
                k_lo = np.where(bits[k] == 1, mid, c_lo)
                k_hi = np.where(bits[k] == 1, c_hi, mid)
                work.append((first + k, k_lo, k_hi, groups[k], depth + 1))
        tris = None if triangles is None else np.asarray(triangles, dtype=np.float64)
        return cls(
            **b.arrays(),
            prim_lo=lo_,
            prim_hi=hi_,
            triangles=tris,
            pad=pad,
            max_items=max_items,
            max_depth=max_depth,
        )


def _surface(lo: np.ndarray, hi: np.ndarray) -> float:
    e = hi - lo
    return float(2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]))


def _sah_plane(
    plo: np.ndarray, phi: np.ndarray, c_lo: np.ndarray, c_hi: np.ndarray, costs: tuple[float, ...]
) -> tuple[float, int, float]:
    """(cost, axis, position) of the cheapest plane through a box face inside the cell.

    For a plane x_a = s: N_L = #(lo_a < s), N_R = #(hi_a > s) (``sides``), the child cells'
    areas A_L, A_R, and cost = C_t + C_i·b·(A_L N_L + A_R N_R)/A, where b = 1 − empty_bonus
    when a side is empty. A plane must make progress: an empty side (cutting off empty space),
    or both sides smaller than the node; without that rule the SAH keeps shaving slivers off a
    cluster of triangles around a shared vertex, whose tiny areas make every sliver look cheap.
    """
    traversal, intersect, empty_bonus = costs
    m = len(plo)
    e = c_hi - c_lo
    area = _surface(c_lo, c_hi)
    if area <= 0:
        return (np.inf, -1, 0.0)
    cand = np.concatenate([plo, phi])  # (2m, 3) the box faces, as candidate positions
    sorted_lo, sorted_hi = np.sort(plo, axis=0), np.sort(phi, axis=0)
    n_left = np.stack([np.searchsorted(sorted_lo[:, a], cand[:, a], "left") for a in range(3)], 1)
    n_right = m - np.stack(
        [np.searchsorted(sorted_hi[:, a], cand[:, a], "right") for a in range(3)], 1
    )
    cross = np.array([e[1] * e[2], e[2] * e[0], e[0] * e[1]])  # face area normal to each axis
    perimeter = np.array([e[1] + e[2], e[2] + e[0], e[0] + e[1]])
    a_left = 2 * (cross + (cand - c_lo) * perimeter)
    a_right = 2 * (cross + (c_hi - cand) * perimeter)
    empty = (n_left == 0) | (n_right == 0)
    bonus = np.where(empty, 1 - empty_bonus, 1.0)
    cost = traversal + intersect * bonus * (a_left * n_left + a_right * n_right) / area
    inside = (cand > c_lo) & (cand < c_hi)
    progress = ((n_left < m) & (n_right < m)) | empty
    cost = np.where(inside & progress, cost, np.inf)
    i, a = np.unravel_index(int(np.argmin(cost)), cost.shape)
    if not np.isfinite(cost[i, a]):
        return (np.inf, -1, 0.0)
    return (float(cost[i, a]), int(a), float(cand[i, a]))


@dataclass(frozen=True, eq=False)
class KdTree(BoxTree):
    """A kd-tree (axis-aligned BSP); ``axis`` and ``position`` (N,) give each inner node's
    plane x_axis = position (−1 and NaN at leaves)."""

    axis: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    position: np.ndarray = field(default_factory=lambda: np.zeros(0))
    split: str = "sah"

    @classmethod
    def build(
        cls,
        lo: ArrayLike,
        hi: ArrayLike,
        split: str = "sah",
        leaf_size: int = 4,
        max_depth: int = 24,
        traversal_cost: float = 1.0,
        intersect_cost: float = 2.0,
        empty_bonus: float = 0.5,
        triangles: ArrayLike | None = None,
    ) -> KdTree:
        """Build over (n, 3) boxes.

        Args:
            split: "sah" or "middle" (module docstring).
            leaf_size: a cell with at most this many primitives is a leaf.
            max_depth: no deeper leaves (primitives crossing planes multiply with depth).
            traversal_cost, intersect_cost: the SAH's C_t and C_i; a cell becomes a leaf when
                no plane costs less than C_i·N.
            empty_bonus: SAH cost factor 1 − bonus for planes with an empty side.
            triangles: (n, 3, 3) to make queries test triangles.
        """
        lo_, hi_ = _boxes(lo, hi, "KdTree.build")
        if split not in KD_SPLITS:
            raise ValueError(f"KdTree.build: split must be one of {KD_SPLITS}, got {split!r}")
        pad = scene_pad(lo_, hi_)
        plo, phi = lo_ - pad, hi_ + pad
        b = _Builder()
        root = b.new(1)
        axes: dict[int, tuple[int, float]] = {}
        work = []
        if len(lo_):
            work.append((root, plo.min(axis=0), phi.max(axis=0), np.arange(len(lo_)), 0))
        costs = (traversal_cost, intersect_cost, empty_bonus)
        while work:
            node, c_lo, c_hi, prims, depth = work.pop()
            b.cells[node] = (c_lo, c_hi)
            if len(prims) <= leaf_size or depth >= max_depth:
                b.leaf(node, prims)
                continue
            if split == "middle":
                # The middle of the contents' bounds (inside the cell) on their longest axis.
                b_lo = np.maximum(plo[prims].min(axis=0), c_lo)
                b_hi = np.minimum(phi[prims].max(axis=0), c_hi)
                a = int(np.argmax(b_hi - b_lo))
                s = float((b_lo[a] + b_hi[a]) / 2)
            else:
                cost, a, s = _sah_plane(plo[prims], phi[prims], c_lo, c_hi, costs)
                if a < 0 or cost >= intersect_cost * len(prims):
                    b.leaf(node, prims)
                    continue
            below, above = sides(plo[prims, a], phi[prims, a], s)
            shrinks = not below.all() and not above.all()
            empty_cut = split == "sah" and not (below.any() and above.any())
            if not (shrinks or empty_cut):
                b.leaf(node, prims)  # one side keeps every primitive: no progress
                continue
            first = b.new(2)
            b.table[node] = [first, 2, 0, 0]
            axes[node] = (a, s)
            l_hi, r_lo = c_hi.copy(), c_lo.copy()
            l_hi[a], r_lo[a] = s, s
            work.append((first + 1, r_lo, c_hi, prims[above], depth + 1))
            work.append((first, c_lo, l_hi, prims[below], depth + 1))
        arrays = b.arrays()
        axis = np.full(len(b.table), -1, dtype=np.int64)
        position = np.full(len(b.table), np.nan)
        for node, (a, s) in axes.items():
            axis[node], position[node] = a, s
        if len(lo_) == 0:
            arrays["node_lo"], arrays["node_hi"] = np.zeros((1, 3)), np.zeros((1, 3))
        tris = None if triangles is None else np.asarray(triangles, dtype=np.float64)
        return cls(
            **arrays,
            prim_lo=lo_,
            prim_hi=hi_,
            triangles=tris,
            pad=pad,
            axis=axis,
            position=position,
            split=split,
        )
