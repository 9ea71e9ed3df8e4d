"""Lesson 13 (procedural textures and noise) runs headless and prints the predicted figures."""

from __future__ import annotations

import math
import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson13(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    module = load_lesson("13_procedural.py")
    out = tmp_path_factory.mktemp("lesson_13")
    return module.run(out), out


def test_stripe_aliasing(lesson13) -> None:
    """Near the camera aastep is ~10× better than step; far away it aliases like step (within
    40 %) while the box filter stays 5× better."""
    f, out = lesson13
    assert f["stripe_aastep_near"] < f["stripe_step_near"] / 8
    assert f["stripe_aastep_far"] > 0.6 * f["stripe_step_far"]
    assert f["stripe_box_filter_far"] < f["stripe_aastep_far"] / 5
    for name in ("stripe_step", "stripe_aastep", "stripe_box", "stripe_ssaa64"):
        assert (out / f"{name}.png").is_file()


def test_quad_derivatives(lesson13) -> None:
    """Coarse: the lower row's and the left column's differences; fine: the fragment's own
    (different, v is not linear on screen); fwidth = |dFdx| + |dFdy|."""
    f, _ = lesson13
    assert f["quad_dfdx"] == pytest.approx(f["quad_v10"] - f["quad_v00"], abs=1e-12)
    assert f["quad_dfdy"] == pytest.approx(f["quad_v01"] - f["quad_v00"], abs=1e-12)
    assert f["quad_fine_dfdx_upper"] == pytest.approx(f["quad_v11"] - f["quad_v01"], abs=1e-12)
    assert f["quad_fine_dfdy_right"] == pytest.approx(f["quad_v11"] - f["quad_v10"], abs=1e-12)
    assert abs(f["quad_fine_dfdx_upper"] - f["quad_dfdx"]) > 1e-4
    assert f["quad_fwidth"] == pytest.approx(abs(f["quad_dfdx"]) + abs(f["quad_dfdy"]))


def test_perlin_by_hand(lesson13) -> None:
    f, _ = lesson13
    assert f["perlin_by_hand"] == pytest.approx(f["perlin_library"], abs=1e-15)
    assert f["perlin_published"] == pytest.approx(0.13691995878400012, abs=1e-15)
    assert (f["cubic_s2_0"], f["cubic_s2_1"]) == (6.0, -6.0)
    assert (f["quintic_s2_0"], f["quintic_s2_1"]) == (0.0, 0.0)
    assert f["jump_classic"] > 1.0 and f["jump_improved"] < 1e-3


def test_fbm_converges(lesson13) -> None:
    """The spread grows with octaves towards σ₁/√(1 − gain²) (within 1 %)."""
    f, out = lesson13
    assert f["fbm_std_1"] < f["fbm_std_6"]
    assert f["fbm_std_6"] == pytest.approx(f["fbm_std_limit"], rel=0.01)
    assert (out / "fbm.png").is_file()


def test_worley_and_materials(lesson13) -> None:
    f, out = lesson13
    assert 0 < f["worley_f1"] < f["worley_f2"] < math.sqrt(8)
    assert f["worley_2x2_seams"] > 0
    for key in ("marble", "wood"):
        assert 0.1 < f[f"{key}_mean"] < 0.9 and f[f"{key}_std"] > 0.1
        assert (out / f"{key}.png").is_file()
    assert (out / "worley_f2_minus_f1.png").is_file()
