"""Properties of the static overlap tests, the frustum tests and the dynamic sweeps."""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import combinations

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from scipy.optimize import linprog
from strategies import (
    boxes,
    camera_positions,
    dyadic_vectors,
    int_triangles,
    obbs,
    perspective_params,
    rigid_motions,
    spheres,
    triangles3,
    unit_axes,
    vectors3,
)

from rtgp_lab.geometry import look_at, perspective
from rtgp_lab.geometry.camera import frustum_planes
from rtgp_lab.geometry.intersect import (
    INSIDE,
    OUTSIDE,
    aabb_aabb,
    box_corners,
    closest_point_triangle,
    frustum_aabb,
    frustum_sphere,
    obb_obb,
    plane_aabb,
    plane_points_side,
    plane_sphere,
    sphere_aabb,
    sphere_plane_sweep,
    sphere_sphere,
    sphere_sphere_sweep,
    tri_tri,
    tri_tri_batch,
)


def _move(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ m[:3, :3].T + m[:3, 3]


# --- planes, spheres, boxes --------------------------------------------------------------------


@given(n=unit_axes(), offset=st.floats(-100, 100), box=boxes())
def test_plane_box_vertex_and_extent_forms_agree(
    n: np.ndarray, offset: float, box: tuple[np.ndarray, np.ndarray]
) -> None:
    """sign of f(v_i) = n·v_i + d over the 8 corners (all +: +1, all −: −1, else 0) equals the
    extent form's s ± e test, away from a corner on the plane."""
    lo, hi = box
    plane = np.r_[n, offset]
    corners = box_corners(lo, hi)
    f = corners @ n + offset
    assume(np.abs(f).min() > 1e-9 * (1 + np.abs(corners).max()))
    assert int(plane_points_side(plane, corners)) == int(plane_aabb(plane, lo, hi))


@given(n=unit_axes(), offset=st.floats(-100, 100), sphere=spheres())
def test_plane_sphere_matches_its_extreme_points(
    n: np.ndarray, offset: float, sphere: tuple[np.ndarray, float]
) -> None:
    """The sphere's extreme points along n, c ± r n, decide: both on one side (+1 / −1) or one
    on each (0), away from tangency."""
    c, r = sphere
    top, bottom = (c + r * n) @ n + offset, (c - r * n) @ n + offset
    assume(min(abs(top), abs(bottom)) > 1e-9 * (1 + np.abs(c).max() + r))
    expected = 1 if bottom > 0 else (-1 if top < 0 else 0)
    assert int(plane_sphere(np.r_[2.5 * n, 2.5 * offset], c, r)) == expected  # any |n|


@given(a=spheres(), b=spheres(), motion=rigid_motions())
def test_sphere_sphere_is_symmetric_and_rigid(
    a: tuple[np.ndarray, float], b: tuple[np.ndarray, float], motion: np.ndarray
) -> None:
    """s(A, B) = s(B, A) exactly; s(M A, M B) = s(A, B) away from touching."""
    (ca, ra), (cb, rb) = a, b
    result = bool(sphere_sphere(ca, ra, cb, rb))
    assert result == bool(sphere_sphere(cb, rb, ca, ra))
    gap = float(np.linalg.norm(ca - cb)) - (ra + rb)
    assume(abs(gap) > 1e-9 * (1 + np.abs(np.r_[ca, cb]).max()))
    assert result == (gap <= 0)
    assert bool(sphere_sphere(_move(motion, ca), ra, _move(motion, cb), rb)) == result


@given(lo1=dyadic_vectors(), s1=dyadic_vectors(12), lo2=dyadic_vectors(), s2=dyadic_vectors(12))
@example(lo1=np.zeros(3), s1=np.ones(3), lo2=np.array([1.0, 0, 0]), s2=np.ones(3))
def test_aabb_aabb_is_interval_logic(
    lo1: np.ndarray, s1: np.ndarray, lo2: np.ndarray, s2: np.ndarray
) -> None:
    """overlap ⇔ max(lo1, lo2) ≤ min(hi1, hi2) on every axis (touching faces overlap), and it
    is symmetric."""
    hi1, hi2 = lo1 + np.abs(s1), lo2 + np.abs(s2)
    expected = all(max(lo1[a], lo2[a]) <= min(hi1[a], hi2[a]) for a in range(3))
    assert bool(aabb_aabb(lo1, hi1, lo2, hi2)) == expected
    assert bool(aabb_aabb(lo2, hi2, lo1, hi1)) == expected


@given(sphere=spheres(), box=boxes(), data=st.data())
def test_sphere_aabb_matches_a_witness_and_samples(
    sphere: tuple[np.ndarray, float], box: tuple[np.ndarray, np.ndarray], data: st.DataObject
) -> None:
    """Arvo says overlap ⇔ the box point nearest the centre is within r. Oracle: a witness
    (that clamped point) when it says yes; when it says no, no sampled box point (corners,
    face centres, random points) is within r."""
    c, r = sphere
    lo, hi = box
    q = np.clip(c, lo, hi)
    dist = float(np.linalg.norm(q - c))
    assume(abs(dist - r) > 1e-9 * (1 + np.abs(c).max()))
    result = bool(sphere_aabb(c, r, lo, hi))
    if result:
        assert dist <= r
    else:
        rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
        samples = np.r_[box_corners(lo, hi), rng.uniform(lo, hi, (64, 3)), [(lo + hi) / 2]]
        assert np.linalg.norm(samples - c, axis=1).min() > r


# --- OBB / OBB ---------------------------------------------------------------------------------


def _obb_margin(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> float:
    """max τ such that some x is inside both boxes shrunk by τ (linear program): > 0 when
    they overlap, < 0 when apart. Independent of the SAT."""
    rows, rhs = [], []
    for c, axes, half in (a, b):
        for i in range(3):
            ax = axes[:, i]
            rows += [np.r_[ax, 1.0], np.r_[-ax, 1.0]]
            rhs += [half[i] + ax @ c, half[i] - ax @ c]
    res = linprog(
        [0, 0, 0, -1.0],
        A_ub=np.array(rows),
        b_ub=np.array(rhs),
        bounds=[(None, None)] * 4,
        method="highs",
    )
    assert res.status == 0
    return float(res.x[3])


@given(a=obbs(), b=obbs())
@example(  # separated only by an edge × edge axis (lesson 08)
    a=(np.zeros(3), np.eye(3), np.ones(3)),
    b=(
        3.0 * np.array([1.0, 1.0, 0.0]) / math.sqrt(2),
        np.array([[0.70710678, 0.0, 0.70710678], [0.5, 0.70710678, -0.5], [-0.5, 0.70710678, 0.5]]),
        np.ones(3),
    ),
)
def test_obb_obb_agrees_with_a_linear_program(
    a: tuple[np.ndarray, np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> None:
    """SAT over the 15 axes ⇔ the boxes share a point (LP oracle), away from touching; and
    obb_obb(A, B) = obb_obb(B, A)."""
    margin = _obb_margin(a, b)
    note(f"LP margin {margin}")
    assume(abs(margin) > 1e-7)
    assert bool(obb_obb(*a, *b)) == (margin > 0)
    assert bool(obb_obb(*b, *a)) == (margin > 0)


@given(a=obbs(), b=obbs(), motion=rigid_motions())
def test_obb_obb_is_invariant_under_rigid_motion(
    a: tuple[np.ndarray, np.ndarray, np.ndarray],
    b: tuple[np.ndarray, np.ndarray, np.ndarray],
    motion: np.ndarray,
) -> None:
    """obb_obb(M A, M B) = obb_obb(A, B) away from touching."""
    assume(abs(_obb_margin(a, b)) > 1e-7)
    r = motion[:3, :3]
    moved = [(_move(motion, c), r @ axes, half) for c, axes, half in (a, b)]
    assert bool(obb_obb(*moved[0], *moved[1])) == bool(obb_obb(*a, *b))


# --- triangle / triangle -----------------------------------------------------------------------

Point = tuple[Fraction, Fraction, Fraction]


def _sub(p: Point, q: Point) -> Point:
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def _cross(u: Point, v: Point) -> Point:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _dot(u: Point, v: Point) -> Fraction:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _orient2(
    a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction], c: tuple[Fraction, Fraction]
) -> Fraction:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _on_segment2(
    p: tuple[Fraction, Fraction], a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction]
) -> bool:
    """p collinear with a, b: is it between them?"""
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _segments_meet2(
    p: tuple[Fraction, Fraction],
    q: tuple[Fraction, Fraction],
    r: tuple[Fraction, Fraction],
    s: tuple[Fraction, Fraction],
) -> bool:
    d1, d2 = _orient2(r, s, p), _orient2(r, s, q)
    d3, d4 = _orient2(p, q, r), _orient2(p, q, s)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return (
        (d1 == 0 and _on_segment2(p, r, s))
        or (d2 == 0 and _on_segment2(q, r, s))
        or (d3 == 0 and _on_segment2(r, p, q))
        or (d4 == 0 and _on_segment2(s, p, q))
    )


def _segment_meets_triangle(p: Point, q: Point, tri: list[Point]) -> bool:
    """Exact: does the closed segment pq meet the closed, non-degenerate triangle?"""
    a, b, c = tri
    n = _cross(_sub(b, a), _sub(c, a))
    o1, o2 = _dot(n, _sub(p, a)), _dot(n, _sub(q, a))
    if (o1 > 0 and o2 > 0) or (o1 < 0 and o2 < 0):
        return False
    drop = max(range(3), key=lambda i: abs(n[i]))
    keep = [i for i in range(3) if i != drop]

    def flat(x: Point) -> tuple[Fraction, Fraction]:
        return (x[keep[0]], x[keep[1]])

    fa, fb, fc = flat(a), flat(b), flat(c)

    def in_triangle(x: tuple[Fraction, Fraction]) -> bool:
        s = (_orient2(fa, fb, x), _orient2(fb, fc, x), _orient2(fc, fa, x))
        return all(v >= 0 for v in s) or all(v <= 0 for v in s)

    if o1 == 0 and o2 == 0:  # the segment lies in the triangle's plane
        fp, fq = flat(p), flat(q)
        return (
            in_triangle(fp)
            or in_triangle(fq)
            or any(_segments_meet2(fp, fq, u, v) for u, v in ((fa, fb), (fb, fc), (fc, fa)))
        )
    w = o1 / (o1 - o2)  # where the segment crosses the plane
    x = (p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1]), p[2] + w * (q[2] - p[2]))
    return in_triangle(flat(x))


def exact_tri_tri(a: np.ndarray, b: np.ndarray) -> bool:
    """Exact oracle: closed triangles meet iff an edge of one meets the other (an extreme
    point of the convex intersection lies on the boundary of one of them)."""
    ta = [tuple(Fraction(float(x)) for x in v) for v in a]
    tb = [tuple(Fraction(float(x)) for x in v) for v in b]
    return any(
        _segment_meets_triangle(p, q, tri)  # type: ignore[arg-type]
        for edges, tri in ((ta, tb), (tb, ta))
        for p, q in combinations(edges, 2)
    )


def _area2(t: np.ndarray) -> float:
    return float(np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0])))


@st.composite
def int_triangle_pairs(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """Two integer triangles; half the time both in the plane z = 0 (coplanar pairs are rare
    otherwise, and they are the case the in-plane axes exist for)."""
    a, b = draw(int_triangles()), draw(int_triangles())
    if draw(st.booleans()):
        a[:, 2] = b[:, 2] = 0.0
    return a, b


@given(pair=int_triangle_pairs())
@example(
    pair=(
        np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]),
        np.array([[2.0, 2, 0], [4, 2, 0], [2, 4, 0]]),
    )
)
@example(
    pair=(
        np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]),
        np.array([[1.0, 1, 0], [3, 1, 0], [1, 3, 0]]),
    )
)
@example(
    pair=(
        np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]),
        np.array([[2.0, 0, 0], [3, 0, 1], [3, 1, -1]]),
    )
)
@example(
    pair=(
        np.array([[0.0, 0, 0], [4, 0, 0], [0, 4, 0]]),
        np.array([[1.0, 1, 0], [2, 1, 0], [1, 2, 0]]),
    )
)
@example(
    pair=(
        np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]),
        np.array([[1.0, 1, 1], [1, 1, -1], [3, 3, 0]]),
    )
)
def test_tri_tri_equals_exact_arithmetic_on_integer_triangles(
    pair: tuple[np.ndarray, np.ndarray],
) -> None:
    """On integer corners (every SAT product exact in float64) tri_tri equals an exact
    rational edge/triangle oracle in every case: coplanar, touching at a vertex or along an
    edge, nested, crossing, apart."""
    a, b = pair
    assume(_area2(a) > 0 and _area2(b) > 0)
    assert tri_tri(a, b) == exact_tri_tri(a, b)


@given(a=triangles3(), b=triangles3())
def test_tri_tri_is_symmetric(a: np.ndarray, b: np.ndarray) -> None:
    """tri_tri(a, b) = tri_tri(b, a) for every input: swapping the triangles negates each edge
    cross product exactly, which mirrors every projection and gap test."""
    assert tri_tri(a, b) == tri_tri(b, a)


def _sat_separation(a: np.ndarray, b: np.ndarray) -> float:
    """max over candidate unit axes of the gap between the projections (< 0: overlap depth
    on the best axis); a robustness margin for the invariance property."""
    ea, eb = np.roll(a, -1, axis=0) - a, np.roll(b, -1, axis=0) - b
    na, nb = np.cross(ea[0], ea[1]), np.cross(eb[0], eb[1])
    axes = [na, nb] + [np.cross(u, v) for u in ea for v in eb]
    axes += [np.cross(n, e) for n in (na, nb) for e in (*ea, *eb)]
    best = -math.inf
    for axis in axes:
        length = np.linalg.norm(axis)
        if length < 1e-9:
            continue
        pa, pb = a @ axis / length, b @ axis / length
        best = max(best, pb.min() - pa.max(), pa.min() - pb.max())
    return float(best)


@given(a=triangles3(), b=triangles3(), motion=rigid_motions())
def test_tri_tri_is_invariant_under_rigid_motion(
    a: np.ndarray, b: np.ndarray, motion: np.ndarray
) -> None:
    """tri_tri(M a, M b) = tri_tri(a, b), away from touching (|SAT separation| > 1e-6)."""
    assume(_area2(a) > 1e-3 and _area2(b) > 1e-3)
    assume(abs(_sat_separation(a, b)) > 1e-6)
    assert tri_tri(_move(motion, a), _move(motion, b)) == tri_tri(a, b)


@given(
    a=st.lists(int_triangles(), min_size=1, max_size=6),
    b=st.lists(int_triangles(), min_size=1, max_size=6),
)
def test_tri_tri_batch_equals_pairwise(a: list[np.ndarray], b: list[np.ndarray]) -> None:
    """tri_tri_batch(A[:, None], B[None]) is the table of tri_tri over all pairs."""
    table = tri_tri_batch(np.array(a)[:, None], np.array(b)[None])
    assert table.tolist() == [[tri_tri(x, y) for y in b] for x in a]


@given(p=vectors3(20.0), tri=triangles3(), data=st.data())
def test_closest_point_triangle_beats_samples(
    p: np.ndarray, tri: np.ndarray, data: st.DataObject
) -> None:
    """The closest point lies on the triangle (barycentrics ≥ 0) and is no farther from p than
    any of 200 sampled points of the triangle."""
    assume(_area2(tri) > 1e-3)
    q = closest_point_triangle(p, tri)
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    u, v = np.linalg.lstsq(np.stack([e1, e2], axis=1), q - tri[0], rcond=None)[0]
    assert min(u, v, 1 - u - v) >= -1e-9
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    w = rng.dirichlet(np.ones(3), 200)
    samples = np.r_[w @ tri, tri]
    assert np.linalg.norm(q - p) <= np.linalg.norm(samples - p, axis=1).min() + 1e-9


# --- the view frustum --------------------------------------------------------------------------


@st.composite
def cameras(draw: st.DrawFn) -> np.ndarray:
    """(4, 4) clip_from_world of a perspective camera (up not near the view direction)."""
    eye, target = draw(camera_positions()), draw(camera_positions())
    look = target - eye
    assume(np.linalg.norm(look) > 1e-2)
    up = draw(unit_axes())
    assume(np.linalg.norm(np.cross(look / np.linalg.norm(look), up)) > 1e-2)
    fovy, aspect, near, _ = draw(perspective_params())
    # far/near below 1e4, drawn so rather than filtered: perspective_params goes to 1e5, and
    # rejecting the rest discarded ~80% of the draws, at the edge of hypothesis' health check.
    far = near * draw(st.floats(1.01, 1e4, exclude_max=True))
    return perspective(fovy, aspect, near, far) @ look_at(eye, target, up)


def _clip_inside(clip_from_world: np.ndarray, points: np.ndarray, tol: float) -> np.ndarray:
    """The clip-volume test −w ≤ x, y, z ≤ w (w > 0), independent of the plane extraction;
    ``tol`` > 0 asks for points safely inside, < 0 accepts points just outside."""
    c = np.c_[points, np.ones(len(points))] @ clip_from_world.T
    w = c[:, 3:]
    return (w[:, 0] > 0) & np.all(np.abs(c[:, :3]) <= w * (1 - tol), axis=1)


@given(clip_from_world=cameras(), box=boxes(), data=st.data())
def test_frustum_aabb_agrees_with_corner_sampling(
    clip_from_world: np.ndarray, box: tuple[np.ndarray, np.ndarray], data: st.DataObject
) -> None:
    """INSIDE ⇔ all 8 corners pass the clip test (a convex frustum holds the box iff it holds
    its corners); OUTSIDE ⇒ no sampled point of the box passes it."""
    lo, hi = box
    planes = frustum_planes(clip_from_world)
    code = int(frustum_aabb(planes, lo, hi))
    corners = box_corners(lo, hi)
    dist = corners @ planes[:, :3].T + planes[:, 3]
    assume(np.abs(dist).min() > 1e-6 * (1 + np.abs(corners).max()))
    assert (code == INSIDE) == bool(_clip_inside(clip_from_world, corners, 0.0).all())
    if code == OUTSIDE:
        rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
        samples = np.r_[corners, rng.uniform(lo, hi, (200, 3))]
        assert not _clip_inside(clip_from_world, samples, 1e-9).any()


@given(clip_from_world=cameras(), sphere=spheres(), data=st.data())
def test_frustum_sphere_agrees_with_sampling(
    clip_from_world: np.ndarray, sphere: tuple[np.ndarray, float], data: st.DataObject
) -> None:
    """OUTSIDE ⇒ no sampled point of the sphere is inside the frustum; INSIDE ⇒ every sampled
    point (surface and interior) is."""
    c, r = sphere
    planes = frustum_planes(clip_from_world)
    s = planes[:, :3] @ c + planes[:, 3]
    assume(np.abs(np.abs(s) - r).min() > 1e-6 * (1 + r + np.abs(c).max()))
    code = int(frustum_sphere(planes, c, r))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    u = rng.normal(size=(300, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    samples = c + r * u * np.r_[np.ones(150), rng.uniform(0, 1, 150)][:, None]
    if code == OUTSIDE:
        assert not _clip_inside(clip_from_world, samples, 1e-9).any()
    if code == INSIDE:
        assert _clip_inside(clip_from_world, samples, -1e-9).all()


# --- dynamic tests -----------------------------------------------------------------------------

TIMES = np.linspace(0.0, 1.0, 401)


@given(
    c0=vectors3(10.0),
    c1=vectors3(10.0),
    r=st.floats(0.01, 3.0),
    n=unit_axes(),
    offset=st.floats(-5, 5),
)
@example(
    c0=np.array([2.0, 0, 0]), c1=np.array([8.0, 0, 0]), r=0.5, n=np.array([1.0, 0, 0]), offset=-5.0
)
def test_sphere_plane_sweep_is_the_first_sampled_contact(
    c0: np.ndarray, c1: np.ndarray, r: float, n: np.ndarray, offset: float
) -> None:
    """With s(t) the centre's signed distance: at the returned t, |s(t)| = r (or t = 0 with
    |s(0)| ≤ r) and no earlier sampled time is in contact; None ⇒ no sampled contact."""
    s = (c0 + TIMES[:, None] * (c1 - c0)) @ n + offset
    contact = np.abs(s) - r
    assume(np.abs(contact).min() > 1e-6)  # no sample grazes the contact
    t = sphere_plane_sweep(c0, c1, r, np.r_[n, offset])
    if t is None:
        assert (contact > 0).all()
        return
    assert 0.0 <= t <= 1.0
    assert (contact[TIMES < t - 1e-9] > 0).all()
    at = float((c0 + t * (c1 - c0)) @ n + offset)
    assert abs(abs(at) - r) <= 1e-9 * (1 + np.abs(c0).max() + np.abs(c1).max()) or (
        t == 0 and abs(at) <= r
    )


@given(
    a=vectors3(10.0),
    va=vectors3(10.0),
    ra=st.floats(0.01, 3.0),
    b=vectors3(10.0),
    vb=vectors3(10.0),
    rb=st.floats(0.01, 3.0),
)
@example(
    a=np.zeros(3),
    va=np.array([10.0, 0, 0]),
    ra=1.0,
    b=np.array([6.0, 0.5, 0]),
    vb=np.array([-2.0, 0, 0]),
    rb=1.0,
)
def test_sphere_sphere_sweep_is_the_first_sampled_contact_and_symmetric(
    a: np.ndarray, va: np.ndarray, ra: float, b: np.ndarray, vb: np.ndarray, rb: float
) -> None:
    """|a(t) − b(t)| = r_a + r_b at the returned t, no earlier sampled contact, None ⇒ no
    sampled contact; swapping A and B gives the same answer."""
    gap = np.linalg.norm((a - b) + TIMES[:, None] * (va - vb), axis=1) - (ra + rb)
    assume(np.abs(gap).min() > 1e-6)
    t = sphere_sphere_sweep(a, va, ra, b, vb, rb)
    t_swapped = sphere_sphere_sweep(b, vb, rb, a, va, ra)
    assert (t is None) == (t_swapped is None)
    if t is None:
        assert (gap > 0).all()
        return
    assert t_swapped is not None and abs(t - t_swapped) <= 1e-12
    assert (gap[TIMES < t - 1e-9] > 0).all()
    dist = float(np.linalg.norm((a + t * va) - (b + t * vb)))
    assert abs(dist - (ra + rb)) <= 1e-8 * (1 + ra + rb) or (t == 0 and dist <= ra + rb)
