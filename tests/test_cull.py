"""View-frustum culling before the vertex stage (pipeline/cull.py): it never culls a mesh
with a pixel in the frame (each mesh rendered alone is the oracle), the image is the image
without culling bit for bit, hierarchical and flat cull the same meshes as the extent test
of geometry.frustum_aabb, and the counters equal a recount of the pipeline's own work."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.cli import main
from rtgp_lab.geometry.camera import frustum_planes, look_at, perspective
from rtgp_lab.geometry.overlaps import OUTSIDE, frustum_aabb
from rtgp_lab.geometry.transforms import rotate_axis, scale, translate
from rtgp_lab.pipeline.cull import cull_objects
from rtgp_lab.pipeline.frame import RenderError, load_trace, render
from rtgp_lab.scene import meshes
from rtgp_lab.scene.builtin import builtin_scene
from rtgp_lab.scene.model import Camera, Material, Mesh, Scene
from rtgp_lab.spatial.bvh import transform_boxes

W, H = 48, 36


def _hidden_scene(seed: int, count: int = 10) -> Scene:
    """A random camera and ``count`` random cubes and spheres around it, some behind it,
    some across the near plane, some beyond the far one, some just off the sides."""
    rng = np.random.default_rng(seed)
    eye = rng.uniform(-3, 3, 3)
    target = eye + rng.normal(size=3) * 5
    near = rng.uniform(0.1, 1.0)
    far = rng.uniform(8.0, 30.0)
    camera = Camera(look_at(eye, target, [0.0, 1.0, 0.0]),
                    perspective(math.radians(rng.uniform(30, 90)), W / H, near, far))  # fmt: skip
    shapes = [meshes.cube(1.0), meshes.icosphere(1)]
    out = []
    for k in range(count):
        shape = shapes[k % 2]
        at = eye + rng.uniform(-1, 1, 3) * rng.uniform(0.5, 1.2) * far
        world = (
            translate(at)
            @ rotate_axis(rng.normal(size=3), rng.uniform(0, 6))
            @ scale(rng.uniform(0.3, 3.0, 3))
        )
        colors = np.tile(rng.uniform(0.2, 1.0, 4), (len(shape.positions), 1))
        colors[:, 3] = 1.0
        out.append(Mesh(f"m{k}", shape.positions, shape.indices, colors=colors,
                        world_from_model=world, material=Material(shading="unlit")))  # fmt: skip
    return Scene(f"hidden {seed}", camera, tuple(out))


@pytest.mark.parametrize("seed", range(8))
def test_never_culls_a_visible_mesh_and_keeps_the_image(seed: int) -> None:
    """Each mesh rendered alone: one that puts a fragment in the frame is never culled;
    the frame with culling (flat or hierarchical) equals the frame without, bit for bit."""
    scene = _hidden_scene(seed)
    plain = render(scene, W, H)
    for mode in ("flat", "hierarchical"):
        culled = render(scene, W, H, cull=mode)
        assert np.array_equal(culled.color, plain.color)
        assert np.array_equal(culled.depth, plain.depth)
        record = cull_objects(scene, mode)
        for d in range(len(scene.meshes)):
            alone = Scene("alone", scene.camera, (scene.meshes[d],))
            drawn = render(alone, W, H).counters["fragments"]
            if record.culled[d]:
                assert drawn == 0, f"mesh {d} culled by {mode} but has {drawn} fragments"


def test_culls_the_outside_meshes_of_hidden_scenes() -> None:
    """Over the hidden scenes, the meshes culled are exactly those the extent test
    (geometry.frustum_aabb) finds outside, for both modes, and there are some."""
    total = 0
    for seed in range(30):
        scene = _hidden_scene(seed)
        planes = frustum_planes(scene.camera.clip_from_view @ scene.camera.view_from_world)
        boxes = [transform_boxes(m.world_from_model, m.positions.min(0), m.positions.max(0))
                 for m in scene.meshes]  # fmt: skip
        brute = np.array([frustum_aabb(planes, lo, hi) == OUTSIDE for lo, hi in boxes])
        for mode in ("flat", "hierarchical"):
            assert np.array_equal(cull_objects(scene, mode).culled, brute)
        total += int(brute.sum())
    assert total > 50


def test_counters_equal_a_recount() -> None:
    """On the city: the triangles and vertices not submitted are the difference of the
    pipeline's own counts with and without culling, and the sizes of the culled meshes;
    the hierarchy spends fewer plane tests than the flat loop for the same culls."""
    scene = builtin_scene("city")
    plain = render(scene, 64, 48).counters
    flat = render(scene, 64, 48, cull="flat").counters
    tree = render(scene, 64, 48, cull="hierarchical").counters
    record = cull_objects(scene, "flat")
    sizes = sum(len(scene.meshes[d].indices) for d in np.flatnonzero(record.culled))
    for c in (flat, tree):
        assert c["objects"] == len(scene.meshes)
        assert c["objects_culled"] == int(record.culled.sum()) > len(scene.meshes) / 2
        assert c["triangles_not_submitted"] == plain["triangles"] - c["triangles"] == sizes
        assert c["vertices_not_submitted"] == plain["vertices_shaded"] - c["vertices_shaded"]
    assert flat["cull_plane_tests"] >= len(scene.meshes)
    assert tree["cull_plane_tests"] < flat["cull_plane_tests"] / 4


def test_trace_records_why_and_replays(tmp_path) -> None:
    """The culling table says, per draw, its outcome and the plane that culled it; the
    plane is one the draw's box is really outside; a saved trace replays to the same
    culling and counters."""
    scene = _hidden_scene(3)
    frame = render(scene, W, H, trace="primitives", cull="hierarchical")
    assert frame.trace is not None
    table = frame.trace.table("culling")
    planes = frustum_planes(scene.camera.clip_from_view @ scene.camera.view_from_world)
    for d in range(len(scene.meshes)):
        m = scene.meshes[d]
        lo, hi = transform_boxes(m.world_from_model, m.positions.min(0), m.positions.max(0))
        if table["outcome"][d] == OUTSIDE:
            k = int(table["plane"][d])
            c, h = (lo + hi) / 2, (hi - lo) / 2
            assert planes[k, :3] @ c + planes[k, 3] + np.abs(planes[k, :3]) @ h < 0
        else:
            assert table["plane"][d] == -1
    path = tmp_path / "t.npz"
    frame.trace.save(path)
    again = load_trace(path).replay("primitives")
    assert np.array_equal(again.table("culling")["outcome"], table["outcome"])
    assert again.counters == frame.trace.counters


def test_bad_cull_mode(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(RenderError, match="cull must be one of none, flat, hierarchical"):
        render(_hidden_scene(0), W, H, cull="portal")
    with pytest.raises(SystemExit) as exit_:
        main(["render", "triangles", "--cull", "portal", "--out", "o"])
    assert exit_.value.code == 2
    assert "--cull: invalid choice: 'portal'" in capsys.readouterr().err


# --- occlusion culling -------------------------------------------------------------------


def _wall_scene(seed: int) -> Scene:
    """A wide box (the occluder) a few units in front of a random camera, and random cubes
    and spheres behind it, beside it and in front of it."""
    rng = np.random.default_rng(100 + seed)
    camera = Camera(look_at([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
                    perspective(math.radians(60), W / H, 0.1, 60.0))  # fmt: skip
    wall_mesh = meshes.cube(1.0)
    shapes = [meshes.cube(1.0), meshes.icosphere(1)]
    draws = [Mesh("wall", wall_mesh.positions, wall_mesh.indices,
                  world_from_model=translate([rng.uniform(-1, 1), rng.uniform(-1, 1), -4.0])
                  @ scale([rng.uniform(2, 5), rng.uniform(2, 4), 0.5]),
                  material=Material(shading="unlit", color=(0.5, 0.5, 0.5, 1.0)))]  # fmt: skip
    for k in range(12):
        shape = shapes[k % 2]
        colour = (*rng.uniform(0.2, 1, 3).tolist(), 1.0)
        at = [rng.uniform(-4, 4), rng.uniform(-3, 3), -rng.uniform(2.5, 25.0)]
        world = (
            translate(at)
            @ rotate_axis(rng.normal(size=3), rng.uniform(0, 6))
            @ scale(rng.uniform(0.2, 1.0, 3))
        )
        draws.insert(int(rng.integers(0, len(draws) + 1)),
                     Mesh(f"m{k}", shape.positions, shape.indices, world_from_model=world,
                          material=Material(shading="unlit", color=colour)))  # fmt: skip
    return Scene(f"wall {seed}", camera, tuple(draws))


def test_occlusion_keeps_every_visible_mesh_and_the_image() -> None:
    """Hidden scenes behind a wall, the occluder drawn anywhere in the draw order: the image
    and depth equal the unculled frame's bit for bit; no draw with a pixel in the final
    frame is culled; every occluded draw, rendered alone, has all its fragments behind the
    prepass's depth (the oracle of "hidden"); some draws are occluded."""
    occluded_total = 0
    for seed in range(10):
        scene = _wall_scene(seed)
        plain = render(scene, W, H, trace="primitives")
        culled = render(scene, W, H, trace="primitives", cull="occlusion")
        assert np.array_equal(culled.color, plain.color)
        assert np.array_equal(culled.depth, plain.depth)
        table = culled.trace.table("culling")
        draw_of = plain.trace.table("primitives")["draw_id"]
        seen = set(draw_of[np.unique(plain.prim_id[plain.prim_id >= 0])].tolist())
        gone = set(np.flatnonzero(table["occluded"] | (table["outcome"] == OUTSIDE)).tolist())
        assert not seen & gone, (seed, seen & gone)
        occluders = np.flatnonzero(table["occluder"])
        prepass = Scene("prepass", scene.camera, tuple(scene.meshes[d] for d in occluders))
        behind = render(prepass, W, H).depth
        for d in np.flatnonzero(table["occluded"]):
            alone = render(Scene("alone", scene.camera, (scene.meshes[d],)), W, H)
            drawn = alone.prim_id >= 0
            assert np.all(alone.depth[drawn] > behind[drawn]), (seed, d)
        occluded_total += int(table["occluded"].sum())
    assert occluded_total > 10


def test_hzb_is_conservative() -> None:
    """The HZB's answer for a rectangle is at least the exact farthest depth in it, and
    each level is the max of 2x2 of the one below (odd sides padded with the far plane, so
    the 1x1 top of a 37x53 image is 1.0)."""
    from rtgp_lab.pipeline.occlusion import hzb_levels, hzb_max

    rng = np.random.default_rng(5)
    depth = rng.uniform(0, 1, (37, 53)).astype(np.float32)
    levels = hzb_levels(depth)
    assert levels[-1].shape == (1, 1) and levels[-1][0, 0] == 1.0
    assert np.array_equal(levels[1][:18, :26], np.maximum.reduce(
        [depth[0:36:2, 0:52:2], depth[1:36:2, 0:52:2], depth[0:36:2, 1:52:2],
         depth[1:36:2, 1:52:2]]))  # fmt: skip
    for _ in range(300):
        r0, r1 = sorted(rng.integers(0, 37, 2))
        c0, c1 = sorted(rng.integers(0, 53, 2))
        assert hzb_max(levels, (r0, c0, r1, c1)) >= depth[r0 : r1 + 1, c0 : c1 + 1].max()


def test_occlusion_is_refused_where_it_would_change_the_image() -> None:
    """With blending on a draw, occlusion culling does nothing and says why."""
    from dataclasses import replace

    from rtgp_lab.scene.model import State

    scene = _wall_scene(0)
    glass = replace(scene, meshes=(replace(scene.meshes[0], state=State(blend="alpha")),
                                   *scene.meshes[1:]))  # fmt: skip
    record = cull_objects(glass, "occlusion", lambda s: render(s, W, H).depth)
    assert "blends" in record.blocker and not record.occluded.any()


def test_fragments_trace_of_a_culled_frame_derives_its_columns(tmp_path) -> None:
    """A fragments trace of a culled frame, saved and loaded, derives its fragments'
    triangle and draw columns from the culled scene exactly as the frame had them."""
    scene = _wall_scene(1)
    frame = render(scene, W, H, trace="fragments", cull="occlusion")
    assert frame.trace is not None
    path = tmp_path / "f.npz"
    frame.trace.save(path)
    loaded = load_trace(path)
    for column in ("prim_id", "draw_id", "b0", "p2"):
        assert np.array_equal(loaded.table("fragments")[column],
                              frame.trace.table("fragments")[column]), column  # fmt: skip
    culled = np.flatnonzero(frame.trace.table("culling")["occluded"])
    assert len(culled) and not np.isin(loaded.table("fragments")["draw_id"], culled).any()


def test_a_culled_caster_still_casts_its_shadow() -> None:
    """The shadow passes draw every caster: looking down at the high slab's shadow on the
    floor of shadow_floor, with the slab and the other casters culled from the eye's view,
    the image is the unculled one, and the slab's shadow is in it (the image without the
    slab differs)."""
    from dataclasses import replace

    scene = builtin_scene("shadow_floor")
    view = look_at([-2.0, 2.0, -0.5], [-2.0, 0.0, -3.1], [0.0, 1.0, 0.0])
    scene = replace(scene, camera=replace(scene.camera, view_from_world=view))
    plain = render(scene, W, H)
    frame = render(scene, W, H, cull="flat", trace="primitives")
    assert frame.trace is not None
    culled = np.flatnonzero(frame.trace.table("culling")["outcome"] == OUTSIDE)
    assert "slab_high" in {scene.meshes[d].name for d in culled}
    assert np.array_equal(frame.color, plain.color)
    no_slab = replace(scene, meshes=tuple(m for m in scene.meshes if m.name != "slab_high"))
    assert not np.array_equal(render(no_slab, W, H).color, plain.color)
