"""Mesh data: area-weighted vertex normals, primitives, and mesh files through trimesh.

Shapes (n vertices, m triangles):
    positions: (n, 3) float64 model space
    indices: (m, 3) int64, counter-clockwise seen from the front (outside)
    colors: (n, 4) float64 RGBA in [0, 1], or None
    normals: (n, 3) float64 unit length (zero where undefined), or None
    uvs: (n, 2) float64, or None

Every builder returns a :class:`MeshData` (a named tuple, so it unpacks as
``positions, indices, colors, normals, uvs``). The world is y-up: :func:`plane` lies in the
xz-plane facing +y and :func:`cylinder` stands along +y.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import trimesh


class MeshData(NamedTuple):
    """The arrays of one triangle mesh (see the module docstring for shapes)."""

    positions: np.ndarray
    indices: np.ndarray
    colors: np.ndarray | None
    normals: np.ndarray | None
    uvs: np.ndarray | None


class MeshFileError(ValueError):
    """A mesh file that is missing or that trimesh cannot turn into triangles."""


def vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (the notes' "Polygon Meshes": the normal attribute).

    n_v = normalize(Σ over faces f touching v of (b - a) × (c - a)); the cross product's
    length is twice the face's area, so larger faces weigh more. Positions are first scaled
    by a power of two (exact) so that huge or tiny coordinates neither overflow nor
    underflow. A vertex whose faces all have zero area (or that no face uses) gets the zero
    vector.

    Args:
        positions: (n, 3) model-space positions.
        indices: (m, 3) vertex indices of counter-clockwise triangles.

    Returns:
        (n, 3) float64 unit normals, or zero rows where the normal is undefined.
    """
    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    n = len(p)
    # Scale by 2^-e so that max |p| is in [0.5, 1): exact, and keeps the cross finite.
    biggest = float(np.max(np.abs(p))) if p.size else 0.0
    if biggest > 0.0 and np.isfinite(biggest):
        p = np.ldexp(p, -np.frexp(biggest)[1])
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    face = np.cross(b - a, c - a)
    summed = np.zeros((n, 3))
    for corner in range(3):
        for axis in range(3):
            summed[:, axis] += np.bincount(f[:, corner], weights=face[:, axis], minlength=n)
    # Normalize in two steps, by the largest component and then by the length, so that a
    # sum in the subnormal range still gives a unit vector.
    largest = np.max(np.abs(summed), axis=1) if n else np.zeros(0)
    defined = largest > 0.0
    scaled = summed[defined] / largest[defined, None]
    out = np.zeros((n, 3))
    out[defined] = scaled / np.linalg.norm(scaled, axis=1, keepdims=True)
    return out


def icosphere(subdivisions: int = 3, radius: float = 1.0) -> MeshData:
    """A geodesic sphere: an icosahedron subdivided ``subdivisions`` times (20·4^s triangles).

    Normals are exact: position / radius.
    """
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    positions = np.array(sphere.vertices, dtype=np.float64)
    indices = np.array(sphere.faces, dtype=np.int64)
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    return MeshData(positions, indices, None, normals, None)


# For each face of the cube: its outward normal n and two in-face axes with u × v = n, so
# that the corners -u-v, +u-v, +u+v, -u+v run counter-clockwise seen from outside.
_CUBE_FACES = (
    ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
    ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
    ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
)
_QUAD_UV = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def cube(size: float = 1.0) -> MeshData:
    """An axis-aligned cube of edge ``size`` centred at the origin, flat-shaded.

    Each face has its own 4 vertices (24 in all) so normals and uvs are per face; 12
    triangles. uvs cover [0, 1]² on every face.
    """
    positions, normals, uvs, indices = [], [], [], []
    for k, (n, u, v) in enumerate(_CUBE_FACES):
        n_, u_, v_ = (np.array(x, dtype=np.float64) for x in (n, u, v))
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            positions.append((n_ + su * u_ + sv * v_) * (size / 2.0))
            normals.append(n_)
        uvs.append(_QUAD_UV)
        indices += [[4 * k, 4 * k + 1, 4 * k + 2], [4 * k, 4 * k + 2, 4 * k + 3]]
    return MeshData(
        np.array(positions),
        np.array(indices, dtype=np.int64),
        None,
        np.array(normals),
        np.concatenate(uvs),
    )


def plane(size: tuple[float, float] = (1.0, 1.0), segments: tuple[int, int] = (1, 1)) -> MeshData:
    """A grid in the xz-plane (y = 0) facing +y, centred at the origin.

    Args:
        size: (width along x, depth along z).
        segments: (cells along x, cells along z); 2·sx·sz triangles.

    Returns:
        MeshData with (sx+1)(sz+1) vertices in rows of constant z, u along +x, v along -z.
    """
    sx, sz = int(segments[0]), int(segments[1])
    u = np.linspace(0.0, 1.0, sx + 1)
    v = np.linspace(0.0, 1.0, sz + 1)
    uu, vv = np.meshgrid(u, v)
    x = (uu - 0.5) * size[0]
    z = (0.5 - vv) * size[1]
    positions = np.stack([x.ravel(), np.zeros(x.size), z.ravel()], axis=1)
    uvs = np.stack([uu.ravel(), vv.ravel()], axis=1)
    # Cell (i, j) has corners a=(i, j), b=(i+1, j), c=(i+1, j+1), d=(i, j+1) in (u, v) steps;
    # v runs towards -z, so a, b, c is counter-clockwise seen from +y.
    i, j = np.meshgrid(np.arange(sx), np.arange(sz))
    a = (j * (sx + 1) + i).ravel()
    b, c, d = a + 1, a + sx + 2, a + sx + 1
    indices = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int64)
    normals = np.tile([0.0, 1.0, 0.0], (len(positions), 1))
    return MeshData(positions, indices, None, normals, uvs)


def cylinder(radius: float = 1.0, height: float = 2.0, sections: int = 32) -> MeshData:
    """A closed cylinder along +y centred at the origin (trimesh's, turned from z to y).

    Caps share vertices with the side, so the area-weighted normals are rounded at the rims.
    """
    solid = trimesh.creation.cylinder(radius=radius, height=height, sections=sections)
    v = np.asarray(solid.vertices, dtype=np.float64)
    # (x, y, z) -> (x, z, -y): a proper rotation by -90° about x, exact, winding kept.
    positions = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)
    indices = np.array(solid.faces, dtype=np.int64)
    return MeshData(positions, indices, None, vertex_normals(positions, indices), None)


def _loaded_normals(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """The vertex normals the file carried, or None (trimesh would otherwise compute them)."""
    # trimesh keeps loaded normals in its cache and computes them lazily when absent;
    # the cache is the only place that tells the two apart.
    cache = getattr(getattr(mesh, "_cache", None), "cache", {})
    normals = cache.get("vertex_normals")
    if normals is None or np.shape(normals) != (len(mesh.vertices), 3):
        return None
    return np.array(normals, dtype=np.float64)


def _part(mesh: trimesh.Trimesh, world_from_part: np.ndarray) -> MeshData:
    """One geometry of a file's scene, moved by its scene-graph transform."""
    positions = np.array(mesh.vertices, dtype=np.float64)
    indices = np.array(mesh.faces, dtype=np.int64)
    normals = _loaded_normals(mesh)
    visual: Any = mesh.visual
    colors = uvs = None
    if visual is not None and visual.kind == "vertex":
        colors = np.asarray(visual.vertex_colors, dtype=np.float64) / 255.0
    if visual is not None and visual.kind == "texture" and getattr(visual, "uv", None) is not None:
        uvs = np.array(visual.uv, dtype=np.float64)
    if not np.array_equal(world_from_part, np.eye(4)):
        linear = world_from_part[:3, :3]
        positions = positions @ linear.T + world_from_part[:3, 3]
        if normals is not None:
            # Normals transform by the inverse transpose of the linear part.
            normals = normals @ np.linalg.inv(linear)
            normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
        if np.linalg.det(linear) < 0.0:
            indices = indices[:, ::-1].copy()  # a mirror flips the winding; flip it back
    return MeshData(positions, indices, colors, normals, uvs)


def load_mesh_file(path: str | Path) -> MeshData:
    """Read a triangle mesh file (OBJ, PLY, STL, glTF/GLB, ... whatever trimesh reads).

    The file's vertices are kept in order (no merging). A file holding a scene of several
    meshes is concatenated with each part's scene-graph transform applied. Vertex colours
    (as RGBA in [0, 1]), the file's own vertex normals and texture coordinates are returned
    when every part has them, otherwise None. Face colours and textures are not read.

    Args:
        path: the mesh file.

    Returns:
        MeshData with (n, 3) positions and (m, 3) indices, m > 0.

    Raises:
        MeshFileError: the file is missing, of a format trimesh does not know, unreadable,
            or holds no triangles.
    """
    path = Path(path)
    if not path.is_file():
        raise MeshFileError(f"no such file: {path}")
    try:
        loaded = trimesh.load_scene(path, process=False)
        parts = []
        # nodes_geometry has no stable order: sort by geometry (file order), then node name.
        order = {name: k for k, name in enumerate(loaded.geometry)}
        placed = [(node, *loaded.graph[node]) for node in loaded.graph.nodes_geometry]
        placed.sort(key=lambda item: (order.get(item[2], len(order)), str(item[0])))
        for _, world_from_part, name in placed:
            geometry = loaded.geometry[name]
            if isinstance(geometry, trimesh.Trimesh) and len(geometry.faces):
                parts.append(_part(geometry, np.asarray(world_from_part, dtype=np.float64)))
    except Exception as error:  # trimesh's loaders raise many types; report them all alike
        raise MeshFileError(
            f"trimesh cannot read {path} ({type(error).__name__}: {error}); readable formats "
            f"include obj, ply, stl, glb, gltf, off"
        ) from error
    if not parts:
        raise MeshFileError(f"{path} holds no triangles")
    offsets = np.cumsum([0] + [len(p.positions) for p in parts[:-1]])
    positions = np.concatenate([p.positions for p in parts])
    indices = np.concatenate([p.indices + o for p, o in zip(parts, offsets, strict=True)])

    def joined(arrays: list[np.ndarray | None]) -> np.ndarray | None:
        present = [a for a in arrays if a is not None]
        return np.concatenate(present) if len(present) == len(arrays) else None

    return MeshData(
        positions,
        indices,
        joined([p.colors for p in parts]),
        joined([p.normals for p in parts]),
        joined([p.uvs for p in parts]),
    )
