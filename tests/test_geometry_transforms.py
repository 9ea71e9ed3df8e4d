"""Properties of rtgp_lab.geometry.transforms: builders, composition, inverses, normals."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from strategies import (
    affine_matrices,
    angles,
    axes,
    finite_floats,
    scale_factors,
    unit_axes,
    vectors3,
)

from rtgp_lab.geometry import (
    compose,
    inverse,
    normal_matrix,
    perspective,
    reflect,
    rotate_axis,
    rotate_x,
    rotate_y,
    rotate_z,
    scale,
    shear,
    transform_points,
    transform_vectors,
    translate,
)


def test_elementary_rotations_are_the_notes_matrices() -> None:
    """R_yz(ψ), R_zx(θ), R_xy(φ) of the notes, entry by entry, at ψ = θ = φ = 0.3."""
    a = 0.3
    c, s = math.cos(a), math.sin(a)
    np.testing.assert_allclose(
        rotate_x(a)[:3, :3], [[1, 0, 0], [0, c, -s], [0, s, c]], rtol=0, atol=1e-15
    )
    np.testing.assert_allclose(
        rotate_y(a)[:3, :3], [[c, 0, s], [0, 1, 0], [-s, 0, c]], rtol=0, atol=1e-15
    )
    np.testing.assert_allclose(
        rotate_z(a)[:3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]], rtol=0, atol=1e-15
    )


def test_rotations_are_right_handed() -> None:
    """R_z(90°) x̂ = ŷ, R_x(90°) ŷ = ẑ, R_y(90°) ẑ = x̂ (counter-clockwise about each axis)."""
    q = math.pi / 2
    np.testing.assert_allclose(transform_vectors(rotate_z(q), [1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(transform_vectors(rotate_x(q), [0, 1, 0]), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(transform_vectors(rotate_y(q), [0, 0, 1]), [1, 0, 0], atol=1e-15)


def test_shear_fills_the_notes_entries() -> None:
    """shear(xy, xz, yx, yz, zx, zy) = [[1, yx, zx], [xy, 1, zy], [xz, yz, 1]] (notes' layout)."""
    m = shear(xy=1.0, xz=2.0, yx=3.0, yz=4.0, zx=5.0, zy=6.0)
    np.testing.assert_array_equal(m[:3, :3], [[1, 3, 5], [1, 1, 6], [2, 4, 1]])
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(m[:3, 3], [0, 0, 0])


def test_scale_and_translate_layouts() -> None:
    """scale(s) = diag(s, 1); translate(t) has t in the last column; scalar s is uniform."""
    np.testing.assert_array_equal(scale([2, 3, 4]), np.diag([2.0, 3.0, 4.0, 1.0]))
    np.testing.assert_array_equal(scale(2.0), np.diag([2.0, 2.0, 2.0, 1.0]))
    np.testing.assert_array_equal(translate([1, 2, 3])[:, 3], [1, 2, 3, 1])


@given(axis=axes(), angle=angles())
@example(axis=np.array([0.0, 0.0, 1.0]), angle=math.pi)
def test_rotate_axis_is_a_rotation(axis: np.ndarray, angle: float) -> None:
    """Rodrigues: RᵀR = I, det R = 1, R u = u (the axis is fixed)."""
    r = rotate_axis(axis, angle)[:3, :3]
    u = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(r) - 1.0) < 1e-12
    np.testing.assert_allclose(r @ u, u, atol=1e-12)


@given(angle=angles())
def test_rotate_axis_matches_elementary_rotations(angle: float) -> None:
    """rotate_axis(x̂, a) = rotate_x(a), likewise for ŷ and ẑ."""
    for axis, builder in (((1, 0, 0), rotate_x), ((0, 1, 0), rotate_y), ((0, 0, 1), rotate_z)):
        np.testing.assert_allclose(rotate_axis(axis, angle), builder(angle), atol=1e-14)


@given(a=affine_matrices(), b=affine_matrices(), c=affine_matrices(), p=vectors3())
def test_compose_is_right_to_left(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, p: np.ndarray
) -> None:
    """compose(a, b, c) = a @ b @ c, and compose(a, b, c) p = a (b (c p)): c acts first."""
    m = compose(a, b, c)
    np.testing.assert_allclose(m, a @ b @ c, rtol=1e-12, atol=1e-12)
    stepwise = transform_points(a, transform_points(b, transform_points(c, p)))
    scale_ = 1.0 + float(np.abs(stepwise).max()) + float(np.abs(m).max()) * (1 + np.abs(p).max())
    np.testing.assert_allclose(transform_points(m, p), stepwise, atol=1e-12 * scale_)


def test_compose_order_matters() -> None:
    """T·R p ≠ R·T p: rotating then translating (1,0,0) gives (2,1,0); the other way (0,3,0)."""
    t, r = translate([2, 0, 0]), rotate_z(math.pi / 2)
    np.testing.assert_allclose(transform_points(compose(t, r), [1, 0, 0]), [2, 1, 0], atol=1e-15)
    np.testing.assert_allclose(transform_points(compose(r, t), [1, 0, 0]), [0, 3, 0], atol=1e-15)
    np.testing.assert_array_equal(compose(), np.eye(4))


@given(m=affine_matrices())
def test_inverse_of_affine_composition(m: np.ndarray) -> None:
    """inverse(m) @ m = I and m @ inverse(m) = I, to within cond(m) · 1e-14."""
    cond = float(np.linalg.cond(m))
    note(f"cond(m) = {cond:.3g}")
    tol = 1e-14 * cond * (1.0 + float(np.abs(m[:3, 3]).max()))
    np.testing.assert_allclose(inverse(m) @ m, np.eye(4), atol=tol)
    np.testing.assert_allclose(m @ inverse(m), np.eye(4), atol=tol)
    np.testing.assert_array_equal(inverse(m)[3], [0, 0, 0, 1])


@given(a=affine_matrices(2), b=affine_matrices(2))
def test_inverse_of_product_reverses_order(a: np.ndarray, b: np.ndarray) -> None:
    """(a b)⁻¹ = b⁻¹ a⁻¹ (the notes: invert each transformation, in the reverse order)."""
    lhs, rhs = inverse(compose(a, b)), compose(inverse(b), inverse(a))
    tol = 1e-13 * float(np.linalg.cond(a) * np.linalg.cond(b)) * (1 + float(np.abs(lhs).max()))
    np.testing.assert_allclose(lhs, rhs, atol=tol)


def test_inverse_of_projective_matrix() -> None:
    """inverse(P) P = I for a perspective matrix (the general, non-affine path)."""
    p = perspective(1.0, 1.5, 0.1, 100.0)
    np.testing.assert_allclose(inverse(p) @ p, np.eye(4), atol=1e-12)


@given(normal=axes(), p=vectors3())
def test_reflect_is_an_involution_with_det_minus_one(normal: np.ndarray, p: np.ndarray) -> None:
    """H = reflect(n): H H = I, det H = −1, H n = −n, and points of the plane n·p = 0 stay."""
    h = reflect(normal)
    n = normal / np.linalg.norm(normal)
    np.testing.assert_allclose(h @ h, np.eye(4), atol=1e-14)
    assert abs(np.linalg.det(h) + 1.0) < 1e-12
    np.testing.assert_allclose(transform_vectors(h, n), -n, atol=1e-14)
    on_plane = p - (p @ n) * n
    np.testing.assert_allclose(transform_points(h, on_plane), on_plane, atol=1e-12)


def test_reflect_about_axis_plane_is_the_notes_minus_one_scale() -> None:
    """reflect(ŷ) = scale(1, −1, 1): the notes' reflection across the x axis, in 3D."""
    np.testing.assert_array_equal(reflect([0, 1, 0]), scale([1, -1, 1]))


@given(sx=scale_factors(), sy=scale_factors(), sz=scale_factors(), a=unit_axes(), b=unit_axes())
def test_normal_matrix_keeps_normals_perpendicular(
    sx: float, sy: float, sz: float, a: np.ndarray, b: np.ndarray
) -> None:
    """For tangents t1, t2 and n = t1 × t2: (N n) · (A t1) = (N n) · (A t2) = 0, N = A⁻ᵀ."""
    n = np.cross(a, b)
    assume(np.linalg.norm(n) > 1e-3)
    m = compose(rotate_axis([1, 2, 3], 0.7), scale([sx, sy, sz]))
    nn = normal_matrix(m) @ n
    nn /= np.linalg.norm(nn)
    for t in (a, b):
        tt = transform_vectors(m, t)
        tt /= np.linalg.norm(tt)
        note(f"dot = {nn @ tt:.3g}")
        assert abs(nn @ tt) < 1e-12


def test_naive_normal_transform_is_wrong_under_nonuniform_scale() -> None:
    """Under scale(2, 1, 1) the 45° normal (1,1,0)/√2 goes naively to (2,1,0), correctly to
    (½,1,0): an error of atan(2) − atan(½) ≈ 36.87°."""
    m = scale([2.0, 1.0, 1.0])
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    naive = transform_vectors(m, n)
    correct = normal_matrix(m) @ n
    cos = naive @ correct / (np.linalg.norm(naive) * np.linalg.norm(correct))
    error_deg = math.degrees(math.acos(cos))
    expected_deg = math.degrees(math.atan(2.0) - math.atan(0.5))
    assert abs(error_deg - expected_deg) < 1e-9
    tangent = transform_vectors(m, [1.0, -1.0, 0.0])
    assert abs(correct @ tangent) < 1e-15
    assert abs(naive @ tangent) > 1.0


@given(m=affine_matrices(), v=vectors3())
def test_transform_vectors_ignores_translation(m: np.ndarray, v: np.ndarray) -> None:
    """M v (w = 0) = M p1 − M p0 for p1 − p0 = v: the difference of two transformed points."""
    p0 = np.array([0.5, -0.25, 2.0])
    lhs = transform_vectors(m, v)
    rhs = transform_points(m, p0 + v) - transform_points(m, p0)
    note(f"lhs = {lhs}, rhs = {rhs}")
    np.testing.assert_allclose(lhs, rhs, atol=1e-9 * (1.0 + float(np.abs(m).max())) * 10)


@given(p=st.lists(vectors3(), min_size=1, max_size=5).map(np.array), w=finite_floats(10.0))
def test_transform_points_divides_by_w(p: np.ndarray, w: float) -> None:
    """transform_points(w·M, p) = transform_points(M, p): (x, y, z, w) and w·(x, y, z, w) are
    the same point after the divide by w."""
    assume(abs(w) > 1e-3)
    m = compose(translate([1.0, 2.0, 3.0]), rotate_z(0.4))
    out = transform_points(w * m, p)
    np.testing.assert_allclose(out, transform_points(m, p), rtol=1e-12, atol=1e-9)
    assert out.shape == p.shape
    assert transform_points(m, p[0]).shape == (3,)
