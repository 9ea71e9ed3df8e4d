"""Shadow volumes of a closed caster mesh: silhouette edges and extrusion to infinity.

A light is a homogeneous point L = (l, 1) for a point light at l, or L = (−d, 0) for a
directional light travelling along d (``homogeneous_light``). A triangle (a, b, c) lies on
the plane π = (n, −n·a), n = (b − a) × (c − a), and faces the light when π·L > 0 (on the
plane, π·L = 0, it does not). A silhouette edge joins a light-facing triangle and one that
is not. Every point v goes to infinity away from the light as

    v∞ = (L_w·v − L_xyz, 0)        (a point light: the direction v − l; directional: d)

The volume is closed and wound counter-clockwise seen from outside (its front faces are
those a view ray enters it by):

    near cap   the light-facing triangles as they are
    far cap    the other triangles, their corners at infinity (for a directional light
               every corner is d: zero area, nothing drawn)
    sides      for every silhouette edge a→b of a light-facing triangle, the quad
               (b, a, a∞, b∞), as triangles (b, a, a∞), (b, a∞, b∞)

The stencil counts the volume's faces along each view ray: z-pass the faces in front of the
visible surface (+1 front, −1 back), z-fail (Carmack's reverse) those behind it (+1 back,
−1 front); a pixel is in shadow where the count is not 0. Z-pass miscounts when the eye is
inside a volume (the faces it entered by are behind it); z-fail needs the caps, and the far
cap's points at infinity stay inside the frustum only with a far plane at infinity
(``camera.perspective_infinite``). Positions are (n, 4) homogeneous, so the vertex stage
takes them as they are.

The caster must be closed: every edge of its triangles (corners welded by position) used
once in each direction. Pure numpy, like the rest of ``rtgp_lab.geometry``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


class ShadowVolumeError(ValueError):
    """A caster a shadow volume cannot be built from (names the mesh and the edge)."""


@dataclass(frozen=True, eq=False)
class ShadowVolume:
    """A caster's shadow volume.

    Attributes:
        positions: (n, 4) float64 homogeneous world positions: the welded corners, then
            the same corners at infinity (w = 0), n = 2k.
        indices: (m, 3) int64 counter-clockwise seen from outside: near cap, far cap, sides.
        facing: (t,) bool the caster's triangles facing the light.
        silhouette: (s, 2) int64 silhouette edges a→b (welded corner indices) as the
            light-facing triangle runs them.
        parts: (near cap, far cap, sides) triangle counts, in the order of ``indices``.
    """

    positions: np.ndarray
    indices: np.ndarray
    facing: np.ndarray
    silhouette: np.ndarray
    parts: tuple[int, int, int]


def homogeneous_light(kind: str, vector: ArrayLike) -> np.ndarray:
    """(4,) L of a ``point`` light at ``vector`` or a ``directional`` one travelling along it."""
    v = np.asarray(vector, dtype=np.float64).reshape(3)
    if kind == "point":
        return np.append(v, 1.0)
    if kind == "directional":
        return np.append(-v, 0.0)
    raise ValueError(f"shadow volume: a light must be 'point' or 'directional', got {kind!r}")


def weld(positions: ArrayLike, indices: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(k, 3) distinct positions and the (m, 3) indices into them (corners equal in all
    three coordinates become one)."""
    p = np.asarray(positions, dtype=np.float64)[:, :3]
    unique, inverse = np.unique(p, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)[np.asarray(indices, dtype=np.int64)]


def check_closed(indices: np.ndarray, n_vertices: int, name: str) -> None:
    """ShadowVolumeError unless every directed edge a→b of ``indices`` occurs once and
    b→a once too (a closed, consistently wound surface)."""
    a = indices.reshape(-1)
    b = indices[:, [1, 2, 0]].reshape(-1)
    key = a * n_vertices + b
    values, counts = np.unique(key, return_counts=True)
    if (counts > 1).any():
        k = int(values[np.argmax(counts > 1)])
        raise ShadowVolumeError(
            f"shadow volume: mesh {name!r} uses edge ({k // n_vertices}, {k % n_vertices}) "
            f"twice in the same direction (a caster must be consistently wound and manifold)"
        )
    open_ = ~np.isin(b * n_vertices + a, values)
    if open_.any():
        i = int(np.argmax(open_))
        raise ShadowVolumeError(
            f"shadow volume: mesh {name!r} is not closed: edge ({a[i]}, {b[i]}) of triangle "
            f"{i // 3} has no neighbour (a caster must be a closed mesh)"
        )


def light_facing(positions: np.ndarray, indices: np.ndarray, light: np.ndarray) -> np.ndarray:
    """(m,) bool: π·L > 0 for every triangle's plane π = (n, −n·a), n = (b − a) × (c − a)."""
    a, b, c = (positions[indices[:, k]] for k in range(3))
    n = np.cross(b - a, c - a)
    plane_dot = n @ light[:3] - np.einsum("ij,ij->i", n, a) * light[3]
    return plane_dot > 0.0


def silhouette_edges(indices: np.ndarray, facing: np.ndarray, n_vertices: int) -> np.ndarray:
    """(s, 2) the edges a→b of light-facing triangles whose neighbour (the triangle with
    b→a) does not face the light; ``indices`` closed (``check_closed``)."""
    a = indices.reshape(-1)
    b = indices[:, [1, 2, 0]].reshape(-1)
    tri = np.repeat(np.arange(len(indices)), 3)
    key = a * n_vertices + b
    order = np.argsort(key)
    neighbour = tri[order[np.searchsorted(key[order], b * n_vertices + a)]]
    edge = facing[tri] & ~facing[neighbour]
    return np.stack([a[edge], b[edge]], axis=1)


def shadow_volume(
    positions: ArrayLike, indices: ArrayLike, light: ArrayLike, name: str = "caster"
) -> ShadowVolume:
    """The shadow volume (module docstring) of the closed mesh ``positions`` (n, 3) world
    space, ``indices`` (m, 3), cast by the homogeneous light ``light`` (4,).

    Raises:
        ShadowVolumeError: the mesh (named ``name``) is not closed, or it has no triangles.
    """
    p = np.asarray(positions, dtype=np.float64)
    idx = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    if len(idx) == 0:
        raise ShadowVolumeError(f"shadow volume: mesh {name!r} has no triangles")
    if not np.isfinite(p).all():
        raise ShadowVolumeError(f"shadow volume: mesh {name!r} has non-finite positions")
    lit = np.asarray(light, dtype=np.float64).reshape(4)
    corners, tris = weld(p, idx)
    k = len(corners)
    check_closed(tris, k, name)
    facing = light_facing(corners, tris, lit)
    edges = silhouette_edges(tris, facing, k)
    at_infinity = np.column_stack([lit[3] * corners - lit[:3], np.zeros(k)])
    homogeneous = np.vstack([np.column_stack([corners, np.ones(k)]), at_infinity])
    a, b = edges[:, 0], edges[:, 1]
    sides = np.concatenate([np.stack([b, a, a + k], 1), np.stack([b, a + k, b + k], 1)])
    near, far = tris[facing], tris[~facing] + k
    return ShadowVolume(
        positions=homogeneous,
        indices=np.concatenate([near, far, sides]).astype(np.int64),
        facing=facing,
        silhouette=edges,
        parts=(len(near), len(far), len(sides)),
    )
