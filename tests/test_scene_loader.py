"""The scene description: TOML files and dicts build the same Scene, with the documented
defaults and conveniences (look-at camera, fovy in degrees, T·R·S, primitives, files)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from rtgp_lab.geometry.camera import look_at, orthographic, perspective
from rtgp_lab.geometry.transforms import rotate_axis, scale, translate
from rtgp_lab.scene import Scene, SceneError, load_scene
from rtgp_lab.scene.loader import scene_from_dict

SCENE_TOML = """
name = "demo"

[camera]
eye = [1.0, 2.0, 5.0]
target = [0.0, 0.0, 0.0]
fovy = 45.0
near = 0.25
far = 100.0

[state]
cull = "back"
depth_test = "lequal"
blend = "alpha"
clear_color = [0.1, 0.2, 0.3, 1.0]

[state.stencil]
enabled = true
func = "equal"
ref = 1
depth_pass = "replace"

[[light]]
kind = "point"
position = [0.0, 4.0, 0.0]
intensity = 2.5

[[mesh]]
name = "tri"
positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
colors = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
uvs = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
translate = [1.0, 2.0, 3.0]
rotate = [0.0, 1.0, 0.0, 30.0]
scale = 2.0

[mesh.material]
shading = "lambert"
color = [0.5, 0.5, 0.5]

[[mesh]]
name = "ball"
primitive = "icosphere"
subdivisions = 1
radius = 0.5
"""

SCENE_DICT = {
    "name": "demo",
    "camera": {
        "eye": [1.0, 2.0, 5.0],
        "target": [0.0, 0.0, 0.0],
        "fovy": 45.0,
        "near": 0.25,
        "far": 100.0,
    },
    "state": {
        "cull": "back",
        "depth_test": "lequal",
        "blend": "alpha",
        "clear_color": [0.1, 0.2, 0.3, 1.0],
        "stencil": {"enabled": True, "func": "equal", "ref": 1, "depth_pass": "replace"},
    },
    "light": [{"kind": "point", "position": [0.0, 4.0, 0.0], "intensity": 2.5}],
    "mesh": [
        {
            "name": "tri",
            "positions": [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            "colors": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            "uvs": [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            "translate": [1.0, 2.0, 3.0],
            "rotate": [0.0, 1.0, 0.0, 30.0],
            "scale": 2.0,
            "material": {"shading": "lambert", "color": [0.5, 0.5, 0.5]},
        },
        {"name": "ball", "primitive": "icosphere", "subdivisions": 1, "radius": 0.5},
    ],
}


def assert_same_scene(a: Scene, b: Scene) -> None:
    """Equal scenes: same values everywhere, arrays equal element for element."""
    assert a.name == b.name
    np.testing.assert_array_equal(a.camera.view_from_world, b.camera.view_from_world)
    np.testing.assert_array_equal(a.camera.clip_from_view, b.camera.clip_from_view)
    assert a.lights == b.lights
    assert a.state == b.state
    assert len(a.meshes) == len(b.meshes)
    for ma, mb in zip(a.meshes, b.meshes, strict=True):
        assert ma.name == mb.name
        assert ma.material == mb.material
        for key in ("positions", "indices", "colors", "normals", "uvs", "world_from_model"):
            va, vb = getattr(ma, key), getattr(mb, key)
            assert (va is None) == (vb is None), key
            if va is not None:
                assert va.dtype == vb.dtype and va.shape == vb.shape, key
                np.testing.assert_array_equal(va, vb, err_msg=key)


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_toml_file_and_dict_give_the_same_scene(tmp_path: Path) -> None:
    """load_scene(file) == scene_from_dict(the same structure as a dict)."""
    from_file = load_scene(write(tmp_path, SCENE_TOML))
    from_dict = scene_from_dict(SCENE_DICT)
    assert_same_scene(from_file, from_dict)
    assert load_scene(str(write(tmp_path, SCENE_TOML))).name == "demo"  # a str path works too


def test_documented_values_of_the_demo_scene() -> None:
    """fovy is degrees, aspect defaults to 4/3, T·R·S order, RGB colours get alpha 1."""
    s = scene_from_dict(SCENE_DICT)
    expected_view = look_at([1.0, 2.0, 5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(s.camera.view_from_world, expected_view)
    expected_projection = perspective(math.radians(45.0), 4.0 / 3.0, 0.25, 100.0)
    np.testing.assert_array_equal(s.camera.clip_from_view, expected_projection)
    tri, ball = s.meshes
    trs = translate([1, 2, 3]) @ rotate_axis([0, 1, 0], math.radians(30.0)) @ scale(2.0)
    np.testing.assert_array_equal(tri.world_from_model, trs)
    assert tri.colors is not None and tri.colors.shape == (3, 4)
    np.testing.assert_array_equal(tri.colors[:, 3], 1.0)
    np.testing.assert_array_equal(tri.indices, [[0, 1, 2]])  # default: consecutive triangles
    assert tri.indices.dtype == np.int64
    assert tri.material.shading == "lambert" and tri.material.color == (0.5, 0.5, 0.5, 1.0)
    assert len(ball.indices) == 80 and ball.normals is not None
    assert s.state.stencil.enabled and s.state.stencil.depth_pass == "replace"
    assert s.state.stencil.fail == "keep"  # unspecified stencil fields keep GL's defaults
    assert s.lights[0].kind == "point" and s.lights[0].vector == (0.0, 4.0, 0.0)
    assert s.lights[0].color == (1.0, 1.0, 1.0)


def test_defaults_are_opengls_and_missing_camera_is_identity() -> None:
    """An empty description is a valid empty scene: identity camera, GL state, no draws."""
    s = scene_from_dict({})
    assert s.name == "scene" and s.meshes == () and s.lights == ()
    np.testing.assert_array_equal(s.camera.view_from_world, np.eye(4))
    np.testing.assert_array_equal(s.camera.clip_from_view, np.eye(4))
    assert s.state.cull == "none" and s.state.depth_test == "less" and s.state.depth_write
    assert s.state.blend == "none"
    assert s.state.clear_color == (0.0, 0.0, 0.0, 0.0) and s.state.clear_depth == 1.0
    assert s.state.clear_stencil == 0 and not s.state.stencil.enabled


def test_file_name_is_the_default_scene_name(tmp_path: Path) -> None:
    assert load_scene(write(tmp_path, "", "my_scene.toml")).name == "my_scene"


def test_camera_explicit_matrices_and_ortho() -> None:
    """view/projection are row-major; ortho = [l, r, b, t] with near/far is glOrtho."""
    view = np.arange(16.0).reshape(4, 4)
    proj = np.diag([2.0, 3.0, 4.0, 1.0])
    s = scene_from_dict({"camera": {"view": view.tolist(), "projection": proj.tolist()}})
    np.testing.assert_array_equal(s.camera.view_from_world, view)
    np.testing.assert_array_equal(s.camera.clip_from_view, proj)
    s = scene_from_dict({"camera": {"ortho": [-2, 2, -1.5, 1.5], "near": -1, "far": 10}})
    np.testing.assert_array_equal(s.camera.clip_from_view, orthographic(-2, 2, -1.5, 1.5, -1, 10))
    np.testing.assert_array_equal(s.camera.view_from_world, np.eye(4))
    s = scene_from_dict({"camera": {"fovy": 90, "aspect": 2.0, "near": 1, "far": 3}})
    np.testing.assert_array_equal(s.camera.clip_from_view, perspective(math.pi / 2, 2.0, 1, 3))


def test_homogeneous_positions_keep_four_columns() -> None:
    """n x 4 positions stay (n, 4): with the identity camera they are clip coordinates."""
    clip = [[0.5, 0.5, 0.0, 2.0], [-1.0, 0.0, 0.5, 1.0], [0.0, -1.0, -0.5, 0.5]]
    (mesh,) = scene_from_dict({"mesh": [{"positions": clip}]}).meshes
    assert mesh.positions.shape == (3, 4)
    np.testing.assert_array_equal(mesh.positions, clip)
    assert mesh.name == "mesh0"


def test_valid_edge_cases_zero_area_huge_and_tiny_numbers() -> None:
    """Zero-area triangles, 1e30 and subnormal coordinates and ints are valid numbers."""
    positions = [[0, 0, 0], [1e30, -1e30, 5e-324], [2e30, -2e30, 1e-310]]  # collinear
    (mesh,) = scene_from_dict({"mesh": [{"positions": positions}]}).meshes
    assert mesh.positions.dtype == np.float64
    np.testing.assert_array_equal(mesh.positions, np.array(positions, dtype=np.float64))


def test_explicit_transform_and_numpy_arrays_are_accepted() -> None:
    m = np.eye(4)
    m[0, 3] = 7.0
    d = {
        "mesh": [
            {
                "positions": np.zeros((3, 3), dtype=np.float32),
                "indices": np.array([[0, 1, 2]], dtype=np.int32),
                "transform": m,
            }
        ]
    }
    (mesh,) = scene_from_dict(d).meshes
    np.testing.assert_array_equal(mesh.world_from_model, m)
    assert mesh.positions.dtype == np.float64 and mesh.indices.dtype == np.int64


def test_normals_auto_and_primitives() -> None:
    """normals = "auto" is area-weighted; each primitive builds its documented mesh."""
    d = {
        "mesh": [
            {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": "auto"},
            {"primitive": "cube", "size": 2.0},
            {"primitive": "plane", "size": [4, 2], "segments": [3, 2]},
            {"primitive": "cylinder", "radius": 0.5, "height": 3, "sections": 8},
            {"primitive": "icosphere"},
        ]
    }
    tri, cube, plane, cylinder, sphere = scene_from_dict(d).meshes
    np.testing.assert_array_equal(tri.normals, [[0, 0, 1]] * 3)
    assert len(cube.indices) == 12 and np.abs(cube.positions).max() == 1.0
    assert len(plane.indices) == 2 * 3 * 2
    np.testing.assert_allclose(np.ptp(plane.positions, axis=0), [4, 0, 2])
    np.testing.assert_allclose(np.ptp(cylinder.positions, axis=0)[1], 3.0)
    assert len(sphere.indices) == 20 * 4**3  # default subdivisions 3


def test_depth_test_booleans() -> None:
    """TOML `depth_test = false` disables the test; `true` means GL's default, less."""
    assert scene_from_dict({"state": {"depth_test": False}}).state.depth_test == "false"
    assert scene_from_dict({"state": {"depth_test": True}}).state.depth_test == "less"


def test_mesh_file_relative_to_the_toml_file(tmp_path: Path) -> None:
    """`file` is resolved against the TOML file's folder; the mesh gets its transform."""
    (tmp_path / "models").mkdir()
    box = trimesh.creation.box()
    box.export(tmp_path / "models" / "box.ply")
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    text = '[[mesh]]\nname = "box"\nfile = "../models/box.ply"\ntranslate = [0, 1, 0]\n'
    (mesh,) = load_scene(write(scenes, text)).meshes
    loaded = trimesh.load_mesh(tmp_path / "models" / "box.ply", process=False)
    np.testing.assert_array_equal(mesh.positions, loaded.vertices)
    np.testing.assert_array_equal(mesh.indices, loaded.faces)
    np.testing.assert_array_equal(mesh.world_from_model, translate([0, 1, 0]))


def test_load_scene_names_and_paths(tmp_path: Path) -> None:
    assert load_scene("triangles").name == "triangles"
    with pytest.raises(SceneError, match="built-in scene name"):
        load_scene("no_such_scene")
    with pytest.raises(SceneError, match="no such file"):
        load_scene(tmp_path / "missing.toml")
    with pytest.raises(SceneError, match="a directory"):
        load_scene(tmp_path)


def test_load_scene_takes_a_dict_as_the_loader_does() -> None:
    assert_same_scene(load_scene(SCENE_DICT), scene_from_dict(SCENE_DICT))
