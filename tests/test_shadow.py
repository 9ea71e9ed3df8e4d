"""Shadow maps (pipeline/shadow.py): hard shadows against ray-traced truth on random scenes,
the built-in shadow scenes against OpenGL (sampler2DShadow, NEAREST and LINEAR), the depth
pass's polygon offset against its closed form, the passes as trace sections, and bad
shadow tables."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.pipeline.shadow import MRD_D24
from rtgp_lab.reference.compare import compare
from rtgp_lab.scene import load_scene
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.study.shadow_bias import classify
from rtgp_lab.trace.schema import SCHEMA_VERSION


def _hidden_scene(seed: int, **shadow) -> rtgp_lab.Scene:
    """A floor with three to five boxes at random places, heights and turns, under a
    directional light from a random direction 45 to 80 degrees up."""
    rng = np.random.default_rng(seed)
    lambert = {"shading": "lambert", "ambient": 0.0}
    meshes = [{"name": "floor", "primitive": "plane", "size": [10.0, 10.0], "material": lambert}]
    for k in range(int(rng.integers(3, 6))):
        s = float(rng.uniform(0.4, 1.2))
        x, z = (float(v) for v in rng.uniform(-3.0, 3.0, 2))
        meshes.append({"name": f"box{k}", "primitive": "cube", "size": s,
                       "rotate": [0.0, 1.0, 0.0, float(rng.uniform(0.0, 90.0))],
                       "translate": [x, float(rng.uniform(s / 2, 3.0)), z],
                       "material": lambert})  # fmt: skip
    up, around = np.radians(rng.uniform(45.0, 80.0)), rng.uniform(0.0, 2 * np.pi)
    direction = [float(np.cos(up) * np.cos(around)), float(-np.sin(up)),
                 float(np.cos(up) * np.sin(around))]  # fmt: skip
    return load_scene({
        "name": f"hidden {seed}",
        "camera": {"eye": [0.0, 8.0, 8.0], "target": [0.0, 0.0, 0.0], "fovy": 50.0,
                   "near": 0.5, "far": 40.0},
        "state": {"cull": "back"},
        "light": [{"kind": "directional", "direction": direction,
                   "shadow": {"size": 256, **shadow}}],
        "mesh": meshes,
    })  # fmt: skip


@settings(max_examples=3)
@given(st.integers(0, 2**32 - 1))
def test_hard_shadow_matches_ray_traced_truth_away_from_edges(seed):
    scene = _hidden_scene(seed, normal_offset=1.0)
    frame = rtgp_lab.render(scene, 256, 192, trace="fragments")
    c = classify(scene, frame)
    far = ~c.near_edge(2.0)
    assert far.sum() > 0.8 * len(far)  # most of the frame is tested
    assert (~c.truth_lit[far]).sum() > 50  # and some of it is in shadow
    wrong = far & (c.ours_lit != c.truth_lit)
    assert not wrong.any(), (c.pixel[wrong][:5], c.visibility[wrong][:5])


@pytest.mark.parametrize("name", ["shadow_floor", "shadow_spot"])
def test_builtin_shadow_scenes_match_opengl(name):
    """shadow_floor compares with GL_NEAREST, shadow_spot with GL_LINEAR."""
    cmp = compare(load_scene(name), 320, 240)
    assert cmp.coverage_mismatches == 0
    assert cmp.color_over <= 0.001 * cmp.covered_ours, (cmp.color_max, cmp.color_over)


def test_shadowed_and_lit_pixels_differ_by_the_light_term():
    """The lighting table's shadow column is the shadow table's visibility, and a fully
    shadowed sample contributes nothing."""
    frame = rtgp_lab.render(load_scene("shadow_floor"), 160, 120, trace="fragments")
    lighting, shadow = frame.trace.table("lighting"), frame.trace.table("shadow")
    rows = lighting["light"] == 0
    assert np.array_equal(lighting["frag_id"][rows], shadow["frag_id"])
    assert np.array_equal(lighting["shadow"][rows], shadow["visibility"])
    dark = shadow["visibility"] == 0
    assert dark.any() and (~dark).any()
    for c in "rgb":
        assert np.all(lighting[f"contribution_{c}"][rows][dark] == 0)
    # the nearest filter's one tap: the verdict is the comparison it records
    assert np.array_equal(shadow["compared"] <= shadow["stored"], shadow["visibility"] == 1)


def test_depth_pass_polygon_offset_is_factor_dz_plus_units_r():
    """The floor's depth in the pass: each merge depth is the fragment's z moved by
    factor·max(|∂z/∂x|, |∂z/∂y|) + units·r, with the plane's slopes fitted by least squares
    to the pass's own fragments."""
    scene = load_scene("shadow_floor")
    frame = rtgp_lab.render(scene, 64, 48, trace="fragments")
    depth_pass = frame.trace.passes[0]
    factor, units = scene.lights[0].shadow.slope_bias
    assert depth_pass.meta["polygon_offset"] == [factor, units]
    f, m = depth_pass.table("fragments"), depth_pass.table("merge")
    floor = f["prim_id"] == 0
    a = np.stack([f["x"][floor] + 0.5, f["y"][floor] + 0.5, np.ones(floor.sum())], 1)
    (dzdx, dzdy, _), *_ = np.linalg.lstsq(a, f["z"][floor].astype(np.float64), rcond=None)
    expected = f["z"][floor] + factor * max(abs(dzdx), abs(dzdy)) + units * MRD_D24
    assert np.abs(m["depth"][floor] * MRD_D24 - expected).max() < 2 * MRD_D24


def test_passes_are_trace_sections_saved_and_loaded_exactly(tmp_path):
    scene = load_scene("shadow_spot")
    a = rtgp_lab.render(scene, 64, 48, trace="fragments").trace
    a.save(tmp_path / "a.npz")
    rtgp_lab.render(scene, 64, 48, trace="fragments").trace.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    b = rtgp_lab.load_trace(tmp_path / "a.npz")
    assert len(b.passes) == 1 and b.passes[0].width == 512
    for name in ("fragments", "merge"):
        for column in ("x", "y", "depth") if name == "merge" else ("x", "prim_id", "z"):
            assert np.array_equal(a.passes[0].table(name)[column],
                                  b.passes[0].table(name)[column])  # fmt: skip
    # a pixel of the depth pass replays from the loaded file as drawn
    x, y = int(a.passes[0].table("merge")["x"][0]), int(a.passes[0].table("merge")["y"][0])
    history = b.passes[0].pixel_history(x, 511 - y)
    assert history and history[0].piece_id == int(a.passes[0].table("fragments")["piece_id"][0])
    assert b.summary()["passes"][0]["width"] == 512


@pytest.mark.parametrize(
    "shadow, field",
    [
        ({"size": 0}, "light[0].shadow.size"),
        ({"size": 100000}, "light[0].shadow.size"),
        ({"size": 64, "filter": "gaussian"}, "light[0].shadow.filter"),
        ({"size": 64, "kernel": -3}, "light[0].shadow.kernel"),
        ({"size": 64, "bias": float("nan")}, "light[0].shadow.bias"),
        ({"size": 64, "wobble": 1}, "light[0].shadow.wobble"),
        ({"bias": 0.1}, "light[0].shadow.size"),
    ],
)
def test_bad_shadow_tables_name_the_field(shadow, field):
    scene = {"name": "bad", "light": [{"kind": "directional", "direction": [0, -1, 0],
                                       "shadow": shadow}], "mesh": []}  # fmt: skip
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]")):
        load_scene(scene)


def test_shadow_on_a_point_light_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('name = "s"\n[[light]]\nkind = "point"\nposition = [0, 1, 0]\n'
                    "shadow = { size = 64 }\n")  # fmt: skip
    assert main(["render", str(path), "--size", "8x8", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "light[0].shadow" in err and "directional and spot" in err and "\n" not in err
    assert not (tmp_path / "o").exists()


def test_shadow_bias_study_charts_acne_and_peter_panning(tmp_path, capsys):
    from rtgp_lab.study.shadow_bias import ShadowBiasSettings, run

    settings = ShadowBiasSettings(width=96, height=72, factors=(0.0, 2.0, 64.0), biases=(0.0,),
                                  offsets=(1.0,), sizes=(64,), repeats=1)  # fmt: skip
    result = run(tmp_path, settings)
    assert (tmp_path / "shadow_bias.png").stat().st_size > 0
    text = capsys.readouterr().out
    assert "slope-scaled bias, per filter" in text  # the chart drawn in characters
    for points in result["slope"].values():
        no_bias, some, far_too_much = points
        assert no_bias["acne"] > 0.3 and no_bias["fails"]  # acne without bias
        assert some["acne"] < 0.01 and some["peter"] < some["acne"] + 0.01
        assert far_too_much["peter"] > 0.05 and far_too_much["fails"]  # peter-panning
    assert result["normal"][0]["acne"] < 0.01  # a normal offset of one texel cures it too


def test_old_versions_and_stray_pass_members_are_refused(tmp_path):
    """A version-4 file (before passes) says which version this reads; a pass member that
    belongs to no pass in meta.json is named."""
    import io
    import json
    import zipfile

    from rtgp_lab.trace.store import TraceError

    path = tmp_path / "a.npz"
    rtgp_lab.render(load_scene("shadow_spot"), 16, 12, trace="counters").trace.save(path)

    def rewrite(target, meta_change=None, extra=None):
        with zipfile.ZipFile(path) as src, zipfile.ZipFile(target, "w") as dst:
            for info in src.infolist():
                data = src.read(info.filename)
                if info.filename == "meta.json" and meta_change is not None:
                    meta = json.loads(data)
                    meta_change(meta)
                    data = json.dumps(meta).encode()
                dst.writestr(info.filename, data)
            for name, data in (extra or {}).items():
                dst.writestr(name, data)

    old = tmp_path / "old.npz"
    rewrite(old, lambda m: m.update(schema_version=4))
    with pytest.raises(
        TraceError, match=rf"schema version 4 is not supported .*reads version {SCHEMA_VERSION}"
    ):
        rtgp_lab.load_trace(old)
    stray = tmp_path / "stray.npz"
    column = io.BytesIO()
    np.save(column, np.zeros(2, np.int32))
    rewrite(stray, extra={"passes/3/merge/x.npy": column.getvalue()})
    with pytest.raises(TraceError, match=r"passes/3/merge.*belongs to no pass"):
        rtgp_lab.load_trace(stray)
