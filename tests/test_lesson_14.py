"""Lesson 14 (shadows and global illumination) runs headless and prints the predicted
figures."""

from __future__ import annotations

import math
import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson14(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    module = load_lesson("14_shadows_gi.py")
    out = tmp_path_factory.mktemp("lesson_14")
    return module.run(out), out


def test_two_passes_and_one_lookup(lesson14) -> None:
    f, out = lesson14
    assert f["pass_width"] == 512
    assert f["lookups"] == f["fragments"]  # every fragment of the lit floor scene looks up
    assert 0.0 < f["shadowed"] < 0.5
    assert f["lookup_texel_i"] == math.floor(f["lookup_u_texels"])
    assert f["lookup_lit_by_hand"] == f["lookup_visibility"] == 0.0
    for name in ("shadow_floor", "shadow_map", "shadow_acne_0", "shadow_acne_3"):
        assert (out / f"{name}.png").is_file()


def test_acne_cured_by_bias_and_peter_panning_from_too_much(lesson14) -> None:
    f, _ = lesson14
    assert 0.3 < f["acne_0"] < 0.7  # about half the slope shadows itself without bias
    assert f["acne_1"] < 0.01 and f["acne_2"] < 0.01  # slope bias, normal offset
    assert f["peter_3"] > 0.5 > f["peter_1"]  # far too much bias lights the shadow


def test_filters(lesson14) -> None:
    f, _ = lesson14
    assert f["penumbra_nearest_2"] == 0.0  # one tap: 0 or 1
    assert 0.0 < f["penumbra_hardware_2"] < 0.1
    assert f["penumbra_poisson_2"] > 0.5 > f["penumbra_poisson_5"]
    weights = [f[f"hardware_w{k}"] for k in range(4)]
    assert sum(weights) == pytest.approx(1.0, abs=1e-12)
    # three of the four taps lit: s is one minus the unlit tap's bilinear weight
    assert f["hardware_lit_taps"] == 3
    assert min(abs(f["hardware_s"] - (1 - w)) for w in weights) < 1e-12


# Stencil shadows


def test_planar_shadow_lands_on_the_plane_and_is_blended_once(lesson14) -> None:
    f, out = lesson14
    assert f["planar_corner_y"] == pytest.approx(0.0, abs=1e-12)
    assert f["planar_twice_without"] > 100 and f["planar_twice_with"] == 0
    assert (out / "planar_shadow_with_stencil.png").is_file()


def test_zpass_inverts_both_pixels_with_the_eye_inside_and_zfail_does_not(lesson14) -> None:
    """Truly lit: z-pass counts one exit (255, shadow), z-fail 0; truly shadowed: z-pass 0,
    z-fail one exit behind the floor (1)."""
    f, out = lesson14
    assert f["pixel_lit_stencil_zpass"] == 255 and f["pixel_lit_stencil_zfail"] == 0
    assert f["pixel_shadowed_stencil_zpass"] == 0 and f["pixel_shadowed_stencil_zfail"] == 1
    assert f["mismatch_inside_zfail"] == 0 and f["mismatch_inside_zpass"] > 10_000
    assert f["mismatch_outside_zpass"] == f["mismatch_outside_zfail"] == 0
    assert (out / "zpass_inside.png").is_file()


# Environment maps and ambient occlusion


def test_cube_lookup(lesson14) -> None:
    """r = (0.3, −0.8, 0.5): face −y, s = ½(0.3/0.8 + 1), t = ½(−0.5/0.8 + 1); beside the
    +z/+x edge seamless filtering mixes in +x's red, clamping does not."""
    f, out = lesson14
    assert f["cube_face"] == 3
    assert f["cube_s"] == pytest.approx(0.6875, abs=1e-7)
    assert f["cube_t"] == pytest.approx(0.1875, abs=1e-7)
    assert f["seam_red"] > 50 and f["seam_blue"] > 50 and f["clamp_red"] == 0
    for name in ("seamless", "clamped"):
        assert (out / f"cube_panorama_{name}.png").is_file()


def test_vectors(lesson14) -> None:
    f, _ = lesson14
    assert f["reflect_y"] == pytest.approx(math.sqrt(0.5), abs=1e-12)
    assert f["refract_theta"] == pytest.approx(math.degrees(math.asin(math.sqrt(0.5) / 1.5)))
    assert f["tir_norm"] == 0.0
    assert f["sphere_side_s"] == pytest.approx(0.5 + 1 / (2 * math.sqrt(2)), abs=1e-12)


def test_sh_and_hemisphere(lesson14) -> None:
    """SH exact for a constant sky, within 1 % for p = 2, beyond it for p = 8; the
    hemisphere light exact for sky and ground."""
    f, _ = lesson14
    assert f["sh_const_error"] < 1e-12
    assert f["sh_sun2_error"] < 0.01 < f["sh_sun8_error"]
    assert f["hemisphere_error"] < 1e-12 and f["sh_step_error"] < 0.002


def test_ambient_occlusion(lesson14) -> None:
    f, out = lesson14
    assert f["ao_plane"] == 0.0
    assert f["ao_wall"] == pytest.approx(f["ao_wall_exact"], abs=0.01)
    assert f["ssao_halo_error"] > 2 * f["ssao_rest_error"]
    assert f["ssao_rejected"] > 0 and f["ssao_off_screen"] > 0
    for name in ("ao_raycast", "ao_ssao", "ao_error"):
        assert (out / f"{name}.png").is_file()


def test_light_map(lesson14) -> None:
    """Lit texels hold exactly n·l; some are shadowed, and AO darkens the contacts."""
    f, out = lesson14
    assert f["lightmap_lit"] == pytest.approx(f["lightmap_cos"], abs=1e-15)
    assert 0.01 < f["lightmap_shadow"] < 0.5 and f["lightmap_ao_max"] > 0.2
    assert (out / "lightmap.png").is_file()


def test_ray_shaders(lesson14) -> None:
    """The primary ray's triangle is the rasterizer's away from edges; the TLAS is entered
    on every ray, some shadow rays are blocked and some are not."""
    f, out = lesson14
    assert f["rt_agree"] > 0.999
    assert f["rt_tlas_nodes"] >= 1.0 and f["rt_blas_nodes"] > 0.0
    assert 0.0 < f["rt_occluded"] < 1.0
    assert (out / "raytrace.png").is_file()


def test_declared_passes(lesson14) -> None:
    """A section per declared pass; the monitor minifies the pass's chain; the fog factor
    redone from the window depth is the table's; the first tenth of the distances takes
    most of the depth range."""
    f, out = lesson14
    assert f["passes"] == 2 and f["monitor_lambda"] > 0.0
    assert f["fog_by_hand"] == pytest.approx(f["fog_table"], abs=1e-12)
    assert f["z_first_tenth"] > 0.8
    assert (out / "render_to_texture.png").is_file()
    # the gbuffer pass shades each covered pixel once (forward: every fragment, hidden ones
    # too); its ssao darkens some pixels, none to black
    assert f["gbuffer_evaluations"] < f["forward_evaluations"]
    assert 0.0 < f["ssao_min_factor"] < 0.95 and 0.0 < f["ssao_darkened"] < 0.5
    assert (out / "spheres_ssao.png").is_file()
