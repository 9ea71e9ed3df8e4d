"""Reflection and refraction vectors and sphere maps (notes: "Environment mapping").

GLSL's built-ins (GLSL 4.60 §8.5), for an incident direction I and a unit normal N:

    reflect(I, N)      = I − 2·(N·I)·N
    refract(I, N, η)   = η·I − (η·(N·I) + √k)·N,   k = 1 − η²·(1 − (N·I)²)
                         and 0 when k < 0 (total internal reflection); η = n₁ / n₂

The sphere map is the picture of a mirrored ball seen from far away along −z (eye space);
GL's sphere-map texgen (GL 2.1 §2.12.4) maps the reflected eye vector r = reflect(u, n)
(u: the unit vector from the eye to the vertex, n the eye-space normal) to

    m = 2·√(r_x² + r_y² + (r_z + 1)²),   s = r_x / m + ½,   t = r_y / m + ½

and its inverse takes the point (x, y) = (2s − 1, 2t − 1) of the unit disk to the ball's
normal n = (x, y, √(1 − x² − y²)) and the direction it mirrors, r = reflect((0, 0, −1), n).
Every direction but r = (0, 0, −1) (the ball's rim, where the whole circle m = 0 meets)
has one (s, t).

Shapes: vectors (n, 3) float64 (broadcast), (s, t) (n, 2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1, keepdims=True)


def reflect(incident: ArrayLike, normal: ArrayLike) -> np.ndarray:
    """GLSL reflect(I, N) = I − 2·(N·I)·N (N unit)."""
    i, n = np.asarray(incident, dtype=np.float64), np.asarray(normal, dtype=np.float64)
    return i - 2.0 * _dot(n, i) * n


def refract(incident: ArrayLike, normal: ArrayLike, eta: float | ArrayLike) -> np.ndarray:
    """GLSL refract(I, N, η) (module docstring): 0 where k < 0 (I, N unit)."""
    i, n = np.asarray(incident, dtype=np.float64), np.asarray(normal, dtype=np.float64)
    e = np.asarray(eta, dtype=np.float64)
    if e.ndim:
        e = e[..., None]
    c = _dot(n, i)
    k = 1.0 - e * e * (1.0 - c * c)
    out = e * i - (e * c + np.sqrt(np.maximum(k, 0.0))) * n
    return np.where(k < 0.0, 0.0, out)


def sphere_map_st(reflected: ArrayLike) -> np.ndarray:
    """(n, 2) sphere-map coordinates (s, t) of eye-space reflected directions r (unit)."""
    r = np.asarray(reflected, dtype=np.float64)
    m = 2.0 * np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2 + (r[..., 2] + 1.0) ** 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([r[..., 0] / m + 0.5, r[..., 1] / m + 0.5], axis=-1)


def sphere_map_texgen(eye_position: ArrayLike, eye_normal: ArrayLike) -> np.ndarray:
    """GL's GL_SPHERE_MAP texgen: (s, t) of a vertex at ``eye_position`` (eye space, the
    eye at the origin) with unit eye-space normal ``eye_normal``."""
    p = np.asarray(eye_position, dtype=np.float64)
    u = p / np.linalg.norm(p, axis=-1, keepdims=True)
    return sphere_map_st(reflect(u, eye_normal))


def sphere_map_direction(st: ArrayLike) -> np.ndarray:
    """The eye-space direction a sphere map stores at (s, t) (module docstring); NaN
    outside the disk."""
    q = np.asarray(st, dtype=np.float64)
    x, y = 2.0 * q[..., 0] - 1.0, 2.0 * q[..., 1] - 1.0
    with np.errstate(invalid="ignore"):
        nz = np.sqrt(1.0 - x * x - y * y)
    n = np.stack([x, y, nz], axis=-1)
    return reflect(np.array([0.0, 0.0, -1.0]), n)
