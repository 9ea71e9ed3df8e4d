"""The traversal loops of the spatial structures (numba, written as plain loops).

Every tree (BVH, octree, kd-tree) is stored as a *box tree*: per node its box
``node_lo, node_hi`` (N, 3), its children ``child_first .. child_first + child_count - 1``
(consecutive; child_count 0 for a leaf) and its items ``items[item_start : item_start +
item_count]`` (primitive indices). The kernels only *find candidates*: primitives in the
leaves a query reaches. The exact primitive test (ray/box, ray/triangle, box/box) is then
one vectorized call to ``rtgp_lab.geometry``, the same function brute force uses.

Outputs grow by doubling; counters are arrays indexed per query. With NUMBA_DISABLE_JIT=1
these are ordinary Python functions a debugger can step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Robust slab test (Ize 2013): scaling t_far by 1 + 2γ₃, γ₃ = 3ε/(1 − 3ε), makes the float
# interval contain the exact one.
_EPS = np.finfo(np.float64).eps / 2
_ROBUST = 1.0 + 2.0 * (3.0 * _EPS / (1.0 - 3.0 * _EPS))


@njit(cache=True)
def _grow(buf: np.ndarray, n: int) -> np.ndarray:  # pragma: no cover - numba
    """``buf`` with room for at least one more element after ``n``."""
    if n < len(buf):
        return buf
    bigger = np.empty(2 * len(buf) + 16, dtype=buf.dtype)
    bigger[:n] = buf[:n]
    return bigger


@njit(cache=True)
def ray_box(o, inv, parallel, lo, hi, pad, t_min, t_max):  # pragma: no cover - numba
    """Does the ray (origin o, inverse direction inv) meet the box [lo − pad, hi + pad] at some
    t in [t_min, t_max]? Axes with a zero direction (``parallel``) test the origin instead."""
    t0, t1 = t_min, t_max
    for a in range(3):
        lo_a, hi_a = lo[a] - pad, hi[a] + pad
        if parallel[a]:
            if o[a] < lo_a or o[a] > hi_a:
                return False
            continue
        near = (lo_a - o[a]) * inv[a]
        far = (hi_a - o[a]) * inv[a]
        if near > far:
            near, far = far, near
        far *= _ROBUST
        if near > t0:
            t0 = near
        if far < t1:
            t1 = far
        if t0 > t1:
            return False
    return True


@njit(cache=True)
def tree_ray_candidates(
    node_lo,
    node_hi,
    child_first,
    child_count,
    item_start,
    item_count,
    items,
    n_prims,
    origins,
    directions,
    t_min,
    t_max,
    pad,
):  # pragma: no cover - numba
    """(ray, prim) candidates for every ray: the items of the leaves whose boxes it enters.

    Depth-first with an explicit stack. A primitive stored in several leaves (octree,
    kd-tree) is reported once per ray thanks to a mailbox: ``mailbox[p]`` holds the last ray
    that reported p.

    Returns:
        ray_ids, prim_ids: (k,) candidates; nodes_visited: (n_rays,) box tests made.
    """
    n_rays = origins.shape[0]
    out_ray = np.empty(1024, dtype=np.int64)
    out_prim = np.empty(1024, dtype=np.int64)
    n_out = 0
    nodes_visited = np.zeros(n_rays, dtype=np.int64)
    mailbox = np.full(n_prims, -1, dtype=np.int64)
    stack = np.empty(len(node_lo) + 1, dtype=np.int64)
    inv = np.empty(3)
    parallel = np.empty(3, dtype=np.bool_)
    for r in range(n_rays):
        o = origins[r]
        for a in range(3):
            d = directions[r, a]
            parallel[a] = d == 0.0 or not np.isfinite(1.0 / d)
            inv[a] = 0.0 if parallel[a] else 1.0 / d
        sp = 1
        stack[0] = 0
        while sp > 0:
            sp -= 1
            node = stack[sp]
            nodes_visited[r] += 1
            if not ray_box(o, inv, parallel, node_lo[node], node_hi[node], pad, t_min, t_max):
                continue
            if child_count[node] > 0:
                for c in range(child_count[node]):
                    stack[sp] = child_first[node] + c
                    sp += 1
                continue
            for k in range(item_start[node], item_start[node] + item_count[node]):
                p = items[k]
                if mailbox[p] == r:
                    continue
                mailbox[p] = r
                out_ray = _grow(out_ray, n_out)
                out_prim = _grow(out_prim, n_out)
                out_ray[n_out] = r
                out_prim[n_out] = p
                n_out += 1
    return out_ray[:n_out].copy(), out_prim[:n_out].copy(), nodes_visited


@njit(cache=True)
def boxes_overlap(a_lo, a_hi, b_lo, b_hi, pad):  # pragma: no cover - numba
    """Closed AABB overlap of [a_lo − pad, a_hi + pad] and [b_lo, b_hi]."""
    for a in range(3):
        if a_lo[a] - pad > b_hi[a] or b_lo[a] > a_hi[a] + pad:
            return False
    return True


@njit(cache=True)
def tree_box_candidates(
    node_lo,
    node_hi,
    child_first,
    child_count,
    item_start,
    item_count,
    items,
    n_prims,
    q_lo,
    q_hi,
    pad,
):  # pragma: no cover - numba
    """Primitives in the leaves whose boxes overlap the query box; (candidates, nodes visited)."""
    out = np.empty(256, dtype=np.int64)
    n_out = 0
    visited = 0
    seen = np.zeros(n_prims, dtype=np.bool_)
    stack = np.empty(len(node_lo) + 1, dtype=np.int64)
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = stack[sp]
        visited += 1
        if not boxes_overlap(node_lo[node], node_hi[node], q_lo, q_hi, pad):
            continue
        if child_count[node] > 0:
            for c in range(child_count[node]):
                stack[sp] = child_first[node] + c
                sp += 1
            continue
        for k in range(item_start[node], item_start[node] + item_count[node]):
            p = items[k]
            if not seen[p]:
                seen[p] = True
                out = _grow(out, n_out)
                out[n_out] = p
                n_out += 1
    return out[:n_out].copy(), visited


@njit(cache=True)
def tree_tree_candidates(
    a_lo,
    a_hi,
    a_first,
    a_count,
    a_start,
    a_items_n,
    a_items,
    b_lo,
    b_hi,
    b_first,
    b_count,
    b_start,
    b_items_n,
    b_items,
    pad,
):  # pragma: no cover - numba
    """Simultaneous descent of two box trees: (prim_a, prim_b) candidates from the pairs of
    leaves whose boxes overlap. Of an overlapping pair of inner nodes the one with the larger
    box (sum of extents) is opened; a leaf is opened only against inner nodes of the other.

    Returns:
        prims_a, prims_b: (k,) candidate pairs; node_tests: box/box tests made.
    """
    out_a = np.empty(1024, dtype=np.int64)
    out_b = np.empty(1024, dtype=np.int64)
    n_out = 0
    tests = 0
    cap = 64 + 4 * (len(a_lo) + len(b_lo))
    stack_a = np.empty(cap, dtype=np.int64)
    stack_b = np.empty(cap, dtype=np.int64)
    stack_a[0], stack_b[0] = 0, 0
    sp = 1
    while sp > 0:
        sp -= 1
        na, nb = stack_a[sp], stack_b[sp]
        tests += 1
        if not boxes_overlap(a_lo[na], a_hi[na], b_lo[nb], b_hi[nb], pad):
            continue
        leaf_a, leaf_b = a_count[na] == 0, b_count[nb] == 0
        if leaf_a and leaf_b:
            for i in range(a_start[na], a_start[na] + a_items_n[na]):
                for j in range(b_start[nb], b_start[nb] + b_items_n[nb]):
                    out_a = _grow(out_a, n_out)
                    out_b = _grow(out_b, n_out)
                    out_a[n_out] = a_items[i]
                    out_b[n_out] = b_items[j]
                    n_out += 1
            continue
        size_a = (a_hi[na] - a_lo[na]).sum()
        size_b = (b_hi[nb] - b_lo[nb]).sum()
        open_a = leaf_b or (not leaf_a and size_a >= size_b)
        if sp + 8 >= cap:  # cannot happen for binary trees; keeps the loop safe for others
            bigger_a = np.empty(2 * cap, dtype=np.int64)
            bigger_b = np.empty(2 * cap, dtype=np.int64)
            bigger_a[:sp], bigger_b[:sp] = stack_a[:sp], stack_b[:sp]
            stack_a, stack_b, cap = bigger_a, bigger_b, 2 * cap
        if open_a:
            for c in range(a_count[na]):
                stack_a[sp], stack_b[sp] = a_first[na] + c, nb
                sp += 1
        else:
            for c in range(b_count[nb]):
                stack_a[sp], stack_b[sp] = na, b_first[nb] + c
                sp += 1
    return out_a[:n_out].copy(), out_b[:n_out].copy(), tests


@njit(cache=True)
def grid_hash(i, j, k, mask):  # pragma: no cover - numba
    """Teschner et al. (2003): (i·73856093 xor j·19349663 xor k·83492791) mod table size,
    in wrapping int64 arithmetic (the table size is a power of two, so mod is ``& mask``)."""
    return ((i * 73856093) ^ (j * 19349663) ^ (k * 83492791)) & mask


@njit(cache=True)
def _grid_cell_items(
    cell, bucket_start, entry_cell, entry_prim, mask, stamp, mailbox, out, n_out, counts
):  # pragma: no cover - numba
    """Append the primitives registered in ``cell`` (not yet in ``mailbox`` for ``stamp``);
    counts[0] += entries scanned in the bucket (hash collisions included)."""
    h = grid_hash(cell[0], cell[1], cell[2], mask)
    for e in range(bucket_start[h], bucket_start[h + 1]):
        counts[0] += 1
        c = entry_cell[e]
        if c[0] != cell[0] or c[1] != cell[1] or c[2] != cell[2]:
            continue  # another cell with the same hash
        p = entry_prim[e]
        if mailbox[p] == stamp:
            continue
        mailbox[p] = stamp
        out = _grow(out, n_out)
        out[n_out] = p
        n_out += 1
    return out, n_out


@njit(cache=True)
def grid_box_candidates(
    cell_lo, cell_hi, bucket_start, entry_cell, entry_prim, mask, n_prims
):  # pragma: no cover - numba
    """Primitives registered in the cells [cell_lo, cell_hi] (inclusive integer ranges).

    Returns:
        candidates, cells visited, bucket entries scanned.
    """
    out = np.empty(256, dtype=np.int64)
    n_out = 0
    mailbox = np.full(n_prims, -1, dtype=np.int64)
    counts = np.zeros(1, dtype=np.int64)
    cell = np.empty(3, dtype=np.int64)
    visited = 0
    for i in range(cell_lo[0], cell_hi[0] + 1):
        for j in range(cell_lo[1], cell_hi[1] + 1):
            for k in range(cell_lo[2], cell_hi[2] + 1):
                cell[0], cell[1], cell[2] = i, j, k
                visited += 1
                out, n_out = _grid_cell_items(
                    cell,
                    bucket_start,
                    entry_cell,
                    entry_prim,
                    mask,
                    0,
                    mailbox,
                    out,
                    n_out,
                    counts,
                )
    return out[:n_out].copy(), visited, counts[0]


@njit(cache=True)
def grid_ray_candidates(
    origin_grid,
    size,
    index_lo,
    index_hi,
    bucket_start,
    entry_cell,
    entry_prim,
    mask,
    n_prims,
    origins,
    directions,
    t_min,
    t_max,
):  # pragma: no cover - numba
    """3D-DDA (Amanatides & Woo 1987) through the occupied index range of a hashed grid.

    The ray is clipped to the grid's box, starts in the cell of its entry point and steps
    each time into the neighbour across the nearest cell wall; the wall parameters are
    recomputed from the cell index at every step (not accumulated), so they do not drift.

    Returns:
        ray_ids, prim_ids: (k,) candidates; cells_visited, entries_scanned: (n_rays,).
    """
    n_rays = origins.shape[0]
    out_r = np.empty(1024, dtype=np.int64)
    out_p = np.empty(1024, dtype=np.int64)
    n_out = 0
    cells_visited = np.zeros(n_rays, dtype=np.int64)
    scanned = np.zeros(n_rays, dtype=np.int64)
    mailbox = np.full(n_prims, -1, dtype=np.int64)
    counts = np.zeros(1, dtype=np.int64)
    found = np.empty(64, dtype=np.int64)
    cell = np.empty(3, dtype=np.int64)
    step = np.empty(3, dtype=np.int64)
    box_lo = origin_grid + index_lo * size
    box_hi = origin_grid + (index_hi + 1) * size
    for r in range(n_rays):
        o, d = origins[r], directions[r]
        # Clip the ray to the grid's box (slabs).
        t0, t1 = t_min, t_max
        for a in range(3):
            if d[a] == 0.0:
                if o[a] < box_lo[a] or o[a] > box_hi[a]:
                    t0, t1 = 1.0, 0.0
                continue
            near = (box_lo[a] - o[a]) / d[a]
            far = (box_hi[a] - o[a]) / d[a]
            if near > far:
                near, far = far, near
            t0, t1 = max(t0, near), min(t1, far * _ROBUST)
        if t0 > t1:
            continue
        for a in range(3):
            x = o[a] + t0 * d[a]
            cell[a] = min(
                max(np.int64(np.floor((x - origin_grid[a]) / size)), index_lo[a]), index_hi[a]
            )
            step[a] = 1 if d[a] > 0 else (-1 if d[a] < 0 else 0)
        counts[0] = 0
        while True:
            cells_visited[r] += 1
            found, n_found = _grid_cell_items(
                cell, bucket_start, entry_cell, entry_prim, mask, r, mailbox, found, 0, counts
            )
            for f in range(n_found):
                out_r = _grow(out_r, n_out)
                out_p = _grow(out_p, n_out)
                out_r[n_out] = r
                out_p[n_out] = found[f]
                n_out += 1
            # The nearest wall: its parameter from the cell index, per axis.
            axis, t_wall = -1, np.inf
            for a in range(3):
                if step[a] == 0:
                    continue
                wall = origin_grid[a] + (cell[a] + (1 if step[a] > 0 else 0)) * size
                t_a = (wall - o[a]) / d[a]
                if t_a < t_wall:
                    axis, t_wall = a, t_a
            if axis < 0 or t_wall > t1:
                break
            cell[axis] += step[axis]
            if cell[axis] < index_lo[axis] or cell[axis] > index_hi[axis]:
                break
        scanned[r] = counts[0]
    return out_r[:n_out].copy(), out_p[:n_out].copy(), cells_visited, scanned
