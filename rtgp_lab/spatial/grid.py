"""The hashed uniform grid (notes: "Uniform grid").

Space is cut into cubic cells of side ``cell_size``; cell (i, j, k) = floor((x − origin)/size).
A primitive is registered in every cell its (padded) box overlaps. Cells are not stored
densely but in a hash table (Teschner et al. 2003, so the grid could be unbounded): entries
(cell, primitive) sorted by hash(cell) into buckets. A bucket may hold entries of other
cells with the same hash; lookups compare the stored cell and count every entry scanned.

    grid = HashGrid.build(lo, hi, cell_size=None)       default size: mean primitive extent
    grid.overlap(lo, hi)      primitives overlapping a box: the cells it covers
    grid.ray_cast(o, d)       3D-DDA through the cells along each ray

Shapes: lo, hi (n, 3); entry_cell (E, 3) int64; entry_prim (E,) int64; bucket_start
(table_size + 1,) int64 (bucket h is entries bucket_start[h] : bucket_start[h + 1]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.overlaps import aabb_aabb
from rtgp_lab.spatial import _kernels as k
from rtgp_lab.spatial.boxtree import (
    BoxHits,
    RayHits,
    _rays,
    collect_ray_hits,
    no_ray_hits,
    prim_ray_test,
    scene_pad,
)
from rtgp_lab.spatial.subdivide import _boxes

# Teschner's primes, as in _kernels.grid_hash.
_PRIMES = np.array([73856093, 19349663, 83492791], dtype=np.int64)


def cell_hash(cells: np.ndarray, mask: int) -> np.ndarray:
    """(E, 3) int64 cells -> (E,) bucket indices, wrapping int64 arithmetic like the kernel."""
    c = cells * _PRIMES
    return (c[:, 0] ^ c[:, 1] ^ c[:, 2]) & mask


@dataclass(frozen=True, eq=False)
class HashGrid:
    """A hashed uniform grid over primitive boxes (module docstring)."""

    origin: np.ndarray  # (3,) world position of the corner of cell (0, 0, 0)
    cell_size: float
    index_lo: np.ndarray  # (3,) int64 smallest occupied cell index per axis
    index_hi: np.ndarray  # (3,) int64 largest
    bucket_start: np.ndarray
    entry_cell: np.ndarray
    entry_prim: np.ndarray
    prim_lo: np.ndarray
    prim_hi: np.ndarray
    triangles: np.ndarray | None
    pad: float

    @classmethod
    def build(
        cls,
        lo: ArrayLike,
        hi: ArrayLike,
        cell_size: float | None = None,
        triangles: ArrayLike | None = None,
    ) -> HashGrid:
        """Register (n, 3) boxes; ``cell_size`` defaults to the mean of their largest sides
        (at least the padding, and at least the scene's extent over ∛(64 n)), so that a
        primitive covers a few cells and the index range stays bounded."""
        lo_, hi_ = _boxes(lo, hi, "HashGrid.build")
        pad = scene_pad(lo_, hi_)
        cell_size_given = cell_size
        if cell_size is None:
            cell_size = float((hi_ - lo_).max(axis=1).mean()) if len(lo_) else 1.0
        size = max(float(cell_size), 1e3 * pad, np.finfo(np.float64).tiny)
        origin = lo_.min(axis=0) if len(lo_) else np.zeros(3)
        if cell_size_given is None and len(lo_):
            # Points and slivers would make the mean side tiny against the scene: keep the
            # grid's index range at most ~64 cells per primitive, so that a query box (which
            # walks the cells it spans) and the build stay bounded.
            extent = float((hi_.max(axis=0) - origin).max())
            size = max(size, extent / np.ceil((64.0 * len(lo_)) ** (1.0 / 3.0)))
        first = np.floor((lo_ - pad - origin) / size).astype(np.int64)
        last = np.floor((hi_ + pad - origin) / size).astype(np.int64)
        # One entry per (cell, primitive): expand each primitive's index box.
        counts = np.prod(last - first + 1, axis=1)
        prim = np.repeat(np.arange(len(lo_), dtype=np.int64), counts)
        local = np.arange(counts.sum(), dtype=np.int64) - np.repeat(
            np.cumsum(counts) - counts, counts
        )
        span = (last - first + 1)[prim]
        offset = np.stack(
            [
                local % span[:, 0],
                (local // span[:, 0]) % span[:, 1],
                local // (span[:, 0] * span[:, 1]),
            ],
            axis=1,
        )
        cells = first[prim] + offset
        table = 1 << max(int(np.ceil(np.log2(max(2 * len(cells), 2)))), 1)
        h = cell_hash(cells, table - 1)
        order = np.argsort(h, kind="stable")
        bucket_start = np.searchsorted(h[order], np.arange(table + 1)).astype(np.int64)
        index_lo = first.min(axis=0) if len(lo_) else np.zeros(3, dtype=np.int64)
        index_hi = last.max(axis=0) if len(lo_) else np.zeros(3, dtype=np.int64)
        tris = None if triangles is None else np.asarray(triangles, dtype=np.float64)
        return cls(
            origin,
            size,
            index_lo,
            index_hi,
            bucket_start,
            np.ascontiguousarray(cells[order]),
            np.ascontiguousarray(prim[order]),
            lo_,
            hi_,
            tris,
            pad,
        )

    @property
    def n_prims(self) -> int:
        return len(self.prim_lo)

    @property
    def mask(self) -> int:
        return len(self.bucket_start) - 2

    def overlap(self, lo: ArrayLike, hi: ArrayLike) -> BoxHits:
        """Primitives whose boxes overlap [lo, hi]; nodes_visited counts cells looked up."""
        q_lo = np.asarray(lo, dtype=np.float64).reshape(3)
        q_hi = np.asarray(hi, dtype=np.float64).reshape(3)
        c_lo = np.floor((q_lo - self.origin) / self.cell_size).astype(np.int64)
        c_hi = np.floor((q_hi - self.origin) / self.cell_size).astype(np.int64)
        c_lo, c_hi = np.maximum(c_lo, self.index_lo), np.minimum(c_hi, self.index_hi)
        if self.n_prims == 0 or np.any(c_lo > c_hi):
            return BoxHits(np.zeros(0, dtype=np.int64), 0, 0)
        cand, visited, _ = k.grid_box_candidates(
            c_lo,
            c_hi,
            self.bucket_start,
            self.entry_cell,
            self.entry_prim,
            self.mask,
            self.n_prims,
        )
        keep = aabb_aabb(self.prim_lo[cand], self.prim_hi[cand], q_lo, q_hi)
        return BoxHits(np.sort(cand[keep]), int(visited), len(cand))

    def ray_cast(
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        t_min: float = 0.0,
        t_max: float = np.inf,
    ) -> RayHits:
        """Every primitive each ray hits and the nearest (as ``BoxTree.ray_cast``);
        nodes_visited counts the cells each ray stepped through."""
        o, d = _rays(origins, directions)
        if self.n_prims == 0:
            return no_ray_hits(len(o))
        ray_ids, prim_ids, cells, _ = k.grid_ray_candidates(
            self.origin,
            self.cell_size,
            self.index_lo,
            self.index_hi,
            self.bucket_start,
            self.entry_cell,
            self.entry_prim,
            self.mask,
            self.n_prims,
            o,
            d,
            t_min,
            t_max,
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
        return collect_ray_hits(len(o), ray_ids, prim_ids, t, bary, cells)
