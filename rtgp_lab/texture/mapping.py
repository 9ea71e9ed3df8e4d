"""Techniques that change the lighting: bump, normal, parallax and displacement mapping.

Tangent frames from uvs (Lengyel): for a triangle with edges e1 = p1 − p0, e2 = p2 − p0 and
uv deltas (Δu1, Δv1), (Δu2, Δv2),

    T = (Δv2·e1 − Δv1·e2) / r,   B = (Δu1·e2 − Δu2·e1) / r,   r = Δu1·Δv2 − Δu2·Δv1

summed per vertex over its triangles, then Gram-Schmidt against the normal,
T' = normalize(T − (N·T) N), and the handedness w = sign((N × T')·B) so that B' = w·(N × T').
The TBN matrix [T' B' N] takes tangent space to model space.

    bump      n' = normalize(N − s·(∂h/∂u·T' + ∂h/∂v·B'))   h a height map, finite differences
    normal    n' = normalize(TBN · (2·rgb − 1))               a tangent-space normal map
    parallax  uv' = uv + (s·h(uv) + bias)·V_ts.xy / V_ts.z    V_ts the view vector, tangent space
    displace  p' = p + s·h(uv)·N                              vertices moved along their normals

Shapes: n vertices or fragments; positions, normals (n, 3); uvs (n, 2); tangents (n, 4)
(xyz and the handedness w); height maps (h, w) float64 with row 0 at v = 0.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sample import sample
from rtgp_lab.texture.sampler import Sampler


def _normalize(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def tangent_frames(
    positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, indices: np.ndarray
) -> np.ndarray:
    """Per-vertex tangents (n, 4): unit T' orthogonal to N, and the handedness w = ±1.

    Vertices whose uv mapping is degenerate (r = 0 on all their triangles) get an arbitrary
    unit tangent orthogonal to N.
    """
    p = np.asarray(positions, dtype=np.float64)[:, :3]
    nrm = _normalize(np.asarray(normals, dtype=np.float64))
    uv = np.asarray(uvs, dtype=np.float64)
    tri = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    e1 = p[tri[:, 1]] - p[tri[:, 0]]
    e2 = p[tri[:, 2]] - p[tri[:, 0]]
    d1 = uv[tri[:, 1]] - uv[tri[:, 0]]
    d2 = uv[tri[:, 2]] - uv[tri[:, 0]]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    inv = np.divide(1.0, r, out=np.zeros_like(r), where=np.abs(r) > 1e-20)[:, None]
    t_face = (d2[:, 1:2] * e1 - d1[:, 1:2] * e2) * inv
    b_face = (d1[:, 0:1] * e2 - d2[:, 0:1] * e1) * inv
    t_acc = np.zeros_like(p)
    b_acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(t_acc, tri[:, k], t_face)
        np.add.at(b_acc, tri[:, k], b_face)
    # Gram-Schmidt against the normal; fall back to any vector orthogonal to N.
    t = _gram_schmidt(nrm, t_acc)
    small = np.linalg.norm(t, axis=1) < 1e-12
    if small.any():
        helper = np.where(np.abs(nrm[small, 0:1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        t[small] = np.cross(nrm[small], helper)
    t = _normalize(t)
    w = np.where(np.einsum("ij,ij->i", np.cross(nrm, t), b_acc) < 0.0, -1.0, 1.0)
    return np.concatenate([t, w[:, None]], axis=1)


def _gram_schmidt(nrm: np.ndarray, t: np.ndarray) -> np.ndarray:
    """T − (N·T) N at unit normals N."""
    return t - np.einsum("ij,ij->i", nrm, t)[:, None] * nrm


def orthonormal_tangents(normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """Interpolated tangents (n, 4) made a frame again: T' = normalize(T − (N·T) N) at
    N = normalize(normals), w = sign(w) (+1 at 0), (n, 4)."""
    nrm = _normalize(np.asarray(normals, dtype=np.float64))
    t = np.asarray(tangents, dtype=np.float64)
    w = np.where(t[:, 3] < 0.0, -1.0, 1.0)
    return np.concatenate([_normalize(_gram_schmidt(nrm, t[:, :3])), w[:, None]], axis=1)


def tbn(normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """(n, 3, 3) matrices with columns T', B' = w·(N × T'), N (tangent → model space)."""
    nrm = _normalize(np.asarray(normals, dtype=np.float64))
    t = np.asarray(tangents, dtype=np.float64)
    b = t[:, 3:4] * np.cross(nrm, t[:, :3])
    return np.stack([t[:, :3], b, nrm], axis=2)


def height_gradient(height: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of a height map, wrapping (REPEAT): (∂h/∂i, ∂h/∂j) per texel."""
    h = np.asarray(height, dtype=np.float64)
    dhdi = 0.5 * (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1))
    dhdj = 0.5 * (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0))
    return dhdi, dhdj


def bump_to_normal_map(height: np.ndarray, strength: float = 1.0) -> np.ndarray:
    """The tangent-space normals of a height map, (h, w, 3): normalize(−s∂h/∂i, −s∂h/∂j, 1)."""
    dhdi, dhdj = height_gradient(height)
    n = np.stack([-strength * dhdi, -strength * dhdj, np.ones_like(dhdi)], axis=-1)
    return _normalize(n)


def encode_normal_map(normals_ts: np.ndarray) -> np.ndarray:
    """Tangent-space unit normals (h, w, 3) → RGBA8 (h, w, 4): rgb = round(255·(n + 1)/2)."""
    rgb = np.rint((np.asarray(normals_ts) + 1.0) * 0.5 * 255.0).clip(0, 255).astype(np.uint8)
    alpha = np.full((*rgb.shape[:2], 1), 255, dtype=np.uint8)
    return np.concatenate([rgb, alpha], axis=-1)


def bump_normals(
    normals: np.ndarray,
    tangents: np.ndarray,
    dhdu: np.ndarray,
    dhdv: np.ndarray,
    strength: float = 1.0,
) -> np.ndarray:
    """Bump mapping: n' = normalize(N − s·(∂h/∂u·T' + ∂h/∂v·B')), (n, 3)."""
    m = tbn(normals, tangents)
    t, b, nrm = m[:, :, 0], m[:, :, 1], m[:, :, 2]
    du = np.asarray(dhdu, dtype=np.float64)[:, None]
    dv = np.asarray(dhdv, dtype=np.float64)[:, None]
    return _normalize(nrm - strength * (du * t + dv * b))


def normal_mapped(normals: np.ndarray, tangents: np.ndarray, rgb: np.ndarray) -> np.ndarray:
    """Normal mapping: n' = normalize(TBN · (2·rgb − 1)), rgb (n, 3) in [0, 1]."""
    n_ts = 2.0 * np.asarray(rgb, dtype=np.float64)[:, :3] - 1.0
    return _normalize(np.einsum("nij,nj->ni", tbn(normals, tangents), n_ts))


def to_tangent_space(vectors: np.ndarray, normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """Model-space vectors (n, 3) in tangent space: TBNᵀ·v (TBN is orthonormal)."""
    return np.einsum("nji,nj->ni", tbn(normals, tangents), np.asarray(vectors, float))


def parallax_uv(
    uv: np.ndarray, height: np.ndarray, view_ts: np.ndarray, scale: float, bias: float = 0.0
) -> np.ndarray:
    """Parallax mapping: uv' = uv + (scale·h + bias)·V_ts.xy / V_ts.z, (n, 2).

    Args:
        uv: (n, 2) texture coordinates.
        height: (n,) height h(uv) in [0, 1].
        view_ts: (n, 3) unit vector from the surface to the eye, in tangent space (z > 0
            in front of the surface).
        scale, bias: the height's scale and offset (a common choice: bias = −scale/2).
    """
    v = np.asarray(view_ts, dtype=np.float64)
    z = np.where(np.abs(v[:, 2]) > 1e-6, v[:, 2], 1e-6)
    off = (scale * np.asarray(height, dtype=np.float64) + bias)[:, None]
    return np.asarray(uv, dtype=np.float64) + off * v[:, :2] / z[:, None]


def height_at(height: Texture, uv: np.ndarray) -> np.ndarray:
    """h(uv) (n,): bilinear magnification lookup of channel r (REPEAT), no mipmaps."""
    s = Sampler(mag_filter="linear", min_filter="linear", precision="float")
    return sample(height, s, uv, np.zeros((len(uv), 4))).rgba[:, 0]


def displace(
    positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, height: Texture, scale: float
) -> np.ndarray:
    """Displacement mapping: p' = p + scale·h(uv)·N, (n, 3)."""
    p = np.asarray(positions, dtype=np.float64)[:, :3]
    h = height_at(height, np.asarray(uvs, dtype=np.float64))
    return p + scale * h[:, None] * _normalize(np.asarray(normals, dtype=np.float64))
