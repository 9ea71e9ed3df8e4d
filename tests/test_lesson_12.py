"""Lesson 12 (texturing) and the texture-filtering study run headless with the predicted figures."""

from __future__ import annotations

import math
import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson12(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    module = load_lesson("12_texturing.py")
    out = tmp_path_factory.mktemp("lesson_12")
    return module.run(out), out


def test_magnification_and_minification(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    f, _ = lesson12
    assert f["lam_min"] < 0 < f["lam_max"]
    assert 0.1 < f["magnified_fraction"] < 0.9


def test_mip_memory_and_gamma(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    """Σ/base = 4/3 − 1/(3·4⁸) for 256²; gamma-correct 1×1 of a checker is linear ½."""
    f, _ = lesson12
    assert f["mip_memory_ratio"] == pytest.approx(4 / 3 - 1 / (3 * 4**8), abs=1e-12)
    assert f["checker_linear_srgb"] == pytest.approx(0.5, abs=0.01)
    assert f["checker_linear_naive"] < 0.25


def test_coloured_levels_match_llvmpipe(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    """The grazing plane uses many levels and is within 2/255 of llvmpipe on ≥ 99 % (fails,
    not skips, without the OpenGL reference)."""
    f, out = lesson12
    assert f["levels_used"] >= 5 and f["deepest_level"] >= 6
    assert "gl_within_2" in f, "the OpenGL reference (EGL / llvmpipe) was unavailable"
    assert f["gl_within_2"] >= 0.99
    assert (out / "coloured_levels.png").is_file()


def test_aliasing_ordering(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    f, out = lesson12
    assert f["rmse_nearest"] > f["rmse_bilinear"] > f["rmse_trilinear"]
    assert f["rmse_trilinear"] > f["rmse_anisotropic_x4"]
    assert f["rmse_bilinear"] > f["rmse_ewa_llvmpipe"]  # the EWA does not alias
    assert (out / "texture_filtering.png").is_file()


def test_wrap_modes_at_minus_one(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    f, _ = lesson12
    assert f["wrap_repeat_at_minus_1"] == 3
    assert f["wrap_mirrored_repeat_at_minus_1"] == 0
    assert f["wrap_clamp_to_edge_at_minus_1"] == 0
    assert f["wrap_clamp_to_border_at_minus_1"] == -1
    assert f["wrap_mirror_clamp_to_edge_at_minus_1"] == 0


def test_mapping_techniques(lesson12: tuple[dict[str, float], pathlib.Path]) -> None:
    f, _ = lesson12
    assert f["tangent_orthonormality"] < 1e-12
    assert f["bump_tilt_deg"] == pytest.approx(math.degrees(math.atan(0.3)), abs=1e-9)
    assert f["parallax_shift"] == pytest.approx(0.05 * 0.6 / 0.8)
    assert f["displaced_radius"] == pytest.approx(1.1, abs=1e-9)


def test_study_registered_and_where_filters_fail() -> None:
    """Without mipmaps the far rows alias: there NEAREST is > 2× trilinear's error."""
    from rtgp_lab.study.registry import STUDIES
    from rtgp_lab.study.texture_filtering import FilteringSettings, measure

    assert "texture-filtering" in STUDIES
    m = measure(FilteringSettings(width=64, height=48, repeats=1))["methods"]
    assert m["nearest"]["rmse_bands"][3] > 2 * m["trilinear"]["rmse_bands"][3]
    assert m["anisotropic x4"]["rmse_bands"][3] < m["trilinear"]["rmse_bands"][3]
    # llvmpipe's EWA: no aliasing at the horizon, but blurrier than the box near the camera.
    ewa = m["ewa llvmpipe"]["rmse_bands"]
    assert ewa[3] < m["trilinear"]["rmse_bands"][3] and ewa[3] < m["bilinear"]["rmse_bands"][3]
    assert ewa[0] > 2 * m["anisotropic x4"]["rmse_bands"][0]
    assert all(r["time_s"] > 0 for r in m.values())
