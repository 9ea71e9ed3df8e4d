"""Projector functions: uvs for meshes that have none (notes: "Projector function").

Each takes model-space positions (n, 3) float64 and returns uv (n, 2) float64:

    planar       uv = ((p − o)·a / |a|², (p − o)·b / |b|²)          a, b the plane's axes
    cylindrical  u = ½ + atan2(x, z) / 2π,  v = (y − y_min) / (y_max − y_min)    (axis y)
    spherical    u = ½ + atan2(x, z) / 2π,  v = ½ + asin(y / r) / π
    cube         the dominant axis of p − c picks a face; uv in [0, 1] on that face,
                 optionally packed into a 3 × 2 atlas

with (x, y, z) = p − centre. The seam of cylindrical and spherical maps is at u = 0 ≡ 1
(−z direction); triangles that straddle it need split vertices.

Intermediate surfaces (Bier and Sloan's two-part "S-mapping then O-mapping"; the notes'
three ways, plus the reflected ray): the texture lives on a cylinder or a sphere around the
object (S-mapping, uv from the hit point's cylindrical or spherical coordinates); each
point p of the object picks a point of that surface by a ray (O-mapping):

    surface_normal  the ray along the intermediate surface's inward normal through p
    object_normal   from p along the object's normal n
    centroid        from the object's centroid through p
    reflected       from p along the eye ray reflected about n (environment-map style)
"""

from __future__ import annotations

from typing import Literal

import numpy as np

TAU = 2.0 * np.pi


def _pts(positions: np.ndarray) -> np.ndarray:
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] < 3:
        raise ValueError(f"positions must be (n, 3), got {p.shape}")
    return p[:, :3]


def _centre(p: np.ndarray, centre: np.ndarray | None) -> np.ndarray:
    if centre is None:
        return 0.5 * (p.min(axis=0) + p.max(axis=0))
    return np.asarray(centre, dtype=np.float64)


def planar(
    positions: np.ndarray,
    origin: np.ndarray | None = None,
    u_axis: np.ndarray | None = None,
    v_axis: np.ndarray | None = None,
) -> np.ndarray:
    """Planar projection; by default onto the xy plane of the bounding box, uv in [0, 1]."""
    p = _pts(positions)
    if u_axis is None or v_axis is None or origin is None:
        lo, hi = p.min(axis=0), p.max(axis=0)
        ext = np.where(hi - lo > 0, hi - lo, 1.0)
        origin = lo if origin is None else origin
        u_axis = np.array([ext[0], 0.0, 0.0]) if u_axis is None else u_axis
        v_axis = np.array([0.0, ext[1], 0.0]) if v_axis is None else v_axis
    o = np.asarray(origin, dtype=np.float64)
    a, b = np.asarray(u_axis, dtype=np.float64), np.asarray(v_axis, dtype=np.float64)
    d = p - o
    return np.stack([d @ a / (a @ a), d @ b / (b @ b)], axis=1)


def cylindrical(positions: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """Cylindrical projection about the y axis through ``centre`` (default: bbox centre)."""
    p = _pts(positions)
    d = p - _centre(p, centre)
    u = 0.5 + np.arctan2(d[:, 0], d[:, 2]) / TAU
    lo, hi = p[:, 1].min(), p[:, 1].max()
    v = (p[:, 1] - lo) / (hi - lo) if hi > lo else np.full(len(p), 0.5)
    return np.stack([np.mod(u, 1.0), v], axis=1)


def spherical(positions: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """Spherical (latitude-longitude) projection about ``centre`` (default: bbox centre)."""
    p = _pts(positions)
    d = p - _centre(p, centre)
    r = np.linalg.norm(d, axis=1)
    safe = np.where(r > 0, r, 1.0)
    u = 0.5 + np.arctan2(d[:, 0], d[:, 2]) / TAU
    v = 0.5 + np.arcsin(np.clip(d[:, 1] / safe, -1.0, 1.0)) / np.pi
    return np.stack([np.mod(u, 1.0), v], axis=1)


#: Cube faces in order +x, −x, +y, −y, +z, −z: (u axis, v axis) of each face's plane.
_CUBE_AXES = (
    ((0, 0, -1), (0, 1, 0)),
    ((0, 0, 1), (0, 1, 0)),
    ((1, 0, 0), (0, 0, -1)),
    ((1, 0, 0), (0, 0, 1)),
    ((1, 0, 0), (0, 1, 0)),
    ((-1, 0, 0), (0, 1, 0)),
)


def cube(
    positions: np.ndarray, centre: np.ndarray | None = None, atlas: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Cube projection: (uv (n, 2), face (n,) int in +x, −x, +y, −y, +z, −z order).

    The face is the dominant axis of d = p − centre; the face uv is ½ + ½·(d·a, d·b)/|d_axis|
    (a, b the face's axes, the direction a cube map would look up). With ``atlas`` faces are
    packed into a 3 × 2 grid: face f at column f mod 3, row f // 3.
    """
    p = _pts(positions)
    d = p - _centre(p, centre)
    axis = np.argmax(np.abs(d), axis=1)
    sign = np.take_along_axis(d, axis[:, None], axis=1)[:, 0]
    face = 2 * axis + (sign < 0)
    major = np.where(np.abs(sign) > 0, np.abs(sign), 1.0)
    uv = np.empty((len(p), 2))
    for f, (a, b) in enumerate(_CUBE_AXES):
        sel = face == f
        uv[sel, 0] = 0.5 + 0.5 * (d[sel] @ np.asarray(a, float)) / major[sel]
        uv[sel, 1] = 0.5 + 0.5 * (d[sel] @ np.asarray(b, float)) / major[sel]
    if atlas:
        uv = np.stack([(uv[:, 0] + face % 3) / 3.0, (uv[:, 1] + face // 3) / 2.0], axis=1)
    return np.clip(uv, 0.0, 1.0), face.astype(np.int64)


Surface = Literal["cylinder", "sphere"]
Method = Literal["surface_normal", "object_normal", "centroid", "reflected"]


def _exit_distance(o: np.ndarray, d: np.ndarray, radius: float, surface: Surface) -> np.ndarray:
    """Largest t ≥ 0 with |o + t·d| = radius (sphere) or |(o + t·d)_xz| = radius (cylinder)."""
    if surface == "cylinder":
        o2, d2 = o[:, [0, 2]], d[:, [0, 2]]
    else:
        o2, d2 = o, d
    a = np.einsum("ij,ij->i", d2, d2)
    b = 2.0 * np.einsum("ij,ij->i", o2, d2)
    c = np.einsum("ij,ij->i", o2, o2) - radius**2
    disc = np.maximum(b * b - 4 * a * c, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(a > 0, (-b + np.sqrt(disc)) / (2 * a), 0.0)
    return np.maximum(t, 0.0)


def intermediate_uv(
    positions: np.ndarray,
    normals: np.ndarray,
    surface: Surface = "cylinder",
    method: Method = "object_normal",
    centre: np.ndarray | None = None,
    radius: float | None = None,
    eye: np.ndarray | None = None,
) -> np.ndarray:
    """uv through an intermediate cylinder or sphere (module docstring), (n, 2).

    Args:
        positions: (n, 3) model-space points of the object.
        normals: (n, 3) their unit normals (object_normal, reflected).
        surface: the intermediate surface, centred at ``centre``, axis y for the cylinder.
        method: how a point picks its point on the surface (O-mapping).
        centre: the surface's centre (default: bbox centre, also the object's centroid).
        radius: the surface's radius (default: just enclosing the object).
        eye: (3,) eye position for ``reflected`` (default: far along +z).
    """
    p = _pts(positions)
    c = _centre(p, centre)
    o = p - c
    if radius is None:
        ext = o[:, [0, 2]] if surface == "cylinder" else o
        radius = float(np.linalg.norm(ext, axis=1).max()) * 1.01 + 1e-12
    n = np.asarray(normals, dtype=np.float64)
    if method == "surface_normal":
        d = o.copy()
        if surface == "cylinder":
            d[:, 1] = 0.0
    elif method == "object_normal":
        d = n
    elif method == "centroid":
        d = o
    elif method == "reflected":
        e = np.array([0.0, 0.0, 1e6]) if eye is None else np.asarray(eye, float) - c
        view = o - e
        view /= np.linalg.norm(view, axis=1, keepdims=True)
        d = view - 2.0 * np.einsum("ij,ij->i", view, n)[:, None] * n
    else:
        raise ValueError(f"method must be surface_normal, object_normal, centroid or reflected, "
                         f"got {method!r}")  # fmt: skip
    length = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(length > 0, d / np.where(length > 0, length, 1.0), np.array([0.0, 0.0, 1.0]))
    hit = o + _exit_distance(o, d, radius, surface)[:, None] * d
    if surface == "sphere":
        return spherical(hit, np.zeros(3))
    u = np.mod(0.5 + np.arctan2(hit[:, 0], hit[:, 2]) / TAU, 1.0)
    lo, hi = o[:, 1].min(), o[:, 1].max()
    v = (hit[:, 1] - lo) / (hi - lo) if hi > lo else np.full(len(p), 0.5)
    # The cylinder spans the object's height: rays leaving through a cap take its rim.
    return np.stack([u, np.clip(v, 0.0, 1.0)], axis=1)
