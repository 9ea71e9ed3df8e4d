"""Homogeneous clipping (Sutherland–Hodgman in clip space) and the pieces to rasterize.

Notes: "Clipping"; docs/conformance.md R2, R3. Each triangle that needs clipping is cut against the
planes it violates, one at a time, in llvmpipe's order (right, left, top, bottom, near, far);
an edge crossing a plane creates

    P = N + t·(F − N),  t = d_N / (d_N − d_F)

in float32 (d = signed distance to the plane, ≥ 0 inside), N being the edge's vertex nearer
the plane (Mesa 22's clipper; it keeps P accurate when F is huge). The resulting convex
polygon is split into a fan (p[k−1], p[k], p[0]) as Mesa emits it. Every polygon vertex
carries its barycentrics against the ORIGINAL triangle: perspective ones with the same t
(they are linear in clip space), screen-space ones with the screen-space t that GL uses for
``noperspective``.

Shapes (P pieces, K clip-created polygon vertices):
    piece prim_id (P,), clip (P, 3, 4) float32, cv (P, 3) int64 index into the
        polygon-vertex table (-1 for pieces of triangles that needed no clipping); bary,
        bary_np (P, 3, 3) float64 (row k = corner k's barycentrics against the original
        corners), made when read from cv and the polygon vertices' rows: the identity's row
        k where cv is -1. (Setup looks them up the same way: written out, they were 144 of
        the 216 bytes a piece took, for a million unclipped triangles' identity matrices.)
    polygon vertices: prim_id (K,), clip (K, 4), bary (K, 3), plane (K,) int8 (-1: an
        original corner), t (K,), vertex_id (K,) (-1: created by clipping).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from rtgp_lab.pipeline.assemble import STATUS_ACCEPTED, STATUS_CLIPPED, Primitives
from rtgp_lab.pipeline.threads import for_size
from rtgp_lab.pipeline.vertex import Vertices

MAX_POLY = 16  # 3 corners + at most one new vertex per plane, with room to spare


@dataclass(frozen=True)
class Pieces:
    """Triangles handed to the rasterizer: whole accepted triangles and clipped fan pieces."""

    piece_id: np.ndarray  # (P,) int64
    prim_id: np.ndarray  # (P,) int64
    clip: np.ndarray
    cv: np.ndarray
    corner_bary: np.ndarray  # (K, 3) float64 each polygon vertex's perspective barycentrics
    corner_bary_np: np.ndarray  # (K, 3) float64 and its screen-space ones

    @property
    def bary(self) -> np.ndarray:
        """(P, 3, 3) each corner's perspective barycentrics against the original triangle."""
        return corner_rows(self.cv, self.corner_bary)

    @property
    def bary_np(self) -> np.ndarray:
        """(P, 3, 3) each corner's screen-space barycentrics against the original triangle."""
        return corner_rows(self.cv, self.corner_bary_np)


def corner_rows(cv: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Each piece corner's row of a polygon-vertex table (K, 3): table[cv], and for a
    corner of an unclipped triangle (cv = -1, corner k) the identity's row k
    (``corner_value``, which setup reads them through)."""
    out = np.empty((len(cv), 3, 3))
    _corner_rows(np.ascontiguousarray(cv, dtype=np.int64), table, out)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def corner_value(c, k, j, table):  # pragma: no cover - numba
    """Value j of the row of a piece's corner k whose polygon-vertex id is c
    (``corner_rows``): the identity's row k where c is -1, else table[c]."""
    if c < 0:
        return 1.0 if j == k else 0.0
    return table[c, j]


@njit(cache=True, error_model="numpy")
def _corner_rows(cv, table, out):  # pragma: no cover - numba
    for p in range(cv.shape[0]):
        for k in range(3):
            for j in range(3):
                out[p, k, j] = corner_value(cv[p, k], k, j, table)


@dataclass(frozen=True)
class PolygonVertices:
    """The vertices of the clipped polygons (the trace's clipping table)."""

    cv_id: np.ndarray  # (K,) int64
    prim_id: np.ndarray
    vertex_id: np.ndarray
    plane: np.ndarray
    t: np.ndarray
    clip: np.ndarray
    bary: np.ndarray


@njit(cache=True, error_model="numpy")
def _plane_distance(v: np.ndarray, plane: int, g: np.float32) -> np.float32:
    """Signed distance (≥ 0 inside) in float32, planes in llvmpipe's order (PLANE_ORDER)."""
    x, y, z, w = v[0], v[1], v[2], v[3]
    if plane == 0:
        return g * w - x  # right:  x <= g·w
    if plane == 1:
        return x + g * w  # left:   x >= -g·w
    if plane == 2:
        return g * w - y  # top:    y <= g·w
    if plane == 3:
        return y + g * w  # bottom: y >= -g·w
    if plane == 4:
        return z + w  # near:   z >= -w
    return w - z  # far:    z <= w


@njit(cache=True, error_model="numpy")
def _new_vertex(  # pragma: no cover - numba
    a, b, da, db, plane, prim, v_clip, v_bary, v_bnp, v_plane, v_t, v_prim, v_vid, n_v
):
    """Append the intersection of edge a→b with the plane; return its index.

    Interpolates from the vertex nearer the plane (as Mesa's clipper does, which keeps the
    new vertex accurate when the other one is far away): P = N + t·(F − N), t = d_N/(d_N − d_F).
    """
    if db < 0:  # going out: b is outside
        a_nearer = -db >= da
    else:  # coming in: a is outside
        a_nearer = -da < db
    if a_nearer:
        near, far, d_near, d_far = a, b, da, db
    else:
        near, far, d_near, d_far = b, a, db, da
    t = np.float32(d_near / (d_near - d_far))
    for j in range(4):
        v_clip[n_v, j] = v_clip[near, j] + t * (v_clip[far, j] - v_clip[near, j])
    # Screen-space t for noperspective attributes, from x (else y) after the divide.
    t_np = np.float64(t)
    for j in range(2):
        if v_clip[far, j] != v_clip[near, j]:
            c_far = v_clip[far, j] / v_clip[far, 3]
            c_near = v_clip[near, j] / v_clip[near, 3]
            c_new = v_clip[n_v, j] / v_clip[n_v, 3]
            if c_far != c_near:
                t_np = (c_new - c_near) / (c_far - c_near)
            break
    for j in range(3):
        v_bary[n_v, j] = v_bary[near, j] + t * (v_bary[far, j] - v_bary[near, j])
        v_bnp[n_v, j] = v_bnp[near, j] + t_np * (v_bnp[far, j] - v_bnp[near, j])
    v_plane[n_v] = plane
    v_t[n_v] = t
    v_prim[n_v] = prim
    v_vid[n_v] = -1
    return n_v


@njit(cache=True, error_model="numpy")
def _clip_triangle(  # pragma: no cover - numba
    corners, prim, vids, g, cur, nxt, v_clip, v_bary, v_bnp, v_plane, v_t, v_prim, v_vid, n_v
):
    """Clip one triangle (3, 4) float32 against the planes its corners are outside of.

    Appends its polygon vertices from index ``n_v``; leaves the convex polygon's vertex
    indices in ``cur`` and returns (their number, the new n_v).
    """
    # Start from the three original corners; the clip mask comes from them alone.
    mask = 0
    for k in range(3):
        for j in range(4):
            v_clip[n_v, j] = corners[k, j]
        for j in range(3):
            v_bary[n_v, j] = 1.0 if j == k else 0.0
            v_bnp[n_v, j] = 1.0 if j == k else 0.0
        v_plane[n_v] = -1
        v_t[n_v] = np.nan
        v_prim[n_v] = prim
        v_vid[n_v] = vids[k]
        for plane in range(6):
            if _plane_distance(v_clip[n_v], plane, g) < 0:
                mask |= 1 << plane
        cur[k] = n_v
        n_v += 1
    n_cur = 3
    for plane in range(6):
        if n_cur < 3:
            break
        if not mask & (1 << plane):
            continue
        # Sutherland–Hodgman: for each edge a→b keep a if inside, then the crossing.
        n_nxt = 0
        for k in range(n_cur):
            a = cur[k]
            b = cur[(k + 1) % n_cur]
            da = _plane_distance(v_clip[a], plane, g)
            db = _plane_distance(v_clip[b], plane, g)
            if da >= 0 and n_nxt < MAX_POLY:
                nxt[n_nxt] = a
                n_nxt += 1
            if (da >= 0) != (db >= 0) and n_nxt < MAX_POLY:
                nxt[n_nxt] = _new_vertex(a, b, da, db, plane, prim, v_clip, v_bary, v_bnp,
                                         v_plane, v_t, v_prim, v_vid, n_v)  # fmt: skip
                n_nxt += 1
                n_v += 1
        for k in range(n_nxt):
            cur[k] = nxt[k]
        n_cur = n_nxt
    return n_cur, n_v


@njit(cache=True, parallel=True, error_model="numpy")
def _clip_in_order(clip, vertex_ids, status, g):  # pragma: no cover - numba
    """Pieces of every primitive in primitive order: accepted triangles whole, clipped ones
    cut (``_clip_triangle``) and split into a fan (p[k−1], p[k], p[0]) as Mesa emits it.

    The clipped triangles are cut first, in primitive order (they append to one table of
    polygon vertices); then each triangle's first piece is the number of pieces before it,
    and the pieces are written with the triangles split between the threads.

    Returns the pieces (prim, clip, cv) and the polygon vertices (clip, bary, bary_np,
    plane, t, prim, vertex_id), each with the number actually used.
    """
    n_tri = status.shape[0]
    n_clip = 0
    for t in range(n_tri):
        if status[t] == STATUS_CLIPPED:
            n_clip += 1
    cap_v = n_clip * MAX_POLY
    v_clip = np.empty((cap_v, 4), dtype=np.float32)
    v_bary = np.empty((cap_v, 3), dtype=np.float64)
    v_bnp = np.empty((cap_v, 3), dtype=np.float64)
    v_plane = np.empty(cap_v, dtype=np.int8)
    v_t = np.empty(cap_v, dtype=np.float64)
    v_prim = np.empty(cap_v, dtype=np.int64)
    v_vid = np.empty(cap_v, dtype=np.int64)
    polygons = np.empty((n_clip, 1 + MAX_POLY), dtype=np.int64)  # (count, vertex indices)
    polygon_of = np.empty(n_tri, dtype=np.int64)
    first = np.empty(n_tri + 1, dtype=np.int64)  # pieces before each triangle
    corners = np.empty((3, 4), dtype=np.float32)
    cur = np.empty(MAX_POLY, dtype=np.int64)
    nxt = np.empty(MAX_POLY, dtype=np.int64)
    n_v = 0
    n_poly = 0
    first[0] = 0
    for t in range(n_tri):
        count = 1 if status[t] == STATUS_ACCEPTED else 0
        if status[t] == STATUS_CLIPPED:
            for k in range(3):
                for j in range(4):
                    corners[k, j] = clip[vertex_ids[t, k], j]
            n_cur, n_v = _clip_triangle(corners, t, vertex_ids[t], g, cur, nxt, v_clip, v_bary,
                                        v_bnp, v_plane, v_t, v_prim, v_vid, n_v)  # fmt: skip
            polygons[n_poly, 0] = n_cur
            for k in range(n_cur):
                polygons[n_poly, 1 + k] = cur[k]
            polygon_of[t] = n_poly
            n_poly += 1
            count = max(n_cur - 2, 0)
        first[t + 1] = first[t] + count
    n_p = first[n_tri]
    p_prim = np.empty(n_p, dtype=np.int64)
    p_clip = np.empty((n_p, 3, 4), dtype=np.float32)
    p_cv = np.empty((n_p, 3), dtype=np.int64)
    for t in prange(n_tri):
        o = first[t]
        if status[t] == STATUS_ACCEPTED:
            for k in range(3):
                for j in range(4):
                    p_clip[o, k, j] = clip[vertex_ids[t, k], j]
                p_cv[o, k] = -1
            p_prim[o] = t
        elif status[t] == STATUS_CLIPPED:
            poly = polygon_of[t]
            for k in range(2, polygons[poly, 0]):
                fan = (polygons[poly, k], polygons[poly, 1 + k], polygons[poly, 1])
                q = o + k - 2
                for i in range(3):
                    c = fan[i]
                    for j in range(4):
                        p_clip[q, i, j] = v_clip[c, j]
                    p_cv[q, i] = c
                p_prim[q] = t
    return (p_prim, p_clip, p_cv, n_p,
            v_clip, v_bary, v_bnp, v_plane, v_t, v_prim, v_vid, n_v)  # fmt: skip


def clip(
    primitives: Primitives, vertices: Vertices, guard_band: float
) -> tuple[Pieces, PolygonVertices]:
    """Pass accepted triangles through whole and clip the others into fan pieces.

    Pieces come out in primitive order (the order merge must respect).
    """
    with for_size(len(primitives.status)):
        (p_prim, p_clip, p_cv, n_p,
         v_clip, v_bary, v_bnp, v_plane, v_t, v_prim, v_vid, n_v) = _clip_in_order(
            vertices.clip, np.ascontiguousarray(primitives.vertex_ids), primitives.status,
            np.float32(guard_band),
        )  # fmt: skip
    polygon = PolygonVertices(
        cv_id=np.arange(n_v, dtype=np.int64),
        prim_id=v_prim[:n_v],
        vertex_id=v_vid[:n_v],
        plane=v_plane[:n_v],
        t=v_t[:n_v],
        clip=v_clip[:n_v],
        bary=v_bary[:n_v],
    )
    pieces = Pieces(
        piece_id=np.arange(n_p, dtype=np.int64),
        prim_id=p_prim[:n_p],
        clip=p_clip[:n_p],
        cv=p_cv[:n_p],
        corner_bary=v_bary[:n_v],
        corner_bary_np=v_bnp[:n_v],
    )
    return pieces, polygon
