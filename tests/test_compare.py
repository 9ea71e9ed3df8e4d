"""``compare`` and ``rtgp compare``: each rule variant shows its own difference.

The variants are measured on the ``lattice`` comparison scene (reference/scenes.py): shared
edges through pixel centres, perspective w, one exact depth per triangle, alpha blending and
triangles crossing the viewport edges. Like the conformance tests these never skip: without
an llvmpipe context they fail and say why. No timing is asserted (docs/design.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.reference import CONFORMANCE, GLUnavailable
from rtgp_lab.reference.compare import D24_LSB, DIFF_COLORS, Comparison, compare, write_images
from rtgp_lab.reference.scenes import lattice_scene, resolve_scene
from rtgp_lab.scene import SceneError

W, H = 64, 48
TOL = CONFORMANCE


def run(scene_name: str, rules: str = "gl", width: int = W, height: int = H) -> Comparison:
    try:
        return compare(resolve_scene(scene_name, width, height), width, height, rules)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


@pytest.fixture(scope="module")
def default_640() -> Comparison:
    return run("default", width=640, height=480)


@pytest.fixture(scope="module")
def lattice() -> dict[str, Comparison]:
    return {name: run("lattice", name) for name in rtgp_lab.RULES}


# --- the GL rules ---------------------------------------------------------------------------


def test_default_scene_coverage_prims_colour_and_depth_match(default_640: Comparison) -> None:
    """640x480 default scene: coverage and primitive ids exact, colour and depth gates met."""
    c = default_640
    assert c.coverage_mismatches == 0 and c.coverage_examples == ()
    assert c.prim_mismatches == 0
    assert c.covered_ours == c.covered_gl > 100_000
    assert c.color_over == 0 and max(w.value for w in c.color_max) <= TOL.color
    assert c.depth_max.value <= TOL.depth
    assert c.depth_clipped_p999 <= TOL.clipped
    assert c.clipped > 0  # the floor crosses the near plane
    assert not any(f.startswith(("coverage", "prim", "colour", "depth")) for f in c.failures)
    assert "llvmpipe" in c.renderer


def test_default_scene_within_tolerance_at_64x48() -> None:
    c = run("default")
    assert c.coverage_mismatches == 0
    assert c.within_tolerance, c.failures


def test_default_scene_within_tolerance_at_640x480(default_640: Comparison) -> None:
    """Zero coverage mismatches, and every difference within CONFORMANCE once GL's float32
    error on the icosphere's thin silhouette triangles (float32_slack) is allowed for."""
    assert default_640.coverage_mismatches == 0
    assert default_640.within_tolerance, default_640.failures


def test_lattice_under_gl_rules_is_exact_where_it_can_be(lattice: dict[str, Comparison]) -> None:
    c = lattice["gl"]
    assert c.within_tolerance, c.failures
    assert c.coverage_mismatches == c.prim_mismatches == 0
    assert c.depth_steps == 0 and c.depth_clipped_steps == 0  # one exact depth per triangle
    assert c.clipped > 0 and c.compared > c.clipped


# --- each variant's characteristic difference --------------------------------------------------


def test_no_tie_rule_double_covers_edges(lattice: dict[str, Comparison]) -> None:
    """Without the tie rule the grid's right and top edges are covered too (coverage) and
    every shared edge is drawn twice (the later triangle wins: prim ids)."""
    c = lattice["no-tie-rule"]
    assert c.only_ours > 0 and c.only_gl == 0
    assert c.coverage_mismatches == c.only_ours == c.covered_ours - c.covered_gl
    assert c.prim_mismatches > 0
    assert all(m.prim_ours > m.prim_gl for m in c.prim_examples)  # drawn later
    assert len(c.coverage_examples) == min(20, c.coverage_mismatches)
    assert not c.within_tolerance


def test_affine_interpolation_moves_barycentrics(lattice: dict[str, Comparison]) -> None:
    c = lattice["affine"]
    assert c.coverage_mismatches == c.prim_mismatches == 0
    assert c.bary_persp_max.value > 100 * TOL.bary_persp
    assert c.bary_clipped_max.value > 100 * TOL.clipped
    assert c.bary_screen_max.value <= TOL.bary_screen  # screen-space ones do not change
    assert c.color_over > 0
    assert not c.within_tolerance


def test_truncated_depth_is_one_step_lower(lattice: dict[str, Comparison]) -> None:
    c = lattice["truncate-depth"]
    assert 0 < c.depth_max.value <= D24_LSB * 1.01
    assert c.depth_steps == 1 and c.depth_pixels > 0
    assert c.coverage_mismatches == c.prim_mismatches == 0
    assert c.within_tolerance  # one step is far inside 2e-6


def test_float_blend_is_one_lsb_off() -> None:
    """Layers: 20 alpha-blended full-screen quads. llvmpipe's 8-bit blend is exact (R15);
    float math then rounding moves some pixels by one."""
    gl, flt = run("layers"), run("layers", "float-blend")
    assert gl.color_pixels == 0
    assert flt.color_pixels > 0 and max(w.value for w in flt.color_max) == 1
    assert flt.within_tolerance  # R15: 1 LSB outside the llvmpipe mode


def test_low_subpixel_precision_moves_edges(lattice: dict[str, Comparison]) -> None:
    c = lattice["low-subpixel"]
    assert c.coverage_mismatches > 0
    assert not c.within_tolerance


def test_guard_band_changes_only_clipped_triangles(lattice: dict[str, Comparison]) -> None:
    """A guard band changes where the crossing triangles are clipped, nothing else."""
    c, gl = lattice["guard-band"], lattice["gl"]
    assert c.depth_steps == 0
    assert c.bary_persp_max.value <= TOL.bary_persp
    assert c.compared - c.clipped == gl.compared - gl.clipped


# --- images ----------------------------------------------------------------------------------


def test_diff_image_marks_mismatches(lattice: dict[str, Comparison]) -> None:
    c = lattice["no-tie-rule"]
    img = c.diff_image
    assert img.shape == (H, W, 4) and img.dtype == np.uint8
    cov = c.coverage_examples[0]
    assert tuple(img[cov.y, cov.x, :3]) == DIFF_COLORS["coverage mismatch"][1]
    prim = c.prim_examples[0]
    assert tuple(img[prim.y, prim.x, :3]) == DIFF_COLORS["prim id mismatch"][1]
    gl = lattice["gl"]
    differs = np.abs(gl.ours.astype(int) - gl.opengl.astype(int)).max(-1) > 0
    grey = gl.diff_image[differs, :3]
    assert (grey[:, 0] == grey[:, 1]).all() and (grey[:, 1] == grey[:, 2]).all()
    assert (grey[:, 0] >= 80).all()


def test_write_images(tmp_path, lattice: dict[str, Comparison]) -> None:
    out = tmp_path / "new" / "folder"
    paths = write_images(lattice["affine"], out)
    assert sorted(p.name for p in paths) == ["diff.png", "opengl.png", "ours.png"]
    assert sorted(p.name for p in out.iterdir()) == ["diff.png", "opengl.png", "ours.png"]
    ours = np.asarray(Image.open(out / "ours.png"))
    assert np.array_equal(ours, lattice["affine"].ours)


def test_lattice_vertices_are_on_pixel_centres() -> None:
    scene = lattice_scene(W, H)
    clip = scene.meshes[1].positions
    xw = (clip[:, 0] / clip[:, 3] + 1.0) * W / 2
    assert np.allclose(xw - np.floor(xw), 0.5)


def test_unknown_scene_names_the_comparison_scenes() -> None:
    with pytest.raises(SceneError, match="lattice"):
        resolve_scene("nosuchscene", W, H)


# --- command line ------------------------------------------------------------------------


def test_cli_compare_within_tolerance_exits_0_and_writes_images(tmp_path, capsys) -> None:
    out = tmp_path / "cmp"
    assert main(["compare", "default", "--size", "64x48", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "llvmpipe" in text and "within tolerance" in text and "0 mismatches" in text
    for name in ("ours.png", "opengl.png", "diff.png"):
        img = np.asarray(Image.open(out / name))
        assert img.shape == (48, 64, 4)


def test_cli_compare_beyond_tolerance_exits_1(capsys) -> None:
    assert main(["compare", "lattice", "--size", "64x48", "--rules", "no-tie-rule"]) == 1
    text = capsys.readouterr().out
    assert "BEYOND tolerance" in text and "coverage:" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["compare", "nosuchscene", "--size", "64x48"], "lattice"),
        (["compare", "default", "--size", "64by48"], "expected WIDTHxHEIGHT"),
        (["compare", "default", "--size", "64x48", "--rules", "bogus"], "expected one of"),
    ],
)
def test_cli_bad_arguments_exit_2(capsys, args, message) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err


def test_cli_compare_out_is_a_file_exits_2(tmp_path, capsys) -> None:
    file = tmp_path / "file"
    file.write_text("x")
    assert main(["compare", "default", "--size", "64x48", "--out", str(file)]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_float32_slack_bounds_gls_own_error() -> None:
    """|ours − GL| ≤ conditioning · estimate at every compared pixel of the default scene
    (barycentrics and depth), and the estimate stays below the flat depth gate on most
    pixels: the slack widens the gate only where GL's float32 planes are ill-conditioned."""
    import rtgp_lab
    from rtgp_lab.reference import CONFORMANCE, render_gl
    from rtgp_lab.reference.compare import clipped_primitives, float32_slack, last_written

    scene = rtgp_lab.load_scene("default")
    ours = rtgp_lab.render(scene, 320, 240, trace="fragments")
    gl = render_gl(scene, 320, 240, fragments=True)
    assert gl.prim_id is not None and gl.bary_persp is not None and gl.bary_screen is not None
    written = last_written(ours)
    bary_est, depth_est = float32_slack(ours, written["piece"], 1.0)
    same = (ours.prim_id == gl.prim_id) & (ours.prim_id >= 0)
    same &= ~np.isin(gl.prim_id, clipped_primitives(scene))
    for key, image in (("p", gl.bary_persp), ("b", gl.bary_screen)):
        err = np.abs(written[key] - image).max(-1)[same]
        assert (err <= CONFORMANCE.conditioning * bary_est[same]).all()
    derr = np.abs(ours.depth.astype(np.float64) - gl.depth.astype(np.float64))[same]
    assert (derr <= CONFORMANCE.conditioning * depth_est[same] + CONFORMANCE.depth).all()
    assert np.median(depth_est[same]) < CONFORMANCE.depth / 4


# --- textured scenes ------------------------------------------------------------------------


def test_textured_scene_within_the_texture_gate() -> None:
    """``textured`` at 320x240 (a trilinear and an unmipmapped floor, a magnified crate):
    coverage exact, every pixel textured, colour within texture_color on all but at most
    1 − texture_quantile of them."""
    c = run("textured", width=320, height=240)
    assert c.coverage_mismatches == 0 and c.prim_mismatches == 0
    assert c.textured_pixels == c.covered_gl > 40_000  # every draw of the scene is textured
    assert c.color_over == 0  # no untextured pixel to hold to the 1-LSB gate
    assert c.textured_over <= (1 - TOL.texture_quantile) * c.textured_pixels
    assert c.within_tolerance, c.failures


def test_gl_reference_textures_like_the_texture_reference() -> None:
    """The main reference (reference/gl.py, which compare uses) samples textures exactly as
    the texture reference (reference/gl_texture.py) does: the same llvmpipe colours on the
    unlit ``textured`` scene, where both apply the same rules; and not as the untextured
    base colours would be."""
    from rtgp_lab.reference import render_gl
    from rtgp_lab.reference.gl_texture import render_textured_gl

    scene = rtgp_lab.load_scene("textured")
    ours = render_gl(scene, 160, 120).color
    np.testing.assert_array_equal(ours, render_textured_gl(scene, 160, 120).color)
    colours = np.unique(ours.reshape(-1, 4), axis=0)
    assert len(colours) > 20  # texels, filtered: far more than one colour per draw


def test_textured_gate_counts_only_textured_pixels() -> None:
    """On the untextured default scene nothing is held to the texture gate."""
    c = run("default")
    assert c.textured_pixels == 0 and c.textured_over == 0
