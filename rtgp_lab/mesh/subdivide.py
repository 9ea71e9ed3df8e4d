"""Loop subdivision of triangle meshes (Loop 1987) and Catmull-Clark subdivision of polygon
meshes (Catmull and Clark 1978; notes: "Polygon Meshes", subdivision).

Loop:

Each level splits every triangle into four by a new ("odd") vertex on every edge and moves
the old ("even") vertices, both as fixed weighted sums of the old positions:

    odd, inner edge (a, b) with apexes c, d:   3/8 (a + b) + 1/8 (c + d)
    odd, boundary edge (a, b):                 1/2 (a + b)
    even, inner vertex v of valence k:         (1 − k β) v + β Σ neighbours,
                                               β = (5/8 − (3/8 + 1/4 cos(2π/k))²) / k
    even, boundary vertex v, rim neighbours    3/4 v + 1/8 (r0 + r1)
        r0, r1:

(the boundary rules are the cubic B-spline's, so a rim converges to a curve that depends on
the rim alone). Face (a, b, c) with odd vertices ab, bc, ca becomes (a, ab, ca), (b, bc, ab),
(c, ca, bc), (ab, bc, ca). Every level is recorded with its stencils, so a step can be shown
and replayed: ``LoopStep``.

Catmull-Clark: each level puts a face point in every face, an edge point on every edge and
moves the old vertices; every n-gon becomes n quads (so triangles are taken as the scheme
defines them, and after one level the mesh is all quads):

    face point of face f:                      F = the mean of its corners
    edge point, inner edge (a, b), faces f, g: (a + b + F_f + F_g) / 4
    edge point, boundary edge (a, b):          (a + b) / 2
    vertex point, inner vertex v of valence k: (Q + 2 R + (k − 3) v) / k,
                                               Q the mean of its faces' points,
                                               R the mean of its edges' midpoints
    vertex point, boundary vertex v, rim       3/4 v + 1/8 (r0 + r1)
        neighbours r0, r1:

Corner i of a face, with edge points e(i, i+1) and e(i−1, i), becomes the quad
(v_i, e(i, i+1), F, e(i−1, i)), counter-clockwise as the face was. On a regular grid (every
vertex of valence 4) the rules are the uniform bicubic B-spline's knot insertion; at a
vertex of valence k of an all-quad mesh the limit point is (Halstead et al. 1993)

    v∞ = (k² v + 4 Σ e_j + Σ d_j) / (k (k + 5)),

e_j its k edge neighbours and d_j the corners diagonally opposite it in its k quads
(``catmull_clark_limit``). Every level is recorded: ``CatmullClarkStep``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.mesh.halfedge import HalfEdgeMesh, check_vertices

# An (m, k) integer array of k-gons, or a list of polygons of any sizes.
Polygons = np.ndarray | Sequence[Sequence[int]]


def loop_beta(valence: np.ndarray) -> np.ndarray:
    """Loop's weight of each neighbour of an inner vertex of valence k."""
    k = np.asarray(valence, dtype=np.float64)
    return (5.0 / 8.0 - (3.0 / 8.0 + 0.25 * np.cos(2.0 * np.pi / k)) ** 2) / k


@dataclass(frozen=True)
class LoopStep:
    """One level: the mesh it made and the stencils that made it.

    Attributes:
        vertices, faces: the subdivided mesh (old vertices first, then one per edge).
        edges: (E, 4) int64 per odd vertex the old vertices a, b, c, d of its stencil
            (c, d the apexes, −1 on a boundary edge).
        beta: (n,) float64 the neighbour weight of every even vertex (0 on the rim, whose
            rule is 3/4, 1/8, 1/8).
        rim: (n,) bool the old vertices on a boundary.
    """

    vertices: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    beta: np.ndarray
    rim: np.ndarray


def loop_step(vertices: ArrayLike, faces: ArrayLike) -> LoopStep:
    """One level of Loop subdivision (module docstring)."""
    h = HalfEdgeMesh(vertices, faces)  # raises on a non-manifold mesh
    v, f = h.vertices, h.faces
    n, m = len(v), len(f)
    inner = np.arange(3 * m)
    twin = h.twin[inner]
    # One half-edge per edge: the smaller of a pair, or the inner one of a boundary edge.
    first = (twin >= 3 * m) | (inner < twin)
    he = inner[first]
    edge_of = np.empty(3 * m, dtype=np.int64)
    edge_of[he] = np.arange(len(he))
    pair = twin[~first]
    edge_of[inner[~first]] = edge_of[pair]
    a, b = h.vertex[he], h.vertex[h.next[he]]
    c = h.vertex[h.next[h.next[he]]]
    boundary = h.face[h.twin[he]] < 0
    d = np.where(boundary, -1, h.vertex[h.next[h.next[np.where(boundary, he, h.twin[he])]]])
    odd = np.where(boundary[:, None], 0.5 * (v[a] + v[b]),
                   0.375 * (v[a] + v[b]) + 0.125 * (v[c] + v[np.maximum(d, 0)]))  # fmt: skip
    # Even vertices: valence and neighbour sums over the edges, rim neighbours apart.
    valence = np.bincount(np.r_[a, b], minlength=n)
    total = np.zeros((n, 3))
    np.add.at(total, a, v[b])
    np.add.at(total, b, v[a])
    rim = np.zeros(n, dtype=bool)
    rim[a[boundary]] = rim[b[boundary]] = True
    rim_sum = np.zeros((n, 3))
    np.add.at(rim_sum, a[boundary], v[b[boundary]])
    np.add.at(rim_sum, b[boundary], v[a[boundary]])
    used = valence > 0
    beta = np.zeros(n)
    beta[used & ~rim] = loop_beta(valence[used & ~rim])
    even = (1.0 - valence * beta)[:, None] * v + beta[:, None] * total
    even[rim] = 0.75 * v[rim] + 0.125 * rim_sum[rim]
    # The four children of every face.
    e = n + edge_of.reshape(m, 3)  # odd vertex of edges (0,1), (1,2), (2,0) of each face
    ab, bc, ca = e[:, 0], e[:, 1], e[:, 2]
    children = np.stack([np.c_[f[:, 0], ab, ca], np.c_[f[:, 1], bc, ab], np.c_[f[:, 2], ca, bc],
                         np.c_[ab, bc, ca]], axis=1).reshape(-1, 3)  # fmt: skip
    return LoopStep(np.r_[even, odd], children, np.c_[a, b, c, d], beta, rim)


def loop_subdivide(vertices: ArrayLike, faces: ArrayLike, levels: int = 1) -> list[LoopStep]:
    """``levels`` steps of Loop subdivision, each recorded (the last one's mesh is the
    result)."""
    if isinstance(levels, bool) or not isinstance(levels, int | np.integer) or levels < 0:
        raise ValueError(f"loop_subdivide: levels must be an integer >= 0, got {levels!r}")
    steps: list[LoopStep] = []
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    for _ in range(int(levels)):
        steps.append(loop_step(v, f))
        v, f = steps[-1].vertices, steps[-1].faces
    return steps


@dataclass(frozen=True)
class CatmullClarkStep:
    """One Catmull-Clark level: the mesh it made and the stencils that made it.

    Attributes:
        vertices: (n + m + E, 3) the subdivided mesh's points: the n moved old vertices,
            then the m face points, then the E edge points.
        faces: (Σ sizes, 4) int64 quads, one per corner of an old face, in corner order.
        edges: (E, 4) int64 per edge point the old vertices a, b and the faces f, g of its
            stencil (g = −1 on a boundary edge).
        valence: (n,) int64 the edges at each old vertex (0 for a vertex no face uses).
        rim: (n,) bool the old vertices on a boundary (rule 3/4, 1/8, 1/8).
    """

    vertices: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    valence: np.ndarray
    rim: np.ndarray


def _polygons(vertices: ArrayLike, faces: Polygons) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, corner vertex, corner face) of a polygon mesh given as an (m, k) array or a
    list of index sequences; raises ValueError on bad indices or a repeated corner."""
    v = check_vertices(vertices, "catmull_clark")
    rows = [np.asarray(p) for p in faces]
    for i, p in enumerate(rows):
        if p.ndim != 1 or len(p) < 3 or not np.issubdtype(p.dtype, np.integer):
            raise ValueError(
                f"catmull_clark: face {i} must be 3 or more integer indices, got {p.tolist()}"
            )
        if np.any((p < 0) | (p >= len(v))):
            raise ValueError(
                f"catmull_clark: face {i} {p.tolist()} names a vertex outside 0..{len(v) - 1}"
            )
        if len(np.unique(p)) < len(p):
            raise ValueError(f"catmull_clark: face {i} {p.tolist()} repeats a vertex")
    if not rows:
        return v, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    corner = np.concatenate(rows).astype(np.int64)
    face = np.repeat(np.arange(len(rows)), [len(p) for p in rows])
    return v, corner, face


def catmull_clark_step(vertices: ArrayLike, faces: Polygons) -> CatmullClarkStep:
    """One level of Catmull-Clark subdivision (module docstring). ``faces`` is an (m, k)
    integer array (triangles, quads) or a list of polygons of any sizes; a non-manifold
    edge or vertex raises ValueError naming it."""
    v, corner, face = _polygons(vertices, faces)
    n, c = len(v), len(corner)
    m = int(face[-1]) + 1 if c else 0
    size = np.bincount(face, minlength=m)
    start = np.r_[0, np.cumsum(size)[:-1]]
    index = np.arange(c)
    nxt = np.where(index + 1 == (start + size)[face], start[face], index + 1)
    prv = np.empty(c, dtype=np.int64)
    prv[nxt] = index
    a, b = corner, corner[nxt]  # corner i runs the edge a -> b
    key = np.minimum(a, b) * n + np.maximum(a, b)
    keys, edge_of, count = np.unique(key, return_inverse=True, return_counts=True)
    order = np.argsort(edge_of, kind="stable")
    first = order[np.r_[0, np.cumsum(count)[:-1]]]
    second = order[np.minimum(np.r_[0, np.cumsum(count)[:-1]] + 1, c - 1)]
    if np.any(count > 2):
        e = int(np.flatnonzero(count > 2)[0])
        on = sorted({int(x) for x in face[edge_of == e]})
        raise ValueError(
            f"catmull_clark: non-manifold edge ({keys[e] // n}, {keys[e] % n}): it has "
            f"{count[e]} faces ({', '.join(map(str, on))}), a manifold edge one or two"
        )
    inner = count == 2
    same = inner & (a[first] == a[second])
    if same.any():
        e = int(np.flatnonzero(same)[0])
        raise ValueError(
            f"catmull_clark: edge ({a[first[e]]}, {b[first[e]]}) is run the same way by faces "
            f"{face[first[e]]} and {face[second[e]]} (inconsistent orientation; "
            "rtgp_lab.mesh.orient makes it consistent)"
        )
    # Non-manifold vertices: the fan triangulation's half-edge structure names them.
    fan = np.c_[corner[start[face]], a, b][index != start[face]]
    fan = fan[(fan[:, 0] != fan[:, 1]) & (fan[:, 0] != fan[:, 2])]
    HalfEdgeMesh(v, fan)
    fp = np.zeros((m, 3))
    np.add.at(fp, face, v[corner])
    fp /= np.maximum(size, 1)[:, None]
    ea, eb = a[first], b[first]
    ef, eg = face[first], np.where(inner, face[second], -1)
    ep = np.where(inner[:, None], 0.25 * (v[ea] + v[eb] + fp[ef] + fp[np.maximum(eg, 0)]),
                  0.5 * (v[ea] + v[eb]))  # fmt: skip
    valence = np.bincount(np.r_[ea, eb], minlength=n)
    q = np.zeros((n, 3))
    np.add.at(q, corner, fp[face])
    q /= np.maximum(np.bincount(corner, minlength=n), 1)[:, None]
    mid = 0.5 * (v[ea] + v[eb])
    r = np.zeros((n, 3))
    np.add.at(r, ea, mid)
    np.add.at(r, eb, mid)
    k = np.maximum(valence, 1)[:, None]
    r /= k
    vp = (q + 2.0 * r + (k - 3.0) * v) / k
    rim = np.zeros(n, dtype=bool)
    rim[ea[~inner]] = rim[eb[~inner]] = True
    rim_sum = np.zeros((n, 3))
    np.add.at(rim_sum, ea[~inner], v[eb[~inner]])
    np.add.at(rim_sum, eb[~inner], v[ea[~inner]])
    vp[rim] = 0.75 * v[rim] + 0.125 * rim_sum[rim]
    vp[valence == 0] = v[valence == 0]
    e0 = n + m
    quads = np.c_[corner, e0 + edge_of, n + face, e0 + edge_of[prv]]
    return CatmullClarkStep(np.r_[vp, fp, ep], quads, np.c_[ea, eb, ef, eg], valence, rim)


def catmull_clark(vertices: ArrayLike, faces: Polygons, levels: int = 1) -> list[CatmullClarkStep]:
    """``levels`` steps of Catmull-Clark subdivision, each recorded (the last one's mesh is
    the result)."""
    if isinstance(levels, bool) or not isinstance(levels, int | np.integer) or levels < 0:
        raise ValueError(f"catmull_clark: levels must be an integer >= 0, got {levels!r}")
    steps: list[CatmullClarkStep] = []
    v, f = np.asarray(vertices, dtype=np.float64), faces
    for _ in range(int(levels)):
        steps.append(catmull_clark_step(v, f))
        v, f = steps[-1].vertices, steps[-1].faces
    return steps


def catmull_clark_limit(vertices: ArrayLike, quads: ArrayLike) -> np.ndarray:
    """The limit point of every vertex of a closed all-quad mesh (module docstring):
    (k² v + 4 Σ e_j + Σ d_j) / (k (k + 5)); vertices no quad uses keep their position."""
    v = np.asarray(vertices, dtype=np.float64)
    q = np.asarray(quads, dtype=np.int64)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"catmull_clark_limit: quads must be an (m, 4) array, got {q.shape}")
    n = len(v)
    edge = np.zeros((n, 3))
    diagonal = np.zeros((n, 3))
    for i in range(4):  # each corner: its two edge neighbours in the quad (each edge twice)
        np.add.at(edge, q[:, i], 0.5 * (v[q[:, (i + 1) % 4]] + v[q[:, (i + 3) % 4]]))
        np.add.at(diagonal, q[:, i], v[q[:, (i + 2) % 4]])
    k = np.bincount(q.reshape(-1), minlength=n).astype(np.float64)[:, None]
    out = v.copy()
    used = k[:, 0] > 0
    kk = k[used]
    out[used] = (kk * kk * v[used] + 4.0 * edge[used] + diagonal[used]) / (kk * (kk + 5.0))
    return out
