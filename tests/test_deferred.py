"""Deferred shading (pipeline/deferred.py): the opaque image equals the forward one bit for
bit, the G-buffer holds the last written fragment's inputs, and the counters show both
costs: forward shades every fragment, deferred every covered pixel, once per light sample."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.pipeline.frame import RenderError
from rtgp_lab.pipeline.lighting import light_samples
from rtgp_lab.scene import State, load_scene


@pytest.mark.parametrize("name", ["spheres", "ward", "area", "default", "procedural"])
@pytest.mark.parametrize("trace", ["off", "fragments"])
def test_deferred_equals_forward_bit_for_bit(name, trace):
    scene = load_scene(name)
    forward = rtgp_lab.render(scene, 64, 48)
    deferred = rtgp_lab.render(scene, 64, 48, trace=trace, deferred=True)
    np.testing.assert_array_equal(deferred.color, forward.color)
    np.testing.assert_array_equal(deferred.depth, forward.depth)
    np.testing.assert_array_equal(deferred.prim_id, forward.prim_id)


def test_costs_side_by_side_and_the_gbuffer():
    # the spheres scene seen from behind the back row: the front row hides part of it,
    # so forward shades fragments that lose the depth test; deferred does not
    scene = load_scene("spheres")
    frame = rtgp_lab.render(scene, 96, 72, trace="fragments", deferred=True)
    forward = rtgp_lab.render(scene, 96, 72)
    per_fragment = light_samples(scene.lights)
    g = frame.gbuffer
    assert frame.counters["brdf_evaluations"] == len(g.pixel) * per_fragment
    assert frame.counters["brdf_evaluations_forward"] == forward.counters["brdf_evaluations"]
    assert frame.counters["brdf_evaluations"] < frame.counters["brdf_evaluations_forward"]
    frags = frame.trace.table("fragments")
    merge = frame.trace.table("merge")
    written = merge["written"]
    # every G-buffer row is the last fragment written to its pixel, with its draw and depth
    last: dict[int, int] = {}
    pixel = merge["y"].astype(np.int64) * 96 + merge["x"]
    for i in np.flatnonzero(written):
        last[int(pixel[i])] = int(merge["frag_id"][i])
    for p, f in zip(g.pixel, g.frag_id, strict=True):
        assert last[int(p)] == f
    rows = np.searchsorted(frags["frag_id"], g.frag_id)
    np.testing.assert_array_equal(g.draw_id, frags["draw_id"][rows])
    np.testing.assert_array_equal(g.depth, frags["z"][rows])
    images = g.images(72)
    row, col = 71 - g.pixel[0] // 96, g.pixel[0] % 96
    np.testing.assert_array_equal(images["albedo"][row, col], g.albedo[0])
    material = scene.meshes[int(g.draw_id[0])].material
    np.testing.assert_allclose(g.albedo[:, :3][g.draw_id == g.draw_id[0]][0], material.color[:3])
    # the lighting table holds the deferred pass's rows: one per G-buffer pixel and sample,
    # and one per pixel for the hemisphere light (which takes no BRDF evaluation)
    skies = sum(x.kind == "hemisphere" for x in scene.lights)
    assert len(frame.trace.table("lighting")["frag_id"]) == (
        frame.counters["brdf_evaluations"] + skies * len(g.pixel)
    )


def test_blending_scene_is_refused(tmp_path, capsys):
    scene = load_scene("spheres")
    blended = replace(scene, meshes=(replace(scene.meshes[1], state=State(blend="alpha")),))
    with pytest.raises(RenderError, match="deferred shading takes opaque scenes"):
        rtgp_lab.render(blended, 8, 8, deferred=True)
    path = tmp_path / "glass.toml"
    path.write_text('[[mesh]]\nprimitive = "cube"\nstate = { blend = "alpha" }\n'
                    '[mesh.material]\nshading = "ggx"\n')  # fmt: skip
    out = tmp_path / "o"
    assert main(["render", str(path), "--size", "8x8", "--deferred", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "deferred shading takes opaque scenes" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_deferred_prints_both_costs(tmp_path, capsys):
    assert main(["render", "ward", "--size", "32x24", "--deferred", "--out",
                 str(tmp_path / "o")]) == 0  # fmt: skip
    assert "forward would take" in capsys.readouterr().out


def test_a_deferred_trace_saves_and_loads(tmp_path):
    out = tmp_path / "o"
    assert main(["render", "ward", "--size", "16x12", "--deferred", "--trace", "fragments",
                 "--out", str(out)]) == 0  # fmt: skip
    trace = rtgp_lab.load_trace(out / "trace.npz")
    frame = rtgp_lab.render(load_scene("ward"), 16, 12, deferred=True)
    assert trace.counters["brdf_evaluations_forward"] == frame.counters["brdf_evaluations_forward"]
