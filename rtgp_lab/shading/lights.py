"""Light arriving at surface points: per light, its samples' unit directions l towards the
light, the attenuation a and the light's colour·intensity I (``scene.model.Light``).

    directional  l = −normalize(vector),  a = 1
    point        d = vector − X,  l = d/|d|,  a = 1/(c + l_1·|d| + q·|d|²)   (attenuation
                 (c, l_1, q): (1, 0, 0) none, (0, 0, 1) the inverse square law)
    spot         a = point's a · smoothstep(cos outer, cos inner, −l·axis)
                 smoothstep(e0, e1, x) = t²(3 − 2t),  t = clamp((x − e0)/(e1 − e0), 0, 1)
    area rect    samples P_k = P + (s_k − ½)·w·U + (t_k − ½)·h·W on the w × h rectangle
                 around P, U, W ⊥ its axis; a one-sided Lambertian emitter of intensity I
                 along its axis:  a_k = max(−l_k·axis, 0) / (N·|P_k − X|²)
    area sphere  samples P_k = P + r·s_k on the sphere (s_k its unit normals), a Lambertian
                 emitter of intensity I in every direction:
                 a_k = 4·max(−l_k·s_k, 0) / (N·|P_k − X|²)
    hemisphere   ambient: I·mix(ground, sky, ½(1 + n·up)), no direction

Every product is taken per point (no BLAS reductions), so a point's light does not depend
on the batch it is shaded in (deferred shading relies on it). (s_k, t_k) is the Hammersley
set ((k + ½)/N, the base-2 radical inverse of k); the sphere's s_k are the Fibonacci
sphere's points. Deterministic: the same scene gives the same bits.
A lit colour is then  Σ_lights Σ_k π·I·a_k·f(l_k, v)·max(n·l_k, 0)  (π: a Lambert surface of
albedo ρ under I reflects ρ·I·cos θ, as ``pipeline/shade.py``'s lambert does).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from rtgp_lab.scene.model import Light


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    """GLSL's smoothstep (module docstring); a step at e0 when e1 = e0."""
    if e1 <= e0:
        return (x >= e0).astype(np.float64)
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def unit(v: Any) -> np.ndarray:
    """v / |v| along the last axis, 0 for the zero vector."""
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def hammersley(n: int) -> np.ndarray:
    """(n, 2) the Hammersley set in [0, 1)²."""
    k = np.arange(n)
    inverse = np.zeros(n)
    bit, scale = k.copy(), 0.5
    while np.any(bit):
        inverse += (bit & 1) * scale
        bit >>= 1
        scale *= 0.5
    return np.stack([(k + 0.5) / n, inverse], axis=-1)


def fibonacci_sphere(n: int) -> np.ndarray:
    """(n, 3) unit vectors spread evenly over the sphere."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)


def frame_of(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors U, W with (U, W, axis) orthonormal."""
    a = unit(np.asarray(axis, dtype=np.float64))
    helper = np.array([0.0, 1.0, 0.0]) if abs(a[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = unit(np.cross(helper, a))
    return u, np.cross(a, u)


def sample_points(light: Light) -> np.ndarray:
    """(N, 3) the sample positions of an area light (one, its position, for the others)."""
    p = np.asarray(light.vector, dtype=np.float64)
    if light.kind != "area":
        return p[None, :]
    if light.shape == "sphere":
        return p + light.radius * fibonacci_sphere(light.samples)
    u, w = frame_of(np.asarray(light.direction))
    st = hammersley(light.samples) - 0.5
    return p + st[:, :1] * light.size[0] * u + st[:, 1:] * light.size[1] * w


@njit(cache=True, error_model="numpy")
def _area_sample(p, x, emitter, gain, n, l, a):  # pragma: no cover - numba
    """An area light sample at p (3,) seen from x (F, 3): l = (p − x)/|p − x| (0 at 0),
    a = gain·max(−l·e, 0)/(n·d·d) (0 at d = 0), into l and a; the operations in numpy's
    order (sums from 0.0, left to right; maximum's −0.0), so the same bits as the array
    form of ``incident``."""
    for i in range(x.shape[0]):
        d0, d1, d2 = p[0] - x[i, 0], p[1] - x[i, 1], p[2] - x[i, 2]
        dist = math.sqrt(0.0 + d0 * d0 + d1 * d1 + d2 * d2)
        if dist > 0:
            l[i, 0], l[i, 1], l[i, 2] = d0 / dist, d1 / dist, d2 / dist
        else:
            l[i, 0] = l[i, 1] = l[i, 2] = 0.0
        c = -(0.0 + l[i, 0] * emitter[0] + l[i, 1] * emitter[1] + l[i, 2] * emitter[2])
        cos_e = c if (c > 0.0 or c != c) else 0.0
        a[i] = gain * cos_e / (n * dist * dist) if dist > 0 else 0.0


def incident(light: Light, x: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per sample of ``light``: (l (F, 3), a (F,)) at world points x (F, 3); empty for a
    hemisphere light (module docstring)."""
    x = np.asarray(x, dtype=np.float64)
    if light.kind == "hemisphere":
        return []
    if light.kind == "directional":
        l = np.broadcast_to(unit(-np.asarray(light.vector, dtype=np.float64)), x.shape)
        return [(np.ascontiguousarray(l), np.ones(len(x)))]
    out = []
    points = sample_points(light)
    normals = fibonacci_sphere(light.samples) if light.shape == "sphere" else None
    axis = unit(np.asarray(light.direction, dtype=np.float64))
    for k, p in enumerate(points):
        if light.kind == "area":
            emitter = normals[k] if normals is not None else axis
            gain = 4.0 if normals is not None else 1.0
            l, a = np.empty_like(x), np.empty(len(x))
            _area_sample(p, np.ascontiguousarray(x), emitter, gain, float(len(points)), l, a)
            out.append((l, a))
            continue
        d = p - x
        dist = np.linalg.norm(d, axis=-1)
        l = unit(d)
        c, lin, q = light.attenuation
        a = 1.0 / (c + lin * dist + q * dist * dist)
        if light.kind == "spot":
            cos_theta = -np.sum(l * axis, axis=1)
            inner, outer = math.radians(light.inner), math.radians(light.outer)
            a = a * smoothstep(math.cos(outer), math.cos(inner), cos_theta)
        out.append((l, a))
    return out


def hemisphere_weight(light: Light, n: np.ndarray) -> np.ndarray:
    """(F, 3) I·mix(ground, sky, ½(1 + n·up)) of a hemisphere light at unit normals n."""
    up = unit(np.asarray(light.vector, dtype=np.float64))
    t = 0.5 * (1.0 + np.sum(n * up, axis=1))[:, None]
    sky = np.asarray(light.color, dtype=np.float64)
    ground = np.asarray(light.ground, dtype=np.float64)
    return light.intensity * (ground + t * (sky - ground))


def radiance(light: Light) -> np.ndarray:
    """(3,) the light's colour · intensity."""
    return np.asarray(light.color, dtype=np.float64) * light.intensity
