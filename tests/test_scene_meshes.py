"""Mesh data: area-weighted vertex normals, primitives with outward counter-clockwise faces,
and mesh files (OBJ, PLY, STL, GLB) read through trimesh."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import assume, example, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from rtgp_lab.scene import meshes
from rtgp_lab.scene.meshes import MeshFileError, load_mesh_file, vertex_normals


def face_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """(m, 3) unnormalized (b - a) x (c - a): points out of a counter-clockwise front face."""
    a, b, c = (positions[indices[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def brute_force_sums(positions: np.ndarray, indices: np.ndarray) -> tuple[np.ndarray, ...]:
    """The oracle, a plain loop: per vertex Σ (b - a) × (c - a) and Σ |(b - a) × (c - a)|."""
    sums, sizes = np.zeros((len(positions), 3)), np.zeros(len(positions))
    for tri in indices:
        a, b, c = positions[tri]
        for v in tri:
            sums[v] += np.cross(b - a, c - a)
            sizes[v] += math.hypot(*np.cross(b - a, c - a))
    return sums, sizes


TINY = 2.14263881e-195  # a mesh this small underflows the unscaled cross products to zero


# Coordinates within ±100 (a lesson-sized mesh; tiny values down to subnormals included).
# Normals do not change when a mesh is scaled, so the oracle sums on p scaled by a power of
# two (exact) to max|p| ~ 1, where cross products neither overflow nor underflow. Vertices
# whose faces nearly cancel (|Σ| < 1e-6 Σ|·|, e.g. a face and its reverse) have a normal
# that is pure round-off, so they are assumed away; elsewhere the two agree to ~1e-12.
@given(
    hnp.arrays(np.float64, (6, 3), elements=st.floats(-100, 100)),
    hnp.arrays(np.int64, st.tuples(st.integers(0, 8), st.just(3)), elements=st.integers(0, 5)),
)
@example(p=np.array([[0, TINY, TINY], [TINY, 0, TINY]] + [[TINY] * 3] * 4), f=np.array([[2, 0, 1]]))
@example(
    p=np.array([[6.76200677e-302, 0, 0], [0, 1, 0]] + [[0.0] * 3] * 4), f=np.array([[0, 1, 2]])
)
def test_vertex_normals_equal_the_brute_force_sum(p: np.ndarray, f: np.ndarray) -> None:
    """n_v = normalize(Σ_faces∋v (b - a) × (c - a)), zero where that sum is zero."""
    biggest = np.abs(p).max()
    scaled = np.ldexp(p, -np.frexp(biggest)[1]) if biggest > 0 else p
    sums, sizes = brute_force_sums(scaled, f)
    length = np.array([math.hypot(*v) for v in sums])  # hypot: no underflow in the squares
    assume(np.all((length == 0) | (length > 1e-6 * sizes)))
    expected = np.zeros_like(sums)
    expected[length > 0] = sums[length > 0] / length[length > 0, None]
    got = vertex_normals(p, f)
    np.testing.assert_allclose(got, expected, atol=1e-9)
    norms = np.linalg.norm(got, axis=1)
    assert np.all((np.abs(norms - 1) < 1e-12) | (norms == 0))


def test_vertex_normals_weigh_by_area() -> None:
    """A vertex shared by a +z face of area 2 and a +y face of area 1/2 leans 4:1 to +z."""
    p = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, -1], [1, 0, 0]], dtype=float)
    f = np.array([[0, 1, 2], [0, 4, 3]])  # the second: (4-0) x (3-0) = (1,0,0) x (0,0,-1)
    n = vertex_normals(p, f)
    np.testing.assert_allclose(n[0], np.array([0, 1, 4]) / np.sqrt(17))
    np.testing.assert_allclose(n[1], [0, 0, 1])
    np.testing.assert_allclose(n[3], [0, 1, 0])


def test_vertex_normals_zero_area_and_unused_vertices_are_zero_without_warnings() -> None:
    p = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [5, 5, 5]], dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        n = vertex_normals(p, np.array([[0, 1, 2], [0, 0, 0]]))
    np.testing.assert_array_equal(n, np.zeros((4, 3)))


@pytest.mark.parametrize("magnitude", [1e-300, 1e-160, 1.0, 1e160, 1e300])
def test_vertex_normals_at_huge_and_tiny_scales(magnitude: float) -> None:
    """Scaling a mesh by any factor leaves its normals unchanged (no overflow, no underflow)."""
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 1]], dtype=float)
    n = vertex_normals(p * magnitude, np.array([[0, 1, 2]]))
    np.testing.assert_allclose(n, np.tile([0, -1, 1] / np.sqrt(2), (3, 1)), atol=1e-15)


def assert_closed_and_outward(data: meshes.MeshData) -> None:
    """Every face's counter-clockwise normal points away from the centre (convex solids)."""
    centroids = data.positions[data.indices].mean(axis=1)
    dots = np.einsum("ij,ij->i", face_normals(data.positions, data.indices), centroids)
    assert np.all(dots > 0)


@pytest.mark.parametrize("subdivisions", [0, 1, 3])
def test_icosphere(subdivisions: int) -> None:
    data = meshes.icosphere(subdivisions, radius=2.5)
    assert data.indices.shape == (20 * 4**subdivisions, 3)
    np.testing.assert_allclose(np.linalg.norm(data.positions, axis=1), 2.5)
    assert data.normals is not None
    np.testing.assert_allclose(data.normals, data.positions / 2.5, atol=1e-15)
    assert_closed_and_outward(data)


def test_cube_faces_are_flat_outward_with_uvs() -> None:
    data = meshes.cube(2.0)
    assert data.positions.shape == (24, 3) and data.indices.shape == (12, 3)
    np.testing.assert_array_equal(np.abs(data.positions), np.ones((24, 3)))
    assert_closed_and_outward(data)
    assert data.normals is not None and data.uvs is not None
    fn = face_normals(data.positions, data.indices)
    for k in range(3):  # each corner's normal is its face's normal (|fn| = 2 · area = 4)
        np.testing.assert_allclose(data.normals[data.indices[:, k]], fn / 4.0)
    assert data.uvs.min() == 0.0 and data.uvs.max() == 1.0


def test_plane_faces_up_with_grid_uvs() -> None:
    data = meshes.plane(size=(4.0, 2.0), segments=(3, 2))
    assert data.positions.shape == (12, 3) and data.indices.shape == (12, 3)
    fn = face_normals(data.positions, data.indices)
    assert np.all(fn[:, 1] > 0) and np.all(fn[:, [0, 2]] == 0)
    np.testing.assert_allclose(fn[:, 1].sum() / 2, 8.0)  # total area 4 x 2
    assert data.uvs is not None
    np.testing.assert_allclose(data.uvs[:, 0], data.positions[:, 0] / 4.0 + 0.5)
    np.testing.assert_allclose(data.uvs[:, 1], 0.5 - data.positions[:, 2] / 2.0)


def test_cylinder_stands_along_y() -> None:
    data = meshes.cylinder(radius=0.5, height=3.0, sections=12)
    np.testing.assert_allclose(data.positions[:, 1].min(), -1.5)
    np.testing.assert_allclose(data.positions[:, 1].max(), 1.5)
    np.testing.assert_allclose(np.hypot(data.positions[:, 0], data.positions[:, 2]).max(), 0.5)
    assert_closed_and_outward(data)
    assert data.normals is not None and data.normals.shape == data.positions.shape


# ---------------------------------------------------------------------------------------
# Files


def coloured_quad() -> trimesh.Trimesh:
    return trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5]],
        faces=[[0, 1, 2], [0, 2, 3]],
        vertex_colors=[[255, 0, 0, 255], [0, 255, 0, 128], [0, 0, 255, 255], [255, 255, 0, 0]],
        process=False,
    )


@pytest.mark.parametrize("ext", ["obj", "ply", "glb"])
def test_files_keep_vertices_faces_and_colours(tmp_path: Path, ext: str) -> None:
    mesh = coloured_quad()
    path = tmp_path / f"quad.{ext}"
    mesh.export(path)
    data = load_mesh_file(path)
    np.testing.assert_allclose(data.positions, mesh.vertices, atol=1e-6)  # GLB is float32
    np.testing.assert_array_equal(data.indices, mesh.faces)
    assert data.indices.dtype == np.int64 and data.positions.dtype == np.float64
    assert data.colors is not None
    expected = mesh.visual.vertex_colors / 255.0
    if ext == "obj":  # OBJ vertex colours carry no alpha
        expected[:, 3] = 1.0
    np.testing.assert_allclose(data.colors, expected)


def test_stl_is_a_triangle_soup(tmp_path: Path) -> None:
    box = trimesh.creation.box()
    box.export(tmp_path / "box.stl")
    data = load_mesh_file(tmp_path / "box.stl")
    assert data.colors is None and data.uvs is None
    np.testing.assert_allclose(data.positions[data.indices], box.triangles, atol=1e-6)


def test_obj_normals_and_uvs_are_the_files(tmp_path: Path) -> None:
    """Loaded normals are the file's (here deliberately not the geometric ones)."""
    path = tmp_path / "quad.obj"
    path.write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
        "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
        "vn 1 0 0\nvn 1 0 0\nvn 1 0 0\nvn 1 0 0\n"
        "f 1/1/1 2/2/2 3/3/3\nf 2/2/2 4/4/4 3/3/3\n",
        encoding="utf-8",
    )
    data = load_mesh_file(path)
    np.testing.assert_array_equal(data.indices, [[0, 1, 2], [1, 3, 2]])
    np.testing.assert_array_equal(data.normals, np.tile([1.0, 0, 0], (4, 1)))
    np.testing.assert_array_equal(data.uvs, [[0, 0], [1, 0], [0, 1], [1, 1]])


def test_normals_are_none_when_the_file_has_none(tmp_path: Path) -> None:
    (tmp_path / "t.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", encoding="utf-8")
    assert load_mesh_file(tmp_path / "t.obj").normals is None


def test_a_scene_file_is_concatenated_with_its_transforms(tmp_path: Path) -> None:
    """Parts are moved by their scene-graph transform; a mirror keeps faces outward."""
    scene = trimesh.Scene()
    scene.add_geometry(
        trimesh.creation.box(),
        node_name="a",
        transform=trimesh.transformations.translation_matrix([5, 0, 0]),
    )
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    mirror[1, 3] = -4.0
    scene.add_geometry(trimesh.creation.icosphere(1), node_name="b", transform=mirror)
    scene.export(tmp_path / "two.glb")
    data = load_mesh_file(tmp_path / "two.glb")
    assert len(data.positions) == 8 + 42 and len(data.indices) == 12 + 80
    box_part = data.positions[:8]
    np.testing.assert_allclose(box_part.mean(axis=0), [5, 0, 0], atol=1e-6)
    sphere = meshes.MeshData(
        data.positions[8:] - [0, -4, 0], data.indices[12:] - 8, None, None, None
    )
    assert_closed_and_outward(sphere)


def test_mesh_file_errors(tmp_path: Path) -> None:
    with pytest.raises(MeshFileError, match="no such file"):
        load_mesh_file(tmp_path / "missing.obj")
    (tmp_path / "bad.ply").write_text("garbage", encoding="utf-8")
    with pytest.raises(MeshFileError, match="trimesh cannot read"):
        load_mesh_file(tmp_path / "bad.ply")
    (tmp_path / "x.unknownformat").write_text("garbage", encoding="utf-8")
    with pytest.raises(MeshFileError, match="trimesh cannot read"):
        load_mesh_file(tmp_path / "x.unknownformat")
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\n", encoding="utf-8")
    with pytest.raises(MeshFileError, match="holds no triangles"):
        load_mesh_file(tmp_path / "points.obj")
