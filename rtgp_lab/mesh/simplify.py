"""Quadric error edge collapse (Garland & Heckbert 1997; notes: "Polygon Meshes",
simplification).

Every face plane p = (n, d) with unit n, n·x + d = 0, gives the quadric K_p = p pᵀ; a
vertex's quadric is the sum over its faces weighted by their areas, Q_v = Σ A_f K_f, so that
vᵀ Q_v v (v homogeneous) is the area-weighted sum of squared distances from v to the planes
of its original faces. Collapsing the edge (a, b) into one vertex v̄ costs

    cost = v̄ᵀ (Q_a + Q_b) v̄,   v̄ = argmin: the 3×3 system  A x = −q  (Q = [[A, q], [qᵀ, c]]),

or the best of a, b and their midpoint when A is (nearly) singular. The cheapest edge is
collapsed first (a heap with lazy deletion: an entry is stale once either vertex changed),
its quadric Q_a + Q_b kept by the surviving vertex, until ``target_faces`` remain.

Protection:
    boundary  every boundary edge adds the quadric of the plane through it perpendicular to
              its face, times ``boundary_weight``: moving along the rim is cheap, off it dear;
              an inner edge between two boundary vertices is never collapsed (it would pinch
              the surface)
    topology  the link condition: a and b may share no neighbour other than the apexes of
              their one or two common faces, else the result is not a manifold
    foldover  a collapse that turns any surviving face's normal by more than
              ``max_turn_degrees`` (or makes it degenerate) is refused

Every collapse is recorded (``Collapse``): kept and removed vertex, cost, new position, the
faces removed and those re-pointed from the removed vertex to the kept one, and the kept
vertex's old position, so ``replay`` reproduces the result and ``undo`` steps back.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

#: A point as Python floats (the collapse loop's scalar arithmetic).
Vec3 = tuple[float, ...]

#: |det A| below this times the scale of A (its largest entry cubed) is treated as singular.
SINGULAR = 1e-10


@dataclass(frozen=True)
class Collapse:
    """One edge collapse: vertex ``remove`` merged into ``keep`` at ``position``.

    Attributes:
        keep, remove: vertex indices of the input mesh.
        cost: the quadric error v̄ᵀ (Q_keep + Q_remove) v̄.
        position: (3,) the merged vertex.
        keep_before: (3,) where ``keep`` was before (to step back).
        faces_removed: the one or two faces that had both vertices.
        faces_moved: the faces that had ``remove`` and now have ``keep``.
    """

    keep: int
    remove: int
    cost: float
    position: np.ndarray
    keep_before: np.ndarray
    faces_removed: tuple[int, ...]
    faces_moved: tuple[int, ...]


@dataclass(frozen=True)
class Simplification:
    """The simplified mesh (``vertices``, ``faces``: compacted) and how it was reached.

    ``vertex_ids`` (k,) are the input indices of the kept vertices, ``face_ids`` (j,) of the
    kept faces, both in input order.
    """

    vertices: np.ndarray
    faces: np.ndarray
    collapses: tuple[Collapse, ...]
    vertex_ids: np.ndarray
    face_ids: np.ndarray


def face_quadrics(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m, 4, 4) A_f p pᵀ for every face's plane p = (n, −n·a), n unit (zero if degenerate)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    cross = np.cross(b - a, c - a)
    twice_area = np.linalg.norm(cross, axis=1)
    n = np.divide(cross, twice_area[:, None], out=np.zeros_like(cross),
                  where=twice_area[:, None] > 0)  # fmt: skip
    p = np.c_[n, -np.sum(n * a, axis=1)]
    return 0.5 * twice_area[:, None, None] * p[:, :, None] * p[:, None, :]


def edge_faces(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every half-edge's number of faces on its undirected edge, and the half-edges' origin
    and end: (count (3m,), ends (3m, 2)), half-edge 3f + k from corner k of face f."""
    ends = np.stack([faces.reshape(-1), np.roll(faces, -1, axis=1).reshape(-1)], axis=1)
    _, inverse, count = np.unique(np.sort(ends, axis=1), axis=0, return_inverse=True,
                                  return_counts=True)  # fmt: skip
    return count[inverse.reshape(-1)], ends


def boundary_quadrics(
    vertices: np.ndarray, faces: np.ndarray, rim: np.ndarray, ends: np.ndarray
) -> np.ndarray:
    """(k, 4, 4) the quadrics of the boundary half-edges ``rim`` (indices 3f + k):
    |b − a|² m mᵀ of the plane through the edge (a, b) perpendicular to its face f,
    m = ((b − a) × n, −m·a) with unit (b − a) × n."""
    a, b = ends[rim, 0], ends[rim, 1]
    f = faces[rim // 3]
    p0, p1, p2 = (vertices[f[:, k]] for k in range(3))
    n = np.cross(p1 - p0, p2 - p0)
    edge = vertices[b] - vertices[a]
    m = np.cross(edge, n)
    length = np.linalg.norm(m, axis=1, keepdims=True)
    m = np.divide(m, length, out=np.zeros_like(m), where=length > 0)
    plane = np.c_[m, -np.sum(m * vertices[a], axis=1)]
    weight = np.sum(edge * edge, axis=1)
    return weight[:, None, None] * plane[:, :, None] * plane[:, None, :]


def _packed(q: np.ndarray) -> list[float]:
    """The 10 distinct entries of a symmetric 4×4 quadric, row by row from the diagonal."""
    return [float(q[i, j]) for i in range(4) for j in range(i, 4)]


def _cost(q: list[float], x: float, y: float, z: float) -> float:
    """vᵀ Q v for v = (x, y, z, 1) and Q packed by ``_packed``."""
    return (q[0] * x * x + q[4] * y * y + q[7] * z * z + q[9]
            + 2.0 * (q[1] * x * y + q[2] * x * z + q[5] * y * z
                     + q[3] * x + q[6] * y + q[8] * z))  # fmt: skip


def optimal_point(q: list[float], a: Vec3, b: Vec3) -> tuple[Vec3, float]:
    """The point minimising vᵀ Q v (Cramer's rule on A x = −q) and its cost; the best of
    a, b, (a + b)/2 when A is singular. Scalar Python: the loop calls it for every edge it
    touches, and numpy's per-call overhead on 3×3 systems was most of the time."""
    a11, a12, a13, a22, a23, a33 = q[0], q[1], q[2], q[4], q[5], q[7]
    r1, r2, r3 = -q[3], -q[6], -q[8]
    c11 = a22 * a33 - a23 * a23
    c12 = a13 * a23 - a12 * a33
    c13 = a12 * a23 - a13 * a22
    det = a11 * c11 + a12 * c12 + a13 * c13
    scale = max(abs(a11), abs(a12), abs(a13), abs(a22), abs(a23), abs(a33))
    if scale > 0.0 and abs(det) > SINGULAR * scale**3:
        c22 = a11 * a33 - a13 * a13
        c23 = a12 * a13 - a11 * a23
        c33 = a11 * a22 - a12 * a12
        x = ((c11 * r1 + c12 * r2 + c13 * r3) / det,
             (c12 * r1 + c22 * r2 + c23 * r3) / det,
             (c13 * r1 + c23 * r2 + c33 * r3) / det)  # fmt: skip
        return x, max(0.0, _cost(q, *x))
    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2)
    best = min((a, b, mid), key=lambda p: _cost(q, *p))
    return best, max(0.0, _cost(q, *best))


def _normal(p: list[Vec3]) -> Vec3:
    """(p1 − p0) × (p2 − p0)."""
    ux, uy, uz = p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]
    vx, vy, vz = p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]
    return (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)


def simplify_recorded(
    vertices: ArrayLike,
    faces: ArrayLike,
    target_faces: int,
    boundary_weight: float = 1000.0,
    max_turn_degrees: float = 80.0,
) -> Simplification:
    """Collapse edges, cheapest first, until at most ``target_faces`` faces remain (or no
    collapse is allowed); see the module docstring."""
    pos = np.array(vertices, dtype=np.float64).reshape(-1, 3)
    tri = np.array(faces, dtype=np.int64).reshape(-1, 3)
    if not np.all(np.isfinite(pos)):
        raise ValueError("simplify: vertices must be finite")
    if tri.size and (tri.min() < 0 or tri.max() >= len(pos)):
        raise ValueError(f"simplify: faces must index vertices 0..{len(pos) - 1}")
    if isinstance(target_faces, bool) or not isinstance(target_faces, int | np.integer):
        raise ValueError(f"simplify: target_faces must be an integer, got {target_faces!r}")
    if target_faces < 0:
        raise ValueError(f"simplify: target_faces must be >= 0, got {target_faces}")
    for name, value in (("boundary_weight", boundary_weight),
                        ("max_turn_degrees", max_turn_degrees)):  # fmt: skip
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"simplify: {name} must be finite and >= 0, got {value!r}")
    n, m = len(pos), len(tri)
    min_cos = math.cos(math.radians(max_turn_degrees))
    q = np.zeros((n, 4, 4))
    kf = face_quadrics(pos, tri)
    for k in range(3):
        np.add.at(q, tri[:, k], kf)
    count, ends = edge_faces(tri)
    rim = np.flatnonzero(count == 1)
    kb = boundary_weight * boundary_quadrics(pos, tri, rim, ends)
    np.add.at(q, ends[rim, 0], kb)
    np.add.at(q, ends[rim, 1], kb)
    # Rim vertices: on a boundary edge or on a non-manifold one (three or more faces).
    on_rim = np.zeros(n, dtype=bool)
    on_rim[ends[count != 2].reshape(-1)] = True
    quad = [_packed(qv) for qv in q]
    xyz = [tuple(p) for p in pos.tolist()]
    corners = tri.tolist()
    faces_of: list[set[int]] = [set() for _ in range(n)]
    for f, row in enumerate(corners):
        for v in row:
            faces_of[v].add(f)
    face_alive = np.ones(m, dtype=bool)
    stamp = [0] * n
    heap: list[tuple[float, int, int, int, int, Vec3]] = []

    def neighbours(v: int) -> set[int]:
        out: set[int] = set()
        for f in faces_of[v]:
            out.update(corners[f])
        out.discard(v)
        return out

    def push(a: int, b: int) -> None:
        a, b = min(a, b), max(a, b)
        qa, qb = quad[a], quad[b]
        x, cost = optimal_point([s + t for s, t in zip(qa, qb, strict=True)], xyz[a], xyz[b])
        heapq.heappush(heap, (cost, a, b, stamp[a], stamp[b], x))

    for a, b in np.unique(np.sort(ends, axis=1), axis=0).tolist():
        push(a, b)

    def allowed(a: int, b: int, x: Vec3) -> bool:
        shared = faces_of[a] & faces_of[b]
        if not shared:
            return False
        if on_rim[a] and on_rim[b] and len(shared) != 1:
            return False  # an inner edge joining two rim vertices: it would pinch
        apex = {v for f in shared for v in corners[f]} - {a, b}
        if neighbours(a) & neighbours(b) != apex:
            return False  # the link condition
        for v in (a, b):
            for f in faces_of[v] - shared:
                p = [xyz[w] for w in corners[f]]
                before = _normal(p)
                p[corners[f].index(v)] = x
                after = _normal(p)
                nb = math.sqrt(before[0] ** 2 + before[1] ** 2 + before[2] ** 2)
                na = math.sqrt(after[0] ** 2 + after[1] ** 2 + after[2] ** 2)
                dot = before[0] * after[0] + before[1] * after[1] + before[2] * after[2]
                if na == 0.0 or (nb > 0.0 and dot < min_cos * nb * na):
                    return False
        return True

    collapses: list[Collapse] = []
    alive_faces = m
    while alive_faces > target_faces and heap:
        cost, a, b, sa, sb, x = heapq.heappop(heap)
        if stamp[a] != sa or stamp[b] != sb or not faces_of[a] or not faces_of[b]:
            continue
        if not allowed(a, b, x):
            continue
        shared = faces_of[a] & faces_of[b]
        moved = sorted(faces_of[b] - shared)
        for f in shared:
            face_alive[f] = False
            for v in corners[f]:
                faces_of[v].discard(f)
        for f in moved:
            corners[f] = [a if w == b else w for w in corners[f]]
        faces_of[a].update(moved)
        faces_of[b] = set()
        collapses.append(Collapse(a, b, cost, np.array(x), np.array(xyz[a]),
                                  tuple(sorted(shared)), tuple(moved)))  # fmt: skip
        xyz[a] = x
        quad[a] = [s + t for s, t in zip(quad[a], quad[b], strict=True)]
        on_rim[a] = on_rim[a] or on_rim[b]
        stamp[a] += 1
        stamp[b] += 1
        alive_faces -= len(shared)
        for v in neighbours(a):
            push(a, v)
    pos = np.array(xyz, dtype=np.float64).reshape(-1, 3)
    tri = np.array(corners, dtype=np.int64).reshape(-1, 3)
    return compact(pos, tri, face_alive, tuple(collapses))


def compact(
    pos: np.ndarray, tri: np.ndarray, face_alive: np.ndarray, collapses: tuple[Collapse, ...] = ()
) -> Simplification:
    """The live faces in input order over the vertices they use, renumbered in input order."""
    face_ids = np.flatnonzero(face_alive)
    kept = tri[face_ids]
    vertex_ids = np.unique(kept)
    new = np.full(len(pos), -1, dtype=np.int64)
    new[vertex_ids] = np.arange(len(vertex_ids))
    return Simplification(pos[vertex_ids], new[kept], collapses, vertex_ids, face_ids)


def simplify(
    vertices: ArrayLike, faces: ArrayLike, target_faces: int
) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of the mesh simplified to at most ``target_faces`` faces."""
    s = simplify_recorded(vertices, faces, target_faces)
    return s.vertices, s.faces


def replay(
    vertices: ArrayLike, faces: ArrayLike, collapses: tuple[Collapse, ...] | list[Collapse]
) -> Simplification:
    """Apply recorded collapses to the input mesh, one after another: move ``keep`` to
    ``position``, re-point the faces that had ``remove``, drop the faces removed."""
    pos = np.array(vertices, dtype=np.float64)
    tri = np.array(faces, dtype=np.int64)
    alive = np.ones(len(tri), dtype=bool)
    for c in collapses:
        redo(pos, tri, alive, c)
    return compact(pos, tri, alive, tuple(collapses))


def redo(pos: np.ndarray, tri: np.ndarray, alive: np.ndarray, c: Collapse) -> None:
    """Step one collapse forward in place (``undo``'s inverse): move ``keep`` to
    ``position``, re-point the moved faces at ``keep``, drop the faces removed."""
    pos[c.keep] = c.position
    _repoint(tri, c.faces_moved, c.remove, c.keep)
    alive[list(c.faces_removed)] = False


def _repoint(tri: np.ndarray, faces: tuple[int, ...], old: int, new: int) -> None:
    """In the rows ``faces`` of ``tri``, vertex ``old`` becomes ``new``."""
    moved = np.asarray(faces, dtype=np.int64)
    rows = tri[moved]
    rows[rows == old] = new
    tri[moved] = rows


def undo(pos: np.ndarray, tri: np.ndarray, alive: np.ndarray, c: Collapse) -> None:
    """Step one collapse back in place: restore ``keep``'s position, point the moved faces
    back at ``remove`` and revive the removed faces (arrays over the input's indices)."""
    pos[c.keep] = c.keep_before
    _repoint(tri, c.faces_moved, c.keep, c.remove)
    alive[list(c.faces_removed)] = True
