"""Diffuse image-based lighting by spherical harmonics (Ramamoorthi and Hanrahan 2001).

The irradiance of a surface of normal n under distant radiance L(ω) is

    E(n) = ∫_S² L(ω)·max(n·ω, 0) dω

The clamped cosine is nearly band-limited: in spherical harmonics its coefficients are
Â_0 = π, Â_1 = 2π/3, Â_2 = π/4, Â_3 = 0, Â_4 = −π/24, ..., so nine coefficients of L
(l ≤ 2) give E to within a few percent for any L and exactly for an L of l ≤ 2:

    L_lm = ∫ L(ω) Y_lm(ω) dω ≈ Σ_texels L_texel·Y_lm(ω_texel)·Δω_texel   (projection)
    E(n) ≈ Σ_l Â_l Σ_m L_lm Y_lm(n)

with the real basis Y_00 = 1/(2√π); Y_1,−1 = c₁ y, Y_10 = c₁ z, Y_11 = c₁ x, c₁ = √(3/(4π));
Y_2,−2 = c₂ xy, Y_2,−1 = c₂ yz, Y_21 = c₂ xz, c₂ = √(15/(4π)); Y_20 = c₃ (3z² − 1),
c₃ = √(5/(16π)); Y_22 = c₄ (x² − y²), c₄ = √(15/(16π)). The texel solid angles are exact
(``cubemap.texel_solid_angles``), so a constant environment projects to L_00 = 2√π·L and
E = π·L to rounding.

The reference is Monte Carlo: E(n) ≈ (π/N) Σ_k L(ω_k) with ω_k cosine-distributed about n
(``sampling.py``; stratified: one jittered sample in each cell of a √N × √N grid).

Shapes: coefficients (9, c) float64 for c channels; normals (n, 3) unit.
"""

from __future__ import annotations

import math

import numpy as np

from rtgp_lab.gi.cubemap import (
    CubeMap,
    check_directions,
    sample_cube,
    texel_directions,
    texel_solid_angles,
)
from rtgp_lab.gi.sampling import cosine_hemisphere, stratified_square
from rtgp_lab.texture.sampler import Sampler

#: Â_l for the nine coefficients (l = 0; 1, 1, 1; 2 × 5), in the order of ``sh_basis``.
COSINE_LOBE = np.array([math.pi] + [2.0 * math.pi / 3.0] * 3 + [math.pi / 4.0] * 5)
_NEAREST = Sampler(mag_filter="nearest", min_filter="nearest")


def sh_basis(directions: np.ndarray) -> np.ndarray:
    """(n, 9) the real basis at unit directions, order Y_00; Y_1,−1, Y_10, Y_11;
    Y_2,−2, Y_2,−1, Y_20, Y_21, Y_22 (module docstring)."""
    d = np.asarray(directions, dtype=np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    c0 = 0.5 / math.sqrt(math.pi)
    c1 = math.sqrt(3.0 / (4.0 * math.pi))
    c2 = math.sqrt(15.0 / (4.0 * math.pi))
    c3 = math.sqrt(5.0 / (16.0 * math.pi))
    c4 = math.sqrt(15.0 / (16.0 * math.pi))
    return np.stack([np.full_like(x, c0), c1 * y, c1 * z, c1 * x, c2 * x * y, c2 * y * z,
                     c3 * (3.0 * z * z - 1.0), c2 * x * z, c4 * (x * x - y * y)],
                    axis=-1)  # fmt: skip


def project_cube(cube: CubeMap, channels: int = 3) -> np.ndarray:
    """(9, channels) L_lm of the cube map's level 0 (texel values, rgba8 / 255)."""
    n = cube.size
    dirs = texel_directions(n).reshape(-1, 3)
    weight = np.tile(texel_solid_angles(n).reshape(-1), 6)
    scale = 255.0 if cube.format == "rgba8" else 1.0
    values = np.concatenate([f.levels[0].reshape(-1, 4)[:, :channels] for f in cube.faces])
    return sh_basis(dirs).T @ (values.astype(np.float64) / scale * weight[:, None])


def irradiance_sh(coefficients: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(n, channels) E(n) = Σ Â_l L_lm Y_lm(n) (module docstring)."""
    n = check_directions(normals, "normals")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    return (sh_basis(n) * COSINE_LOBE) @ np.asarray(coefficients, dtype=np.float64)


def irradiance_mc(
    cube: CubeMap, normals: np.ndarray, side: int = 256, seed: int = 0, channels: int = 3
) -> np.ndarray:
    """(n, channels) E(n) by Monte Carlo over side² stratified cosine-distributed
    directions, L read from the cube map's texels (NEAREST, level 0)."""
    nn = check_directions(normals, "normals")
    if not (isinstance(side, int) and side >= 1):
        raise ValueError(f"irradiance_mc: side must be a positive integer, got {side!r}")
    rng = np.random.default_rng(seed)
    out = np.zeros((len(nn), channels))
    for k, n in enumerate(nn / np.linalg.norm(nn, axis=1, keepdims=True)):
        w = cosine_hemisphere(n, stratified_square(side, rng))[0]
        out[k] = math.pi * sample_cube(cube, _NEAREST, w).rgba[:, :channels].mean(axis=0)
    return out
