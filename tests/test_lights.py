"""Lights (shading/lights.py) and BRDF shading in the pipeline (pipeline/lighting.py).

Oracles: the closed forms of one Lambert point under one light (ρ·I·cos θ/d², the cone's
smoothstep written out), the legacy Lambert shader of pipeline/shade.py (an independent
implementation of the same equation), a far area light against the point light it tends
to, and the trace's own terms recombined (D·F·G/(4 n·l n·v), Σ contributions = colour).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.pipeline.frame import RenderError
from rtgp_lab.pipeline.lighting import shade_brdf
from rtgp_lab.pipeline.shade import DrawShading, lit_color
from rtgp_lab.scene import Light, Material, load_scene
from rtgp_lab.scene.loader import scene_from_dict, scene_to_dict

LAMBERT = Material(shading="lambert", ambient=0.0)
UP = np.array([[0.0, 1.0, 0.0]])
ORIGIN = np.zeros((1, 3))
EYE = np.array([0.0, 5.0, 5.0])
WHITE = np.array([[0.5, 0.5, 0.5, 1.0]])


def _lambert(light: Light, normal=UP, position=ORIGIN) -> np.ndarray:
    rgba, _, _ = shade_brdf(LAMBERT, "lambert", WHITE, normal, position, [light], EYE)
    return rgba[0, :3]


@pytest.mark.parametrize("d", [0.5, 2.0, 7.0])
def test_inverse_square_and_clq_attenuation(d):
    square = Light("point", (0.0, d, 0.0), intensity=3.0, attenuation=(0.0, 0.0, 1.0))
    np.testing.assert_allclose(_lambert(square), 0.5 * 3.0 / d**2, rtol=1e-12)
    clq = Light("point", (0.0, d, 0.0), intensity=3.0, attenuation=(1.0, 0.5, 0.25))
    np.testing.assert_allclose(_lambert(clq), 0.5 * 3.0 / (1 + 0.5 * d + 0.25 * d * d),
                               rtol=1e-12)  # fmt: skip


def test_lambert_brdf_equals_the_legacy_lambert_shader():
    # (the BRDF is 0 for a fragment whose normal faces away from the eye, the legacy
    # shader ignores v: the normals here face the eye)
    rng = np.random.default_rng(3)
    x = rng.normal(size=(50, 3))
    n = rng.normal(size=(50, 3))
    n = np.where((np.sum(n * (EYE - x), axis=1) < 0)[:, None], -n, n)
    base = np.c_[rng.random((50, 3)), np.ones(50)]
    lights = [Light("point", (1.0, 2.0, 3.0), intensity=0.7), Light("directional", (0, -1, 1))]
    m = Material(shading="lambert", ambient=0.1)
    legacy = lit_color(DrawShading.of(m, "lambert"), n, x, base, lights, EYE)
    brdf, _, _ = shade_brdf(m, "lambert", base, n, x, lights, EYE)
    np.testing.assert_allclose(brdf, legacy, rtol=1e-12, atol=1e-15)


def test_spot_cone_smoothstep():
    inner, outer = 20.0, 30.0
    spot = Light("spot", (0.0, 1.0, 0.0), direction=(0.0, -1.0, 0.0), inner=inner, outer=outer,
                 attenuation=(1.0, 0.0, 0.0))  # fmt: skip

    def at(angle: float) -> float:  # a floor point seen from the spot at ``angle``
        p = np.array([[math.tan(math.radians(angle)), 0.0, 0.0]])
        l = np.array([0.0, 1.0, 0.0]) - p[0]
        cos_r = l[1] / np.linalg.norm(l)
        return float(_lambert(spot, position=p)[0]) / (0.5 * cos_r)

    assert at(0.0) == pytest.approx(1.0, rel=1e-12)
    assert at(19.0) == pytest.approx(1.0, rel=1e-12)
    assert at(31.0) == 0.0
    c_in, c_out = math.cos(math.radians(inner)), math.cos(math.radians(outer))
    angle = math.degrees(math.acos(0.5 * (c_in + c_out)))  # t = ½ in cos: smoothstep = ½
    assert at(angle) == pytest.approx(0.5, rel=1e-9)
    t = (math.cos(math.radians(25.0)) - c_out) / (c_in - c_out)
    assert at(25.0) == pytest.approx(t * t * (3 - 2 * t), rel=1e-9)


@pytest.mark.parametrize("shape", ["rect", "sphere"])
def test_far_area_light_tends_to_the_point_light(shape):
    d = 40.0
    area = Light("area", (0.0, d, 0.0), intensity=5.0, direction=(0.0, -1.0, 0.0),
                 shape=shape, size=(1.0, 0.5), radius=0.5, samples=256)  # fmt: skip
    point = Light("point", (0.0, d, 0.0), intensity=5.0, attenuation=(0.0, 0.0, 1.0))
    np.testing.assert_allclose(_lambert(area), _lambert(point), rtol=2e-3)


def test_area_light_softens_the_terminator():
    # A surface facing away from the light's centre by 95°: a point light leaves it dark,
    # a sphere light of radius 1 at distance 2 still reaches it (part of it is above the
    # horizon): the soft edge.
    normal = np.array([[math.cos(math.radians(95.0)), math.sin(math.radians(95.0)), 0.0]])
    sphere = Light("area", (2.0, 0.0, 0.0), shape="sphere", radius=1.0, samples=256)
    point = Light("point", (2.0, 0.0, 0.0), attenuation=(0.0, 0.0, 1.0))
    assert _lambert(point, normal)[0] == 0.0
    assert _lambert(sphere, normal)[0] > 0.002


def test_hemisphere_light_mixes_ground_and_sky():
    sky = Light("hemisphere", (0.0, 1.0, 0.0), color=(0.2, 0.4, 0.8), ground=(0.1, 0.0, 0.0))
    np.testing.assert_allclose(_lambert(sky, UP), 0.5 * np.array([0.2, 0.4, 0.8]), rtol=1e-12)
    np.testing.assert_allclose(_lambert(sky, -UP), [0.05, 0.0, 0.0], rtol=1e-12)
    side = np.array([[1.0, 0.0, 0.0]])
    np.testing.assert_allclose(_lambert(sky, side), 0.25 * np.array([0.3, 0.4, 0.8]), rtol=1e-12)


def test_traced_terms_recompose_the_fragment_colour():
    scene = load_scene("spheres")
    frame = rtgp_lab.render(scene, 48, 36, trace="fragments")
    t = frame.trace.table("lighting")
    frags = frame.trace.table("fragments")
    sky_rows = t["light"] == 2  # the hemisphere: a row per fragment, no BRDF evaluation
    assert frame.counters["brdf_evaluations"] == len(t["frag_id"]) - sky_rows.sum()
    ggx = t["D"] > 0
    spec = t["D"] * t["F_r"] * t["G"] / (4.0 * t["n_dot_l"] * t["n_dot_v"])
    np.testing.assert_allclose(t["specular_r"][ggx], spec[ggx], rtol=1e-9)
    lit = t["n_dot_l"] > 0
    assert np.all(t["contribution_r"][~lit & ~sky_rows] == 0.0)
    # colour = Σ contributions + the hemisphere's ambient (ambient k_a = 0 in this scene)
    i = int(np.flatnonzero(frags["draw_id"] == 1)[0]) if "draw_id" in frags else 0
    fid = frags["frag_id"][i]
    rows = t["frag_id"] == fid
    n = np.array([t["n_x"][rows][0], t["n_y"][rows][0], t["n_z"][rows][0]])
    base = np.array(scene.meshes[int(t["draw_id"][rows][0])].material.color[:3])
    sky = scene.lights[2]
    hemi = base * np.asarray(sky.ground) + base * (0.5 * (1 + n[1])) * (
        np.asarray(sky.color) - np.asarray(sky.ground)
    )
    np.testing.assert_allclose([t[f"contribution_{c}"][rows & sky_rows][0] for c in "rgb"],
                               hemi, rtol=1e-12)  # fmt: skip
    total = np.array([t[f"contribution_{c}"][rows].sum() for c in "rgb"])
    np.testing.assert_allclose([frags[f"color_{c}"][i] for c in "rgb"], total, rtol=1e-9)


@pytest.mark.parametrize("name", ["spheres", "ward", "area"])
def test_streamed_and_recorded_frames_agree(name):
    scene = load_scene(name)
    off = rtgp_lab.render(scene, 40, 30)
    traced = rtgp_lab.render(scene, 40, 30, trace="fragments")
    np.testing.assert_array_equal(off.color, traced.color)
    assert off.counters["brdf_evaluations"] == traced.counters["brdf_evaluations"]
    again = scene_from_dict(scene_to_dict(scene))
    np.testing.assert_array_equal(rtgp_lab.render(again, 40, 30).color, off.color)


def test_gouraud_under_a_spot_light_is_a_clear_error():
    scene = load_scene("spheres")
    from dataclasses import replace

    mesh = replace(scene.meshes[0], material=Material(shading="gouraud"))
    bad = replace(scene, meshes=(mesh,))
    with pytest.raises(RenderError, match="gouraud shading lights with directional"):
        rtgp_lab.render(bad, 8, 8)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[[light]]\nkind = "laser"\n', "light[0].kind"),
        ('[[light]]\nkind = "point"\nposition = [0, 1, 0]\nintensity = -1\n',
         "light[0].intensity"),
        ('[[light]]\nkind = "spot"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\n'
         "inner = 30\nouter = 10\n", "light[0].outer"),
        ('[[mesh]]\nprimitive = "cube"\n[mesh.material]\nshading = "glossy"\n',
         "mesh[0].material.shading"),
        ('[[mesh]]\nprimitive = "cube"\n[mesh.material]\nshading = "ggx"\nroughness = 2\n',
         "mesh[0].material.roughness"),
    ],
)  # fmt: skip
def test_bad_lights_and_materials_exit_2_writing_nothing(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["render", str(path), "--size", "8x8", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
