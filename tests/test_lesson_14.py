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
