"""Properties of the ray tests (rtgp_lab.geometry.rays): ray/sphere, slabs, triangles, polygons."""

from __future__ import annotations

import decimal
import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath
from strategies import (
    boxes,
    dyadic_vectors,
    obbs,
    rays,
    rigid_motions,
    spheres,
    triangles3,
    unit_axes,
)

from rtgp_lab.geometry.intersect import (
    point_in_polygon_2d,
    ray_aabb,
    ray_kdop,
    ray_obb,
    ray_polygon,
    ray_sphere_algebraic,
    ray_sphere_geometric,
    ray_sphere_stable,
    ray_triangle_mt,
    ray_triangle_watertight,
    slab_interval,
)

FORMS = (ray_sphere_algebraic, ray_sphere_geometric, ray_sphere_stable)
EPS64 = float(np.finfo(np.float64).eps)


def _move(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    return m[:3, :3] @ p + m[:3, 3]


# --- ray / sphere ------------------------------------------------------------------------------


@given(ray=rays(), sphere=spheres())
@example(ray=(np.zeros(3), np.array([0.0, 0.0, 1.0])), sphere=(np.array([0.0, 0, 5]), 1.0))
@example(ray=(np.zeros(3), np.array([0.0, 0.0, 1.0])), sphere=(np.array([0.0, 0, -5]), 1.0))
@example(ray=(np.zeros(3), np.array([0.0, 0.0, 2.0])), sphere=(np.array([0.3, 0, 0]), 1.0))
def test_ray_sphere_forms_match_closed_form(
    ray: tuple[np.ndarray, np.ndarray], sphere: tuple[np.ndarray, float]
) -> None:
    """With u = d/|d|, l = c − o, s = l·u, m² = |l − s u|²: the ray hits iff m < r and
    (s ≥ 0 or |l| < r), at t = (s ∓ √(r² − m²))/|d| (− from outside, + from inside); all three
    forms agree with it away from tangency and from an origin on the surface."""
    o, d = ray
    c, r = sphere
    length = float(np.linalg.norm(d))
    u = d / length
    l_vec = c - o
    s = float(l_vec @ u)
    m2 = float(np.sum((l_vec - s * u) ** 2))
    l_len = float(np.linalg.norm(l_vec))
    scale2 = l_len**2 + r * r
    assume(abs(r * r - m2) > 1e-9 * scale2)  # not tangent
    assume(abs(l_len - r) > 1e-6 * (l_len + r))  # origin not on the surface
    inside = l_len < r
    hit = m2 < r * r and (s >= 0 or inside)
    for form in FORMS:
        t = float(form(o, d, c, r))
        note(f"{form.__name__}: t = {t}")
        assert math.isfinite(t) == hit
        if hit:
            q = math.sqrt(r * r - m2)
            expected = (s + q if inside else s - q) / length
            assert t >= 0
            assert abs(t - expected) * length <= 1e-6 * (l_len + r)


@given(ray=rays(), sphere=spheres(), motion=rigid_motions())
def test_ray_sphere_stable_is_invariant_under_rigid_motion(
    ray: tuple[np.ndarray, np.ndarray], sphere: tuple[np.ndarray, float], motion: np.ndarray
) -> None:
    """t(M o, R d, M c, r) = t(o, d, c, r) for a rotation R and translation (M = [R | t])."""
    o, d = ray
    c, r = sphere
    l_vec = c - o
    u = d / np.linalg.norm(d)
    m2 = float(np.sum((l_vec - (l_vec @ u) * u) ** 2))
    assume(abs(r * r - m2) > 1e-9 * (float(l_vec @ l_vec) + r * r))
    assume(abs(float(np.linalg.norm(l_vec)) - r) > 1e-6 * r)
    t0 = float(ray_sphere_stable(o, d, c, r))
    t1 = float(ray_sphere_stable(_move(motion, o), motion[:3, :3] @ d, _move(motion, c), r))
    assert math.isfinite(t0) == math.isfinite(t1)
    if math.isfinite(t0):
        scale = float(np.linalg.norm(l_vec)) + r + float(np.abs(motion[:3, 3]).max())
        assert abs(t0 - t1) * np.linalg.norm(d) <= 1e-9 * scale


def _exact_t(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: float) -> Decimal | None:
    with decimal.localcontext() as ctx:
        ctx.prec = 80
        od, dd, cd = ([Decimal(float(x)) for x in v] for v in (o, d, c))
        f = [a - b for a, b in zip(od, cd, strict=True)]
        a = sum(x * x for x in dd)
        b = sum(x * y for x, y in zip(f, dd, strict=True))
        disc = b * b - a * (sum(x * x for x in f) - Decimal(float(r)) ** 2)
        if disc < 0:
            return None
        t = (-b - disc.sqrt()) / a
        return t if t >= 0 else None


@given(
    log_ratio=st.floats(0.5, 8.0),
    impact=st.floats(0.0, 0.9),
    u=unit_axes(),
    w=unit_axes(),
)
@example(log_ratio=6.0, impact=0.5, u=np.array([0.0, 0.0, 1.0]), w=np.array([1.0, 0.0, 0.0]))
def test_ray_sphere_stable_error_bound(
    log_ratio: float, impact: float, u: np.ndarray, w: np.ndarray
) -> None:
    """The stable form's hit point is within 8·ε·(1 + D/r) of the exact one (relative to r),
    for D/r up to 1e8 in float64: its error grows like D/r, not (D/r)² (``rtgp study
    ray-sphere`` measures a median constant of ~0.4)."""
    w = w - (w @ u) * u
    assume(np.linalg.norm(w) > 0.1)
    w = w / np.linalg.norm(w)
    ratio = 10.0**log_ratio
    o = np.array([0.3, -0.2, 0.1])
    c = o + ratio * u
    d = c + impact * w - o
    d = d / np.linalg.norm(d)
    exact = _exact_t(o, d, c, 1.0)
    assume(exact is not None)
    t = float(ray_sphere_stable(o, d, c, 1.0))
    err = float(abs(Decimal(t) - exact)) * float(np.linalg.norm(d))
    note(f"D/r = {ratio:.3g}, error = {err:.3g}, bound = {8 * EPS64 * (1 + ratio):.3g}")
    assert err <= 8 * EPS64 * (1 + ratio)


# --- slabs -------------------------------------------------------------------------------------


def _pow2_direction(v: np.ndarray) -> np.ndarray:
    """Components rounded to 0 or ±2^k (k in −2..1): 1/d is then exact, and so is the slab."""
    out = np.zeros(3)
    for i, x in enumerate(v):
        if x != 0:
            out[i] = math.copysign(2.0 ** round(math.log2(min(max(abs(x), 0.25), 2.0))), x)
    return out if np.any(out) else np.array([0.0, 1.0, 0.0])


def _exact_slab(o: np.ndarray, d: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> Fraction | None:
    """The entry t ≥ 0 in exact rational arithmetic, axis by axis (None: a miss)."""
    near, far = Fraction(0), None
    for a in range(3):
        oa, da, la, ha = (Fraction(float(x[a])) for x in (o, d, lo, hi))
        if da == 0:
            if not la <= oa <= ha:
                return None
            continue
        t1, t2 = (la - oa) / da, (ha - oa) / da
        near = max(near, min(t1, t2))
        far = max(t1, t2) if far is None else min(far, max(t1, t2))
    return near if far is None or near <= far else None


@given(o=dyadic_vectors(48), d=dyadic_vectors(8), lo=dyadic_vectors(), size=dyadic_vectors(12))
@example(
    o=np.zeros(3), d=np.array([1.0, 0, 0]), lo=np.array([1.0, 0, -1]), size=np.array([1.0, 1, 2])
)
@example(
    o=np.array([0.0, 1, 0]),
    d=np.array([1.0, 0, 0]),
    lo=np.array([1.0, -1, -1]),
    size=np.array([2.0, 2, 2]),
)
@example(
    o=np.array([2.0, 0, 0]),
    d=np.array([0.0, 0, -1]),
    lo=np.array([1.0, -1, -1]),
    size=np.array([1.0, 1, 1]),
)
def test_ray_aabb_equals_exact_slabs(
    o: np.ndarray, d: np.ndarray, lo: np.ndarray, size: np.ndarray
) -> None:
    """On dyadic boxes and power-of-two directions every slab quotient is exact, so
    ray_aabb = the exact interval test, ties included: rays along faces (d_i = 0 with o_i on
    the face, where 0·inf would be NaN), through edges and corners, origins on the box."""
    d = _pow2_direction(d)
    hi = lo + np.abs(size)
    expected = _exact_slab(o, d, lo, hi)
    t = float(ray_aabb(o, d, lo, hi))
    note(f"d = {d}, t = {t}, exact {expected}")
    assert not math.isnan(t)
    if expected is None:
        assert t == math.inf
    else:
        assert Fraction(t) == expected


@given(ray=rays(), box=boxes())
def test_ray_aabb_hit_point_is_on_the_box(
    ray: tuple[np.ndarray, np.ndarray], box: tuple[np.ndarray, np.ndarray]
) -> None:
    """A hit at t > 0 lies on the box's surface; just before it the ray is outside; a hit at
    t = 0 has its origin inside."""
    o, d = ray
    lo, hi = box
    t = float(ray_aabb(o, d, lo, hi))
    if not math.isfinite(t):
        return
    p = o + t * d
    tol = 1e-9 * (1 + np.abs(p).max())
    assert np.all(p >= lo - tol) and np.all(p <= hi + tol)
    if t > 0:
        on_face = np.minimum(np.abs(p - lo), np.abs(p - hi)).min()
        assert on_face <= tol


@given(ray=rays(), box=obbs(), motion=rigid_motions())
def test_ray_obb_is_invariant_under_rigid_motion(
    ray: tuple[np.ndarray, np.ndarray],
    box: tuple[np.ndarray, np.ndarray, np.ndarray],
    motion: np.ndarray,
) -> None:
    """t(M o, R d, OBB moved by M) = t(o, d, OBB), away from grazing (entry ≈ exit)."""
    o, d = ray
    c, axes, half = box
    rel = o - c
    near, far = slab_interval(rel @ axes, d @ axes, -half, half)
    span = abs(float(far) - max(float(near), 0.0)) * float(np.linalg.norm(d))
    assume(span > 1e-6 * (1 + float(np.abs(rel).max())))
    r = motion[:3, :3]
    t0 = float(ray_obb(o, d, c, axes, half))
    t1 = float(ray_obb(_move(motion, o), r @ d, _move(motion, c), r @ axes, half))
    assert math.isfinite(t0) == math.isfinite(t1)
    if math.isfinite(t0):
        assert abs(t0 - t1) * np.linalg.norm(d) <= 1e-8 * (
            1 + np.abs(motion[:3, 3]).max() + np.abs(rel).max()
        )


@given(ray=rays(), box=boxes())
def test_ray_kdop_with_the_axes_is_ray_aabb(
    ray: tuple[np.ndarray, np.ndarray], box: tuple[np.ndarray, np.ndarray]
) -> None:
    """A k-DOP whose normals are x, y, z and a loose diagonal slab is the AABB: same t."""
    o, d = ray
    lo, hi = box
    normals = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0]])
    d_min = np.r_[lo, lo.sum() - 1.0]
    d_max = np.r_[hi, hi.sum() + 1.0]
    assert float(ray_kdop(o, d, normals, d_min, d_max)) == float(ray_aabb(o, d, lo, hi))


# --- ray / triangle ----------------------------------------------------------------------------


def _plane_solution(o: np.ndarray, d: np.ndarray, tri: np.ndarray) -> tuple[float, np.ndarray]:
    """Solve o + t d = v0 + u e1 + v e2 with numpy: (t, barycentrics)."""
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    u, v, t = np.linalg.solve(np.stack([e1, e2, -d], axis=1), o - tri[0])
    return float(t), np.array([1 - u - v, u, v])


@given(ray=rays(), tri=triangles3())
@example(
    ray=(np.array([0.5, 0.5, 0.0]), np.array([0.0, 0, 1])),
    tri=np.array([[0.0, 0, 2], [2, 0, 2], [0, 2, 2]]),
)
def test_ray_triangle_tests_agree_with_the_plane_solution(
    ray: tuple[np.ndarray, np.ndarray], tri: np.ndarray
) -> None:
    """Away from edges (all |b_i| > 1e-6), from t = 0 and from grazing rays, both tests hit
    iff b_i ≥ 0 and t ≥ 0 of the solution of o + t d = Σ b_i v_i, with that t and those b_i,
    and the hit point o + t d equals Σ b_i v_i."""
    o, d = ray
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    area2 = float(np.linalg.norm(n))
    assume(area2 > 1e-3)
    cos = abs(float(n @ d)) / (area2 * float(np.linalg.norm(d)))
    assume(cos > 1e-3)
    t_ref, b_ref = _plane_solution(o, d, tri)
    assume(np.abs(b_ref).min() > 1e-6 and abs(t_ref) > 1e-6)
    hit = bool(np.all(b_ref > 0) and t_ref > 0)
    for test in (ray_triangle_mt, ray_triangle_watertight):
        t, b = test(o, d, tri)
        t = float(t)
        assert math.isfinite(t) == hit, test.__name__
        if hit:
            assert abs(t - t_ref) <= 1e-7 * (1 + abs(t_ref))
            assert np.allclose(b, b_ref, atol=1e-7)
            assert np.allclose(o + t * d, b @ tri, atol=1e-6 * (1 + np.abs(tri).max()))


@st.composite
def split_quads(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(quad corners (4, 3) of a convex planar quad, a point on its diagonal a–c, an origin on
    one side within ±60° of the normal)."""
    jitter = np.array([[draw(st.floats(-0.2, 0.2)) for _ in range(2)] for _ in range(4)])
    flat = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]) + jitter
    size = draw(st.floats(0.01, 10.0))
    motion = draw(rigid_motions())
    quad = (np.c_[flat * size, np.zeros(4)]) @ motion[:3, :3].T + motion[:3, 3]
    s = draw(st.floats(0.01, 0.99))  # inside the diagonal: its ends are the mesh's boundary
    target = quad[0] + s * (quad[2] - quad[0])
    normal = motion[:3, 2]
    side = draw(unit_axes())
    away = side + (2.0 * np.sign(side @ normal or 1.0)) * normal
    origin = target + away / np.linalg.norm(away) * draw(st.floats(0.1, 50.0)) * size
    return quad, target, origin


@given(case=split_quads(), dtype=st.sampled_from([np.float32, np.float64]))
@example(
    case=(
        np.array(
            [[100.3, -50.7, 20.1], [101.2, -50.1, 20.0], [100.9, -49.2, 20.6], [100.0, -49.8, 20.7]]
        ),
        np.array([100.6, -49.95, 20.35]),
        np.array([103.1, -48.0, 24.9]),
    ),
    dtype=np.float32,
)
def test_watertight_never_leaks_through_a_shared_edge(
    case: tuple[np.ndarray, np.ndarray, np.ndarray], dtype: type
) -> None:
    """A ray aimed exactly at the diagonal a–c shared by triangles (a, b, c) and (a, c, d)
    hits at least one of them with the watertight test, in float32 and float64 (the edge
    function of the shared edge is computed with the same operands in both)."""
    quad, target, origin = case
    tris = np.stack([quad[[0, 1, 2]], quad[[0, 2, 3]]]).astype(dtype)
    o = origin.astype(dtype)
    d = (target - origin).astype(dtype)
    t, _ = ray_triangle_watertight(o, d, tris, dtype=dtype)
    note(f"t = {t}")
    assert np.isfinite(t).any()


# --- ray / polygon -----------------------------------------------------------------------------


@st.composite
def star_polygons(draw: st.DrawFn) -> np.ndarray:
    """(k, 2) simple star-shaped polygons (radii 0.2 to 1 at increasing angles), non-convex."""
    k = draw(st.integers(3, 9))
    angles = np.sort(np.array([draw(st.floats(0.0, 2 * math.pi)) for _ in range(k)]))
    assume(np.all(np.diff(np.r_[angles, angles[0] + 2 * math.pi]) > 0.05))
    radii = np.array([draw(st.floats(0.2, 1.0)) for _ in range(k)])
    return np.c_[radii * np.cos(angles), radii * np.sin(angles)]


def _distance_to_edges(p: np.ndarray, poly: np.ndarray) -> float:
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    s = np.clip(((p - a) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
    return float(np.linalg.norm(a + s[:, None] * ab - p, axis=1).min())


@given(poly=star_polygons(), x=st.floats(-1.2, 1.2), y=st.floats(-1.2, 1.2))
def test_crossing_test_agrees_with_matplotlib(poly: np.ndarray, x: float, y: float) -> None:
    """The crossing test on a simple (non-convex) polygon equals matplotlib's Path.contains,
    away from the boundary."""
    p = np.array([x, y])
    assume(_distance_to_edges(p, poly) > 1e-9)
    expected = bool(MplPath(poly).contains_point(p))
    assert bool(point_in_polygon_2d(p, poly)) == expected


@given(
    poly=star_polygons(),
    x=st.floats(-1.2, 1.2),
    y=st.floats(-1.2, 1.2),
    motion=rigid_motions(),
    height=st.floats(0.1, 20.0),
)
def test_ray_polygon_in_3d_is_the_2d_crossing_test(
    poly: np.ndarray, x: float, y: float, motion: np.ndarray, height: float
) -> None:
    """A polygon moved into a random plane, and a ray from ``height`` above the point (x, y)
    of its plane straight down: a hit iff (x, y) is inside, at t = height."""
    p2 = np.array([x, y])
    assume(_distance_to_edges(p2, poly) > 1e-6)
    poly3 = np.c_[poly, np.zeros(len(poly))] @ motion[:3, :3].T + motion[:3, 3]
    normal = motion[:3, 2]
    target = _move(motion, np.r_[p2, 0.0])
    t = float(ray_polygon(target + height * normal, -normal, poly3))
    inside = bool(point_in_polygon_2d(p2, poly))
    assert math.isfinite(t) == inside
    if inside:
        assert abs(t - height) <= 1e-9 * (1 + height + np.abs(motion[:3, 3]).max())
