"""Camera matrices with OpenGL conventions (notes: "Look At", "View-Frustum", "The canonical
view volume", "Window to Viewport transformation").

Right-handed view space looking down -z; clip volume -w <= x, y, z <= w; NDC in [-1, 1]^3;
window depth in [0, 1]. All matrices are (4, 4) float64 acting on column vectors.

Shapes:
    planes: (6, 4) float64 rows (a, b, c, d), unit inward normal (a, b, c): a point p is on
        the inside when a·x + b·y + c·z + d >= 0, and that value is its distance to the plane.
    corners: (8, 3) float64, in the order of ``NDC_CUBE_CORNERS``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry import _validate as check
from rtgp_lab.geometry.tolerances import TOLERANCES
from rtgp_lab.geometry.transforms import inverse, transform_points

# The corners of the NDC cube: the near face (z = -1) then the far face (z = +1), each
# counter-clockwise seen from the camera: bottom-left, bottom-right, top-right, top-left.
NDC_CUBE_CORNERS = np.array(
    [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, 1.0],
        [1.0, 1.0, 1.0],
        [-1.0, 1.0, 1.0],
    ]
)
NDC_CUBE_CORNERS.setflags(write=False)

FRUSTUM_PLANE_NAMES = ("left", "right", "bottom", "top", "near", "far")


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if not np.isfinite(n) or n < TOLERANCES.zero_norm:
        raise ValueError(f"{what} must be a finite non-zero vector, got {v.tolist()}")
    return v / n


def _check_perspective_args(func: str, fovy: float, aspect: float, near: float) -> float:
    """Validate fovy, aspect and near; return c = 1 / tan(fovy / 2)."""
    if not (0.0 < fovy < np.pi):
        raise ValueError(f"{func}: fovy must be in (0, pi) radians, got {fovy}")
    if not (0.0 < aspect < np.inf):
        raise ValueError(f"{func}: aspect must be finite and > 0, got {aspect}")
    if not (0.0 < near < np.inf):
        raise ValueError(f"{func}: near must be finite and > 0, got {near}")
    return float(1.0 / np.tan(fovy / 2.0))


def look_at(eye: ArrayLike, target: ArrayLike, up: ArrayLike) -> np.ndarray:
    """view_from_world of a camera at ``eye`` looking at ``target``.

    The notes' basis: w = -look/|look|, u = up x w / |up x w|, v = w x u, then
    M_view = [u; v; w] · T(-eye).

    Args:
        eye: (3,) world-space camera position.
        target: (3,) world-space point the camera looks at.
        up: (3,) world-space up hint, not parallel to target - eye.
    """
    eye = check.vector3(eye, "look_at", "eye")
    look = check.vector3(target, "look_at", "target") - eye
    up = check.vector3(up, "look_at", "up")
    w = -_unit(look, "look_at: target - eye")
    u = _unit(np.cross(up, w), "look_at: up x w (up parallel to target - eye?)")
    v = np.cross(w, u)
    view_from_world = np.eye(4)
    view_from_world[0, :3], view_from_world[1, :3], view_from_world[2, :3] = u, v, w
    view_from_world[:3, 3] = -view_from_world[:3, :3] @ eye
    return view_from_world


def perspective(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    """clip_from_view of a symmetric perspective frustum (the notes' matrix, gluPerspective).

    Args:
        fovy: vertical field of view in radians, in (0, pi).
        aspect: width / height of the viewport, > 0.
        near: distance to the near plane, > 0.
        far: distance to the far plane, > near.
    """
    c = _check_perspective_args("perspective", fovy, aspect, near)
    if not (near < far < np.inf):
        raise ValueError(f"perspective: need 0 < near < far < inf, got near={near}, far={far}")
    m = np.zeros((4, 4))
    m[0, 0] = c / aspect
    m[1, 1] = c
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def perspective_infinite(fovy: float, aspect: float, near: float) -> np.ndarray:
    """clip_from_view of ``perspective`` with the far plane at infinity (far -> inf):

        m22 = −1, m23 = −2·near, m32 = −1

    A view point (x, y, z, 0) at infinity in front of the eye (z < 0) has clip z = w = −z,
    window depth exactly 1: on the far plane, never beyond it (z-fail shadow volumes'
    far caps, ``geometry/shadow_volume.py``). Depth precision near the eye is that of a
    very large far plane.
    """
    c = _check_perspective_args("perspective_infinite", fovy, aspect, near)
    m = np.zeros((4, 4))
    m[0, 0] = c / aspect
    m[1, 1] = c
    m[2, 2] = -1.0
    m[2, 3] = -2.0 * near
    m[3, 2] = -1.0
    return m


def orthographic(
    left: float, right: float, bottom: float, top: float, near: float, far: float
) -> np.ndarray:
    """clip_from_view of an orthographic box (glOrtho): a scale and a translation.

    Maps x in [left, right] to [-1, 1], y in [bottom, top] to [-1, 1] and the view-space
    z in [-near, -far] to [-1, 1] (near and far are distances along -z, as in glOrtho).

    Args:
        left, right: view-space x of the box's sides.
        bottom, top: view-space y of the box's sides.
        near, far: distances from the eye to the near and far planes along -z.
    """
    bounds = np.array([left, right, bottom, top, near, far], dtype=np.float64)
    if not np.all(np.isfinite(bounds)):
        raise ValueError(f"orthographic: bounds must be finite, got {bounds.tolist()}")
    if right == left or top == bottom or far == near:
        raise ValueError(
            f"orthographic: empty box left={left} right={right} bottom={bottom} top={top} "
            f"near={near} far={far}"
        )
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 3] = -(far + near) / (far - near)
    return m


def viewport(
    x: float, y: float, width: float, height: float, depth_near: float = 0.0, depth_far: float = 1.0
) -> np.ndarray:
    """window_from_ndc (glViewport + glDepthRange), rule R4 of docs/conformance.md.

    x_w = (w/2)·x_d + x + w/2, y_w = (h/2)·y_d + y + h/2, z_w = ((f-n)/2)·z_d + (n+f)/2.
    Window coordinates are y-up with pixel centres at half-integers. This is the notes'
    M_viewport with [x_min, x_max] = [-1, 1] and [u_min, u_max] = [x, x + width].

    Args:
        x, y: window coordinates of the viewport's lower-left corner, in pixels.
        width, height: viewport size in pixels, > 0.
        depth_near, depth_far: window depth of NDC z = -1 and z = +1 (glDepthRange).
    """
    values = np.array([x, y, width, height, depth_near, depth_far], dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise ValueError(f"viewport: arguments must be finite, got {values.tolist()}")
    if not (width > 0 and height > 0):
        raise ValueError(f"viewport: width and height must be > 0, got {width} x {height}")
    m = np.eye(4)
    m[0, 0], m[0, 3] = width / 2.0, x + width / 2.0
    m[1, 1], m[1, 3] = height / 2.0, y + height / 2.0
    m[2, 2], m[2, 3] = (depth_far - depth_near) / 2.0, (depth_near + depth_far) / 2.0
    return m


def perspective_reversed_z(
    fovy: float, aspect: float, near: float, far: float | None = None
) -> np.ndarray:
    """clip_from_view of a reversed-Z perspective for a [0, 1] clip depth (glClipControl
    with GL_ZERO_TO_ONE, Vulkan and D3D's native range).

    The near plane goes to NDC z = 1 and the far plane to z = 0, so that the many float
    values close to 0 serve the distant half of the scene. With d = -z_view the distance::

        z_ndc = n·(f - d) / ((f - n)·d)     finite far: row 2 = (0, 0, n/(f-n), n·f/(f-n))
        z_ndc = n / d                        far=None:  row 2 = (0, 0, 0, n)

    Rows 0, 1 and 3 are those of ``perspective``. Use it with the depth test GREATER, the depth
    buffer cleared to 0 and ``viewport(..., depth_near=0, depth_far=1)`` replaced by the
    ZERO_TO_ONE rule z_w = z_ndc (docs/conformance.md R4). It is exactly 1 - the standard window
    depth: reversing alone gains nothing in a fixed-point (D24) buffer; a float buffer gains
    roughly constant relative precision.

    Args:
        fovy: vertical field of view in radians, in (0, pi).
        aspect: width / height of the viewport, > 0.
        near: distance to the near plane, > 0.
        far: distance to the far plane, > near, or None for an infinite far plane.
    """
    c = _check_perspective_args("perspective_reversed_z", fovy, aspect, near)
    m = np.zeros((4, 4))
    m[0, 0] = c / aspect
    m[1, 1] = c
    if far is None:
        m[2, 3] = near
    else:
        if not (near < far < np.inf):
            raise ValueError(
                "perspective_reversed_z: need 0 < near < far < inf (or far=None), "
                f"got near={near}, far={far}"
            )
        m[2, 2] = near / (far - near)
        m[2, 3] = near * far / (far - near)
    m[3, 2] = -1.0
    return m


def frustum_planes(clip_from_world: ArrayLike) -> np.ndarray:
    """The six planes of the view frustum in world space (Gribb & Hartmann, 2001).

    A world point p (homogeneous, w = 1) is inside when -w_c <= x_c, y_c, z_c <= w_c for
    (x_c, y_c, z_c, w_c) = M p. With r0..r3 the rows of M, each inequality is one plane:
    left (r3 + r0)·p >= 0, right (r3 - r0)·p >= 0, bottom r3 + r1, top r3 - r1, near r3 + r2,
    far r3 - r2. Each row is scaled so that (a, b, c) is a unit vector, which makes
    a·x + b·y + c·z + d the signed distance, positive inside.

    Args:
        clip_from_world: (4, 4) matrix with the OpenGL clip volume (z in [-w, w]), e.g.
            perspective(...) @ look_at(...) or an orthographic projection.

    Returns:
        (6, 4) float64 planes in the order of ``FRUSTUM_PLANE_NAMES``: left, right, bottom,
        top, near, far.
    """
    m = check.matrix4(clip_from_world, "frustum_planes", "clip_from_world")
    r0, r1, r2, r3 = m
    planes = np.stack([r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 + r2, r3 - r2])
    lengths = np.linalg.norm(planes[:, :3], axis=1)
    for name, length in zip(FRUSTUM_PLANE_NAMES, lengths, strict=True):
        if length < TOLERANCES.zero_norm:
            raise ValueError(
                f"frustum_planes: the {name} plane of clip_from_world has no normal "
                "(an infinite far plane, or a singular matrix?)"
            )
    return planes / lengths[:, None]


def frustum_corners(clip_from_world: ArrayLike) -> np.ndarray:
    """The eight world-space corners of the view frustum: the NDC cube's corners mapped back.

    corner = world_from_clip (x_d, y_d, z_d, 1), divided by its w, for the corners of
    [-1, 1]^3 (the homogeneous divide makes any representative of the NDC point work).

    Args:
        clip_from_world: (4, 4) invertible matrix with the OpenGL clip volume and a finite far
            plane.

    Returns:
        (8, 3) float64 world-space points in the order of ``NDC_CUBE_CORNERS``: near face
        bottom-left, bottom-right, top-right, top-left, then the far face likewise.
    """
    m = check.matrix4(clip_from_world, "frustum_corners", "clip_from_world")
    return transform_points(inverse(m), NDC_CUBE_CORNERS)
