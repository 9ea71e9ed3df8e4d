"""Procedural materials in scenes: the loader's fields and errors, the shading stage's
numbers against closed forms, and the procedural_samples trace table."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from rtgp_lab import load_trace
from rtgp_lab.pipeline.frame import render
from rtgp_lab.procedural import filtered_checker, worley
from rtgp_lab.scene import SceneError, builtin_scene, scene_from_dict
from rtgp_lab.scene.loader import scene_to_dict
from rtgp_lab.scene.model import MAX_OCTAVES, MaterialProcedural, MaterialTexture
from rtgp_lab.scene.texture_table import texture_to_dict
from rtgp_lab.texture import Sampler, Texture
from rtgp_lab.texture.patterns import checker
from rtgp_lab.trace import schema

W, H = 64, 48


def quad_scene(procedural: dict, uvs: bool = True) -> dict:
    """A screen-aligned quad (identity camera: positions are clip coordinates, w = 1) over
    most of the frame, uv = (x_ndc + 1, y_ndc + 1) / 2 · 4 (affine on screen)."""
    pos = [[-0.75, -0.75, 0.0], [0.75, -0.75, 0.0], [0.75, 0.75, 0.0], [-0.75, 0.75, 0.0]]
    mesh: dict = {"positions": pos, "indices": [[0, 1, 2], [0, 2, 3]],
                  "material": {"shading": "unlit", "procedural": procedural}}  # fmt: skip
    if uvs:
        mesh["uvs"] = [[(x + 1) * 2, (y + 1) * 2] for x, y, _ in pos]
    return {"mesh": [mesh]}


def test_fields_are_read_and_written_back() -> None:
    fields = {"pattern": "marble", "space": "object", "scale": 3, "octaves": 5,
              "filtered": False, "color_a": [1, 0, 0], "color_b": [0, 0, 1, 0.5]}  # fmt: skip
    d = quad_scene(fields)
    mp = scene_from_dict(d).meshes[0].material.procedural
    assert mp == MaterialProcedural("marble", "object", 3.0, 5, False, (1, 0, 0, 1), (0, 0, 1, 0.5))
    again = scene_from_dict(scene_to_dict(scene_from_dict(d)))
    assert again.meshes[0].material.procedural == mp
    s = builtin_scene("procedural")
    back = scene_from_dict(scene_to_dict(s))
    assert [m.material.procedural for m in back.meshes] == [m.material.procedural for m in s.meshes]


@pytest.mark.parametrize(
    "procedural, path, expected",
    [
        ({"pattern": "plaid"}, "mesh[0].material.procedural.pattern", "one of 'checker'"),
        ({}, "mesh[0].material.procedural.pattern", "this key is required"),
        ({"pattern": "noise", "scale": 0}, "mesh[0].material.procedural.scale", "(0, inf)"),
        ({"pattern": "noise", "octaves": 9}, "mesh[0].material.procedural.octaves", "[1, 8]"),
        ({"pattern": "noise", "space": "screen"}, "mesh[0].material.procedural.space", "'uv'"),
        ({"pattern": "noise", "filtered": 1}, "mesh[0].material.procedural.filtered", "boolean"),
        ({"pattern": "noise", "colour": 1}, "mesh[0].material.procedural.colour", "one of the"),
        ({"pattern": "noise", "color_a": [2, 0, 0]}, "mesh[0].material.procedural.color_a[0]",
         "[0, 1]"),
    ],
)  # fmt: skip
def test_bad_fields_name_the_field(procedural: dict, path: str, expected: str) -> None:
    with pytest.raises(SceneError) as caught:
        scene_from_dict(quad_scene(procedural))
    assert caught.value.path == path
    assert expected in caught.value.expected


def test_uv_space_needs_uvs_and_texture_excludes_a_pattern() -> None:
    with pytest.raises(SceneError) as caught:
        scene_from_dict(quad_scene({"pattern": "checker"}, uvs=False))
    assert caught.value.path == "mesh[0].material.procedural.space"
    assert "without uvs" in caught.value.expected
    scene_from_dict(quad_scene({"pattern": "checker", "space": "world"}, uvs=False))
    d = quad_scene({"pattern": "checker"})
    tile = MaterialTexture(Texture.from_array(checker(8, 2)), Sampler())
    d["mesh"][0]["material"]["texture"] = texture_to_dict(tile)
    with pytest.raises(SceneError) as caught:
        scene_from_dict(d)
    assert caught.value.path == "mesh[0].material.procedural"
    assert "not both" in caught.value.expected


def test_samples_match_the_closed_form_on_an_affine_quad() -> None:
    """uv is affine on screen, so at pixel centre (x + ½, y + ½) q = scale·uv exactly as a
    plane, ∂q/∂x = (scale·4/W, 0), ∂q/∂y = (0, scale·4/H) everywhere (helpers included), and
    the mask is the box-filtered checker over those widths."""
    scale = 2.0
    scene = scene_from_dict(quad_scene({"pattern": "checker", "scale": scale}))
    frame = render(scene, W, H, trace="fragments")
    t = frame.trace.table("procedural_samples")
    fr = frame.trace.table("fragments")
    x, y = fr["x"][t["frag_id"]] + 0.5, fr["y"][t["frag_id"]] + 0.5
    u, v = (2 * x / W - 1 + 1) * 2, (2 * y / H - 1 + 1) * 2
    assert np.allclose(t["q_x"], scale * u, atol=1e-9) and np.allclose(t["q_y"], scale * v)
    assert np.allclose(t["dqdx_x"], scale * 4 / W) and np.allclose(t["dqdx_y"], 0, atol=1e-12)
    assert np.allclose(t["dqdy_y"], scale * 4 / H) and np.allclose(t["dqdy_x"], 0, atol=1e-12)
    assert np.all(t["q_z"] == 0)
    assert np.allclose(t["width"], scale * 4 / H)
    expected = filtered_checker(t["q_x"], t["q_y"], t["dqdx_x"], t["dqdy_y"])
    assert np.allclose(t["mask"], expected, atol=1e-12)
    assert np.allclose(t["r"], 1 - t["mask"])  # white (m = 0) to black (m = 1)
    assert t["helpers"].max() > 0  # the diagonal's quads are shared by two triangles


def test_noise_octaves_in_the_trace() -> None:
    """noise: mask = clamp(½ + ½ Σ octave terms); octaves beyond ``octaves`` are 0; filtered,
    an octave whose period is under two pixels (width·2^i ≥ ½) is 0 too."""
    scene = scene_from_dict(quad_scene({"pattern": "noise", "scale": 8.0, "octaves": 6}))
    t = render(scene, W, H, trace="fragments").trace.table("procedural_samples")
    terms = np.stack([t[f"octave_{i}"] for i in range(MAX_OCTAVES)])
    assert np.allclose(t["mask"], np.clip(0.5 + 0.5 * terms.sum(0), 0, 1))
    assert np.all(terms[6:] == 0)
    dead = t["width"][None, :] * 2.0 ** np.arange(MAX_OCTAVES)[:, None] >= 0.5
    assert dead[:6].any() and np.all(terms[dead] == 0)
    assert schema.MAX_OCTAVES == MAX_OCTAVES


def test_cells_mask_is_worley_f1() -> None:
    scene = scene_from_dict(quad_scene({"pattern": "cells", "scale": 3.0}))
    t = render(scene, W, H, trace="fragments").trace.table("procedural_samples")
    q = np.stack([t["q_x"], t["q_y"]], 1)
    assert np.allclose(t["mask"], np.clip(worley(q, 3).f1, 0, 1))


def test_traced_and_untraced_frames_are_the_same_bits(tmp_path: pathlib.Path) -> None:
    """The procedural draws take the recording driver in a streamed frame too; the table
    survives a save and load."""
    scene = builtin_scene("procedural")
    traced = render(scene, 96, 72, trace="fragments")
    assert np.array_equal(traced.color, render(scene, 96, 72).color)
    assert np.array_equal(traced.color, render(scene, 96, 72, trace="counters").color)
    path = tmp_path / "procedural.npz"
    traced.trace.save(path)
    back = load_trace(path).table("procedural_samples")
    for name, column in traced.trace.table("procedural_samples").items():
        assert np.array_equal(back[name], column), name
