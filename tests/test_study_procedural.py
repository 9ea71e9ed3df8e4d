"""``rtgp study noise`` and ``rtgp study procedural-aa`` run headless (small sizes) and show
what theory predicts; times are printed, never asserted (docs/design.md)."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.study.noise import NoiseSettings
from rtgp_lab.study.noise import run as run_noise
from rtgp_lab.study.procedural_aa import AaSettings
from rtgp_lab.study.procedural_aa import run as run_aa
from rtgp_lab.study.registry import STUDIES

SMALL_NOISE = NoiseSettings(samples=100_000, repeats=1, image=128, planes=5000,
                            worley_samples=100_000)  # fmt: skip


@pytest.fixture(scope="module")
def noise(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_noise")
    return run_noise(out, SMALL_NOISE), out


@pytest.fixture(scope="module")
def aa(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_procedural_aa")
    return run_aa(out, AaSettings(width=80, height=60, repeats=1)), out


def test_registered_and_charted(noise, aa) -> None:
    assert "noise" in STUDIES and "procedural-aa" in STUDIES
    assert (noise[1] / "noise.png").is_file()
    assert (aa[1] / "procedural_aa.png").is_file()


def test_only_classic_perlin_has_creases(noise) -> None:
    """Measured median jumps: classic ~3.8, the others below 2e-3 (difference noise)."""
    rows = noise[0]["noises"]
    assert rows["classic Perlin"]["creased"] and rows["classic Perlin"]["jump"] > 1.0
    for name in ("value", "improved Perlin", "simplex"):
        assert not rows[name]["creased"] and rows[name]["jump"] < 0.01, name


def test_ranges_spectra_and_anisotropy(noise) -> None:
    """Classic Perlin stays inside ±0.7; value noise fills ±1. Value noise puts ~20 % of its
    power below ¼ cycle per unit (gradient noises ~3 %, simplex ~0.5 %) and its gradients
    crowd the axes (histogram cv ~0.6); classic Perlin's random unit gradients are the most
    isotropic (cv ~0.06), improved Perlin's 12 directions are not (cv ~0.2)."""
    rows = noise[0]["noises"]
    for d in ("2d", "3d"):
        assert max(-rows["classic Perlin"][d]["min"], rows["classic Perlin"][d]["max"]) < 0.7
        assert rows["value"][d]["max"] > 0.99 and rows["value"][d]["min"] < -0.99
    low = {n: r["spectrum"]["low_share"] for n, r in rows.items()}
    assert low["value"] > 4 * max(low["classic Perlin"], low["improved Perlin"])
    assert low["simplex"] < low["improved Perlin"]
    cv = {n: r["anisotropy"]["cv"] for n, r in rows.items()}
    assert cv["value"] > 2 * cv["improved Perlin"]
    assert cv["classic Perlin"] < 0.5 * min(cv["improved Perlin"], cv["simplex"])


def test_worley_seams_shrink_with_the_window(noise) -> None:
    w = noise[0]["worley"]
    for d in ("2d", "3d"):
        rows = w[d]["windows"]
        assert rows["2"]["f1_seams"] > 0.002 * w[d]["samples"]
        assert rows["3"]["f1_seams"] < rows["2"]["f1_seams"] / 100
        assert rows["3"]["f2_seams"] < rows["2"]["f2_seams"] / 100
        for k in ("4", "5"):
            assert rows[k]["f1_seams"] == rows[k]["f2_seams"] == 0
    assert w["2d_jitter"]["0.8"] == {"f1_seams": 0, "f2_seams": 0}


def test_antialiasing_errors_where_theory_puts_them(aa) -> None:
    """Near the camera aastep removes most of step's jaggies (÷4); where bands get thinner
    than a pixel (far) it aliases like step while the box filter stays < 20 steps; the
    box-filtered checker beats the point-sampled one in every band."""
    stripes = aa[0]["patterns"]["stripes"]
    step, smooth, aastep, box = (stripes[k]["rmse_bands"] for k in
                                 ("step", "smoothstep", "aastep", "box filter"))  # fmt: skip
    assert aastep[0] < step[0] / 4 and aastep[1] < step[1] / 3
    assert aastep[2] > 5 * box[2] and box[2] < 20
    assert "far" in stripes["aastep"]["fails_in"] and "far" not in stripes["box filter"]["fails_in"]
    assert stripes["box filter"]["rmse"] < stripes["aastep"]["rmse"] / 3
    assert smooth[0] > aastep[0]  # a fixed fuzz is not the pixel's width
    checker = aa[0]["patterns"]["checker"]
    for b in range(4):
        assert checker["box filter"]["rmse_bands"][b] < checker["step"]["rmse_bands"][b]
