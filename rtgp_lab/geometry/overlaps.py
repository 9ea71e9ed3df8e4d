"""Static overlap tests between bounding volumes, planes, triangles and the view frustum
(notes: "Intersection tests picking": plane/box, plane/sphere, sphere/sphere, AABB/AABB,
sphere/AABB, SAT, triangle/triangle, view frustum testing).

Shapes (every function broadcasts over leading axes):
    plane: (..., 4) (a, b, c, d) for n·x + d = 0 with n = (a, b, c); the positive half-space
        is n·x + d > 0. n need not be unit length except where a distance is compared with a
        radius (plane/sphere, frustum/sphere), which divides by |n|.
    sphere: center (..., 3), radius (...)
    AABB: lo, hi (..., 3) with lo <= hi
    OBB: center (..., 3), axes (..., 3, 3) unit axes as columns, half (..., 3) half-extents
    triangle: (..., 3, 3) corners as rows
    frustum: planes (6, 4) with inward normals, as ``camera.frustum_planes`` returns

Every volume is closed: touching counts as overlapping. Side tests return an int8 code
(+1 entirely on the positive side, −1 entirely on the negative side, 0 the plane cuts or
touches it); frustum tests return ``Containment`` codes.
"""

from __future__ import annotations

import enum

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.rays import cross, dot
from rtgp_lab.geometry.tolerances import TOLERANCES


class Containment(enum.IntEnum):
    """Where a bounding volume is with respect to the view frustum."""

    OUTSIDE = 0
    INTERSECT = 1
    INSIDE = 2


OUTSIDE, INTERSECT, INSIDE = Containment.OUTSIDE, Containment.INTERSECT, Containment.INSIDE


def _f64(*xs: ArrayLike) -> list[np.ndarray]:
    return [np.asarray(x, dtype=np.float64) for x in xs]


def _side(s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """+1 when s − e > 0, −1 when s + e < 0, else 0, for a signed distance s and extent e."""
    return np.where(s - e > 0, 1, np.where(s + e < 0, -1, 0)).astype(np.int8)


# --- planes ------------------------------------------------------------------------------------


def plane_points_side(plane: ArrayLike, points: ArrayLike) -> np.ndarray:
    """The notes' vertex test: f(v_i) = n·v_i + d for every corner; all of one sign means the
    plane misses the box (works for any convex polytope given its corners).

    Args:
        plane: (..., 4); points: (..., k, 3) corners (8 for a box).

    Returns:
        (...) int8: +1 all f > 0, −1 all f < 0, 0 otherwise.
    """
    pl, p = _f64(plane, points)
    f = dot(p, pl[..., None, :3]) + pl[..., None, 3]
    return np.where((f > 0).all(-1), 1, np.where((f < 0).all(-1), -1, 0)).astype(np.int8)


def box_corners(lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """The 8 corners of the AABB [lo, hi]: (..., 3) -> (..., 8, 3), bit k of the corner index
    choosing hi on axis k."""
    lo_, hi_ = _f64(lo, hi)
    bits = (np.arange(8)[:, None] >> np.arange(3)) & 1
    return np.where(bits == 1, hi_[..., None, :], lo_[..., None, :])


def plane_aabb(plane: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """The notes' extent form: centre c = (lo + hi)/2, half-size h = (hi − lo)/2, the box's
    extent along n e = h_x|n_x| + h_y|n_y| + h_z|n_z| and the centre's signed value
    s = n·c + d. s − e > 0: all on the positive side (the notes swap the two names); s + e < 0:
    all negative; −e ≤ s ≤ e: the plane cuts or touches the box. Same codes as
    ``plane_points_side``, with 6 multiplies instead of 24."""
    pl, lo_, hi_ = _f64(plane, lo, hi)
    n = pl[..., :3]
    c, h = (lo_ + hi_) / 2, (hi_ - lo_) / 2
    e = dot(h, np.abs(n))
    s = dot(n, c) + pl[..., 3]
    return _side(s, e)


def plane_sphere(plane: ArrayLike, center: ArrayLike, radius: ArrayLike) -> np.ndarray:
    """f(c) = (n·c + d)/|n| against r: f > r all positive (+1), f < −r all negative (−1),
    |f| ≤ r the plane cuts (or, at |f| = r, touches) the sphere (0)."""
    pl, c, r = _f64(plane, center, radius)
    n = pl[..., :3]
    s = (dot(n, c) + pl[..., 3]) / np.sqrt(dot(n, n))
    return _side(s, r)


# --- spheres and boxes -------------------------------------------------------------------------


def sphere_sphere(c1: ArrayLike, r1: ArrayLike, c2: ArrayLike, r2: ArrayLike) -> np.ndarray:
    """|c1 − c2|² ≤ (r1 + r2)²: compare squared distances, no square root."""
    a, ra, b, rb = _f64(c1, r1, c2, r2)
    delta = a - b
    return dot(delta, delta) <= (ra + rb) ** 2


def aabb_aabb(lo1: ArrayLike, hi1: ArrayLike, lo2: ArrayLike, hi2: ArrayLike) -> np.ndarray:
    """Three 1D interval tests: overlap iff lo1_i ≤ hi2_i and lo2_i ≤ hi1_i on every axis."""
    a0, a1, b0, b1 = _f64(lo1, hi1, lo2, hi2)
    return np.asarray(((a0 <= b1) & (b0 <= a1)).all(axis=-1))


def aabb_distance2(point: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """Squared distance from a point to the AABB (0 inside): Σ_i (excess beyond lo_i or hi_i)²."""
    p, lo_, hi_ = _f64(point, lo, hi)
    excess = np.maximum(lo_ - p, 0) + np.maximum(p - hi_, 0)
    return dot(excess, excess)


def sphere_aabb(center: ArrayLike, radius: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """Arvo (1990): per axis, the distance from the centre to the interval [lo_i, hi_i]
    (0 when inside it); the sphere overlaps when the sum of their squares is ≤ r²."""
    r = np.asarray(radius, dtype=np.float64)
    return aabb_distance2(center, lo, hi) <= r * r


def obb_obb(
    center_a: ArrayLike,
    axes_a: ArrayLike,
    half_a: ArrayLike,
    center_b: ArrayLike,
    axes_b: ArrayLike,
    half_b: ArrayLike,
) -> np.ndarray:
    """OBB/OBB by the separating axis theorem: 15 axes (Gottschalk 1996; Ericson 4.4.1).

    In A's frame, R = A_axesᵀ B_axes (R_ij = a_i·b_j) and t = A_axesᵀ (c_b − c_a). On an axis
    L the boxes are separated when |t·L| > r_a(L) + r_b(L), with r(L) = Σ h_i |axis_i·L|. The
    axes: A's 3 face normals, B's 3, and the 9 a_i × b_j. For near-parallel edges a_i × b_j
    is round-off; adding ``TOLERANCES.obb_parallel`` to every |R_ij| keeps such an axis from
    reporting a false separation (the face axes then decide).

    Returns:
        (...) bool: True when the boxes overlap (touching included).
    """
    ca, aa, ha, cb, ab, hb = _f64(center_a, axes_a, half_a, center_b, axes_b, half_b)
    r = np.einsum("...ki,...kj->...ij", aa, ab)
    t = np.einsum("...ki,...k->...i", aa, cb - ca)
    abs_r = np.abs(r) + TOLERANCES.obb_parallel
    separated = np.zeros(np.broadcast_shapes(r.shape[:-2], t.shape[:-1]), dtype=bool)
    for i in range(3):  # A's face normals a_i
        rb = (hb * abs_r[..., i, :]).sum(-1)
        separated |= np.abs(t[..., i]) > ha[..., i] + rb
    for j in range(3):  # B's face normals b_j
        ra = (ha * abs_r[..., :, j]).sum(-1)
        separated |= np.abs((t * r[..., :, j]).sum(-1)) > ra + hb[..., j]
    for i in range(3):  # edge pairs: L = a_i × b_j
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = ha[..., i1] * abs_r[..., i2, j] + ha[..., i2] * abs_r[..., i1, j]
            rb = hb[..., j1] * abs_r[..., i, j2] + hb[..., j2] * abs_r[..., i, j1]
            dist = t[..., i2] * r[..., i1, j] - t[..., i1] * r[..., i2, j]
            separated |= np.abs(dist) > ra + rb
    return ~separated


# --- triangles ---------------------------------------------------------------------------------


def tri_tri_batch(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Triangle/triangle by the separating axis theorem over every axis a pair can need.

    Candidate axes: the two normals n_a, n_b; the 9 edge cross products e_i × f_j; and, for
    coplanar (and degenerate) pairs, the in-plane edge normals n × e for both normals and all
    six edges. Two closed convex sets are disjoint iff some axis separates their projections
    (max of one < min of the other); an extra axis can never invent a separation, so this
    set is always right, and the in-plane axes make the coplanar case exact. Axes from
    (nearly) parallel factors, |u × v| < ``TOLERANCES.sat_axis``·|u||v|, are dropped.

    Args:
        a, b: (..., 3, 3) triangles, corners as rows.

    Returns:
        (...) bool: True when they share at least one point.
    """
    ta, tb = _f64(a, b)
    shape = np.broadcast_shapes(ta.shape, tb.shape)
    ta, tb = np.broadcast_to(ta, shape), np.broadcast_to(tb, shape)
    ea = ta[..., [1, 2, 0], :] - ta  # edges a0->a1, a1->a2, a2->a0
    eb = tb[..., [1, 2, 0], :] - tb
    na = cross(ea[..., 0, :], ea[..., 1, :])
    nb = cross(eb[..., 0, :], eb[..., 1, :])
    pairs: list[tuple[np.ndarray, np.ndarray]] = []
    pairs += [(ea[..., i, :], eb[..., j, :]) for i in range(3) for j in range(3)]
    for n in (na, nb):
        pairs += [(n, e[..., i, :]) for e in (ea, eb) for i in range(3)]
    candidates = [(na, None), (nb, None)] + [(cross(u, v), (u, v)) for u, v in pairs]
    separated = np.zeros(shape[:-2], dtype=bool)
    for axis, factors in candidates:
        usable = dot(axis, axis) > 0
        if factors is not None:
            u, v = factors
            usable &= dot(axis, axis) >= TOLERANCES.sat_axis**2 * dot(u, u) * dot(v, v)
        pa = dot(ta, axis[..., None, :])
        pb = dot(tb, axis[..., None, :])
        gap = (pa.max(-1) < pb.min(-1)) | (pb.max(-1) < pa.min(-1))
        separated |= usable & gap
    return ~separated


def tri_tri(a: ArrayLike, b: ArrayLike) -> bool:
    """Do two triangles (3, 3) intersect (touching included)? See ``tri_tri_batch``."""
    return bool(tri_tri_batch(a, b))


def closest_point_triangle(point: ArrayLike, triangle: ArrayLike) -> np.ndarray:
    """The point of the closed triangle nearest to ``point``: the projection on the plane when
    it falls inside (barycentrics ≥ 0), else the nearest of the three clamped edge projections.

    Args:
        point: (..., 3); triangle: (..., 3, 3).

    Returns:
        (..., 3).
    """
    p, tri = _f64(point, triangle)
    shape = np.broadcast_shapes(p.shape, tri.shape[:-1])
    p = np.broadcast_to(p, shape)
    tri = np.broadcast_to(tri, (*shape[:-1], 3, 3))
    v0, v1, v2 = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    n = cross(v1 - v0, v2 - v0)
    nn = dot(n, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = p - (dot(p - v0, n) / nn)[..., None] * n
        # Barycentrics of the projection from the sub-triangle areas.
        b0 = dot(cross(v1 - proj, v2 - proj), n) / nn
        b1 = dot(cross(v2 - proj, v0 - proj), n) / nn
    inside = (nn > 0) & (b0 >= 0) & (b1 >= 0) & (1 - b0 - b1 >= 0)
    best = np.where(inside[..., None], proj, np.nan)
    best_d2 = np.where(inside, dot(proj - p, proj - p), np.inf)
    for a, b in ((v0, v1), (v1, v2), (v2, v0)):
        ab = b - a
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip(np.nan_to_num(dot(p - a, ab) / dot(ab, ab)), 0.0, 1.0)
        q = a + s[..., None] * ab
        d2 = dot(q - p, q - p)
        better = d2 < best_d2
        best = np.where(better[..., None], q, best)
        best_d2 = np.where(better, d2, best_d2)
    return best


# --- the view frustum --------------------------------------------------------------------------


def frustum_sphere(planes: ArrayLike, center: ArrayLike, radius: ArrayLike) -> np.ndarray:
    """Six sphere/plane tests (notes: "View frustum testing"). With the signed distances
    s_k = n_k·c + d_k, positive inside: OUTSIDE when some s_k < −r, INSIDE when every
    s_k ≥ r, INTERSECT otherwise. Conservative: a sphere outside near an edge or corner of
    the frustum, but not fully behind one plane, is reported INTERSECT.

    Args:
        planes: (6, 4) inward planes; center: (..., 3); radius: (...).

    Returns:
        (...) int8 ``Containment`` codes.
    """
    pl, c, r = _f64(planes, center, radius)
    s = dot(c[..., None, :], pl[:, :3]) + pl[:, 3]
    s = s / np.sqrt(dot(pl[:, :3], pl[:, :3]))
    rr = r[..., None]
    out = (s < -rr).any(-1)
    inside = (s >= rr).all(-1)
    return np.where(out, OUTSIDE, np.where(inside, INSIDE, INTERSECT)).astype(np.int8)


def frustum_aabb(planes: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """Six plane/AABB extent tests: OUTSIDE when the box is entirely on the outer side of one
    plane (s + e < 0), INSIDE when entirely on the inner side of all six (s − e ≥ 0),
    INTERSECT otherwise (conservative like ``frustum_sphere``).

    Args:
        planes: (6, 4) inward planes; lo, hi: (..., 3).

    Returns:
        (...) int8 ``Containment`` codes.
    """
    pl, lo_, hi_ = _f64(planes, lo, hi)
    c, h = (lo_ + hi_) / 2, (hi_ - lo_) / 2
    n = pl[:, :3]
    s = dot(c[..., None, :], n) + pl[:, 3]
    e = dot(h[..., None, :], np.abs(n))
    out = (s + e < 0).any(-1)
    inside = (s - e >= 0).all(-1)
    return np.where(out, OUTSIDE, np.where(inside, INSIDE, INTERSECT)).astype(np.int8)
