"""Lesson 14's stencil-shadow part runs headless and prints the figures the notes predict."""

from __future__ import annotations

import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson14(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    module = load_lesson("14_stencil_shadows.py")
    out = tmp_path_factory.mktemp("lesson_14")
    return module.run(out), out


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
