"""Ray tests (notes: "Intersection tests picking": the ray, ray/sphere, ray/box, ray/polygon;
and ray/triangle, the test every ray caster and picker ends in).

A ray is r(t) = o + t·d, t ≥ 0; ``d`` need not be unit length (t is then in units of |d|).
Every function broadcasts over leading axes, so one call tests many rays against one object,
one ray against many objects, or rays against objects pairwise:

    origin, direction: (..., 3)         center: (..., 3), radius: (...)
    lo, hi: (..., 3) AABB corners       axes: (..., 3, 3) OBB axes as columns, half: (..., 3)
    normals: (k, 3), d_min, d_max: (..., k) k-DOP slabs
    triangle: (..., 3, 3) corners v0, v1, v2 as rows       polygon: (k, 3) planar, convex or not

Each returns t: (...) the nearest parameter in [t_min, t_max] (t_min = 0 by default, so a ray
starting inside a sphere or box reports its exit or 0), or +inf for a miss; the triangle tests
also return barycentrics (..., 3), the weights of (v0, v1, v2) of the hit point (NaN on a miss).
Computation is in float64 unless ``dtype`` says otherwise (the studies run float32 too). Dot and
cross products are written out component by component, so a pair (ray, object) gives the same
bits whatever the batch it is in: brute force and the spatial structures can be compared exactly.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from rtgp_lab.geometry.tolerances import TOLERANCES

INF = np.inf


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a·b over the last axis (3), summed in a fixed order: (..., 3) x (..., 3) -> (...)."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis: (..., 3) x (..., 3) -> (..., 3)."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _arrays(dtype: DTypeLike, *xs: ArrayLike) -> list[np.ndarray]:
    return [np.asarray(x, dtype=dtype) for x in xs]


def _nearest(t0: np.ndarray, t1: np.ndarray, t_min: float, t_max: float) -> np.ndarray:
    """The smaller of the roots t0 <= t1 inside [t_min, t_max], or inf (NaN roots miss)."""
    with np.errstate(invalid="ignore"):
        first = (t0 >= t_min) & (t0 <= t_max)
        second = (t1 >= t_min) & (t1 <= t_max)
    return np.where(first, t0, np.where(second, t1, INF))


# --- ray / sphere ------------------------------------------------------------------------------


def ray_sphere_algebraic(
    origin: ArrayLike,
    direction: ArrayLike,
    center: ArrayLike,
    radius: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
    dtype: DTypeLike = np.float64,
) -> np.ndarray:
    """The notes' mathematical solution, as a textbook quadratic.

    With f = o − c: (d·d) t² + 2 (f·d) t + (f·f − r²) = 0, so a = d·d, b = 2 f·d,
    c = f·f − r², Δ = b² − 4ac and t = (−b ∓ √Δ) / 2a. Far from the sphere Δ is the small
    difference of two numbers of size 4|f|², so it loses about log10((|f|/r)²) digits
    (catastrophic cancellation); see ``rtgp study ray-sphere``.
    """
    o, d, c, r = _arrays(dtype, origin, direction, center, radius)
    f = o - c
    a = dot(d, d)
    b = 2 * dot(f, d)
    cc = dot(f, f) - r * r
    disc = b * b - 4 * a * cc
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(disc)
        t0 = (-b - root) / (2 * a)
        t1 = (-b + root) / (2 * a)
    return _nearest(t0, t1, t_min, t_max)


def ray_sphere_geometric(
    origin: ArrayLike,
    direction: ArrayLike,
    center: ArrayLike,
    radius: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
    dtype: DTypeLike = np.float64,
) -> np.ndarray:
    """The notes' geometric solution, with its early outs.

    l = c − o, s = l·d̂ (d̂ = d/|d|): if l² > r² (origin outside) and s < 0 the sphere is
    behind; m² = l² − s² is the squared distance from c to the ray, a miss when m² > r²;
    q = √(r² − m²) and t = s − q from outside, s + q from inside (divided by |d|). m² is again
    a difference of two large numbers: it cancels like the algebraic Δ.
    """
    o, d, c, r = _arrays(dtype, origin, direction, center, radius)
    length = np.sqrt(dot(d, d))
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = d / length[..., None]
        l_vec = c - o
        s = dot(l_vec, unit)
        l2 = dot(l_vec, l_vec)
        r2 = r * r
        outside = l2 > r2
        m2 = l2 - s * s
        q = np.sqrt(r2 - m2)
        t0 = (s - q) / length
        t1 = (s + q) / length
    hit = ~(outside & (s < 0)) & (m2 <= r2)
    return np.where(hit, _nearest(t0, t1, t_min, t_max), INF)


def ray_sphere_stable(
    origin: ArrayLike,
    direction: ArrayLike,
    center: ArrayLike,
    radius: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
    dtype: DTypeLike = np.float64,
) -> np.ndarray:
    """The numerically stable form (Haines, Günther, Akenine-Möller, Ray Tracing Gems ch. 7).

    Two changes to the geometric solution remove both cancellations:
      1. m² = |l − s d̂|², the squared length of the perpendicular from c to the ray, formed
         as a vector first: its error is that of the point s d̂ (eps·|l|), not eps·|l|²;
      2. the roots of t² − 2 s t + (l² − r²) = 0 come from q = s + sign(s)·√(r² − m²), the
         notes' q = −½(b + sign(b)√Δ) with b = −2s: t₀ = (l² − r²)/q and t₁ = q, so no root
         is a difference of nearly equal numbers.
    The hit point is then as accurate as its coordinates can be (eps·|l|).
    """
    o, d, c, r = _arrays(dtype, origin, direction, center, radius)
    length = np.sqrt(dot(d, d))
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = d / length[..., None]
        l_vec = c - o
        s = dot(l_vec, unit)
        perp = l_vec - s[..., None] * unit
        h2 = r * r - dot(perp, perp)
        q = s + np.copysign(np.sqrt(h2), s)
        c_term = dot(l_vec, l_vec) - r * r
        t_a = np.where(q == 0, 0, c_term / q)
        t_b = q
        t0 = np.minimum(t_a, t_b) / length
        t1 = np.maximum(t_a, t_b) / length
    return np.where(h2 >= 0, _nearest(t0, t1, t_min, t_max), INF)


# --- ray / slabs: AABB, OBB, k-DOP -------------------------------------------------------------


def slab_interval(
    origin_proj: np.ndarray, direction_proj: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The parameter interval [t_near, t_far] where the ray is inside every slab.

    Per slab, o·n + t d·n ∈ [lo, hi] gives t between (lo − o·n)/(d·n) and (hi − o·n)/(d·n);
    the ray is in the box for the largest entry and the smallest exit (notes: "Ray-Box").
    A direction parallel to a slab (d·n = 0, or so small that 1/(d·n) overflows) makes those
    quotients ±inf, or 0·inf = NaN when the origin lies on a face: such a slab is instead all
    t when lo ≤ o·n ≤ hi (closed: a ray on a face touches the box) and no t otherwise.

    Args:
        origin_proj, direction_proj: (..., k) o·n and d·n for the k slab normals.
        lo, hi: (..., k) the slab bounds along each normal.

    Returns:
        t_near, t_far: (...) the ray is inside for t_near <= t <= t_far (empty if t_near > t_far).
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = 1.0 / direction_proj
        t1 = (lo - origin_proj) * inv
        t2 = (hi - origin_proj) * inv
    parallel = ~np.isfinite(inv)
    inside = (lo <= origin_proj) & (origin_proj <= hi)
    near = np.where(parallel, np.where(inside, -INF, INF), np.minimum(t1, t2))
    far = np.where(parallel, np.where(inside, INF, -INF), np.maximum(t1, t2))
    return near.max(axis=-1), far.min(axis=-1)


def _slab_hit(near: np.ndarray, far: np.ndarray, t_min: float, t_max: float) -> np.ndarray:
    start = np.maximum(near, t_min)
    return np.where(start <= np.minimum(far, t_max), start, INF)


def ray_aabb(
    origin: ArrayLike,
    direction: ArrayLike,
    lo: ArrayLike,
    hi: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
) -> np.ndarray:
    """Ray against an axis-aligned box [lo, hi] by slabs: the entry t (t_min when the origin is
    inside), or inf. The box is closed: a ray grazing a face or edge hits."""
    o, d, lo_, hi_ = _arrays(np.float64, origin, direction, lo, hi)
    near, far = slab_interval(o, d, lo_, hi_)
    return _slab_hit(near, far, t_min, t_max)


def ray_obb(
    origin: ArrayLike,
    direction: ArrayLike,
    center: ArrayLike,
    axes: ArrayLike,
    half: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
) -> np.ndarray:
    """Ray against an oriented box: the slabs along its three axes (columns of ``axes``),
    c·a_i ± h_i, which is the ray in the box's frame against the AABB [−h, h]."""
    o, d, c, a, h = _arrays(np.float64, origin, direction, center, axes, half)
    rel = o - c
    # Project on the box axes: the columns a_i, so (Aᵀ v)_i = a_i · v.
    o_proj = np.stack([dot(rel, a[..., :, i]) for i in range(3)], axis=-1)
    d_proj = np.stack([dot(d, a[..., :, i]) for i in range(3)], axis=-1)
    near, far = slab_interval(o_proj, d_proj, -h, h)
    return _slab_hit(near, far, t_min, t_max)


def ray_kdop(
    origin: ArrayLike,
    direction: ArrayLike,
    normals: ArrayLike,
    d_min: ArrayLike,
    d_max: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
) -> np.ndarray:
    """Ray against a k-DOP: k/2 slabs d_min ≤ n·x ≤ d_max (notes: the slab test "is also
    applicable to the k-dop"). ``normals`` (k/2, 3) need not be unit length."""
    o, d, n, lo, hi = _arrays(np.float64, origin, direction, normals, d_min, d_max)
    o_proj = np.stack([dot(o, n[i]) for i in range(len(n))], axis=-1)
    d_proj = np.stack([dot(d, n[i]) for i in range(len(n))], axis=-1)
    near, far = slab_interval(o_proj, d_proj, lo, hi)
    return _slab_hit(near, far, t_min, t_max)


# --- ray / triangle ----------------------------------------------------------------------------


def ray_triangle_mt(
    origin: ArrayLike,
    direction: ArrayLike,
    triangle: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
    dtype: DTypeLike = np.float64,
) -> tuple[np.ndarray, np.ndarray]:
    """Möller–Trumbore (1997): solve o + t d = v0 + u e1 + v e2 by Cramer's rule.

    e1 = v1 − v0, e2 = v2 − v0, p = d × e2, det = e1·p (a miss when |det| is ~0: parallel),
    s = o − v0, u = s·p / det, q = s × e1, v = d·q / det, t = e2·q / det; a hit when u ≥ 0,
    v ≥ 0, u + v ≤ 1. Two-sided. Not watertight: a triangle's u and v come from its own edge
    vectors, so the two triangles of a shared edge round the edge differently and a ray
    exactly on it can miss both (``rtgp study ray-triangle`` counts such leaks).

    Returns:
        t: (...) hit parameter or inf; barycentrics: (..., 3) = (1 − u − v, u, v) or NaN.
    """
    o, d, tri = _arrays(dtype, origin, direction, triangle)
    v0, v1, v2 = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    e1, e2 = v1 - v0, v2 - v0
    p = cross(d, e2)
    det = dot(e1, p)
    scale = np.sqrt(dot(d, d) * dot(e1, e1) * dot(e2, e2))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = 1 / det
        s = o - v0
        u = dot(s, p) * inv
        q = cross(s, e1)
        v = dot(d, q) * inv
        t = dot(e2, q) * inv
        hit = (
            (np.abs(det) >= TOLERANCES.ray_parallel * scale)
            & (u >= 0)
            & (v >= 0)
            & (u + v <= 1)
            & (t >= t_min)
            & (t <= t_max)
        )
    bary = np.stack([1 - u - v, u, v], axis=-1)
    return np.where(hit, t, INF), np.where(hit[..., None], bary, np.nan)


def _wider(dtype: np.dtype) -> type[np.floating]:
    """The precision of the watertight test's fallback: float32 -> float64 (there the
    products of float32 numbers are exact, so the sign is exact), float64 -> longdouble
    (x87 extended, 64-bit mantissa, on x86-64; float64 itself where there is none)."""
    return np.float64 if dtype == np.float32 else np.longdouble


def ray_triangle_watertight(
    origin: ArrayLike,
    direction: ArrayLike,
    triangle: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
    dtype: DTypeLike = np.float64,
) -> tuple[np.ndarray, np.ndarray]:
    """Watertight ray/triangle (Woop, Benthin, Wald, JCGT 2013).

    1. Permute: k_z = argmax |d_i|, k_x = k_z + 1, k_y = k_x + 1 (mod 3), swapping k_x and k_y
       when d[k_z] < 0 to keep the winding.
    2. Shear so the ray is +z: with S = (d_x/d_z, d_y/d_z, 1/d_z), each corner relative to
       the origin, A = v − o, becomes (A_x − S_x A_z, A_y − S_y A_z); the ray is the z axis.
    3. 2D edge functions U = C_x B_y − C_y B_x, V = A_x C_y − A_y C_x, W = B_x A_y − B_y A_x;
       when one is exactly 0 it is recomputed in a wider precision (the paper's double
       fallback). The hit needs U, V, W all ≥ 0 or all ≤ 0, det = U + V + W ≠ 0.
    4. t = (U A_z + V B_z + W C_z)·S_z / det; barycentrics (U, V, W) / det.

    Every corner is transformed alone, and an edge's function in the neighbouring triangle is
    the same products with the operands swapped, so it is exactly the negation: the two
    triangles of an edge agree on the side of every ray, and none passes between them.

    Returns:
        t: (...) hit parameter or inf; barycentrics: (..., 3) weights of (v0, v1, v2) or NaN.
    """
    dt = np.dtype(dtype)
    o, d, tri = _arrays(dt, origin, direction, triangle)
    shape = np.broadcast_shapes(o.shape[:-1], d.shape[:-1], tri.shape[:-2])
    o = np.broadcast_to(o, (*shape, 3))
    d = np.broadcast_to(d, (*shape, 3))
    tri = np.broadcast_to(tri, (*shape, 3, 3))

    # 1. The dimension where the ray direction is largest becomes z.
    kz = np.argmax(np.abs(d), axis=-1)
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    d_kz = np.take_along_axis(d, kz[..., None], axis=-1)[..., 0]
    flip = d_kz < 0
    kx, ky = np.where(flip, ky, kx), np.where(flip, kx, ky)

    def pick(v: np.ndarray, k: np.ndarray) -> np.ndarray:
        return np.take_along_axis(v, k[..., None], axis=-1)[..., 0]

    # 2. Shear and scale so that the ray is the +z axis from the origin.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s_x = pick(d, kx) / d_kz
        s_y = pick(d, ky) / d_kz
        s_z = 1 / d_kz
    rel = tri - o[..., None, :]
    sheared = []
    for corner in range(3):
        c = rel[..., corner, :]
        c_z = pick(c, kz)
        sheared.append((pick(c, kx) - s_x * c_z, pick(c, ky) - s_y * c_z, c_z))
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = sheared

    # 3. Edge functions, with the wider fallback where one is exactly zero.
    u = cx * by - cy * bx
    v = ax * cy - ay * cx
    w = bx * ay - by * ax
    zero = (u == 0) | (v == 0) | (w == 0)
    if np.any(zero):
        wide = _wider(dt)
        ax_, ay_, bx_, by_, cx_, cy_ = (x[zero].astype(wide) for x in (ax, ay, bx, by, cx, cy))
        u, v, w = u.copy(), v.copy(), w.copy()
        u[zero] = (cx_ * by_ - cy_ * bx_).astype(dt)
        v[zero] = (ax_ * cy_ - ay_ * cx_).astype(dt)
        w[zero] = (bx_ * ay_ - by_ * ax_).astype(dt)
    inside = ~(((u < 0) | (v < 0) | (w < 0)) & ((u > 0) | (v > 0) | (w > 0)))
    det = u + v + w

    # 4. Distance and barycentrics.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t_scaled = (u * az + v * bz + w * cz) * s_z
        t = t_scaled / det
        hit = inside & (det != 0) & (t >= t_min) & (t <= t_max)
        bary = np.stack([u, v, w], axis=-1) / det[..., None]
    return np.where(hit, t, INF), np.where(hit[..., None], bary, np.nan)


# --- ray / polygon -----------------------------------------------------------------------------


def polygon_normal(polygon: ArrayLike) -> np.ndarray:
    """Newell's normal of a planar polygon (k, 3): Σ (v_i − c) × (v_{i+1} − c), length twice
    the area, pointing so that the corners run counter-clockwise around it."""
    p = np.asarray(polygon, dtype=np.float64)
    rel = p - p.mean(axis=0)
    return cross(rel, np.roll(rel, -1, axis=0)).sum(axis=0)


def point_in_polygon_2d(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """The crossing test (Jordan): a point is inside when a ray from it along +x crosses an odd
    number of edges. An edge (a, b) counts when it straddles the point's y, half-open
    ((a_y > p_y) ≠ (b_y > p_y), so a vertex on the ray is counted once), and the crossing is to
    the right of the point.

    Args:
        points: (..., 2) query points; polygon: (k, 2) corners in order.

    Returns:
        (...) bool.
    """
    px, py = points[..., 0], points[..., 1]
    inside = np.zeros(px.shape, dtype=bool)
    k = len(polygon)
    for i in range(k):
        (ax, ay), (bx, by) = polygon[i], polygon[(i + 1) % k]
        straddles = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
        inside ^= straddles & (px < x_cross)
    return inside


def ray_polygon(
    origin: ArrayLike,
    direction: ArrayLike,
    polygon: ArrayLike,
    t_min: float = 0.0,
    t_max: float = INF,
) -> np.ndarray:
    """Ray against a planar polygon by reducing 3D to 2D (notes: "Ray-Polygon").

    1. The polygon's plane n·x + d = 0 (Newell normal); a ray parallel to it misses.
    2. t = −(n·o + d)/(n·d) and the point p = o + t d on the plane.
    3. Project p and the polygon on a coordinate plane by dropping the largest component of
       n (the projection with the greatest area, so the best conditioned), then the 2D
       crossing test.

    Args:
        origin, direction: (..., 3) rays; polygon: (k, 3) corners of one planar polygon.

    Returns:
        (...) t or inf.
    """
    o, d, poly = _arrays(np.float64, origin, direction, polygon)
    n = polygon_normal(poly)
    plane_d = -float(np.dot(n, poly[0]))
    denom = dot(d, np.broadcast_to(n, d.shape))
    parallel = np.abs(denom) < TOLERANCES.ray_parallel * np.sqrt(dot(d, d)) * np.linalg.norm(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -(dot(o, np.broadcast_to(n, o.shape)) + plane_d) / denom
        p = o + t[..., None] * d
    drop = int(np.argmax(np.abs(n)))
    keep = [i for i in range(3) if i != drop]
    inside = point_in_polygon_2d(p[..., keep], poly[:, keep])
    with np.errstate(invalid="ignore"):
        hit = ~parallel & inside & (t >= t_min) & (t <= t_max)
    return np.where(hit, t, INF)
