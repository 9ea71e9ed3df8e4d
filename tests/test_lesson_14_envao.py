"""Lesson 14's environment-map and AO part runs headless and prints the predicted figures."""

from __future__ import annotations

import math
import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    module = load_lesson("14_environment_ao.py")
    out = tmp_path_factory.mktemp("lesson_14_envao")
    return module.run(out), out


def test_cube_lookup(lesson) -> None:
    """r = (0.3, −0.8, 0.5): face −y, s = ½(0.3/0.8 + 1), t = ½(−0.5/0.8 + 1); beside the
    +z/+x edge seamless filtering mixes in +x's red, clamping does not."""
    f, out = lesson
    assert f["cube_face"] == 3
    assert f["cube_s"] == pytest.approx(0.6875, abs=1e-7)
    assert f["cube_t"] == pytest.approx(0.1875, abs=1e-7)
    assert f["seam_red"] > 50 and f["seam_blue"] > 50 and f["clamp_red"] == 0
    for name in ("seamless", "clamped"):
        assert (out / f"cube_panorama_{name}.png").is_file()


def test_vectors(lesson) -> None:
    f, _ = lesson
    assert f["reflect_y"] == pytest.approx(math.sqrt(0.5), abs=1e-12)
    assert f["refract_theta"] == pytest.approx(math.degrees(math.asin(math.sqrt(0.5) / 1.5)))
    assert f["tir_norm"] == 0.0
    assert f["sphere_side_s"] == pytest.approx(0.5 + 1 / (2 * math.sqrt(2)), abs=1e-12)


def test_sh_and_hemisphere(lesson) -> None:
    """SH exact for a constant sky, within 1 % for p = 2, beyond it for p = 8; the
    hemisphere light exact for sky and ground."""
    f, _ = lesson
    assert f["sh_const_error"] < 1e-12
    assert f["sh_sun2_error"] < 0.01 < f["sh_sun8_error"]
    assert f["hemisphere_error"] < 1e-12 and f["sh_step_error"] < 0.002


def test_ambient_occlusion(lesson) -> None:
    f, out = lesson
    assert f["ao_plane"] == 0.0
    assert f["ao_wall"] == pytest.approx(f["ao_wall_exact"], abs=0.01)
    assert f["ssao_halo_error"] > 2 * f["ssao_rest_error"]
    assert f["ssao_rejected"] > 0 and f["ssao_off_screen"] > 0
    for name in ("ao_raycast", "ao_ssao", "ao_error"):
        assert (out / f"{name}.png").is_file()


def test_light_map(lesson) -> None:
    """Lit texels hold exactly n·l; some are shadowed, and AO darkens the contacts."""
    f, out = lesson
    assert f["lightmap_lit"] == pytest.approx(f["lightmap_cos"], abs=1e-15)
    assert 0.01 < f["lightmap_shadow"] < 0.5 and f["lightmap_ao_max"] > 0.2
    assert (out / "lightmap.png").is_file()
