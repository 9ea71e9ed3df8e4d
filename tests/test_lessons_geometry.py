"""Lessons 03 and 04 run headless and print the figures the theory predicts.

The lesson files start with digits, so they are imported by path.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

from lessons import load_lesson

D24_MAX = 2**24 - 1


@pytest.fixture(scope="module")
def lesson03(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_03")
    return load_lesson("03_transforms.py").run(out), out


@pytest.fixture(scope="module")
def lesson04(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_04")
    return load_lesson("04_projection.py").run(out), out


# --- lesson 03 ---------------------------------------------------------------------------------


def test_03_composition_order(lesson03: tuple[dict[str, float], pathlib.Path]) -> None:
    """T·R (1,0,0) = (2,1,0), R·T (1,0,0) = (0,3,0), |difference| = √8."""
    f, _ = lesson03
    assert (f["tr_x"], f["tr_y"]) == pytest.approx((2.0, 1.0), abs=1e-12)
    assert (f["rt_x"], f["rt_y"]) == pytest.approx((0.0, 3.0), abs=1e-12)
    assert f["tr_vs_rt_distance"] == pytest.approx(math.sqrt(8.0), abs=1e-12)


def test_03_inverse_of_composition(lesson03: tuple[dict[str, float], pathlib.Path]) -> None:
    """(T R S)⁻¹ = S⁻¹ R⁻¹ T⁻¹ to round-off."""
    f, _ = lesson03
    assert f["inverse_composition_error"] < 1e-13
    assert f["inverse_residual"] < 1e-13


def test_03_normals(lesson03: tuple[dict[str, float], pathlib.Path]) -> None:
    """Under scale(2,1,1) the naive normal is off by atan 2 − atan ½ ≈ 36.87°; A⁻ᵀ n ⟂ tangent."""
    f, _ = lesson03
    expected = math.degrees(math.atan(2.0) - math.atan(0.5))
    assert f["naive_normal_error_deg"] == pytest.approx(expected, abs=1e-9)
    assert f["naive_normal_expected_deg"] == pytest.approx(expected, abs=1e-12)
    assert abs(f["correct_normal_dot_tangent"]) < 1e-15
    assert f["naive_normal_dot_tangent"] == pytest.approx(0.6, abs=1e-12)  # cos(53.13°)


def test_03_gimbal_lock(lesson03: tuple[dict[str, float], pathlib.Path]) -> None:
    """σ_min of ∂R/∂(yaw, pitch, roll) = 2√((1 − |sin p|)/2): √2 at 0°, ~0 at 90° (rank 2);
    R(30°, 90°, 0°) = R(50°, 90°, 20°); the lock is detected and yaw takes yaw − roll = 30°."""
    f, _ = lesson03
    for deg in (0, 45, 89):
        predicted = 2.0 * math.sqrt((1.0 - abs(math.sin(math.radians(deg)))) / 2.0)
        assert f[f"gimbal_sigma_min_pitch_{deg}"] == pytest.approx(predicted, rel=1e-6)
        assert f[f"gimbal_rank_pitch_{deg}"] == 3
    assert f["gimbal_sigma_min_pitch_90"] < 1e-8
    assert f["gimbal_rank_pitch_90"] == 2
    assert f["gimbal_same_rotation_error"] < 1e-15
    assert f["gimbal_locked"] == 1.0
    assert f["gimbal_locked_yaw_deg"] == pytest.approx(30.0, abs=1e-9)


def test_03_slerp_versus_nlerp(lesson03: tuple[dict[str, float], pathlib.Path]) -> None:
    """slerp's angular velocity is constant; nlerp's deviates by 1 − sin Ω/Ω (Ω = 75°) at the
    ends, and its angle lags the linear one by a few degrees; the chart is written."""
    f, out = lesson03
    omega = math.radians(75.0)
    assert f["slerp_velocity_deviation"] < 1e-8
    assert f["nlerp_velocity_deviation"] > 0.2
    assert f["nlerp_velocity_deviation"] == pytest.approx(1 - math.sin(omega) / omega, rel=1e-4)
    t = np.linspace(0.0, 1.0, 100001)
    lag = 2 * np.arctan2(t * math.sin(omega), 1 - t + t * math.cos(omega)) - t * 2 * omega
    assert f["nlerp_max_angle_lag_deg"] == pytest.approx(math.degrees(np.abs(lag).max()), rel=1e-3)
    assert (out / "slerp_vs_nlerp.png").stat().st_size > 1000


# --- lesson 04 ---------------------------------------------------------------------------------


def test_04_perspective_entries(lesson04: tuple[dict[str, float], pathlib.Path]) -> None:
    """c/a, c, −(f+n)/(f−n), −2fn/(f−n) for fovy 60°, aspect 16/9, n = 0.1, f = 1000."""
    f, _ = lesson04
    c = 1 / math.tan(math.radians(30))
    n, far = 0.1, 1000.0
    assert f["p00"] == pytest.approx(c * 9 / 16, rel=1e-12)
    assert f["p11"] == pytest.approx(c, rel=1e-12)
    assert f["p22"] == pytest.approx(-(far + n) / (far - n), rel=1e-12)
    assert f["p23"] == pytest.approx(-2 * far * n / (far - n), rel=1e-12)


def test_04_point_journey(lesson04: tuple[dict[str, float], pathlib.Path]) -> None:
    """Clip w = −z_view; the window point lies in the 640x360 viewport with depth in (0, 1)."""
    f, _ = lesson04
    assert f["journey_clip_w"] == pytest.approx(-f["journey_view_z"], abs=0)
    assert 0 < f["journey_window_x"] < 640 and 0 < f["journey_window_y"] < 360
    assert 0 < f["journey_window_z"] < 1


def test_04_d24_matches_closed_form(lesson04: tuple[dict[str, float], pathlib.Path]) -> None:
    """D24: Δz ≈ z²(f − n)/(f n (2^24 − 1)) (first order), within 1% up to z = 100 and a factor
    1.5 at 500 where Δz/z ~ 3e-4 is still small; reversed-Z D24 is the same (d_rev = 1 − d)."""
    f, _ = lesson04
    n, far = f["near"], f["far"]
    for z, rel in ((1.0, 1e-2), (10.0, 1e-2), (100.0, 1e-2), (500.0, 0.5)):
        formula = z * z * (far - n) / (far * n * D24_MAX)
        assert f[f"d24_step_at_{z:g}"] == pytest.approx(formula, rel=rel)
        assert f[f"reversed_d24_step_at_{z:g}"] == pytest.approx(f[f"d24_step_at_{z:g}"], rel=1e-2)
    assert f["reversed_d24_over_d24_median"] == pytest.approx(1.0, abs=1e-3)


def test_04_float32_standard_versus_d24(lesson04: tuple[dict[str, float], pathlib.Path]) -> None:
    """Standard float32 equals D24 for d >= ½ (z >= 2fn/(f + n)), both stepping by 2^-24, and is
    finer only below that; Δz there is ulp32(d)·z²(f − n)/(f n)."""
    f, _ = lesson04
    n, far = f["near"], f["far"]
    assert f["float32_d24_crossover"] == pytest.approx(2 * far * n / (far + n), rel=1e-12)
    assert f["float32_over_d24_min_beyond_crossover"] > 1 - 1e-4
    assert f["float32_over_d24_max_beyond_crossover"] < 1 + 1e-4
    assert f["float32_over_d24_min_below_crossover"] < 0.01
    assert f["float32_worse_than_d24_fraction"] == 0.0
    for z in (1.0, 10.0, 100.0):
        d = far * (z - n) / ((far - n) * z)
        ulp = float(np.spacing(np.float32(d)))
        assert f[f"float32_step_at_{z:g}"] == pytest.approx(
            ulp * z * z * (far - n) / (far * n), rel=1e-2
        )


def test_04_reversed_z_relative_precision(lesson04: tuple[dict[str, float], pathlib.Path]) -> None:
    """Reversed-Z float32 (ZERO_TO_ONE): Δz/z ≈ (ulp(d)/d)(1 − z/f) stays within [2^-25, 2^-23]
    for z <= f/2 while standard float32 spans six orders of magnitude; without glClipControl
    reversed-Z is only 2x finer than D24 (NDC z near −1 has spacing 2^-24, d spacing 2^-25)."""
    f, out = lesson04
    assert 2**-25 <= f["reversed_float32_rel_min"] <= f["reversed_float32_rel_max"] <= 2**-23
    assert f["reversed_float32_rel_max"] / f["reversed_float32_rel_min"] < 4
    assert f["float32_rel_max"] / f["float32_rel_min"] > 1e5
    for z in (1.0, 10.0, 100.0, 500.0):
        assert 2**-25 <= f[f"reversed_float32_step_at_{z:g}"] / z <= 2**-23
    assert f["reversed_float32_step_at_500"] < f["float32_step_at_500"] / 1000
    assert f["reversed_gl_over_d24_median"] == pytest.approx(0.5, rel=1e-2)
    assert (out / "depth_precision.png").stat().st_size > 1000


@pytest.mark.parametrize("filename", ["03_transforms.py", "04_projection.py"])
def test_lessons_main_without_figures(
    filename: str, capsys: pytest.CaptureFixture[str], tmp_path: pathlib.Path
) -> None:
    """main(["--no-figures"]) prints and writes nothing; main(["--out", dir]) writes a PNG."""
    lesson = load_lesson(filename)
    assert lesson.main(["--no-figures"]) == 0
    assert "=" in capsys.readouterr().out
    assert lesson.main(["--out", str(tmp_path / "figs")]) == 0
    assert list((tmp_path / "figs").glob("*.png"))
