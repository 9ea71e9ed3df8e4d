"""Directions over a hemisphere for the integrals of this package.

    stratified square    one jittered point in each cell of a side × side grid of [0, 1)²
    cosine hemisphere    r = √u₁, φ = 2πu₂:  ω = r cos φ·T + r sin φ·B + √(1 − u₁)·n,
                         density cos θ / π (Malley: a uniform point of the unit disk lifted
                         onto the hemisphere), so (π/N) Σ L(ω_k) estimates ∫ L cos θ dω
    tangent frame        T ⟂ n from the world axis least aligned with n, B = n × T

Shapes: normals (n, 3) unit; unit-square points (..., 2); directions (n, k, 3).
"""

from __future__ import annotations

import numpy as np


def stratified_square(side: int, rng: np.random.Generator) -> np.ndarray:
    """(side², 2) one jittered point in each cell of a side × side grid of [0, 1)²."""
    j, i = np.mgrid[0:side, 0:side]
    cells = np.stack([i.reshape(-1), j.reshape(-1)], axis=1).astype(np.float64)
    return (cells + rng.random(cells.shape)) / side


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, B) (n, 3) each: unit tangents and bitangents with T × B = n (module docstring)."""
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    helper = np.zeros_like(n)
    helper[np.arange(len(n)), np.argmin(np.abs(n), axis=1)] = 1.0
    t = np.cross(helper, n)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(n, t)


def cosine_hemisphere(normals: np.ndarray, u: np.ndarray) -> np.ndarray:
    """(n, k, 3) cosine-distributed unit directions about each of (n, 3) unit normals from
    (n, k, 2) (or (k, 2), shared) points of the unit square."""
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    uu = np.broadcast_to(np.asarray(u, dtype=np.float64), (len(n), *np.shape(u)[-2:]))
    t, b = tangent_frames(n)
    r, phi = np.sqrt(uu[..., 0]), 2.0 * np.pi * uu[..., 1]
    z = np.sqrt(np.maximum(1.0 - uu[..., 0], 0.0))
    x, y = r * np.cos(phi), r * np.sin(phi)
    return x[..., None] * t[:, None] + y[..., None] * b[:, None] + z[..., None] * n[:, None]
