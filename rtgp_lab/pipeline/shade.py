"""Shading equations, vectorized over vertices or fragments.

For every light: directional L = normalize(-vector), point L = normalize(vector - X);
I = color · intensity; V = normalize(eye - X); H = normalize(L + V).

    lit(N, X, base) = base.rgb · (k_a + Σ I·max(N·L, 0))
                      + k_s · Σ I·[N·L > 0]·max(N·H, 0)^shininess        (Blinn-Phong)
    alpha = base.a; "lambert" drops the specular sum; nothing is clamped here (the RGBA8
    conversion in merge clamps).

Modes: ``unlit`` interpolates the base colour; ``gouraud`` evaluates lit() per vertex and
interpolates; ``flat`` takes the provoking (last) vertex's gouraud colour; ``lambert`` and
``blinn_phong`` evaluate per fragment with the interpolated, renormalized normal.

Shapes: N (k, 3) unit normals, X (k, 3) world positions, base (k, 4) RGBA.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rtgp_lab.scene.model import Light, Material

SHADING_CODES: dict[str, int] = {
    "unlit": 0,
    "flat": 1,
    "gouraud": 2,
    "lambert": 3,
    "blinn_phong": 4,
}
SHADING_NAMES: dict[int, str] = {v: k for k, v in SHADING_CODES.items()}


@dataclass(frozen=True)
class DrawShading:
    """The constants of one draw's shader."""

    mode: str
    ambient: float
    specular: float
    shininess: float

    @classmethod
    def of(cls, material: Material, mode: str) -> DrawShading:
        return cls(mode, material.ambient, material.specular, material.shininess)


def _normalize(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


def lit_color(
    shading: DrawShading,
    normal: np.ndarray,
    position: np.ndarray,
    base: np.ndarray,
    lights: Sequence[Light],
    eye: np.ndarray,
) -> np.ndarray:
    """lit(N, X, base) of the module docstring; returns (k, 4) RGBA."""
    n = _normalize(normal)
    v = _normalize(eye[None, :] - position)
    diffuse = np.full((len(n), 3), shading.ambient)
    specular = np.zeros((len(n), 3))
    for light in lights:
        intensity = np.asarray(light.color, dtype=np.float64) * light.intensity
        vec = np.asarray(light.vector, dtype=np.float64)
        l_dir = _normalize(
            np.broadcast_to(-vec, n.shape)
            if light.kind == "directional"
            else vec[None, :] - position
        )
        n_dot_l = np.einsum("ij,ij->i", n, l_dir)
        diffuse += np.maximum(n_dot_l, 0.0)[:, None] * intensity
        if shading.mode != "lambert":
            h = _normalize(l_dir + v)
            n_dot_h = np.maximum(np.einsum("ij,ij->i", n, h), 0.0)
            spec = np.where(n_dot_l > 0.0, n_dot_h**shading.shininess, 0.0)
            specular += spec[:, None] * intensity
    out = np.empty((len(n), 4))
    out[:, :3] = base[:, :3] * diffuse + shading.specular * specular
    out[:, 3] = base[:, 3]
    return out


def shade_fragments(
    shading: DrawShading,
    color: np.ndarray,
    normal: np.ndarray,
    position: np.ndarray,
    lights: Sequence[Light],
    eye: np.ndarray,
) -> np.ndarray:
    """The fragment shader of one draw over its fragments' interpolated varyings.

    Args:
        shading: the draw's mode and material constants.
        color: (k, 4) interpolated colour (base, or already lit for gouraud / flat).
        normal: (k, 3) interpolated world normal (renormalized here).
        position: (k, 3) interpolated world position.
        lights: the scene's lights.
        eye: (3,) world-space eye position.

    Returns:
        (k, 4) float64 RGBA, unclamped.
    """
    if shading.mode in ("lambert", "blinn_phong"):
        return lit_color(shading, normal, position, color, lights, eye)
    return color
