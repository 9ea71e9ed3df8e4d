"""Picking: the ray through a window pixel, and the first triangle it hits (notes: "Picking").

A click lands on a pixel, so picking runs the pipeline backwards: window → NDC → clip →
world by the inverse projection, giving the ray from the near plane through the pixel, then a
ray cast against the scene's triangles (an AABB per mesh first, then the triangles).

Shapes:
    Ray.origin, Ray.direction: (3,) world space (or (n, 3) for arrays of pixels); the
        direction is unit length, so t is a world distance from the near plane.
    meshes: a sequence of (m_i, 3, 3) world-space triangles, one array per mesh, in draw
        order; a triangle's index is its row.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry import _validate as check
from rtgp_lab.geometry.rays import cross, dot, ray_aabb, ray_triangle_watertight
from rtgp_lab.geometry.transforms import inverse

CULL_MODES = ("none", "back", "front")


@dataclass(frozen=True)
class Ray:
    """r(t) = origin + t·direction, t ≥ 0."""

    origin: np.ndarray
    direction: np.ndarray


@dataclass(frozen=True)
class PickHit:
    """The first hit of a pick ray.

    Attributes:
        mesh: index of the mesh in the sequence given to ``pick`` (the draw id of a scene).
        triangle: row of the triangle in that mesh's array (its index inside the mesh).
        t: distance along the ray from its origin.
        barycentrics: (3,) weights of the triangle's corners (v0, v1, v2) at the hit.
        point: (3,) world-space hit point.
        box_tests, triangle_tests: ray/AABB and ray/triangle tests made.
    """

    mesh: int
    triangle: int
    t: float
    barycentrics: np.ndarray
    point: np.ndarray
    box_tests: int
    triangle_tests: int


def pick_ray(
    x: ArrayLike, y: ArrayLike, width: int, height: int, clip_from_world: ArrayLike
) -> Ray:
    """The world-space ray through the centre of window pixel (x, y).

    Pixel (x, y) counts x from the left and y from the top (image rows); its centre in
    y-up window coordinates is (x + ½, height − y − ½), in NDC
    x_d = 2 (x + ½)/width − 1, y_d = 1 − 2 (y + ½)/height. The NDC points (x_d, y_d, ∓1) on
    the near and far planes go back to world space by world_from_clip = clip_from_world⁻¹
    and the homogeneous divide; the ray starts on the near plane, as the clipped frustum
    does, and points to the far one.

    Args:
        x, y: pixel indices (scalars or arrays of equal shape).
        width, height: window size in pixels.
        clip_from_world: (4, 4) projection · view matrix (OpenGL clip volume).

    Returns:
        The Ray; origin and direction have shape (..., 3) for x of shape (...).
    """
    m = check.matrix4(clip_from_world, "pick_ray", "clip_from_world")
    if width < 1 or height < 1:
        raise ValueError(f"pick_ray: width and height must be >= 1, got {width} x {height}")
    xs, ys = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    x_d = 2.0 * (xs + 0.5) / width - 1.0
    y_d = 1.0 - 2.0 * (ys + 0.5) / height
    world_from_clip = inverse(m)
    ends = []
    for z_d in (-1.0, 1.0):
        ndc = np.stack([x_d, y_d, np.full_like(x_d, z_d), np.ones_like(x_d)], axis=-1)
        world = ndc @ world_from_clip.T
        ends.append(world[..., :3] / world[..., 3:])
    near, far = ends
    direction = far - near
    direction = direction / np.sqrt(dot(direction, direction))[..., None]
    return Ray(origin=near, direction=direction)


def pick(
    ray: Ray, meshes: Sequence[ArrayLike], cull: str | Sequence[str] = "none"
) -> PickHit | None:
    """The nearest triangle hit by ``ray`` over all meshes, or None.

    The rules of thumb: one cheap ray/AABB test per mesh first, and the triangles (the
    watertight test, float64) only of the meshes whose box the ray enters nearer than the
    best hit so far. Ties in t go to the earlier mesh and triangle, as a depth test LESS
    keeps the first fragment drawn.

    Args:
        ray: a single ray ((3,) origin and direction).
        meshes: per mesh (m_i, 3, 3) world-space triangles.
        cull: "none", "back" or "front", for all meshes or one per mesh: back faces
            (counter-clockwise seen from behind, n·d ≥ 0) are not pickable with "back".

    Returns:
        The first hit, or None when the ray hits nothing.
    """
    o = check.vector3(ray.origin, "pick", "ray.origin")
    d = check.vector3(ray.direction, "pick", "ray.direction")
    culls = [cull] * len(meshes) if isinstance(cull, str) else list(cull)
    if len(culls) != len(meshes) or any(c not in CULL_MODES for c in culls):
        raise ValueError(f"pick: cull must be one of {CULL_MODES} or one per mesh, got {cull!r}")
    best: tuple[float, int, int, np.ndarray] | None = None
    box_tests = triangle_tests = 0
    for mesh_id, triangles in enumerate(meshes):
        tris = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
        if len(tris) == 0:
            continue
        box_tests += 1
        t_box = float(ray_aabb(o, d, tris.min(axis=(0, 1)), tris.max(axis=(0, 1))))
        if best is not None and not t_box < best[0]:
            continue
        triangle_tests += len(tris)
        t, bary = ray_triangle_watertight(o, d, tris)
        facing = dot(cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), d)
        if culls[mesh_id] == "back":
            t = np.where(facing < 0, t, np.inf)
        elif culls[mesh_id] == "front":
            t = np.where(facing > 0, t, np.inf)
        k = int(np.argmin(t))  # the first of equal minima
        if np.isfinite(t[k]) and (best is None or t[k] < best[0]):
            best = (float(t[k]), mesh_id, k, bary[k])
    if best is None:
        return None
    t_hit, mesh_id, k, bary = best
    return PickHit(mesh_id, k, t_hit, bary, o + t_hit * d, box_tests, triangle_tests)
