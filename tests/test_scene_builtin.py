"""Built-in scenes load and have the properties their documentation promises."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rtgp_lab.scene
from rtgp_lab.geometry.camera import viewport
from rtgp_lab.scene import Mesh, Scene, SceneError, builtin_names, builtin_scene

WIDTH, HEIGHT = 640, 480


def view_positions(scene: Scene, mesh: Mesh) -> np.ndarray:
    """(n, 4) view-space positions of a mesh's vertices."""
    p = mesh.positions
    if p.shape[1] == 3:
        p = np.column_stack([p, np.ones(len(p))])
    return p @ (scene.camera.view_from_world @ mesh.world_from_model).T


def window_triangles(scene: Scene, mesh: Mesh) -> np.ndarray:
    """(m, 3, 3) window coordinates (y up) of a mesh's triangles, all vertices in front."""
    clip = view_positions(scene, mesh) @ scene.camera.clip_from_view.T
    assert np.all(clip[:, 3] > 0)
    ndc = clip / clip[:, 3:]
    window = ndc @ viewport(0, 0, WIDTH, HEIGHT).T
    return window[mesh.indices][:, :, :3]


def signed_areas(tris: np.ndarray) -> np.ndarray:
    """Twice the signed area in window space: > 0 counter-clockwise (front facing)."""
    e1, e2 = tris[:, 1, :2] - tris[:, 0, :2], tris[:, 2, :2] - tris[:, 0, :2]
    return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]


def inside(tri: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Which (k, 2) points are strictly inside a counter-clockwise (3, 2+) triangle."""
    result = np.ones(len(points), dtype=bool)
    for i in range(3):
        a, b = tri[i, :2], tri[(i + 1) % 3, :2]
        result &= (b[0] - a[0]) * (points[:, 1] - a[1]) - (b[1] - a[1]) * (points[:, 0] - a[0]) > 0
    return result


def overlap(tri_a: np.ndarray, tri_b: np.ndarray) -> bool:
    """The two triangles cover some pixel centre in common."""
    xs, ys = np.meshgrid(np.arange(WIDTH) + 0.5, np.arange(HEIGHT) + 0.5)
    centres = np.column_stack([xs.ravel(), ys.ravel()])
    return bool(np.any(inside(tri_a, centres) & inside(tri_b, centres)))


def near_far(scene: Scene) -> tuple[float, float]:
    """near and far of a perspective clip_from_view (the notes' matrix)."""
    m = scene.camera.clip_from_view
    return m[2, 3] / (m[2, 2] - 1.0), m[2, 3] / (m[2, 2] + 1.0)


def test_names() -> None:
    names = builtin_names()
    assert names == sorted(names)
    assert {"default", "triangles", "icosphere", "layers", "near_plane"} <= set(names)
    assert {"textured", "textured_levels", "small_triangles"} <= set(names)
    with pytest.raises(SceneError) as caught:
        builtin_scene("nope")
    assert all(name in caught.value.expected for name in names)


def test_catalog_lists_the_scenes_builtin_builds() -> None:
    """scene.catalog names the code-built scenes without building them: the same ones."""
    from rtgp_lab.scene import builtin
    from rtgp_lab.scene.catalog import CODE_SCENES

    assert sorted(builtin._BUILDERS) == sorted(CODE_SCENES)
    assert not set(CODE_SCENES) & {"default", "triangles"}  # those are the TOML files


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_loads_as_a_scene(name: str) -> None:
    scene = builtin_scene(name)
    assert isinstance(scene, Scene) and scene.name == name
    for mesh in scene.meshes:
        assert mesh.indices.dtype == np.int64 and mesh.positions.dtype == np.float64
        assert mesh.indices.min() >= 0 and mesh.indices.max() < len(mesh.positions)


def test_toml_builtins_are_package_files() -> None:
    """default and triangles ship as scene/builtin/*.toml (package data)."""
    folder = Path(rtgp_lab.scene.__file__).parent / "builtin"
    assert {"default.toml", "triangles.toml"} <= {p.name for p in folder.glob("*.toml")}


def test_default_camera_state_and_light() -> None:
    """640x480 (aspect 4/3), fovy 60°, near 0.5, far 50, back-face culling, dark grey."""
    scene = builtin_scene("default")
    m = scene.camera.clip_from_view
    assert m[1, 1] == pytest.approx(1.0 / math.tan(math.radians(30.0)))
    assert m[1, 1] / m[0, 0] == pytest.approx(4.0 / 3.0)
    assert near_far(scene) == pytest.approx((0.5, 50.0))
    assert scene.state.cull == "back"
    r, g, b, a = scene.state.clear_color
    assert a == 1.0 and r == g == b and 0.0 < r < 0.5
    assert [light.kind for light in scene.lights] == ["directional"]


def test_default_has_a_lit_mesh_with_normals() -> None:
    scene = builtin_scene("default")
    lit = [m for m in scene.meshes if m.material.shading == "blinn_phong"]
    assert lit and all(m.normals is not None and len(m.indices) > 100 for m in lit)


def test_default_has_a_triangle_crossing_the_near_plane() -> None:
    """Some triangle has a vertex behind the near plane (z_view > -near) and one before it."""
    scene = builtin_scene("default")
    near, _ = near_far(scene)
    crossing = []
    for mesh in scene.meshes:
        z = view_positions(scene, mesh)[:, 2][mesh.indices]
        if np.any((z > -near).any(axis=1) & (z < -near).any(axis=1)):
            crossing.append(mesh.name)
    assert crossing == ["floor"]


def test_default_has_a_clockwise_triangle_and_front_facing_flat_triangles() -> None:
    """The one-triangle meshes in front of the camera: one clockwise, the others CCW."""
    scene = builtin_scene("default")
    near, _ = near_far(scene)
    singles = {}
    for mesh in scene.meshes:
        if len(mesh.indices) == 1 and np.all(view_positions(scene, mesh)[:, 2] < -near):
            singles[mesh.name] = signed_areas(window_triangles(scene, mesh))[0]
    clockwise = [name for name, area in singles.items() if area < 0]
    assert clockwise == ["backface"]
    assert len(singles) >= 3


def test_default_has_two_overlapping_triangles_at_different_depths_near_drawn_first() -> None:
    scene = builtin_scene("default")
    by_name = {m.name: m for m in scene.meshes}
    near_tri = window_triangles(scene, by_name["near_red"])[0]
    far_tri = window_triangles(scene, by_name["far_green"])[0]
    assert overlap(near_tri, far_tri)
    assert near_tri[:, 2].max() < far_tri[:, 2].min()  # window depth: near_red is nearer
    names = [m.name for m in scene.meshes]
    assert names.index("near_red") < names.index("far_green")


def test_triangles_scene() -> None:
    """Two overlapping vertex-coloured triangles, unlit, no lights, identity camera."""
    scene = builtin_scene("triangles")
    assert scene.lights == () and len(scene.meshes) == 2
    np.testing.assert_array_equal(scene.camera.view_from_world, np.eye(4))
    np.testing.assert_array_equal(scene.camera.clip_from_view, np.eye(4))
    first, second = scene.meshes
    for mesh in scene.meshes:
        assert mesh.material.shading == "unlit" and mesh.colors is not None
        assert len(np.unique(mesh.colors, axis=0)) == 3  # a different colour per vertex
    a, b = window_triangles(scene, first)[0], window_triangles(scene, second)[0]
    assert overlap(a, b)
    assert a[:, 2].max() < b[:, 2].min()  # the first drawn is the nearer


def test_icosphere_benchmark() -> None:
    scene = builtin_scene("icosphere")
    (mesh,) = scene.meshes
    assert len(mesh.indices) == 81920 and mesh.normals is not None
    assert scene.lights and mesh.material.shading == "blinn_phong"
    assert np.all(signed_areas(window_triangles(scene, mesh)) != 0)


def test_layers_benchmark() -> None:
    """20 full-screen quads, back to front, alpha-blended."""
    scene = builtin_scene("layers")
    assert len(scene.meshes) == 20 and scene.state.blend == "alpha"
    depths = []
    for mesh in scene.meshes:
        tris = window_triangles(scene, mesh)
        assert np.all(signed_areas(tris) > 0)
        assert tris[:, :, 0].min() == 0 and tris[:, :, 0].max() == WIDTH
        assert tris[:, :, 1].min() == 0 and tris[:, :, 1].max() == HEIGHT
        assert signed_areas(tris).sum() / 2 == WIDTH * HEIGHT
        assert mesh.colors is not None and np.all(mesh.colors[:, 3] < 1)
        depths.append(tris[0, 0, 2])
    assert np.all(np.diff(depths) < 0)  # each layer nearer than the one before


def test_near_plane_benchmark() -> None:
    """About 10k triangles; some straddle the near plane, some lie behind the eye."""
    scene = builtin_scene("near_plane")
    (mesh,) = scene.meshes
    assert 9000 <= len(mesh.indices) <= 11000
    near, _ = near_far(scene)
    z = view_positions(scene, mesh)[:, 2][mesh.indices]
    straddling = (z > -near).any(axis=1) & (z < -near).any(axis=1)
    assert straddling.sum() > 100
    assert np.any((z > 0).all(axis=1)) and np.any((z < -near).all(axis=1))


def test_small_triangles_benchmark() -> None:
    """About a million unlit vertex-coloured triangles of 1 to 8 pixels at 640x480, depth
    test on, tiling the viewport once per grid; the grids cross one another in depth."""
    scene = builtin_scene("small_triangles")
    assert scene.state.depth_test == "less" and scene.state.depth_write
    assert 950_000 <= sum(len(m.indices) for m in scene.meshes) <= 1_050_000
    lowest, highest = [], []
    for mesh in scene.meshes:
        assert mesh.material.shading == "unlit" and mesh.colors is not None
        assert len(np.unique(mesh.colors.round(6), axis=0)) > 1000  # a colour per vertex
        tris = window_triangles(scene, mesh)
        area = signed_areas(tris) / 2
        assert area.min() >= 1.0 and area.max() <= 8.0 + 1e-9
        assert area.sum() == pytest.approx(WIDTH * HEIGHT)
        z = tris[:, :, 2]
        assert z.min() > 0.0 and z.max() < 1.0  # inside the depth range: nothing clipped
        lowest.append(z.min())
        highest.append(z.max())
    # Every grid reaches both in front of and behind some other grid.
    assert all(lo < max(highest[:k] + highest[k + 1 :]) for k, lo in enumerate(lowest))
    assert all(hi > min(lowest[:k] + lowest[k + 1 :]) for k, hi in enumerate(highest))
    # Deterministic: built the same twice.
    again = builtin_scene("small_triangles")
    for a, b in zip(scene.meshes, again.meshes, strict=True):
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.colors, b.colors)


@pytest.mark.parametrize("name", ["textured", "textured_levels"])
def test_textured_scenes(name: str) -> None:
    """16 unlit textured triangles, back faces culled: a floor split into a trilinear half
    and a half without mipmaps (textured) or with 8x anisotropy and tinted levels, and a
    crate with a 16x16 tile."""
    from rtgp_lab.texture.patterns import LEVEL_RGB

    scene = builtin_scene(name)
    assert sum(len(m.indices) for m in scene.meshes) == 16 and scene.state.cull == "back"
    left, right, _ = scene.meshes
    for mesh in scene.meshes:
        assert mesh.material.shading == "unlit" and mesh.uvs is not None
        assert mesh.material.texture is not None
    lt, rt, ct = (m.material.texture for m in scene.meshes)
    assert lt is not None and rt is not None and ct is not None
    assert lt.sampler.min_filter == rt.sampler.min_filter == "linear_mipmap_linear" or (
        name == "textured" and rt.sampler.min_filter == "linear"
    )
    assert lt.texture.width == 64 and lt.texture.n_levels == 7
    assert ct.texture.width == 16 and ct.sampler.wrap_s == "clamp_to_edge"
    # The halves meet at x = 0; the floor runs far beyond the horizon's resolution.
    assert left.positions[:, 0].max() == right.positions[:, 0].min() == 0.0
    assert left.positions[:, 2].min() <= -300
    if name == "textured_levels":
        assert rt.sampler.max_anisotropy == 8.0
        for k, level in enumerate(lt.texture.levels):
            mean = level[..., :3].reshape(-1, 3).mean(axis=0)
            distance = np.abs(LEVEL_RGB[:7].astype(float) - mean).sum(axis=1)
            assert int(np.argmin(distance)) == k  # each level reads as its own colour
    else:
        assert rt.sampler.max_anisotropy == 1.0
