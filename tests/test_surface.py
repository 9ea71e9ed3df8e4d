"""Normal and bump maps (pipeline/surface.py): the perturbed normal against closed forms of
a flat panel whose frame is known, the trace's records against texture/mapping.py, the
image against the GLSL twin (reference/surface_glsl.py) drawn by llvmpipe, deferred against
forward, the scene field's round trip and its bad input."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.geometry.transforms import rotate_x, rotate_y
from rtgp_lab.reference.compare import compare
from rtgp_lab.scene import Light, Material, Mesh, Scene, load_scene
from rtgp_lab.scene.loader import scene_from_dict, scene_to_dict
from rtgp_lab.scene.meshes import plane
from rtgp_lab.scene.model import Camera, MaterialSurface, MaterialTexture
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.mapping import bump_normals, normal_mapped, parallax_uv
from rtgp_lab.texture.sampler import Sampler

# The panel stands up (+y → +z) and turns 35° about y: T = W·x̂ (u), B = W·(−ẑ) (v), N = W·ŷ.
W = rotate_y(math.radians(35.0)) @ rotate_x(math.radians(90.0))
T, B, N = W[:3, 0], -W[:3, 2], W[:3, 1]
CLAMP = Sampler(min_filter="linear", wrap_s="clamp_to_edge", wrap_t="clamp_to_edge")


def _panel(surface: MaterialSurface, shading: str = "lambert") -> Scene:
    p = plane((2.0, 2.0))
    material = Material(shading, ambient=0.0, surface=surface)
    mesh = Mesh("panel", p.positions, p.indices, normals=p.normals, uvs=p.uvs,
                world_from_model=W, material=material)  # fmt: skip
    eye = 3.0 * N
    camera = Camera(look_at(eye, np.zeros(3), np.array([0.0, 1.0, 0.0])),
                    perspective(math.radians(45.0), 4.0 / 3.0, 0.1, 20.0))  # fmt: skip
    light = Light("spot", tuple(eye + T), direction=tuple(-N), inner=30.0, outer=45.0)
    return Scene("panel", camera, (mesh,), (light,))


def _table(frame, name: str) -> dict[str, np.ndarray]:
    return {c: np.asarray(frame.trace.table(name)[c]) for c in frame.trace.table(name)}


def test_a_constant_normal_map_tilts_n_by_the_panels_frame():
    m = np.array([0.3, -0.5, 0.81])
    m /= np.linalg.norm(m)
    rgb = np.rint((m + 1.0) * 127.5).astype(np.uint8)
    image = np.zeros((8, 8, 4), np.uint8)
    image[..., :3], image[..., 3] = rgb, 255
    surface = MaterialSurface("normal", MaterialTexture(Texture.from_array(image), CLAMP))
    frame = rtgp_lab.render(_panel(surface), 48, 36, trace="fragments")
    s = _table(frame, "surface_samples")
    d = 2.0 * rgb / 255.0 - 1.0
    expected = d[0] * T + d[1] * B + d[2] * N
    expected /= np.linalg.norm(expected)
    got = np.stack([s["n_x"], s["n_y"], s["n_z"]], 1)
    assert len(got) > 500
    np.testing.assert_allclose(got, np.broadcast_to(expected, got.shape), atol=1e-12)
    np.testing.assert_allclose(np.stack([s["t_x"], s["t_y"], s["t_z"]], 1),
                               np.broadcast_to(T, got.shape), atol=1e-12)  # fmt: skip
    assert np.all(s["w"] == 1.0)
    # the lighting table lights each fragment with n' (renormalized: within an ulp)
    lit = _table(frame, "lighting")
    row = {f: k for k, f in enumerate(s["frag_id"])}
    k = np.array([row[f] for f in lit["frag_id"]])
    for c in "xyz":
        np.testing.assert_allclose(lit[f"n_{c}"], s[f"n_{c}"][k], rtol=0, atol=1e-15)


def test_a_height_ramp_bumps_n_towards_minus_t():
    # h = i / 255 along u: ∂h/∂i = 1/255 everywhere inside, n' = normalize(N − s·T/255)
    ramp = np.zeros((4, 256, 4), np.uint8)
    ramp[..., 0] = np.arange(256, dtype=np.uint8)[None, :]
    strength = 20.0
    surface = MaterialSurface("bump", MaterialTexture(Texture.from_array(ramp), CLAMP), strength)
    frame = rtgp_lab.render(_panel(surface), 48, 36, trace="fragments")
    s = _table(frame, "surface_samples")
    inside = (s["u"] > 3 / 256) & (s["u"] < 253 / 256)
    assert inside.sum() > 500
    np.testing.assert_allclose(s["dh_di"][inside], 1.0 / 255.0, rtol=1.0 / 128)
    np.testing.assert_allclose(s["dh_dj"][inside], 0.0, atol=1e-15)
    expected = N - strength / 255.0 * T
    expected /= np.linalg.norm(expected)
    got = np.stack([s["n_x"], s["n_y"], s["n_z"]], 1)[inside]
    np.testing.assert_allclose(got, np.broadcast_to(expected, got.shape), atol=1e-3)


def test_the_wall_trace_records_mappings_closed_forms():
    frame = rtgp_lab.render(load_scene("wall"), 64, 48, trace="fragments")
    s = _table(frame, "surface_samples")
    n0 = np.stack([s["n0_x"], s["n0_y"], s["n0_z"]], 1)
    t = np.stack([s["t_x"], s["t_y"], s["t_z"], s["w"]], 1)
    got = np.stack([s["n_x"], s["n_y"], s["n_z"]], 1)
    normal, bump, parallax = s["kind"] == 1, s["kind"] == 2, s["kind"] == 3
    assert normal.any() and bump.any() and parallax.any()
    rgb = np.stack([s["map_r"], s["map_g"], s["map_b"]], 1)
    np.testing.assert_allclose(got[normal], normal_mapped(n0[normal], t[normal], rgb[normal]),
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(
        got[bump],
        bump_normals(n0[bump], t[bump], 0.5 * (s["h_i1"] - s["h_i0"])[bump],
                     0.5 * (s["h_j1"] - s["h_j0"])[bump], 4.0),
        atol=1e-12,
    )  # fmt: skip
    uv = np.stack([s["u"], s["v"]], 1)[parallax]
    view = np.stack([s[f"view_ts_{c}"] for c in "xyz"], 1)[parallax]
    shift = np.stack([s["shift_u"], s["shift_v"]], 1)[parallax]
    np.testing.assert_allclose(uv + shift, parallax_uv(uv, s["map_a"][parallax], view, 0.06,
                                                       -0.03), atol=1e-15)  # fmt: skip
    assert np.all(view[:, 2] > 0) and np.max(np.abs(shift)) > 0.01  # uv units: ~1.3 texels
    shifted = np.stack([s[f"shifted_{c}"] for c in "rgb"], 1)[parallax]
    np.testing.assert_allclose(got[parallax], normal_mapped(n0[parallax], t[parallax], shifted),
                               atol=1e-12)  # fmt: skip
    # the maps do tilt the normals: the joints' slopes turn n' well away from N
    assert np.max(np.linalg.norm(got - n0, axis=1)) > 0.5


def _check(cmp) -> None:
    assert cmp.coverage_mismatches == 0
    assert cmp.color_over <= 0.001 * cmp.covered_ours, (cmp.color_max, cmp.color_over)


def test_the_wall_matches_opengl():
    _check(compare(load_scene("wall"), 160, 120))


def test_blinn_phong_under_a_directional_light_takes_the_map_in_opengl_too():
    wall = load_scene("wall")
    meshes = tuple(replace(m, material=replace(m.material, shading="blinn_phong", ambient=0.05))
                   for m in wall.meshes)  # fmt: skip
    scene = replace(wall, meshes=meshes, lights=(Light("directional", (0.6, -0.8, -0.5)),))
    _check(compare(scene, 128, 96))


@pytest.mark.parametrize("trace", ["off", "fragments"])
def test_deferred_equals_forward_on_the_wall(trace):
    scene = load_scene("wall")
    forward = rtgp_lab.render(scene, 64, 48)
    deferred = rtgp_lab.render(scene, 64, 48, trace=trace, deferred=True)
    np.testing.assert_array_equal(deferred.color, forward.color)


def test_the_surface_field_round_trips():
    scene = load_scene("wall")
    again = scene_from_dict(scene_to_dict(scene))
    assert [m.material.surface.kind for m in again.meshes] == ["normal", "bump", "parallax"]
    assert again.meshes[2].material.surface.scale == 0.06
    np.testing.assert_array_equal(rtgp_lab.render(again, 32, 24).color,
                                  rtgp_lab.render(scene, 32, 24).color)  # fmt: skip


MAP = '[mesh.material.surface.map]\ndata = {format = "rgba8", levels = [{width = 1, height = 1, base64 = "gICA/w=="}]}\n'  # noqa: E501
PLANE = '[[mesh]]\nprimitive = "plane"\n[mesh.material]\nshading = "lambert"\n'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (PLANE + '[mesh.material.surface]\nkind = "relief"\n' + MAP,
         "mesh[0].material.surface.kind"),
        (PLANE + '[mesh.material.surface]\nkind = "parallax"\nscale = 2\n' + MAP,
         "mesh[0].material.surface.scale"),
        (PLANE + '[mesh.material.surface]\nkind = "bump"\nstrength = -1\n' + MAP,
         "mesh[0].material.surface.strength"),
        (PLANE + '[mesh.material.surface]\nkind = "normal"\n', "mesh[0].material.surface"),
        ('[[mesh]]\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n[mesh.material]\n'
         'shading = "lambert"\n[mesh.material.surface]\nkind = "normal"\n' + MAP,
         "mesh[0].material.surface"),
    ],
)  # fmt: skip
def test_bad_surfaces_exit_2_writing_nothing(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text('[[light]]\nkind = "directional"\ndirection = [0, -1, 0]\n' + text)
    assert main(["render", str(path), "--size", "8x8", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
