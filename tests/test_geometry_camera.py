"""Properties of rtgp_lab.geometry.camera: look_at, projections, viewport, frustum planes."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from strategies import (
    axes,
    camera_positions,
    ortho_params,
    perspective_params,
    viewport_params,
)

from rtgp_lab.geometry import (
    FRUSTUM_PLANE_NAMES,
    NDC_CUBE_CORNERS,
    frustum_corners,
    frustum_planes,
    inverse,
    look_at,
    orthographic,
    perspective,
    perspective_reversed_z,
    transform_points,
    viewport,
)


def view_frustum_corners(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    """The (8, 3) view-space corners from the parameters, in NDC_CUBE_CORNERS order:
    at distance d the half-height is d·tan(fovy/2) and the half-width aspect times that."""
    out = []
    for x_d, y_d, z_d in NDC_CUBE_CORNERS:
        d = near if z_d < 0 else far
        half_h = d * math.tan(fovy / 2)
        out.append([x_d * aspect * half_h, y_d * half_h, -d])
    return np.array(out)


@st.composite
def cameras(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eye, target, up) with target − eye at least 1 cm and up not within ~0.6° of it."""
    eye, target, up = draw(camera_positions()), draw(camera_positions()), draw(axes())
    look = target - eye
    assume(np.linalg.norm(look) > 1e-2)
    sin_angle = np.linalg.norm(np.cross(look, up)) / (np.linalg.norm(look) * np.linalg.norm(up))
    assume(sin_angle > 1e-2)
    return eye, target, up


@given(camera=cameras())
@example(camera=(np.zeros(3), np.array([0.0, 0.0, -1.0]), np.array([0.0, 1.0, 0.0])))
def test_look_at_is_a_rigid_view_transform(
    camera: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> None:
    """V = look_at(e, t, u): RᵀR = I, det R = +1, V e = 0, V t = (0, 0, −|t − e|), and the up
    hint maps into the upper half of the yz-plane (x = 0, y > 0)."""
    eye, target, up = camera
    v = look_at(eye, target, up)
    r = v[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(r) - 1.0) < 1e-12
    scale_ = 1.0 + float(np.abs(eye).max())
    np.testing.assert_allclose(transform_points(v, eye), 0.0, atol=1e-12 * scale_)
    dist = float(np.linalg.norm(target - eye))
    np.testing.assert_allclose(transform_points(v, target), [0, 0, -dist], atol=1e-11 * scale_)
    up_view = r @ up
    note(f"up in view space = {up_view}")
    assert abs(up_view[0]) < 1e-12 and up_view[1] > 0


def test_look_at_canonical_is_identity() -> None:
    """A camera at the origin looking down −z with y up is the canonical configuration."""
    np.testing.assert_allclose(look_at([0, 0, 0], [0, 0, -1], [0, 1, 0]), np.eye(4), atol=0)


@given(params=perspective_params())
@example(params=(math.radians(60), 16 / 9, 0.1, 1000.0))
def test_perspective_maps_frustum_corners_to_ndc_cube(
    params: tuple[float, float, float, float],
) -> None:
    """P · corner / w = the NDC cube corner (±1, ±1, ±1), near face at z = −1, far at +1."""
    corners = view_frustum_corners(*params)
    ndc = transform_points(perspective(*params), corners)
    note(f"max error {np.abs(ndc - NDC_CUBE_CORNERS).max():.3g}")
    np.testing.assert_allclose(ndc, NDC_CUBE_CORNERS, atol=1e-9)


@given(params=perspective_params(), x=st.floats(-1, 1), y=st.floats(-1, 1), d=st.floats(0, 1))
def test_perspective_w_is_the_distance(
    params: tuple[float, float, float, float], x: float, y: float, d: float
) -> None:
    """clip w = −z_view: the perspective divide is a divide by the distance along −z."""
    _fovy, _aspect, near, far = params
    z = -(near + d * (far - near))
    clip = perspective(*params) @ np.array([x, y, z, 1.0])
    assert clip[3] == -z


@given(params=ortho_params())
def test_orthographic_maps_box_corners_to_ndc_cube(
    params: tuple[float, float, float, float, float, float],
) -> None:
    """O · (x ∈ {l, r}, y ∈ {b, t}, z ∈ {−n, −f}) = (±1, ±1, ±1), and w stays 1."""
    left, right, bottom, top, near, far = params
    corners = np.array(
        [
            [left if x < 0 else right, bottom if y < 0 else top, -near if z < 0 else -far]
            for x, y, z in NDC_CUBE_CORNERS
        ]
    )
    m = orthographic(*params)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    extent = max(abs(v) for v in params) / min(right - left, top - bottom, far - near)
    np.testing.assert_allclose(transform_points(m, corners), NDC_CUBE_CORNERS, atol=1e-13 * extent)


@given(params=viewport_params())
def test_viewport_maps_ndc_corners_to_window_corners(
    params: tuple[float, float, float, float, float, float],
) -> None:
    """window_from_ndc (±1, ±1, ±1) = (x or x + w, y or y + h, depth_near or depth_far)."""
    x, y, width, height, dn, df = params
    expected = np.array(
        [
            [x if xd < 0 else x + width, y if yd < 0 else y + height, dn if zd < 0 else df]
            for xd, yd, zd in NDC_CUBE_CORNERS
        ]
    )
    window = transform_points(viewport(*params), NDC_CUBE_CORNERS)
    np.testing.assert_allclose(window, expected, rtol=0, atol=1e-12)


def test_viewport_centre_is_a_half_integer_pixel_centre_for_odd_sizes() -> None:
    """NDC (0, 0) lands at (x + w/2, y + h/2): the centre of pixel (1, 1) of a 3x3 viewport."""
    np.testing.assert_allclose(transform_points(viewport(0, 0, 3, 3), [0, 0, 0]), [1.5, 1.5, 0.5])


@st.composite
def world_cameras(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, tuple[float, ...]]:
    """(clip_from_world, view_from_world, (fovy, aspect, near, far))."""
    eye, target, up = draw(cameras())
    fovy = draw(st.floats(0.1, 3.0))
    aspect = draw(st.floats(0.2, 5.0))
    near = draw(st.floats(0.05, 5.0))
    far = near * draw(st.floats(2.0, 1e3))
    view = look_at(eye, target, up)
    return perspective(fovy, aspect, near, far) @ view, view, (fovy, aspect, near, far)


def _world_point_in_frustum(
    view: np.ndarray, params: tuple[float, ...], fx: float, fy: float, fd: float
) -> np.ndarray:
    """The world point at fraction fd of the depth range and fractions (fx, fy) ∈ [−1, 1] of
    the half-extent at that depth; inside the frustum exactly when |fx|, |fy| <= 1, fd ∈ [0, 1]."""
    fovy, aspect, near, far = params
    d = near + fd * (far - near)
    half_h = d * math.tan(fovy / 2)
    p_view = np.array([fx * aspect * half_h, fy * half_h, -d])
    return transform_points(inverse(view), p_view)


@given(cam=world_cameras(), fx=st.floats(-1, 1), fy=st.floats(-1, 1), fd=st.floats(0, 1))
def test_points_inside_the_frustum_are_inside_all_planes(
    cam: tuple[np.ndarray, np.ndarray, tuple[float, ...]], fx: float, fy: float, fd: float
) -> None:
    """For p inside the frustum, a·x + b·y + c·z + d >= 0 for all six planes; the near plane's
    value is the distance to it, |p − eye| along the view axis minus near."""
    clip_from_world, view, params = cam
    planes = frustum_planes(clip_from_world)
    p = _world_point_in_frustum(view, params, fx, fy, fd)
    dist = planes[:, :3] @ p + planes[:, 3]
    note(dict(zip(FRUSTUM_PLANE_NAMES, dist.tolist(), strict=True)))
    scale_ = 1e-9 * (1.0 + float(np.abs(p).max()) + params[3])
    assert np.all(dist >= -scale_)
    np.testing.assert_allclose(np.linalg.norm(planes[:, :3], axis=1), 1.0, atol=1e-12)
    near, far = params[2], params[3]
    expected_near = fd * (far - near)
    assert abs(dist[4] - expected_near) < scale_ * 10
    assert abs(dist[5] - (far - near - expected_near)) < scale_ * 10


@given(
    cam=world_cameras(),
    fx=st.floats(-1, 1),
    fy=st.floats(-1, 1),
    fd=st.floats(0, 1),
    which=st.sampled_from(["x", "y", "near", "far"]),
)
def test_points_outside_the_frustum_are_outside_a_plane(
    cam: tuple[np.ndarray, np.ndarray, tuple[float, ...]],
    fx: float,
    fy: float,
    fd: float,
    which: str,
) -> None:
    """Pushing a point 10% beyond one side makes that plane's signed distance negative."""
    clip_from_world, view, params = cam
    if which == "x":
        fx = 1.1 if fx >= 0 else -1.1
    elif which == "y":
        fy = 1.1 if fy >= 0 else -1.1
    else:
        fd = -0.1 if which == "near" else 1.1
    p = _world_point_in_frustum(view, params, fx, fy, fd)
    planes = frustum_planes(clip_from_world)
    dist = planes[:, :3] @ p + planes[:, 3]
    note(dict(zip(FRUSTUM_PLANE_NAMES, dist.tolist(), strict=True)))
    assert dist.min() < 0


# Each NDC corner lies on one x plane, one y plane and one z plane.
CORNER_PLANES = [
    (0 if x < 0 else 1, 2 if y < 0 else 3, 4 if z < 0 else 5) for x, y, z in NDC_CUBE_CORNERS
]


@given(cam=world_cameras())
def test_frustum_corners_lie_on_three_planes(
    cam: tuple[np.ndarray, np.ndarray, tuple[float, ...]],
) -> None:
    """Each corner c has |plane · c| ≈ 0 on its three planes and >= 0 on the other three; and
    the corners equal those computed from fovy, aspect, near, far."""
    clip_from_world, view, params = cam
    corners = frustum_corners(clip_from_world)
    planes = frustum_planes(clip_from_world)
    dist = corners @ planes[:, :3].T + planes[:, 3]
    tol = 1e-8 * (1.0 + float(np.abs(corners).max()))
    for i, on in enumerate(CORNER_PLANES):
        note(f"corner {i}: {dist[i]}")
        np.testing.assert_allclose(dist[i, list(on)], 0.0, atol=tol)
        assert np.all(dist[i] >= -tol)
    expected = transform_points(inverse(view), view_frustum_corners(*params))
    np.testing.assert_allclose(corners, expected, atol=tol)


def test_frustum_planes_of_an_orthographic_box() -> None:
    """For glOrtho(−1, 2, −3, 4, 1, 10) the planes are x >= −1, x <= 2, y >= −3, y <= 4,
    z <= −1, z >= −10 (view = world)."""
    planes = frustum_planes(orthographic(-1, 2, -3, 4, 1, 10))
    expected = np.array(
        [[1, 0, 0, 1], [-1, 0, 0, 2], [0, 1, 0, 3], [0, -1, 0, 4], [0, 0, -1, -1], [0, 0, 1, 10]]
    )
    np.testing.assert_allclose(planes, expected, atol=1e-14)


@given(params=perspective_params(), d=st.floats(0, 1))
def test_reversed_z_is_one_minus_standard_window_depth(
    params: tuple[float, float, float, float], d: float
) -> None:
    """z_ndc of perspective_reversed_z = 1 − window depth of perspective (depth range [0, 1]):
    near → 1, far → 0, and x, y, w are those of the standard matrix."""
    _fovy, _aspect, near, far = params
    dist = near + d * (far - near)
    p = np.array([0.3, -0.2, -dist])
    standard = transform_points(viewport(0, 0, 1, 1) @ perspective(*params), p)
    reversed_ = transform_points(perspective_reversed_z(*params), p)
    np.testing.assert_allclose(reversed_[2], 1.0 - standard[2], atol=1e-9)
    std_clip = perspective(*params)
    rev_clip = perspective_reversed_z(*params)
    np.testing.assert_array_equal(rev_clip[[0, 1, 3]], std_clip[[0, 1, 3]])
    ends = transform_points(rev_clip, [[0, 0, -near], [0, 0, -far]])[:, 2]
    np.testing.assert_allclose(ends, [1.0, 0.0], atol=1e-9)


@given(near=st.floats(0.01, 10.0), dist_over_near=st.floats(1.0, 1e12))
def test_infinite_reversed_z_is_near_over_distance(near: float, dist_over_near: float) -> None:
    """With far = None, z_ndc = near / distance: 1 at the near plane, → 0 at infinity."""
    m = perspective_reversed_z(1.0, 1.0, near)
    z = transform_points(m, [0.0, 0.0, -near * dist_over_near])[2]
    assert abs(z - 1.0 / dist_over_near) <= 1e-15 * (1.0 / dist_over_near) + 1e-300
