"""Contacts between triangle meshes from their intersecting triangle pairs (an approximation).

Shapes (h intersecting triangle pairs):
    ta, tb: (h, 3, 3) float64 world-space triangles of A and B (corners as rows).
    segments: (h, 2, 3) the intersection segment of each pair (both ends equal for a
        coplanar pair: the mean of the two centroids).

Two closed surfaces that interpenetrate cross along curves made of the segments in which
their triangles cut each other. From the h intersecting pairs (notes: "Narrow-phase", the
contact "at mesh level"):

    segment   T_a ∩ plane(T_b) and T_b ∩ plane(T_a) are segments on the line
              plane(T_a) ∩ plane(T_b); their common part is the pair's intersection.
    normal    a separating-axis estimate over the features in contact: the candidates are
              the face normals n_a of A's intersecting triangles and −n_b of B's (outward
              normals, turned to point from A to B); with V_A, V_B the corners of those
              triangles, the overlap along a candidate u is
                  d(u) = max_{a ∈ V_A} u·a − min_{b ∈ V_B} u·b     (the deepest vertex),
              and the normal is the candidate of least overlap, d = d(n) the pair's depth.
    points    the segment midpoints p_k, one contact point per triangle pair, each with
              d_k = min(d, max(0, max_i n·(a_i − p_k)) + max(0, max_j n·(p_k − b_j)))
              over the corners a_i of T_a and b_j of T_b: how far A's triangle reaches past
              the contact into B plus how far B's reaches into A.

The approximation: for box-like meshes and faces pressed into each other this is the exact
minimum translation (the candidates include the true axis and the contact corners are
triangle corners); in general it errs by up to the size of the triangles involved, so it is
only as good as the tessellation, and edge-against-edge contacts (whose axis is a cross
product, not a face normal) get a face normal. A mesh wholly inside another (no surfaces
crossing) gives no contact at all.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rtgp_lab.collision.tolerances import TOLERANCES


@njit(cache=True)
def _plane_cut(t, n, d, tol, out):  # pragma: no cover
    """Points of triangle t on the plane n·x = d: vertices within tol, edge crossings.

    Writes up to 6 points into ``out``; returns their number."""
    m = 0
    s = np.empty(3)
    for i in range(3):
        s[i] = t[i, 0] * n[0] + t[i, 1] * n[1] + t[i, 2] * n[2] - d
        if abs(s[i]) <= tol:
            s[i] = 0.0
            out[m] = t[i]
            m += 1
    for i in range(3):
        j = (i + 1) % 3
        if (s[i] < 0.0 and s[j] > 0.0) or (s[i] > 0.0 and s[j] < 0.0):
            out[m] = t[i] + (t[j] - t[i]) * (s[i] / (s[i] - s[j]))
            m += 1
    return m


@njit(cache=True)
def intersection_segments(ta, tb, tol, parallel):  # pragma: no cover
    """(h, 2, 3) segments and (h,) coplanar flags of intersecting triangle pairs."""
    h = ta.shape[0]
    segments = np.zeros((h, 2, 3))
    coplanar = np.zeros(h, np.bool_)
    pa = np.empty((6, 3))
    pb = np.empty((6, 3))
    for k in range(h):
        a, b = ta[k], tb[k]
        na = np.cross(a[1] - a[0], a[2] - a[0])
        nb = np.cross(b[1] - b[0], b[2] - b[0])
        line = np.cross(na, nb)
        scale = np.sqrt((na @ na) * (nb @ nb))
        if np.sqrt(line @ line) <= parallel * scale or scale == 0.0:
            coplanar[k] = True
            centre = (a[0] + a[1] + a[2] + b[0] + b[1] + b[2]) / 6.0
            segments[k, 0] = centre
            segments[k, 1] = centre
            continue
        ma = _plane_cut(a, nb / np.sqrt(nb @ nb), (nb @ b[0]) / np.sqrt(nb @ nb), tol, pa)
        mb = _plane_cut(b, na / np.sqrt(na @ na), (na @ a[0]) / np.sqrt(na @ na), tol, pb)
        # Both cuts lie on the line of the two planes: intersect their extents along it.
        lo_a, hi_a, lo_b, hi_b = np.inf, -np.inf, np.inf, -np.inf
        ia0 = ia1 = ib0 = ib1 = 0
        for i in range(ma):
            s = pa[i] @ line
            if s < lo_a:
                lo_a, ia0 = s, i
            if s > hi_a:
                hi_a, ia1 = s, i
        for i in range(mb):
            s = pb[i] @ line
            if s < lo_b:
                lo_b, ib0 = s, i
            if s > hi_b:
                hi_b, ib1 = s, i
        if ma == 0 or mb == 0:
            # tri_tri said they meet, but round-off lost the cut: use the centroids
            centre = (a[0] + a[1] + a[2] + b[0] + b[1] + b[2]) / 6.0
            segments[k, 0] = centre
            segments[k, 1] = centre
            continue
        segments[k, 0] = pa[ia0] if lo_a >= lo_b else pb[ib0]
        segments[k, 1] = pa[ia1] if hi_a <= hi_b else pb[ib1]
    return segments, coplanar


def _unit_normals(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(h, 3) unit face normals (zero for degenerate triangles) and (h,) whether defined."""
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    ok = length[:, 0] > TOLERANCES.zero_length
    return n / np.where(ok[:, None], length, 1.0), ok


def mesh_contact(
    ta: np.ndarray, tb: np.ndarray, centre_a: np.ndarray, centre_b: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The contact of two meshes from their h ≥ 1 intersecting triangle pairs.

    Args:
        ta, tb: (h, 3, 3) world-space triangles of A and B, pair k is (ta[k], tb[k]).
        centre_a, centre_b: (3,) centres of mass (the normal when no face normal exists).

    Returns:
        points (h, 3), normal (3,) unit from A to B, depths (h,) (module docstring).
    """
    ta = np.ascontiguousarray(ta, dtype=np.float64)
    tb = np.ascontiguousarray(tb, dtype=np.float64)
    segments, _ = intersection_segments(ta, tb, TOLERANCES.plane_side, TOLERANCES.parallel)
    points = 0.5 * (segments[:, 0] + segments[:, 1])
    # Candidate axes: A's face normals and B's reversed, each distinct one once.
    na, ok_a = _unit_normals(ta)
    nb, ok_b = _unit_normals(tb)
    candidates = np.unique(np.round(np.concatenate([na[ok_a], -nb[ok_b]]), 12), axis=0)
    if len(candidates) == 0:
        direction = centre_b - centre_a
        length = float(np.linalg.norm(direction))
        candidates = (
            (direction / length)[None]
            if length > TOLERANCES.zero_length
            else np.array([[0.0, 1.0, 0.0]])
        )
    candidates /= np.linalg.norm(candidates, axis=1, keepdims=True)
    # The overlap along each candidate: A's deepest corner minus B's (the features' SAT).
    corners_a = np.unique(ta.reshape(-1, 3), axis=0)
    corners_b = np.unique(tb.reshape(-1, 3), axis=0)
    overlap = (corners_a @ candidates.T).max(axis=0) - (corners_b @ candidates.T).min(axis=0)
    best = int(np.argmin(overlap))
    normal, depth = candidates[best], max(float(overlap[best]), 0.0)
    reach_a = np.einsum("hij,j->hi", ta, normal) - (points @ normal)[:, None]
    reach_b = (points @ normal)[:, None] - np.einsum("hij,j->hi", tb, normal)
    depths = np.maximum(reach_a.max(axis=1), 0.0) + np.maximum(reach_b.max(axis=1), 0.0)
    return points, normal, np.minimum(depths, depth)
