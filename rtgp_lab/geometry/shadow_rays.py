"""Ray-traced shadow truth per pixel: the oracle stencil shadows are judged against.

For every pixel centre the ray from the eye e through it,

    r(t) = e + t·(p − e),   p = world_from_clip · (x_d, y_d, 0, 1), divided by its w,

(x_d, y_d the pixel centre's NDC, ``picking.pick_ray``'s; the NDC point at z = 0 rather
than the far plane, which a far plane at infinity sends to w = 0) finds its first surface
among the scene's triangles; from that point x a shadow ray x + s·(l − x), 0 < s < 1, runs
to a point light l (or x − s·d, s > 0, against a directional light's d) and the pixel is
in shadow when it hits a caster's triangle. Every test is the watertight ray/triangle
(``rays.ray_triangle_watertight``) in float64, brute force over the triangles, the rays in
chunks.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.rays import ray_triangle_watertight
from rtgp_lab.geometry.transforms import inverse

#: Rays tested against all the triangles at once.
CHUNK = 2048


def pixel_rays(
    eye: ArrayLike, clip_from_world: ArrayLike, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """(H·W, 3) origins (the eye) and directions p − e through every pixel centre, rows
    from the top (module docstring)."""
    y, x = np.mgrid[0:height, 0:width]
    x_d = 2.0 * (x.reshape(-1) + 0.5) / width - 1.0
    y_d = 1.0 - 2.0 * (y.reshape(-1) + 0.5) / height
    ndc = np.stack([x_d, y_d, np.zeros_like(x_d), np.ones_like(x_d)], axis=1)
    world = ndc @ inverse(np.asarray(clip_from_world, dtype=np.float64)).T
    e = np.asarray(eye, dtype=np.float64).reshape(3)
    return np.broadcast_to(e, (len(x_d), 3)), world[:, :3] / world[:, 3:] - e


def first_hits(
    origins: np.ndarray, directions: np.ndarray, triangles: np.ndarray, t_max: float = np.inf
) -> tuple[np.ndarray, np.ndarray]:
    """(R,) t of each ray's first hit among ``triangles`` (T, 3, 3) (inf: none) and (R,)
    the triangle's row (−1: none); ties go to the earlier row."""
    t_out = np.full(len(origins), np.inf)
    k_out = np.full(len(origins), -1, dtype=np.int64)
    if len(triangles) == 0:
        return t_out, k_out
    for a in range(0, len(origins), CHUNK):
        o = origins[a : a + CHUNK, None, :]
        d = directions[a : a + CHUNK, None, :]
        t, _ = ray_triangle_watertight(o, d, triangles[None, :, :, :], 0.0, t_max)
        t = np.where(t > 0.0, t, np.inf)
        k = np.argmin(t, axis=1)
        best = t[np.arange(len(k)), k]
        t_out[a : a + CHUNK] = best
        k_out[a : a + CHUNK] = np.where(np.isfinite(best), k, -1)
    return t_out, k_out


def in_shadow(points: np.ndarray, light: ArrayLike, casters: np.ndarray) -> np.ndarray:
    """(P,) bool: the shadow ray from each point towards the homogeneous light (4,)
    (``shadow_volume.homogeneous_light``) hits one of ``casters`` (C, 3, 3) before it."""
    lit = np.asarray(light, dtype=np.float64).reshape(4)
    if lit[3] != 0.0:
        directions, t_max = lit[:3] / lit[3] - points, 1.0
    else:
        directions, t_max = np.broadcast_to(lit[:3], points.shape), np.inf
    t, _ = first_hits(points, np.ascontiguousarray(directions), casters, t_max)
    return np.isfinite(t) & (t < t_max)
