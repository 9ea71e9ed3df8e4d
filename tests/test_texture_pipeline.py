"""Texturing in the pipeline: scene tables, round trip, trace table and OpenGL conformance."""

from __future__ import annotations

import json
import pathlib
import zipfile

import numpy as np
import pytest

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.pipeline.frame import load_trace, render
from rtgp_lab.reference.gl import GLUnavailable
from rtgp_lab.reference.gl_texture import GLSamples, render_textured_gl
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.loader import scene_from_dict, scene_to_dict
from rtgp_lab.scene.model import Camera, Material, MaterialTexture, Mesh, Scene
from rtgp_lab.texture import Sampler, Texture, write_image
from rtgp_lab.trace.schema import TABLES
from rtgp_lab.trace.store import TraceError, read_trace, write_trace
from rtgp_lab.trace.trace import Trace

W, H = 96, 72


def coloured_levels(n: int = 64) -> Texture:
    rng = np.random.default_rng(11)
    count = n.bit_length()
    colours = rng.integers(0, 256, (count, 4)).astype(np.uint8)
    colours[:, 3] = 255
    return Texture.from_levels(
        [np.broadcast_to(colours[k], (n >> k, n >> k, 4)).copy() for k in range(count)]
    )


def checker(n: int = 64) -> Texture:
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    on = ((i // 4 + j // 4) % 2 == 0)[..., None]
    img = np.where(on, np.array([230, 200, 40, 255]), np.array([20, 40, 180, 255]))
    return Texture.from_array(img.astype(np.uint8))


def ground(texture: Texture, sampler: Sampler) -> Scene:
    """A grazing ground plane, uvs repeating 8 × 12 times."""
    pos = np.array([[-20, 0, -60], [20, 0, -60], [20, 0, 2], [-20, 0, 2]], dtype=float)
    uvs = np.array([[0, 0], [8, 0], [8, 12], [0, 12]], dtype=float)
    mat = Material(shading="unlit", texture=MaterialTexture(texture, sampler))
    mesh = Mesh("ground", pos, np.array([[0, 2, 1], [0, 3, 2]]), uvs=uvs, material=mat)
    view = look_at(np.array([0, 2.0, 4]), np.array([0, 0, -10.0]), np.array([0, 1.0, 0]))
    return Scene("ground", Camera(view, perspective(np.radians(60), W / H, 0.1, 100)), (mesh,))


def gl(scene: Scene) -> GLSamples:
    try:
        return render_textured_gl(scene, W, H)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


@pytest.mark.parametrize("name", ["levels", "checker"])
def test_grazing_plane_matches_llvmpipe(name: str) -> None:
    """Coloured mip levels (and a checker), trilinear, lod = llvmpipe: ≥ 99 % within 2/255."""
    tex = coloured_levels() if name == "levels" else checker()
    scene = ground(tex, Sampler(min_filter="linear_mipmap_linear", lod="llvmpipe"))
    frame = render(scene, W, H)
    ref = gl(scene)
    covered = ref.uv[..., 0] != -1
    assert ((frame.prim_id >= 0) == covered).all()
    diff = np.abs(frame.color.astype(int) - ref.color.astype(int)).max(axis=-1)
    assert (diff[covered] <= 2).mean() >= 0.99


def test_texture_samples_table_and_replay(tmp_path: pathlib.Path) -> None:
    """The trace holds one texture_samples row per textured fragment, schema columns, and
    a saved trace reloads and replays to the same table."""
    scene = ground(coloured_levels(), Sampler(min_filter="linear_mipmap_linear"))
    frame = render(scene, W, H, trace="fragments")
    table = frame.trace.table("texture_samples")
    assert set(table) == set(TABLES["texture_samples"])
    assert len(table["frag_id"]) == frame.counters["fragments"]
    assert (table["lam"] > 0).any() and (table["weight"] >= 0).all()
    path = tmp_path / "t.rtgp"
    frame.trace.save(path)
    loaded = Trace.load(path)
    again = render(loaded.scene(), W, H, trace="fragments").trace.table("texture_samples")
    for k, v in table.items():
        np.testing.assert_array_equal(again[k], v)


def test_scene_dict_round_trip_embedded_and_files(tmp_path: pathlib.Path) -> None:
    """to_dict → from_dict → to_dict is exact: embedded texels, image files with sha256."""
    scene = ground(checker(), Sampler(wrap_s="mirrored_repeat", lod_bias=0.25))
    d = scene_to_dict(scene)
    assert scene_to_dict(scene_from_dict(json.loads(json.dumps(d)))) == d
    image = tmp_path / "checker.png"
    write_image(image, checker().levels[0])
    mesh = d["meshes"][0] if "meshes" in d else d["mesh"][0]
    mesh["material"]["texture"] = {"image": str(image), "min_filter": "nearest"}
    from_file = scene_from_dict(d)
    mt = from_file.meshes[0].material.texture
    assert mt is not None and mt.texture.n_levels == 7 and mt.sampler.min_filter == "nearest"
    assert (mt.texture.levels[0] == checker().levels[0]).all()
    d2 = scene_to_dict(from_file)
    assert scene_to_dict(scene_from_dict(d2)) == d2
    # The recorded digest refuses a changed file.
    write_image(image, checker(32).levels[0])
    with pytest.raises(SceneError, match="sha256"):
        scene_from_dict(d2)


def test_toml_levels_and_errors(tmp_path: pathlib.Path) -> None:
    from rtgp_lab.scene.load import load_scene

    tex = coloured_levels(8)
    names = []
    for k, lv in enumerate(tex.levels):
        write_image(tmp_path / f"l{k}.png", lv)
        names.append(f'"l{k}.png"')
    quad = """
[[mesh]]
positions = [[-1,-1,0],[1,-1,0],[1,1,0]]
indices = [[0,1,2]]
uvs = [[0,0],[1,0],[1,1]]
[mesh.material.texture]
"""
    good = tmp_path / "good.toml"
    good.write_text(quad + f"levels = [{', '.join(names)}]\nwrap = 'clamp_to_edge'\n")
    scene = load_scene(good)
    mt = scene.meshes[0].material.texture
    assert mt is not None and mt.texture.n_levels == 4 and mt.sampler.wrap_t == "clamp_to_edge"
    bad = tmp_path / "bad.toml"
    bad.write_text(quad + 'levels = ["l0.png", "l2.png"]\n')
    with pytest.raises(SceneError, match="levels"):
        load_scene(bad)
    bad.write_text(quad + 'image = "l0.png"\nmin_filter = "trilinear"\n')
    with pytest.raises(SceneError, match="min_filter"):
        load_scene(bad)
    # An image wider than llvmpipe's largest texture is refused, naming the file's field.
    write_image(tmp_path / "wide.png", np.zeros((1, 16385, 4), np.uint8))
    bad.write_text(quad + 'image = "wide.png"\n')
    with pytest.raises(SceneError, match=r"image.*at most 16384 texels a side.*16385x1"):
        load_scene(bad)


def test_textured_builtin_matches_llvmpipe() -> None:
    """The ``textured`` scene at 160x120: coverage exact; the trilinear half and the crate
    ≥ 99.9 % within 2/255 of llvmpipe (measured: all within 1/255); the half without
    mipmaps ≥ 99.8 % (measured 99.90 %, 6 of 5840 pixels up to 5/255: it aliases, so where
    GL's float32 uv differs from ours in the last bits a sample can cross a square's edge).
    The crate is magnified and the trilinear half reads every level."""
    from rtgp_lab.scene import builtin_scene

    scene = builtin_scene("textured")
    w, h = 160, 120
    frame = render(scene, w, h, trace="fragments")
    try:
        ref = render_textured_gl(scene, w, h)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")
    covered = ref.uv[..., 0] != -1
    assert ((frame.prim_id >= 0) == covered).all()
    diff = np.abs(frame.color.astype(int) - ref.color.astype(int)).max(axis=-1)
    draw_of_prim = np.concatenate([np.full(len(m.indices), d) for d, m in enumerate(scene.meshes)])
    draw = np.where(covered, draw_of_prim[np.maximum(frame.prim_id, 0)], -1)
    for d, share in enumerate((0.999, 0.998, 0.999)):
        assert (diff[draw == d] <= 2).mean() >= share, scene.meshes[d].name
    t = frame.trace.table("texture_samples")
    crate = t["draw_id"] == 2
    assert t["magnified"][crate].mean() > 0.8
    assert set(np.unique(t["level_a"][t["draw_id"] == 0])) == set(range(7))
    assert (t["level_a"][t["draw_id"] == 1] == 0).all()  # no mipmaps: level 0, any λ
    assert t["lam"][t["draw_id"] == 1].max() > 6


def test_an_unfiltered_textured_trace_derives_sample_ids_and_colours(tmp_path: pathlib.Path):
    """Four unlit draws side by side: untextured; RGBA8 (the kernel's texture_samples); EWA
    and float32 textures (the recording driver's). The unfiltered trace stores neither its
    samples' frag_id and draw_id nor its float colours; derived, rendered or loaded, they
    equal what the trace filtered by an ROI of the whole frame stores, bit for bit, and
    every texture_samples column has its schema dtype. A file that lost a sample row is
    corrupt, by name."""
    base = ground(coloured_levels(), Sampler(min_filter="linear_mipmap_linear"))
    m = base.meshes[0]
    float_tex = Texture.from_array(np.linspace(0, 1, 32 * 32 * 4, dtype=np.float32)
                                   .reshape(32, 32, 4))  # fmt: skip
    textures = (None, m.material.texture,
                MaterialTexture(checker(), Sampler(min_filter="linear_mipmap_linear",
                                                   max_anisotropy=8.0)),
                MaterialTexture(float_tex, Sampler()))  # fmt: skip
    meshes = tuple(
        Mesh(f"ground{k}", m.positions / [4, 1, 1] + [10 * k - 15, 0, 0], m.indices, uvs=m.uvs,
             colors=np.array([[1, 0.5, 0.25, 1], [0.5, 1, 1, 0.75]] * 2),
             material=Material(shading="unlit", texture=t))
        for k, t in enumerate(textures)
    )  # fmt: skip
    scene = Scene("four grounds", base.camera, meshes)
    frame = render(scene, W, H, trace="fragments")
    whole = render(scene, W, H, trace="fragments", roi=(0, 0, W, H)).trace
    f_stored, s_stored = whole.table("fragments"), whole.table("texture_samples")
    assert set(np.unique(s_stored["draw_id"]).tolist()) == {1, 2, 3}
    path = tmp_path / "t.npz"
    frame.trace.save(path)
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    assert "texture_samples/u.npy" in names
    assert not {"texture_samples/frag_id.npy", "texture_samples/draw_id.npy",
                "fragments/color_r.npy"} & names  # fmt: skip
    for trace in (frame.trace, load_trace(path)):
        f, s = trace.table("fragments"), trace.table("texture_samples")
        for column in TABLES["texture_samples"]:
            assert s[column].dtype == TABLES["texture_samples"][column][0], column
            np.testing.assert_array_equal(s[column], s_stored[column], err_msg=column)
        for c in "rgba":
            assert f[f"color_{c}"].dtype == np.float64
            np.testing.assert_array_equal(f[f"color_{c}"], f_stored[f"color_{c}"])
    meta, tables = read_trace(path)
    tables["texture_samples"] = {k: v[1:] for k, v in tables["texture_samples"].items()}
    write_trace(tmp_path / "short.npz", meta, tables)
    with pytest.raises(TraceError, match=r"table 'texture_samples' holds .* corrupt"):
        load_trace(tmp_path / "short.npz").table("texture_samples")["frag_id"]
    # Without its samples at all, the textured draws' colours cannot be derived.
    del tables["texture_samples"]
    write_trace(tmp_path / "no_samples.npz", meta, tables)
    with pytest.raises(TraceError, match=r"no texture_samples .* corrupt"):
        load_trace(tmp_path / "no_samples.npz").table("fragments")["color_r"]
