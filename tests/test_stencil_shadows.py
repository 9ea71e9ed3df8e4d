"""Stencil shadows: two-sided stencil and colour masks against llvmpipe, shadow volumes
against ray-traced truth, planar shadows blended once, and the bad casters and fields."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rtgp_lab.cli import main
from rtgp_lab.geometry.planar_shadow import plane_from_point_normal, shadow_matrix
from rtgp_lab.geometry.shadow_volume import (
    ShadowVolumeError,
    check_closed,
    homogeneous_light,
    shadow_volume,
)
from rtgp_lab.pipeline.frame import render
from rtgp_lab.reference.compare import compare
from rtgp_lab.reference.gl import render_gl
from rtgp_lab.scene import SceneError, scene_from_dict, scene_to_dict, shadows
from rtgp_lab.scene.builtin import builtin_scene
from rtgp_lab.scene.meshes import cube
from rtgp_lab.scene.model import STENCIL_FUNCS, STENCIL_OPS

W, H = 160, 120


# --- two-sided stencil and colour masks, against OpenGL --------------------------------

#: Two overlapping clip-space triangles of each winding (CCW front, CW back), drawn twice.
_TRIS = [
    [[-0.9, -0.8, 0.2], [0.7, -0.6, 0.2], [-0.1, 0.9, 0.2]],  # CCW
    [[-0.6, 0.7, -0.1], [0.8, 0.6, -0.1], [0.0, -0.9, -0.1]],  # CW
    [[-0.8, 0.1, 0.5], [0.9, -0.2, 0.5], [0.1, 0.8, 0.5]],  # CCW, behind
    [[-0.7, -0.7, -0.4], [0.2, 0.9, -0.4], [0.9, -0.8, -0.4]],  # CW, in front
]


def _two_sided_scene(front: dict, back: dict, color_mask: list[bool]) -> dict:
    meshes = []
    for k, tri in enumerate(_TRIS * 2):
        meshes.append({
            "name": f"t{k}", "positions": tri,
            "material": {"color": [0.2 + 0.1 * k, 0.9 - 0.1 * k, 0.5, 0.6]},
            "state": {"depth_write": k < 4, "color_mask": color_mask, "blend": "alpha",
                      "stencil": {"enabled": True, **front, "back": back}},
        })  # fmt: skip
    return {"camera": {"view": np.eye(4).tolist(), "projection": np.eye(4).tolist()},
            "mesh": meshes, "state": {"clear_stencil": 3}}  # fmt: skip


@pytest.mark.parametrize(
    ("front", "back", "color_mask"),
    [
        ({"depth_pass": "incr_wrap", "depth_fail": "invert"},
         {"depth_pass": "decr_wrap", "depth_fail": "incr"}, [False, False, False, False]),
        ({"func": "lequal", "ref": 4, "fail": "replace", "depth_pass": "decr"},
         {"func": "gequal", "ref": 2, "mask": 6, "depth_pass": "zero", "write_mask": 5},
         [True, False, True, False]),
    ],
)  # fmt: skip
def test_two_sided_stencil_and_colour_mask_match_opengl(front, back, color_mask):
    """Separate front/back stencil ops (wrapping below 0 included) and a colour mask: the
    stencil buffer equals llvmpipe's exactly, colour within the gates."""
    scene = scene_from_dict(_two_sided_scene(front, back, color_mask))
    cmp = compare(scene, 48, 40)
    assert cmp.stencil_mismatches == 0 and cmp.within_tolerance, cmp.failures
    ours = render(scene, 48, 40).stencil
    assert len(np.unique(ours)) >= 3  # the faces left different counts


_FACES = st.fixed_dictionaries({
    "func": st.sampled_from(STENCIL_FUNCS), "ref": st.integers(0, 255),
    "mask": st.integers(0, 255), "fail": st.sampled_from(STENCIL_OPS),
    "depth_fail": st.sampled_from(STENCIL_OPS), "depth_pass": st.sampled_from(STENCIL_OPS),
    "write_mask": st.integers(0, 255),
})  # fmt: skip
_FEW = settings(max_examples=4, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])  # fmt: skip


@_FEW
@given(_FACES, _FACES, st.lists(st.booleans(), min_size=4, max_size=4))
def test_any_two_sided_state_matches_opengl(front, back, color_mask):
    """Any front and back func, ref, masks and ops (a property over the whole state):
    the stencil buffer equals llvmpipe's, the colour within 1 LSB. (Few examples: llvmpipe
    compiles a fragment pipeline for every new state, about 2 s each.)"""
    scene = scene_from_dict(_two_sided_scene(front, back, color_mask))
    ours, gl = render(scene, 32, 24), render_gl(scene, 32, 24)
    assert np.array_equal(ours.stencil, gl.stencil)
    assert np.abs(ours.color.astype(int) - gl.color.astype(int)).max() <= 1


def test_masked_channels_keep_the_cleared_colour():
    """color_mask [r, g, b, a] = [F, T, F, T] writes only green and alpha (a closed form:
    red and blue stay the clear colour's)."""
    d = _two_sided_scene({}, {}, [False, True, False, True])
    d["state"]["clear_color"] = [0.4, 0.0, 0.8, 0.0]
    frame = render(scene_from_dict(d), 48, 40)
    assert (frame.color[..., 0] == 102).all() and (frame.color[..., 2] == 204).all()
    assert frame.color[..., 1].max() > 0


@pytest.mark.parametrize("name", sorted(shadows.SCENES))
def test_shadow_scenes_match_opengl(name):
    """Every built-in shadow scene: coverage, prim ids and stencil exact, colour ≤ 1 LSB;
    the shadow volumes' stencil read back from llvmpipe is not all zero."""
    scene = builtin_scene(name)
    cmp = compare(scene, W, H)
    assert cmp.within_tolerance, cmp.failures
    assert cmp.stencil_mismatches == 0
    if "volume" in name:
        assert (render_gl(scene, W, H).stencil != 0).any()


def test_multisampled_two_sided_stencil_matches_opengl():
    """Per sample, the back faces' ops too: 4 samples, every gate (stencil after the
    resolve, sample 0's as glBlitFramebuffer NEAREST takes it)."""
    cmp = compare(builtin_scene("shadow_volume_inside_zfail"), W, H, samples=4)
    assert cmp.within_tolerance and cmp.stencil_mismatches == 0, cmp.failures


# --- shadow volumes against ray-traced truth -------------------------------------------


@pytest.fixture(scope="module")
def volume_counts() -> dict[tuple[str, str], tuple[int, int]]:
    """(view, method) -> (mismatched floor pixels against the rays, floor pixels)."""
    out = {}
    for view in ("outside", "inside"):
        truth = shadows.shadow_truth(view, W, H)
        for method in ("zpass", "zfail"):
            scene = shadows.volume_scene(method, view)
            frame = render(scene, W, H)
            out[view, method] = (truth.mismatches(scene, frame.stencil, frame.prim_id),
                                 int(truth.floor.sum()))  # fmt: skip
    return out


def test_zfail_equals_ray_traced_truth_where_zpass_fails(volume_counts):
    """Eye outside: both counts equal the rays at every floor pixel. Eye inside the volume:
    z-fail still does; z-pass is off by one at every floor pixel (lit where shadowed and
    the reverse)."""
    assert volume_counts["outside", "zpass"][0] == 0
    assert volume_counts["outside", "zfail"][0] == 0
    assert volume_counts["inside", "zfail"][0] == 0
    wrong, floor = volume_counts["inside", "zpass"]
    assert floor > 0.5 * W * H and wrong == floor


def test_stencil_per_pixel_is_traced():
    """The traced frame is the untraced one's bits, and the merge table's last stencil_after
    at every pixel is the stencil buffer's value."""
    scene = builtin_scene("shadow_volume_inside_zfail")
    plain, traced = render(scene, W, H), render(scene, W, H, trace="fragments")
    for image in ("color", "depth", "stencil", "prim_id"):
        assert np.array_equal(getattr(plain, image), getattr(traced, image)), image
    m = traced.trace.table("merge")
    flat = (H - 1 - m["y"]).astype(np.int64) * W + m["x"]
    last = np.zeros(W * H, dtype=np.uint8)
    last[flat] = m["stencil_after"]  # later rows overwrite earlier ones: merge order
    assert np.array_equal(last, plain.stencil.reshape(-1))
    assert (m["stencil_after"] != m["stencil_before"]).any()
    # A shadowed pixel's history: the volume's fragments count ±1, the lit pass fails the
    # stencil test (the count is not 0) and leaves the value.
    row, x = (int(v) for v in np.argwhere(plain.stencil == 1)[0])
    events = traced.trace.pixel_history(x, row)
    volume = [e for e in events if e.draw_id == 2]
    assert volume and all(abs(e.stencil_after - e.stencil_before) <= 1 for e in volume)
    assert events[-1].stencil_after == 1 and not events[-1].stencil_pass


def test_volume_is_closed_and_outward():
    """The volume of a cube from a point light straight above is itself closed: the top
    face (2 triangles) is the near cap, the other 10 the far cap, and the silhouette is the
    top face's 4 edges (8 side triangles); a directional light sends every corner to the
    one point at infinity d."""
    positions, indices, *_ = cube(1.0)
    vol = shadow_volume(positions, indices, homogeneous_light("point", (0.0, 5.0, 0.0)))
    check_closed(vol.indices, len(vol.positions), "volume")
    assert len(vol.silhouette) == 4 and vol.parts == (2, 10, 8)
    tops = vol.positions[vol.silhouette.reshape(-1), 1]
    assert np.all(tops == 0.5)
    directional = shadow_volume(positions, indices, homogeneous_light("directional", (0, -1, 0)))
    assert np.all(directional.positions[8:] == [0.0, -1.0, 0.0, 0.0])


def test_shadow_matrix_projects_onto_the_plane_along_the_light():
    """P·(S X) = 0 and S X, X, L are collinear (rank 2), for a point and a directional
    light."""
    rng = np.random.default_rng(3)
    plane = plane_from_point_normal([0.0, 0.2, 0.0], [0.1, 1.0, -0.2])
    for light in ([1.0, 5.0, 2.0, 1.0], [0.3, 1.0, 0.2, 0.0]):
        s = shadow_matrix(plane, light)
        for x in rng.uniform(-2, 2, (10, 3)):
            xh = np.append(x, 1.0)
            sx = s @ xh
            assert abs(plane @ sx) < 1e-12 * np.abs(sx).max()
            assert np.linalg.matrix_rank(np.stack([sx, xh, light]), tol=1e-9) == 2


# --- planar shadows are blended once ---------------------------------------------------


def _shadow_writes(scene) -> np.ndarray:
    """(H·W,) per pixel the written fragments of the ``box shadow`` draw (the trace)."""
    draw = [m.name for m in scene.meshes].index("box shadow")
    frame = render(scene, W, H, trace="fragments")
    f, m = frame.trace.table("fragments"), frame.trace.table("merge")
    rows = (f["draw_id"] == draw) & m["written"]
    flat = (H - 1 - m["y"][rows]).astype(np.int64) * W + m["x"][rows]
    return np.bincount(flat, minlength=W * H)


def test_planar_shadow_darkens_each_pixel_once():
    """With the stencil at most one shadow fragment is blended per pixel; without it the
    flattened box covers many pixels twice, over the same pixels."""
    once = _shadow_writes(shadows.planar_shadow_scene())
    twice = _shadow_writes(shadows.planar_shadow_scene(stencil=False))
    assert once.max() == 1 and twice.max() >= 2
    assert np.array_equal(once > 0, twice > 0)
    assert (twice >= 2).sum() > 100


# --- bad input ---------------------------------------------------------------------------


def test_open_caster_is_one_line_naming_the_mesh():
    positions, indices, *_ = cube(1.0)
    with pytest.raises(ShadowVolumeError, match=r"mesh 'lid' is not closed: edge \(\d+, \d+\)"):
        shadow_volume(positions, indices[:-1], homogeneous_light("point", (0, 5, 0)), "lid")
    flipped = indices.copy()
    flipped[0] = flipped[0, ::-1]
    with pytest.raises(ShadowVolumeError, match=r"mesh 'flip' uses edge .* same direction"):
        shadow_volume(positions, flipped, homogeneous_light("point", (0, 5, 0)), "flip")
    with pytest.raises(ValueError, match="lies on"):
        shadow_matrix([0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("state", "fragment"),
    [
        ({"color_mask": "none"}, "mesh[0].state.color_mask"),
        ({"color_mask": [True, True, False]}, "mesh[0].state.color_mask"),
        ({"color_mask": [True, 1, True, True]}, "mesh[0].state.color_mask[1]"),
        ({"stencil": {"back": {"enabled": True}}}, "mesh[0].state.stencil.back"),
        ({"stencil": {"back": {"depth_pass": "wrap"}}}, "mesh[0].state.stencil.back.depth_pass"),
        ({"stencil": {"back": {"ref": 256}}}, "mesh[0].state.stencil.back.ref"),
    ],
)
def test_bad_stencil_and_mask_fields_name_the_field(state, fragment):
    with pytest.raises(SceneError) as info:
        scene_from_dict({"mesh": [{"name": "a", "positions": _TRIS[0], "state": state}]})
    assert fragment in str(info.value) and len(str(info.value).splitlines()) == 1


def test_back_stencil_and_mask_round_trip_and_inherit_the_front():
    """Keys a back table omits are the front's; both survive JSON."""
    d = _two_sided_scene({"ref": 7, "depth_pass": "incr"}, {"depth_pass": "decr"}, [True] * 4)
    d["mesh"][0]["state"]["color_mask"] = False
    scene = scene_from_dict(d)
    st = scene.draw_state(0)
    assert st.stencil.back is not None and st.stencil.back.ref == 7
    assert (st.stencil.back.depth_pass, st.color_mask) == ("decr", (False,) * 4)
    again = scene_from_dict(json.loads(json.dumps(scene_to_dict(scene))))
    assert again.draw_state(0) == st and again.draw_state(1) == scene.draw_state(1)


def test_far_plane_at_infinity_from_toml():
    """far = "infinity" is the limit of the finite perspective as far grows (closed form:
    m22 -> −1, m23 -> −2·near); any other string is a clear error naming camera.far."""
    cam = {"eye": [0, 0, 5], "target": [0, 0, 0], "fovy": 50, "near": 0.1}
    inf = scene_from_dict({"camera": {**cam, "far": "infinity"}}).camera.clip_from_view
    big = scene_from_dict({"camera": {**cam, "far": 1e12}}).camera.clip_from_view
    np.testing.assert_allclose(inf, big, rtol=1e-9, atol=1e-9)
    assert inf[2, 2] == -1.0 and inf[2, 3] == -0.2
    with pytest.raises(SceneError, match=r"camera\.far"):
        scene_from_dict({"camera": {**cam, "far": "forever"}})


def test_cli_rejects_a_bad_color_mask(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[mesh]]\nname = "x"\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n'
                   'state = { color_mask = [true, true] }\n')  # fmt: skip
    out = tmp_path / "o"
    assert main(["render", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "color_mask" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
