"""Catmull-Clark subdivision (rtgp_lab.mesh.subdivide) against closed forms: the bicubic
B-spline's knot insertion on a regular grid, hand-derived points and limit points of a cube
and a tetrahedron, the rim's cubic B-spline rules; χ kept under hypothesis. (No installed
library implements Catmull-Clark: vtk and trimesh have Loop, butterfly and midpoint only.)"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from rtgp_lab.mesh import HalfEdgeMesh
from rtgp_lab.mesh.shapes import torus_slab
from rtgp_lab.mesh.subdivide import catmull_clark, catmull_clark_limit

# The cube [-1, 1]^3, quads counter-clockwise seen from outside.
_CUBE_V = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
_CUBE_F = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4],
                    [1, 5, 7, 3]])  # fmt: skip


def _grid(rows: int, cols: int, periodic: bool) -> np.ndarray:
    """Quads of a rows x cols grid of vertices i * cols + j (wrapped round both ways when
    periodic: a torus of valence-4 vertices only)."""
    ri, rj = (rows, cols) if periodic else (rows - 1, cols - 1)
    i, j = (x.reshape(-1) for x in np.meshgrid(np.arange(ri), np.arange(rj), indexing="ij"))
    i1, j1 = (i + 1) % rows, (j + 1) % cols
    return np.c_[i * cols + j, i1 * cols + j, i1 * cols + j1, i * cols + j1]


def _triangulated(faces: np.ndarray) -> np.ndarray:
    return np.r_[faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]]


def test_regular_grid_is_bicubic_bspline_refinement() -> None:
    """On a periodic 5x6 grid of random control points every new point is the uniform
    bicubic B-spline's refinement, the tensor product of the curve masks (1, 6, 1) / 8 at
    old points and (1, 1) / 2 between them, computed here by rolling the grid."""
    rows, cols = 5, 6
    p = np.random.default_rng(3).normal(size=(rows, cols, 3))
    step = catmull_clark(p.reshape(-1, 3), _grid(rows, cols, periodic=True))[0]

    def even(g: np.ndarray, axis: int) -> np.ndarray:
        return (np.roll(g, 1, axis) + 6.0 * g + np.roll(g, -1, axis)) / 8.0

    def odd(g: np.ndarray, axis: int) -> np.ndarray:
        return (g + np.roll(g, -1, axis)) / 2.0

    fine = np.concatenate([even(even(p, 0), 1), odd(odd(p, 0), 1), odd(even(p, 0), 1),
                           even(odd(p, 0), 1)]).reshape(-1, 3)  # fmt: skip
    assert len(step.vertices) == 4 * rows * cols == len(fine)
    d, which = cKDTree(fine).query(step.vertices)
    assert d.max() < 1e-12 and len(set(which.tolist())) == len(fine)
    # The old vertices come first, in order: vertex (i, j) moved by the (1, 6, 1) mask.
    assert np.allclose(step.vertices[: rows * cols], even(even(p, 0), 1).reshape(-1, 3))
    assert np.all(step.valence == 4) and not step.rim.any()


def test_cube_points_and_limits() -> None:
    """The cube [-1, 1]^3: one level moves a corner (valence 3) to 5/9 of itself (Q = c/3,
    R = 2c/3); the limit mask gives 1/2 of the corner at every level, so the steps and the
    mask agree, and the corner converges to it (the error shrinks 6x a level); a face
    centre's limit is 68/81 of the way out ((16 + 4·4·3/4 + 4·5/9) / 36)."""
    steps = catmull_clark(_CUBE_V, _CUBE_F, 4)
    corner, centre = 7, 8  # vertex (1, 1, 1); the first face point, face 0 (x = -1)
    assert np.allclose(steps[0].vertices[corner], 5 / 9)
    assert np.allclose(steps[0].vertices[centre], [-1, 0, 0])
    assert np.allclose(catmull_clark_limit(_CUBE_V, _CUBE_F)[corner], 0.5)
    errors = []
    for s in steps:
        limit = catmull_clark_limit(s.vertices, s.faces)
        assert np.allclose(limit[corner], 0.5, atol=1e-12)
        assert np.allclose(limit[centre], [-68 / 81, 0, 0], atol=1e-12)
        errors.append(float(np.abs(s.vertices[corner] - 0.5).max()))
    assert np.allclose(np.array(errors[:-1]) / np.array(errors[1:]), 6.0, rtol=1e-9)
    assert [len(s.faces) for s in steps] == [24, 96, 384, 1536]
    assert np.all(steps[0].valence[:8] == 3)


def test_triangles_as_the_scheme_defines() -> None:
    """A regular tetrahedron centred at the origin: each triangle becomes three quads; a
    corner moves to 7/27 of itself (Q = v/9, R = v/3, valence 3); the face points are the
    triangles' centroids; the mesh is all quads with χ = 2 from then on."""
    tv = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    tf = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    steps = catmull_clark(tv, tf, 2)
    assert np.allclose(steps[0].vertices[:4], 7 / 27 * tv)
    assert np.allclose(steps[0].vertices[4:8], tv[tf].mean(axis=1))
    assert [s.faces.shape for s in steps] == [(12, 4), (48, 4)]
    for s in steps:
        h = HalfEdgeMesh(s.vertices, _triangulated(s.faces))
        assert h.euler_characteristic() == 2 and h.boundary_loops() == []


def test_boundary_rules() -> None:
    """An open flat 4x4 quad grid: everything stays in its plane; the rim is the cubic
    B-spline of the rim, so a corner moves by the closed form 3/4 c + 1/8 (r0 + r1), rim
    edge points are midpoints, and a rim vertex's new position ignores the inside."""
    xs = np.linspace(0.0, 3.0, 4)
    v = np.array([[x, y, 0.0] for x in xs for y in xs])
    v[5, 2] = v[6, 2] = 1.0  # lift two inner vertices: the rim must not notice
    step = catmull_clark(v, _grid(4, 4, periodic=False))[0]
    assert step.rim.sum() == 12 and int(np.sum(step.edges[:, 3] < 0)) == 12
    assert np.allclose(step.vertices[0], 0.75 * v[0] + 0.125 * (v[1] + v[4]))
    assert np.allclose(step.vertices[1], 0.75 * v[1] + 0.125 * (v[0] + v[2]))
    rim = np.flatnonzero(step.rim)
    assert np.all(step.vertices[rim, 2] == 0)
    boundary = step.edges[:, 3] < 0
    e0 = 16 + 9
    a, b = step.edges[boundary, 0], step.edges[boundary, 1]
    assert np.allclose(step.vertices[e0 + np.flatnonzero(boundary)], 0.5 * (v[a] + v[b]))
    (loop,) = HalfEdgeMesh(step.vertices, _triangulated(step.faces)).boundary_loops()
    assert len(loop) == 24


def _merge_pairs(faces: np.ndarray, picks: list[int]) -> list[list[int]]:
    """Merge triangles with the neighbour across their first edge into quads (a mixed
    polygon mesh; each triangle merged once at most)."""
    across = {(int(f[i]), int(f[(i + 1) % 3])): k for k, f in enumerate(faces) for i in range(3)}
    merged: dict[int, list[int]] = {}
    used: set[int] = set()
    for pick in picks:
        k = pick % len(faces)
        a, b, c = (int(x) for x in faces[k])
        g = across[(b, a)]
        if k in used or g in used:
            continue
        d = next(int(x) for x in faces[g] if x not in (a, b))
        merged[k] = [a, d, b, c]
        used |= {k, g}
    return [merged[k] if k in merged else faces[k].tolist() for k in range(len(faces))
            if k in merged or k not in used]  # fmt: skip


_BASES = {
    "cube": (_CUBE_V, _CUBE_F),
    "quad torus": (np.random.default_rng(1).normal(size=(12, 3)), _grid(3, 4, periodic=True)),
    "icosahedron": (trimesh.creation.icosahedron().vertices, trimesh.creation.icosahedron().faces),
    "two-holed": torus_slab(2),
}


@given(
    base=st.sampled_from(sorted(_BASES)),
    picks=st.lists(st.integers(0, 10_000), max_size=8),
    levels=st.integers(1, 2),
)
def test_keeps_euler_characteristic(base: str, picks: list[int], levels: int) -> None:
    """Random closed polygon meshes (triangle meshes with random neighbour pairs merged into
    quads, quad meshes) keep χ through Catmull-Clark; each level has V + E + F vertices and
    one quad per old corner."""
    v, f = (np.asarray(x) for x in _BASES[base])
    start = HalfEdgeMesh(v, f if f.shape[1] == 3 else _triangulated(f)).euler_characteristic()
    faces: list[list[int]] = _merge_pairs(f, picks) if f.shape[1] == 3 else f.tolist()
    corners = sum(len(p) for p in faces)
    steps = catmull_clark(v, faces, levels)
    first = steps[0]
    assert len(first.faces) == corners
    assert len(first.vertices) == len(v) + len(faces) + len(first.edges)
    h = HalfEdgeMesh(steps[-1].vertices, _triangulated(steps[-1].faces))
    assert h.euler_characteristic() == start and h.boundary_loops() == []


def test_bad_input_is_named() -> None:
    v = np.zeros((6, 3))
    with pytest.raises(ValueError, match=r"non-manifold edge \(0, 1\): it has 3 faces \(0, 1, 2\)"):
        catmull_clark(v, [[0, 1, 2, 3], [1, 0, 4], [0, 1, 5]])
    with pytest.raises(ValueError, match=r"edge \(0, 1\) is run the same way by faces 0 and 1"):
        catmull_clark(v, [[0, 1, 2, 3], [0, 1, 4, 5]])
    with pytest.raises(ValueError, match=r"face 1 \[0, 9, 2\] names a vertex outside 0..5"):
        catmull_clark(v, [[0, 1, 2], [0, 9, 2]])
    with pytest.raises(ValueError, match=r"face 0 must be 3 or more integer indices"):
        catmull_clark(v, [[0, 1]])
    with pytest.raises(ValueError, match=r"face 0 \[0, 1, 1, 2\] repeats a vertex"):
        catmull_clark(v, [[0, 1, 1, 2]])
    with pytest.raises(ValueError, match="non-manifold vertex 0"):
        catmull_clark(np.zeros((5, 3)), [[0, 1, 2], [0, 3, 4]])
    bad = v.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="vertex 2 is not finite"):
        catmull_clark(bad, [[0, 1, 2]])
    with pytest.raises(ValueError, match="levels must be an integer >= 0"):
        catmull_clark(_CUBE_V, _CUBE_F, -1)
    assert catmull_clark(_CUBE_V, _CUBE_F, 0) == []
