"""Environment mapping drawn through the pipeline (pipeline/environment.py) against closed
forms and OpenGL (Mesa llvmpipe):

* ``material.environment`` is read, written back, and bad values name their field (the CLI
  says so in one line, exit 2, nothing written);
* per fragment the trace's r is the mirror of −v about n (reflect: r·n = v·n and r + v ∥ n)
  or obeys Snell's law (refract: |r × n| = |v × n| / ior, r on the far side), its face is the
  major axis of r (Table 8.19) and (s, t) its face coordinates; a mirror's colour is the
  sampled texel, a mixed one (1 − mix)·c + mix·env;
* a sphere map (mode sphere): the eye-space mirror direction and GL's sphere-map (s, t),
  and the same picture as the cube map within 1 LSB on 99 % of the ball;
* traced and untraced frames are bit-identical; the debugger's formula panel shows the lookup;
* ``rtgp compare`` on both built-in scenes (seamless, and the refraction one without
  seamless filtering): coverage exact, colour within 1 LSB on >= 99.9 % of the pixels;
  and on the ``wall`` with an environment beside its texture and surface maps (each sampler
  on its own texture unit).

These fail, not skip, without the OpenGL reference.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rtgp_lab.cli import main
from rtgp_lab.gi.cubemap import FACE_NAMES
from rtgp_lab.pipeline.frame import render
from rtgp_lab.reference.compare import compare
from rtgp_lab.scene import SceneError, builtin_scene, load_scene, scene_from_dict, scene_to_dict
from rtgp_lab.scene.model import MaterialEnvironment
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.model import DebuggerModel

W, H = 96, 72


def sphere_scene(environment: dict) -> dict:
    """An environment-mapped unlit icosphere in front of a perspective camera."""
    camera = {"eye": [0.0, 0.0, 3.0], "target": [0.0, 0.0, 0.0], "fovy": 50.0,
              "aspect": W / H, "near": 0.1, "far": 10.0}  # fmt: skip
    material = {"shading": "unlit", "environment": environment}
    mesh = {"name": "ball", "primitive": "icosphere", "subdivisions": 3, "radius": 1.0,
            "normals": "auto", "material": material}  # fmt: skip
    return {"camera": camera, "mesh": [mesh]}


def environment_table(frame):
    t = frame.trace.table("environment_samples")
    return {k: np.asarray(v) for k, v in t.items()}


def test_fields_are_read_and_written_back() -> None:
    fields = {"map": "checker", "size": 16, "mode": "refract", "ior": 1.33, "mix": 0.25,
              "seamless": False}  # fmt: skip
    me = scene_from_dict(sphere_scene(fields)).meshes[0].material.environment
    assert me == MaterialEnvironment("checker", 16, "refract", 1.33, 0.25, False)
    again = scene_from_dict(scene_to_dict(scene_from_dict(sphere_scene(fields))))
    assert again.meshes[0].material.environment == me
    assert scene_from_dict(sphere_scene({"map": "sky"})).meshes[0].material.environment == (
        MaterialEnvironment("sky"))  # fmt: skip
    s = builtin_scene("environment_refract")
    back = scene_from_dict(scene_to_dict(s))
    assert [m.material.environment for m in back.meshes] == [
        m.material.environment for m in s.meshes]  # fmt: skip


@pytest.mark.parametrize(
    "environment, path, expected",
    [
        ({}, "mesh[0].material.environment.map", "this key is required"),
        ({"map": "forest"}, "mesh[0].material.environment.map", "one of 'sky'"),
        ({"map": "sky", "mode": "glass"}, "mesh[0].material.environment.mode", "'sphere'"),
        ({"map": "sky", "size": 0}, "mesh[0].material.environment.size", "[1, 1024]"),
        ({"map": "sky", "ior": 0.9}, "mesh[0].material.environment.ior", "[1, 4]"),
        ({"map": "sky", "ior": float("nan")}, "mesh[0].material.environment.ior", "[1, 4]"),
        ({"map": "sky", "mix": 1.5}, "mesh[0].material.environment.mix", "[0, 1]"),
        ({"map": "sky", "seamless": 1}, "mesh[0].material.environment.seamless", "boolean"),
        ({"map": "sky", "lod": 1}, "mesh[0].material.environment.lod", "one of the"),
    ],
)  # fmt: skip
def test_bad_fields_name_the_field(environment: dict, path: str, expected: str) -> None:
    with pytest.raises(SceneError) as caught:
        scene_from_dict(sphere_scene(environment))
    assert caught.value.path == path
    assert expected in caught.value.expected


def test_cli_refuses_a_bad_environment_in_one_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[[mesh]]\nprimitive = "cube"\n[mesh.material]\n'
                   'environment = { map = "sky", ior = 0.5 }\n')  # fmt: skip
    out = tmp_path / "o"
    assert main(["render", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "environment.ior" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_reflected_vectors_faces_and_colours_in_the_trace() -> None:
    """The mirror law, the major axis and the face coordinates per fragment, and the
    fragment's colour the sampled texel (mix 1); untraced output is bit-identical."""
    scene = scene_from_dict(sphere_scene({"map": "checker", "size": 16}))
    frame = render(scene, W, H, trace="fragments")
    t = environment_table(frame)
    n, v, r = (np.column_stack([t[f"{p}_{c}"] for c in "xyz"]) for p in ("n", "v", "dir"))
    assert len(r) > 1000
    assert np.allclose(np.linalg.norm(n, axis=1), 1) and np.allclose(np.linalg.norm(v, axis=1), 1)
    assert np.allclose(np.sum(r * n, axis=1), np.sum(v * n, axis=1), atol=1e-12)
    assert np.allclose(np.cross(r + v, n), 0, atol=1e-12)
    # Table 8.19: the major axis (ties aside), its sign, and s = ½(sc/|ma| + 1).
    a = np.abs(r)
    clear = np.sort(a, axis=1)[:, 2] > np.sort(a, axis=1)[:, 1] + 1e-9
    axis = np.argmax(a, axis=1)
    face = 2 * axis + (r[np.arange(len(r)), axis] < 0)
    assert np.array_equal(t["face"][clear], face[clear])
    assert len(set(t["face"].tolist())) >= 5  # a sphere sees (almost) every face
    on_z = clear & (face == 4)  # +z: sc = r_x, tc = −r_y, ma = r_z
    assert on_z.sum() > 100
    assert np.allclose(t["s"][on_z], 0.5 * (r[on_z, 0] / r[on_z, 2] + 1), atol=1e-6)
    assert np.allclose(t["t"][on_z], 0.5 * (-r[on_z, 1] / r[on_z, 2] + 1), atol=1e-6)
    assert {FACE_NAMES[k] for k in t["face"]} <= set(FACE_NAMES)
    color = frame.trace.table("fragments")["color_r"]
    frag = {int(k): i for i, k in enumerate(frame.trace.table("fragments")["frag_id"])}
    rows = np.array([frag[int(k)] for k in t["frag_id"]])
    assert np.array_equal(np.asarray(color)[rows], t["r"])
    plain = render(scene, W, H)
    assert np.array_equal(plain.color, frame.color)


def test_refraction_obeys_snell_and_a_mix_is_linear() -> None:
    """refract: |r × n| = |v × n| / ior with r going into the surface (r·n < 0); a material
    with mix m shows (1 − m)·colour + m·env in its fragments' colour."""
    ior, m = 1.5, 0.3
    d = sphere_scene({"map": "sky", "size": 16, "mode": "refract", "ior": ior, "mix": m})
    d["mesh"][0]["material"]["color"] = [0.2, 0.4, 0.6, 1.0]
    frame = render(scene_from_dict(d), W, H, trace="fragments")
    t = environment_table(frame)
    n, v, r = (np.column_stack([t[f"{p}_{c}"] for c in "xyz"]) for p in ("n", "v", "dir"))
    assert np.allclose(np.linalg.norm(r, axis=1), 1)
    sin_i, sin_t = np.linalg.norm(np.cross(v, n), axis=1), np.linalg.norm(np.cross(r, n), axis=1)
    assert np.allclose(sin_t, sin_i / ior, atol=1e-12)
    assert np.all(np.sum(r * n, axis=1) < 0)
    fr = frame.trace.table("fragments")
    frag = {int(k): i for i, k in enumerate(fr["frag_id"])}
    rows = np.array([frag[int(k)] for k in t["frag_id"]])
    for c, base in zip("rgb", (0.2, 0.4, 0.6), strict=True):
        assert np.allclose(np.asarray(fr[f"color_{c}"])[rows], (1 - m) * base + m * t[c],
                           atol=1e-12)  # fmt: skip


def test_a_sphere_map_shows_what_the_cube_map_does() -> None:
    """mode sphere: r is the eye-space mirror direction (the view's rotation of the world
    one), (s, t) = (r_x/m + ½, r_y/m + ½) with m = 2√(r_x² + r_y² + (r_z + 1)²), no face; and
    the ball looks like the cube-mapped one: within 1 LSB on 99 % of its pixels (the sun's
    and the horizon's edges differ, two samplings of one environment)."""
    sphere = scene_from_dict(sphere_scene({"map": "sky", "size": 64, "mode": "sphere"}))
    cube = scene_from_dict(sphere_scene({"map": "sky", "size": 64}))
    a, b = render(sphere, W, H, trace="fragments"), render(cube, W, H, trace="fragments")
    ta, tb = environment_table(a), environment_table(b)
    assert np.array_equal(ta["frag_id"], tb["frag_id"]) and np.all(ta["face"] == -1)
    r = np.column_stack([ta[f"dir_{c}"] for c in "xyz"])
    world = np.column_stack([tb[f"dir_{c}"] for c in "xyz"])
    rotation = sphere.camera.view_from_world[:3, :3]
    assert np.allclose(r, world @ rotation.T, atol=1e-12)
    m = 2 * np.sqrt(r[:, 0] ** 2 + r[:, 1] ** 2 + (r[:, 2] + 1) ** 2)
    assert np.allclose(ta["s"], r[:, 0] / m + 0.5) and np.allclose(ta["t"], r[:, 1] / m + 0.5)
    covered = a.prim_id >= 0
    diff = np.abs(a.color.astype(np.int64) - b.color.astype(np.int64)).max(axis=-1)[covered]
    assert covered.sum() > 2000 and (diff <= 1).mean() >= 0.99


@pytest.mark.parametrize(
    "name, seamless", [("environment_reflect", True), ("environment_refract", True),
                       ("environment_refract", False)],
)  # fmt: skip
def test_compare_on_the_environment_scenes(name: str, seamless: bool) -> None:
    """rtgp compare's gates, and colour within 1 LSB on >= 99.9 % of the pixels."""
    scene = builtin_scene(name)
    if not seamless:
        meshes = tuple(replace(m, material=replace(
            m.material, environment=replace(m.material.environment, seamless=False)))
            for m in scene.meshes)  # fmt: skip
        scene = replace(scene, meshes=meshes)
    cmp = compare(scene, 160, 120)
    assert cmp.within_tolerance, cmp.failures
    assert cmp.coverage_mismatches == 0 and cmp.prim_mismatches == 0
    diff = np.abs(cmp.ours.astype(np.int64) - cmp.opengl.astype(np.int64)).max(axis=-1)
    assert (diff <= 1).mean() >= 0.999


@pytest.mark.parametrize("mode", ["reflect", "sphere"])
def test_a_surface_mapped_textured_wall_takes_an_environment_too(mode: str) -> None:
    """One draw with a texture (unit 0), a normal, bump or parallax map (unit 1) and a cube
    map (unit 2) or sphere map (unit 3): llvmpipe draws it (a shared unit is a GL error) and
    rtgp compare's gates hold with half the environment mixed in."""
    wall = load_scene("wall")
    env = MaterialEnvironment("sky", 16, mode, 1.5, 0.5, True)
    meshes = tuple(replace(m, material=replace(m.material, environment=env))
                   for m in wall.meshes)  # fmt: skip
    assert all(m.material.texture is not None and m.material.surface is not None
               for m in meshes)  # fmt: skip
    cmp = compare(replace(wall, meshes=meshes), W, H)
    assert cmp.within_tolerance, cmp.failures
    assert cmp.coverage_mismatches == 0 and cmp.color_over <= 0.001 * cmp.covered_ours
    plain = render(wall, W, H).color.astype(np.int64)
    assert (np.abs(cmp.ours.astype(np.int64) - plain).max(axis=-1) > 2).mean() > 0.5


def test_formula_panel_shows_the_lookup() -> None:
    """The debugger's formula panel lists n, v, r, the face and (s, t) of a mirror fragment,
    as the environment_samples table holds them."""
    scene = scene_from_dict(sphere_scene({"map": "checker", "size": 16}))
    trace = render(scene, W, H, trace="fragments").trace
    table = trace.table("environment_samples")
    model = DebuggerModel(FrameData.from_trace(trace, "ball"))
    r = len(table["frag_id"]) // 2
    model.select(Selection("frag", int(table["frag_id"][r])))
    text = explain(model).plain
    assert "environment checker 16² · reflect · mix 1" in text
    assert f"face {FACE_NAMES[int(table['face'][r])]}" in text
    assert f"{float(table['dir_x'][r]):.4f}" in text and f"{float(table['s'][r]):.4f}" in text
