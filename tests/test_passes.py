"""Passes a scene declares (pipeline/passes.py): the scene fields and their errors, a
colour pass's attachment against rendering its camera alone, the post pass's fog against
its closed form, one trace section per pass (byte-identical runs, sections that replay
alone), and the built-in render_to_texture scene against OpenGL (llvmpipe)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.pipeline.frame import RenderError, load_trace
from rtgp_lab.scene import SceneError, scene_from_dict
from rtgp_lab.scene.loader import scene_to_dict

CAMERA: dict[str, Any] = {"eye": [3.0, 3.0, 3.0], "target": [0.0, 0.3, 0.0], "fovy": 45.0,
                          "near": 1.0, "far": 12.0, "aspect": 4.0 / 3.0}  # fmt: skip
MESHES = [
    {"name": "floor", "primitive": "plane", "size": [6.0, 6.0],
     "material": {"shading": "lambert", "color": [0.7, 0.7, 0.6, 1.0]}},
    {"name": "box", "primitive": "cube", "translate": [0.5, 0.5, 0.0],
     "material": {"shading": "lambert", "color": [0.8, 0.3, 0.2, 1.0]}},
]  # fmt: skip
LIGHT = [{"kind": "directional", "direction": [-0.4, -1.0, -0.6]}]
STATE = {"clear_color": [0.2, 0.25, 0.3, 1.0]}


def _screen(ref: str, **sampler: Any) -> dict[str, Any]:
    """A full-screen quad (clip coordinates, uvs 0..1) sampling attachment ``ref``."""
    return {
        "name": "screen",
        "positions": [[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]],
        "indices": [[0, 1, 2], [0, 2, 3]],
        "uvs": [[0, 0], [1, 0], [1, 1], [0, 1]],
        "material": {"shading": "unlit", "texture": {"pass": ref, **sampler}},
    }


def _copy_scene(ref: str) -> dict[str, Any]:
    """A frame whose last draw shows pass ``cam``'s attachment ``ref`` texel for pixel
    over everything (the pass's draws, drawn in the frame too, in clip space)."""
    nearest = {"mipmaps": False, "min_filter": "nearest", "mag_filter": "nearest"}
    screen = {**_screen(ref, **nearest), "state": {"depth_test": "always"}}
    return {
        "mesh": [*MESHES, screen],
        "light": LIGHT,
        "state": STATE,
        "pass": [{"name": "cam", "kind": "depth" if ref.endswith("depth") else "color",
                  "size": [64, 48], "camera": CAMERA}],
    }  # fmt: skip


def test_colour_attachment_is_the_pass_camera_rendered_alone() -> None:
    """Oracle: the same draws from the same camera as a frame of their own; a NEAREST
    full-screen quad at the pass's size reads texel (x, y) at pixel (x, y)."""
    alone = scene_from_dict({"camera": CAMERA, "mesh": MESHES, "light": LIGHT, "state": STATE})
    expected = rtgp_lab.render(alone, 64, 48).color
    shown = rtgp_lab.render(scene_from_dict(_copy_scene("cam.color")), 64, 48)
    assert np.array_equal(shown.color, expected)
    assert (expected[..., 0] != expected[0, 0, 0]).sum() > 500  # the box and floor are in it
    # a depth pass's depth attachment is sampled as (d, 0, 0, 1)
    depth = rtgp_lab.render(scene_from_dict(_copy_scene("cam.depth")), 64, 48).color
    d = rtgp_lab.render(alone, 64, 48).depth.astype(np.float64)
    assert np.array_equal(depth[..., 0], np.floor(d * 255.0 + 0.5).astype(np.uint8))
    assert not depth[..., 1:3].any() and (depth[..., 3] == 255).all()


def test_fog_post_pass_is_its_closed_form_and_each_pass_is_a_section(tmp_path: Path) -> None:
    """Oracle: f = exp(−ρ·d) with d = 2nf / (f + n − z_ndc (f − n)), the perspective's
    eye-space depth, over the frame's own colour and depth."""
    fog = {"name": "fog", "kind": "post", "density": 0.2, "fog_color": [1.0, 0.5, 0.0]}
    scene = scene_from_dict({"camera": CAMERA, "mesh": MESHES, "light": LIGHT, "state": STATE,
                             "pass": [fog]})  # fmt: skip
    plain = rtgp_lab.render(replace(scene, passes=()), 64, 48)
    fogged = rtgp_lab.render(scene, 64, 48, trace="fragments")
    n, f = CAMERA["near"], CAMERA["far"]
    z = 2.0 * plain.depth.astype(np.float64) - 1.0
    dist = 2.0 * n * f / (f + n - z * (f - n))
    k = np.exp(-0.2 * dist)[..., None]
    rgb = k * plain.color[..., :3] / 255.0 + (1.0 - k) * np.array([1.0, 0.5, 0.0])
    assert np.abs(fogged.color[..., :3].astype(int) - np.floor(rgb * 255 + 0.5)).max() <= 1
    assert np.array_equal(fogged.depth, plain.depth)  # post passes write colour only
    trace = fogged.trace
    assert [p.meta["pass"] for p in trace.passes] == [{"name": "fog", "kind": "post"}]
    post = trace.passes[0].table("post")
    assert len(post["frag_id"]) == 64 * 48  # the quad's fragments: a pixel each
    assert np.allclose(np.sort(post["distance"]), np.sort(dist.reshape(-1)), rtol=1e-12)
    # byte-identical repeated runs; a loaded section derives its own columns
    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    trace.save(a)
    rtgp_lab.render(scene, 64, 48, trace="fragments").trace.save(b)
    assert a.read_bytes() == b.read_bytes()
    loaded = load_trace(a)
    assert loaded.scene().passes[0].name == "fog"
    frags = loaded.passes[0].table("fragments")
    assert set(np.unique(frags["prim_id"])) == {0, 1}


def test_render_to_texture_sections_and_opengl() -> None:
    """The built-in scene: a section per declared pass in draw order (oracle: the scene's
    passes), exact coverage and colour within 1 LSB of llvmpipe on ≥ 99.9 % of pixels."""
    from rtgp_lab.reference.compare import compare

    scene = rtgp_lab.load_scene("render_to_texture")
    trace = rtgp_lab.render(scene, 160, 120, trace="fragments").trace
    assert [(p.meta["pass"]["name"], p.width, p.height) for p in trace.passes] == [
        ("camera", 128, 96), ("fog", 160, 120)]  # fmt: skip
    assert trace.counters["passes_declared"] == 2
    # the monitor samples the pass's mip chain (trilinear: more than one level read)
    samples = trace.table("texture_samples")
    monitor = np.asarray(samples["draw_id"]) == 3
    assert monitor.any() and np.asarray(samples["level_a"])[monitor].max() >= 1
    cmp = compare(scene, 320, 240)
    assert cmp.coverage_mismatches == 0 and cmp.prim_mismatches == 0
    diff = np.abs(cmp.ours.astype(int) - cmp.opengl.astype(int)).max(-1)
    assert (diff > 1).sum() <= math.floor(0.001 * diff.size), diff.max()
    assert scene_to_dict(scene_from_dict(scene_to_dict(scene))) == scene_to_dict(scene)


BAD: list[tuple[dict[str, Any], str, str, str]] = [
    ({"pass": [{"name": "p", "kind": "shadow"}]}, "pass[0].kind", "gbuffer", "'shadow'"),
    ({"pass": [{"name": "p", "kind": "color", "size": 0}]}, "pass[0].size", "1", "0"),
    ({"pass": [{"name": "p", "kind": "color", "size": [64, 9000]}]}, "pass[0].size[1]", "8192",
     "9000"),
    ({"pass": [{"name": "p", "kind": "color"}, {"name": "p", "kind": "depth"}]},
     "pass[1].name", "no other pass", "'p'"),
    ({"pass": [{"name": "frame", "kind": "color"}]}, "pass[0].name", "other than 'frame'",
     "'frame'"),
    ({"pass": [{"name": "f", "kind": "post"}, {"name": "p", "kind": "color"}]},
     "pass[1].kind", "post passes last", "after post pass 'f'"),
    ({"pass": [{"name": "f", "kind": "post", "input": "later"}]}, "pass[0].input",
     "an earlier post pass", "'later'"),
    ({"pass": [{"name": "c", "kind": "color"}, {"name": "f", "kind": "post", "input": "c"}]},
     "pass[1].input", "the frame's size", "'c'"),
    ({"pass": [{"name": "p", "kind": "post", "size": 64}]}, "pass[0].size", "no size for a post",
     "64"),
    ({"pass": [{"name": "p", "kind": "color", "light": 0}]}, "pass[0].light",
     "directional or spot", "light 0"),
    ({"mesh": [_screen("nowhere.color")]}, "mesh[0].material.texture.pass", "the name of a pass",
     "'nowhere'"),
    ({"mesh": [_screen("p.normals")]}, "mesh[0].material.texture.pass",
     "NAME.color|depth|albedo|normal|position|material", "'p.normals'"),
    ({"mesh": [_screen("p.color")], "pass": [{"name": "p", "kind": "depth"}]},
     "mesh[0].material.texture.pass", "depth pass 'p' (p.depth)", "p.color"),
    ({"mesh": [_screen("p.normal")], "pass": [{"name": "p", "kind": "color"}]},
     "mesh[0].material.texture.pass", "color pass 'p' (p.color, p.depth)", "p.normal"),
    ({"mesh": [_screen("f.color")], "pass": [{"name": "f", "kind": "post"}]},
     "mesh[0].material.texture.pass", "a color, depth or gbuffer pass", "post pass 'f'"),
    ({"mesh": [_screen("g.normal")], "pass": [{"name": "g", "kind": "gbuffer",
                                              "draws": ["screen"]}]},
     "pass[0].draws[0]", "no cycles", "samples pass 'g'"),
    ({"mesh": [_screen("p.color")], "pass": [{"name": "p", "kind": "color",
                                              "draws": ["screen"]}]},
     "pass[0].draws[0]", "no cycles", "samples pass 'p'"),
    ({"mesh": [_screen("q.color")], "pass": [{"name": "p", "kind": "color", "draws": ["screen"]},
                                              {"name": "q", "kind": "color"}]},
     "pass[0].draws[0]", "drawn before 'p'", "samples pass 'q'"),
    ({"pass": [{"name": "p", "kind": "color", "draws": ["ghost"]}]}, "pass[0].draws[0]",
     "the name of a mesh", "'ghost'"),
    ({"pass": [{"name": "a", "kind": "post", "effect": "ssao"}]}, "pass[0].gbuffer",
     "a gbuffer pass", "nothing"),
    ({"pass": [{"name": "g", "kind": "gbuffer", "light": 0}, {"name": "a", "kind": "post",
                "effect": "ssao", "gbuffer": "g"}], "light": LIGHT},
     "pass[1].gbuffer", "the scene's camera (no camera, no light): there are none", "'g'"),
    ({"pass": [{"name": "a", "kind": "post", "effect": "ssao", "density": 0.2}]},
     "pass[0].density", "no density for a ssao post pass", "0.2"),
    ({"pass": [{"name": "a", "kind": "post", "gbuffer": "g"}]}, "pass[0].gbuffer",
     "no gbuffer for a fog post pass", "'g'"),
    ({"pass": [{"name": "g", "kind": "gbuffer"}, {"name": "a", "kind": "post",
                "effect": "ssao", "gbuffer": "g", "radius": 0}]}, "pass[1].radius", "0", "0"),
    ({"pass": [{"name": "g", "kind": "gbuffer"}, {"name": "a", "kind": "post",
                "effect": "ssao", "gbuffer": "g", "samples": 2000}]}, "pass[1].samples",
     "1024", "2000"),
]  # fmt: skip


@pytest.mark.parametrize(("description", "path", "expected", "got"), BAD)
def test_bad_passes_name_the_field(description: dict, path: str, expected: str, got: str) -> None:
    with pytest.raises(SceneError) as caught:
        scene_from_dict(description)
    error = caught.value
    assert (error.path, str(error).count("\n")) == (path, 0), str(error)
    assert expected in error.expected and got in error.got, str(error)


def test_cli_refuses_a_bad_pass_with_status_2(tmp_path: Path, capsys) -> None:
    path = tmp_path / "cycle.toml"
    path.write_text('[[mesh]]\nname = "m"\nprimitive = "plane"\n'
                    'material = { texture = { pass = "p.color" } }\n'
                    '[[pass]]\nname = "p"\nkind = "color"\ndraws = ["m"]\n')  # fmt: skip
    out = tmp_path / "out"
    assert main(["render", str(path), "--size", "32x24", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{path}: pass[0].draws[0]: expected" in err
    assert not out.exists()


def test_chained_passes_replay_alone_and_match_opengl(tmp_path: Path) -> None:
    """A colour pass drawing a quad that samples an earlier one, a depth pass from a light
    and two post passes: sections in draw order, each loaded section's fragments derived
    from its own scene (its attachments embedded), and llvmpipe's frame within 1 LSB."""
    from rtgp_lab.reference.compare import compare

    def quad(name: str, ref: str, y: float) -> dict[str, Any]:
        return {
            "name": name,
            "primitive": "plane",
            "size": [1.5, 1.0],
            "rotate": [1, 0, 0, 90],
            "translate": [-1.5, y, -1.0],
            "material": {"shading": "unlit", "texture": {"pass": ref, "min_filter": "linear"}},
        }

    other = {
        "eye": [-3.0, 2.0, 4.0],
        "target": [0.0, 0.5, 0.0],
        "fovy": 50.0,
        "near": 0.5,
        "far": 20.0,
    }
    scene = scene_from_dict({
        "camera": CAMERA, "light": LIGHT, "state": STATE,
        "mesh": [*MESHES, quad("qa", "a.color", 1.0), quad("qb", "b.color", 2.2),
                 quad("qs", "sun.depth", 3.4)],
        "pass": [{"name": "a", "kind": "color", "size": 32},
                 {"name": "sun", "kind": "depth", "light": 0, "size": 32},
                 {"name": "b", "kind": "color", "size": [40, 30], "camera": other,
                  "draws": ["floor", "box", "qa"]},
                 {"name": "f1", "kind": "post", "density": 0.05},
                 {"name": "f2", "kind": "post", "input": "f1", "density": 0.3}],
    })  # fmt: skip
    trace = rtgp_lab.render(scene, 96, 72, trace="fragments").trace
    names = [(p.meta["pass"]["name"], p.width, p.height) for p in trace.passes]
    assert names == [("a", 32, 32), ("sun", 32, 32), ("b", 40, 30), ("f1", 96, 72),
                     ("f2", 96, 72)]  # fmt: skip
    assert [len(p.scene().meshes) for p in trace.passes] == [2, 2, 3, 1, 1]
    path = tmp_path / "chain.npz"
    trace.save(path)
    loaded = load_trace(path)
    for mine, theirs in zip(loaded.passes, trace.passes, strict=True):
        assert np.array_equal(mine.table("fragments")["prim_id"],
                              theirs.table("fragments")["prim_id"])  # fmt: skip
    cmp = compare(scene, 96, 72)
    assert cmp.coverage_mismatches == 0
    assert np.abs(cmp.ours.astype(int) - cmp.opengl.astype(int)).max() <= 1


#: MESHES BRDF-shaded (the G-buffer holds the BRDF draws' pixels).
BRDF_MESHES = [{**m, "material": {**m["material"], "shading": "cook_torrance"}} for m in MESHES]


def _gbuffer_scene(ref: str) -> Any:
    """``_copy_scene`` with pass ``cam`` a gbuffer pass of BRDF_MESHES."""
    d = _copy_scene(ref)
    d["mesh"] = BRDF_MESHES + d["mesh"][len(MESHES) :]
    d["pass"][0]["kind"] = "gbuffer"
    return scene_from_dict(d)


def test_gbuffer_pass_is_deferred_and_its_normal_is_the_forward_one() -> None:
    """Oracles: the forward frame of the draws alone (deferred lighting equals it bit for
    bit), and the normal the forward path interpolated for the last fragment written to
    each pixel (its lighting and merge tables), shown through a NEAREST quad (unorm8)."""
    shown = rtgp_lab.render(_gbuffer_scene("cam.color"), 64, 48, trace="fragments")
    alone = scene_from_dict({"camera": CAMERA, "mesh": BRDF_MESHES, "light": LIGHT,
                             "state": STATE})  # fmt: skip
    forward = rtgp_lab.render(alone, 64, 48, trace="fragments")
    assert np.array_equal(shown.color, forward.color)
    section = shown.trace.passes[0]
    assert section.meta["pass"] == {"name": "cam", "kind": "gbuffer"}
    # a deferred frame's trace: both costs, the lighting pass's rows one per covered pixel
    assert section.counters["brdf_evaluations_forward"] == forward.counters["brdf_evaluations"]
    assert section.counters["brdf_evaluations"] < section.counters["brdf_evaluations_forward"]
    normal = rtgp_lab.render(_gbuffer_scene("cam.normal"), 64, 48).color
    n, _ = _forward_normals(forward.trace, 64, 48)
    expected = np.floor(np.clip(n, 0, 1) * 255 + 0.5)  # 0 where no BRDF draw wrote
    assert np.array_equal(normal[..., :3], expected)
    assert (expected.sum(-1) > 0).sum() > 1000


def _forward_normals(trace: Any, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """((H, W, 3) the normal the forward frame interpolated for the last fragment written
    to each pixel, rows y up, 0 elsewhere; (H, W) where one was), from its lighting and
    merge tables."""
    lit, merge = trace.table("lighting"), trace.table("merge")
    ids, first = np.unique(lit["frag_id"], return_index=True)
    n = np.stack([np.asarray(lit[f"n_{c}"])[first] for c in "xyz"], axis=1)
    out, has = np.zeros((h, w, 3)), np.zeros((h, w), bool)
    for i in np.flatnonzero(merge["written"]):  # merge order: the last write wins
        row = np.searchsorted(ids, merge["frag_id"][i])
        out[h - 1 - merge["y"][i], merge["x"][i]] = n[row]
        has[h - 1 - merge["y"][i], merge["x"][i]] = True
    return out, has


def test_ssao_post_pass_darkens_by_the_gbuffer_occlusion() -> None:
    """Oracle: gi/ao.py's SSAO of the forward frame's own depth and interpolated normals
    (turned to view space), rgb = (1 − AO)·c over the forward frame; the box's contact
    with the floor is occluded."""
    from rtgp_lab.gi.ao import SsaoSettings, ssao

    d = {"camera": CAMERA, "mesh": BRDF_MESHES, "light": LIGHT, "state": STATE}
    alone = scene_from_dict(d)
    passes = [{"name": "g", "kind": "gbuffer", "size": [64, 48]},
              {"name": "ao", "kind": "post", "effect": "ssao", "gbuffer": "g", "radius": 0.6,
               "samples": 24}]  # fmt: skip
    shown = rtgp_lab.render(scene_from_dict({**d, "pass": passes}), 64, 48, trace="fragments")
    forward = rtgp_lab.render(alone, 64, 48, trace="fragments")
    n, has = _forward_normals(forward.trace, 64, 48)
    view = n @ alone.camera.view_from_world[:3, :3].T
    view[has] /= np.linalg.norm(view[has], axis=-1, keepdims=True)
    depth = np.where(has, forward.depth, 1.0)
    ao = ssao(depth[::-1], view[::-1], alone.camera.clip_from_view,
              SsaoSettings(samples=24, radius=0.6)).occlusion[::-1]  # fmt: skip
    rgb = (1.0 - ao)[..., None] * forward.color[..., :3] / 255.0
    assert np.abs(shown.color[..., :3].astype(int) - np.floor(rgb * 255 + 0.5)).max() <= 1
    assert (ao > 0.05).sum() > 40 and (ao[has] < 0.02).sum() > 1000  # contact vs open floor
    darker = forward.color[..., :3].astype(int) - shown.color[..., :3]
    assert (darker.max(-1) > 1).sum() > 20 and darker.min() >= 0
    post = shown.trace.passes[1].table("post")
    assert shown.trace.passes[1].meta["pass"] == {"name": "ao", "kind": "post"}
    assert np.allclose(np.sort(post["factor"]), np.sort(1.0 - ao.reshape(-1)), atol=1e-6)
    with pytest.raises(RenderError, match=r"gbuffer pass 'g' is 64x48, the frame 32x24"):
        rtgp_lab.render(scene_from_dict({**d, "pass": passes}), 32, 24)


def test_gbuffer_pass_colour_matches_opengl() -> None:
    """The reference draws a gbuffer pass as a color pass (deferred lighting is forward
    lighting); the frame showing its colour: exact coverage, within 1 LSB of llvmpipe."""
    from rtgp_lab.reference.compare import compare

    cmp = compare(_gbuffer_scene("cam.color"), 64, 48)
    assert cmp.coverage_mismatches == 0 and cmp.prim_mismatches == 0
    assert np.abs(cmp.ours.astype(int) - cmp.opengl.astype(int)).max() <= 1


def test_gbuffer_pass_errors() -> None:
    """A gbuffer pass with a shadow-mapped light names the pass (deferred frames look no
    shadow maps up); the GL reference refuses the G-buffer's own attachments."""
    from rtgp_lab.reference.gl import render_gl

    scene = _gbuffer_scene("cam.normal")
    with pytest.raises(RenderError, match=r"^pass 'cam' \(gbuffer\): .*shadow") as caught:
        shadow = rtgp_lab.load_scene("shadow_floor").lights[0].shadow
        rtgp_lab.render(replace(scene, lights=(replace(scene.lights[0], shadow=shadow),)), 32, 24)
    assert "\n" not in str(caught.value)
    with pytest.raises(ValueError, match=r"samples cam\.normal; the GL reference draws"):
        render_gl(scene, 32, 24)


def test_cli_refuses_an_ssao_gbuffer_of_another_size(tmp_path: Path, capsys) -> None:
    path = tmp_path / "ao.toml"
    path.write_text('[[mesh]]\nname = "m"\nprimitive = "plane"\nmaterial = { shading = "ggx" }\n'
                    '[[pass]]\nname = "g"\nkind = "gbuffer"\nsize = [64, 48]\n'
                    '[[pass]]\nname = "ao"\nkind = "post"\neffect = "ssao"\n'
                    'gbuffer = "g"\n')  # fmt: skip
    out = tmp_path / "out"
    assert main(["render", str(path), "--size", "32x24", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "gbuffer pass 'g' is 64x48, the frame 32x24" in err
    assert not out.exists()
