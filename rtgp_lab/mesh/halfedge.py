"""The half-edge structure of an indexed triangle mesh (notes: "Polygon Meshes").

Every triangle f = (a, b, c) owns three half-edges, h = 3f + k for its corner k, running
from ``faces[f, k]`` to ``faces[f, (k + 1) % 3]``:

    vertex[h] = faces[f, k]          the half-edge's origin
    face[h]   = f                    (−1 for a boundary half-edge)
    next[h]   = 3f + (k + 1) % 3     the next half-edge round the face, counter-clockwise
    twin[h]   = the half-edge from its end back to its origin, in the neighbouring face

An edge with one face only gets a boundary half-edge as its twin (numbered from 3F on), and
the boundary half-edges are linked by ``next`` round each hole: a boundary loop. Twins are
matched by sorting the undirected edge keys (argsort), so building is O(H log H) in numpy.

A mesh the structure can hold is an oriented 2-manifold with boundary:
    every edge has one or two faces, and two faces run it in opposite directions;
    the faces round every vertex form one fan (a disc, or a half-disc at the boundary).
Anything else raises ValueError naming the offending edge or vertex.

Euler: χ = V − E + F, and for c components with b boundary loops χ = 2c − 2g − b, so the
genus is g = (2c − b − χ) / 2 (V counts the vertices faces use).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def check_vertices(vertices: ArrayLike, who: str) -> np.ndarray:
    """``vertices`` as an (n, 3) float64 array of finite numbers, or a ValueError that
    ``who`` names."""
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"{who}: vertices must be an (n, 3) array, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise ValueError(f"{who}: vertex {bad} is not finite ({v[bad].tolist()})")
    return v


def _check(vertices: ArrayLike, faces: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    v = check_vertices(vertices, "HalfEdgeMesh")
    f = np.asarray(faces)
    if f.size == 0:
        f = f.reshape(0, 3)
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
        raise ValueError(
            f"HalfEdgeMesh: faces must be an (m, 3) integer array, got {f.dtype} {f.shape}"
        )
    f = f.astype(np.int64)
    out = (f < 0) | (f >= len(v))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise ValueError(
            f"HalfEdgeMesh: face {i} {f[i].tolist()} names a vertex outside 0..{len(v) - 1}"
        )
    same = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])
    if same.any():
        i = int(np.flatnonzero(same)[0])
        raise ValueError(
            f"HalfEdgeMesh: face {i} {f[i].tolist()} repeats a vertex (a degenerate face; "
            "rtgp_lab.mesh.consolidate removes them)"
        )
    return v, f


def _one_per_vertex(counts: np.ndarray, what: str) -> None:
    """Raise on the first vertex with more than one of ``what``."""
    if np.any(counts > 1):
        bad = int(np.flatnonzero(counts > 1)[0])
        raise ValueError(
            f"HalfEdgeMesh: non-manifold vertex {bad}: {counts[bad]} {what} meet there "
            "(faces touching only at a vertex)"
        )


@dataclass(frozen=True, eq=False)
class HalfEdgeMesh:
    """An oriented triangle mesh as half-edges (see the module docstring).

    Attributes:
        vertices: (n, 3) float64 positions.
        faces: (m, 3) int64 the indexed triangles it was built from.
        vertex, face, next, twin: (H,) int64 per half-edge; H = 3m + boundary half-edges.
        out: (n,) int64 one half-edge leaving each vertex (a boundary one for a boundary
            vertex), −1 for a vertex no face uses.
    """

    vertices: np.ndarray
    faces: np.ndarray
    vertex: np.ndarray
    face: np.ndarray
    next: np.ndarray
    twin: np.ndarray
    out: np.ndarray

    def __init__(self, vertices: ArrayLike, faces: ArrayLike) -> None:
        v, f = _check(vertices, faces)
        m, n = len(f), len(v)
        origin = f.reshape(-1)
        dest = np.roll(f, -1, axis=1).reshape(-1)
        h_inner = 3 * m
        # Undirected edge keys; equal keys are the same edge. Sorting groups them.
        lo, hi = np.minimum(origin, dest), np.maximum(origin, dest)
        key = lo * n + hi
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        starts = np.flatnonzero(np.r_[True, sorted_key[1:] != sorted_key[:-1]])
        counts = np.diff(np.r_[starts, h_inner])
        if np.any(counts > 2):
            g = int(np.flatnonzero(counts > 2)[0])
            hs = order[starts[g] : starts[g] + counts[g]]
            a, b = int(lo[hs[0]]), int(hi[hs[0]])
            raise ValueError(
                f"HalfEdgeMesh: non-manifold edge ({a}, {b}): it has {counts[g]} faces "
                f"({', '.join(str(int(h) // 3) for h in hs)}), a manifold edge one or two"
            )
        twin = np.full(h_inner, -1, dtype=np.int64)
        pair = starts[counts == 2]
        h0, h1 = order[pair], order[pair + 1]
        wrong = origin[h0] == origin[h1]
        if wrong.any():
            h = int(h0[np.flatnonzero(wrong)[0]])
            a, b = int(origin[h]), int(dest[h])
            raise ValueError(
                f"HalfEdgeMesh: edge ({a}, {b}) is run in the same direction by faces "
                f"{h // 3} and {int(h1[np.flatnonzero(wrong)[0]]) // 3} (inconsistent "
                "orientation; rtgp_lab.mesh.consolidate orients the faces)"
            )
        twin[h0], twin[h1] = h1, h0
        # Boundary half-edges: the twin of an inner half-edge a -> b is b -> a, face −1.
        lonely = np.flatnonzero(twin < 0)
        nb = len(lonely)
        b_ids = h_inner + np.arange(nb, dtype=np.int64)
        twin = np.r_[twin, lonely]
        twin[lonely] = b_ids
        b_origin = dest[lonely]
        _one_per_vertex(np.bincount(b_origin, minlength=n), "boundary fans")
        # The boundary half-edge b -> a continues with the boundary half-edge leaving a.
        leaving = np.full(n, -1, dtype=np.int64)
        leaving[b_origin] = b_ids
        b_next = leaving[origin[lonely]]
        k = np.arange(h_inner) % 3
        nxt = np.r_[np.arange(h_inner) - k + (k + 1) % 3, b_next].astype(np.int64)
        vertex = np.r_[origin, b_origin].astype(np.int64)
        face = np.r_[np.repeat(np.arange(m, dtype=np.int64), 3), np.full(nb, -1, np.int64)]
        # One fan per vertex: the rotation h -> twin(prev(h)) cycles through the half-edges
        # leaving a vertex; more than one cycle at a vertex is a non-manifold vertex.
        prev = np.empty_like(nxt)
        prev[nxt] = np.arange(len(nxt))
        rot = twin[prev]
        n_h = len(nxt)
        graph = coo_matrix((np.ones(n_h), (np.arange(n_h), rot)), shape=(n_h, n_h))
        _, cycle = connected_components(graph, directed=True, connection="weak")
        fans = np.zeros(n, dtype=np.int64)
        first = np.unique(cycle, return_index=True)[1]
        np.add.at(fans, vertex[first], 1)
        _one_per_vertex(fans, "separate fans of faces")
        out = np.full(n, -1, dtype=np.int64)
        out[vertex[::-1]] = np.arange(n_h)[::-1]  # the first inner half-edge leaving it
        out[b_origin] = b_ids  # a boundary vertex starts from its boundary half-edge
        for name, value in (("vertices", v), ("faces", f), ("vertex", vertex), ("face", face),
                            ("next", nxt), ("twin", twin), ("out", out)):  # fmt: skip
            object.__setattr__(self, name, value)

    # --- counts and topology -------------------------------------------------------------

    @property
    def n_vertices(self) -> int:
        """Vertices some face uses."""
        return int(np.count_nonzero(self.out >= 0))

    @property
    def n_edges(self) -> int:
        """Undirected edges: inner half-edges pair up, boundary ones stand alone."""
        n_inner = 3 * len(self.faces)
        return (n_inner + (len(self.next) - n_inner)) // 2

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def euler_characteristic(self) -> int:
        """χ = V − E + F."""
        return self.n_vertices - self.n_edges + self.n_faces

    def boundary_loops(self) -> list[np.ndarray]:
        """Every hole as its vertices in order (following ``next`` of boundary half-edges)."""
        first_b = 3 * len(self.faces)
        seen = np.zeros(len(self.next) - first_b, dtype=bool)
        loops = []
        for start in range(first_b, len(self.next)):
            if seen[start - first_b]:
                continue
            loop = []
            h = start
            while not seen[h - first_b]:
                seen[h - first_b] = True
                loop.append(int(self.vertex[h]))
                h = int(self.next[h])
            loops.append(np.array(loop, dtype=np.int64))
        return loops

    def n_components(self) -> int:
        """Connected pieces of the surface (faces joined by shared edges)."""
        m = len(self.faces)
        if m == 0:
            return 0
        inner = np.flatnonzero(self.face[self.twin[: 3 * m]] >= 0)
        a, b = inner // 3, self.twin[inner] // 3
        graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(m, m))
        return int(connected_components(graph, directed=False)[0])

    def genus(self) -> int:
        """g = (2c − b − χ) / 2 for c components and b boundary loops."""
        twice = 2 * self.n_components() - len(self.boundary_loops()) - self.euler_characteristic()
        return twice // 2

    # --- walks ---------------------------------------------------------------------------

    def face_loop(self, f: int) -> list[int]:
        """The vertices of face f by following ``next`` from its first half-edge."""
        h0 = 3 * int(f)
        loop, h = [], h0
        while True:
            loop.append(int(self.vertex[h]))
            h = int(self.next[h])
            if h == h0:
                return loop

    def one_ring(self, v: int) -> list[int]:
        """The neighbours of v in counter-clockwise order, by h -> twin(prev(h)) from
        ``out[v]``; a boundary vertex starts one step past its boundary half-edge and ends
        on it, so its fan is walked from one rim neighbour to the other."""
        start = int(self.out[v])
        if start < 0:
            return []
        if self.face[start] < 0:
            start = int(self.twin[self._prev(start)])
        ring, h = [], start
        while True:
            ring.append(int(self.vertex[self.next[h]]))
            h = int(self.twin[self._prev(h)])
            if h == start:
                return ring

    def _prev(self, h: int) -> int:
        g = h
        while int(self.next[g]) != h:
            g = int(self.next[g])
        return g

    def to_indexed(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, faces) read back from the half-edges: faces[f] = vertex of 3f, 3f+1,
        3f+2 following ``next``."""
        m = len(self.faces)
        h0 = np.arange(m, dtype=np.int64) * 3
        h1 = self.next[h0]
        h2 = self.next[h1]
        return self.vertices.copy(), np.stack([self.vertex[h0], self.vertex[h1],
                                               self.vertex[h2]], axis=1)  # fmt: skip
