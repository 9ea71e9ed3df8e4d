"""Lesson 10 (physics) runs headless and prints the figures the theory predicts."""

from __future__ import annotations

import math
import pathlib

import pytest

from lessons import load_lesson
from rtgp_lab.cli import main as rtgp


@pytest.fixture(scope="module")
def lesson10(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_10")
    return load_lesson("10_physics.py").run(out), out


def test_falling_body(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """a = 10, h = 1, t = 10: Euler ½ a h² n(n − 1) = 450, Euler-Cromer n(n + 1): 550,
    Verlet exact 500; Euler's x at t = 4 is 60 (the notes' table says 70)."""
    f, _ = lesson10
    assert (f["fall_euler"], f["fall_euler_cromer"], f["fall_verlet"]) == (450.0, 550.0, 500.0)
    assert f["fall_euler_t4"] == 60.0


def test_energy_after_1000_periods(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """ωh = 0.1, 62831 steps: RK4 0.9991, Verlet 0.9992, Euler-Cromer within ±5 %
    (its range [1/(1 + y/2), 1/(1 − y/2)]), Euler (1 + y²)ⁿ ≈ 3e271."""
    f, _ = lesson10
    y, n = 0.1, 62831
    assert f["energy_steps"] == n
    assert round(f["energy_rk4"], 4) == 0.9991
    assert round(f["energy_verlet"], 4) == round(f["energy_stormer"], 4) == 0.9992
    assert abs(f["energy_euler_cromer"] - 1) < 0.05
    assert f["energy_euler_cromer_max"] == pytest.approx(1 / (1 - y / 2), rel=1e-6)
    assert f["energy_euler_cromer_min"] == pytest.approx(1 / (1 + y / 2), rel=1e-6)
    assert math.log(f["energy_euler"]) == pytest.approx(n * math.log1p(y * y), rel=1e-9)
    for method in ("euler_richardson", "rk4", "verlet", "stormer"):
        assert f[f"energy_{method}"] == pytest.approx(f[f"energy_{method}_theory"], rel=1e-8)


def test_stability_limits(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """Bisection: 0, 2, 0, 2√2, 2, 2 to three digits; |λ(0.5)| = √1.25, (1 + 0.5⁴/4)^½."""
    f, _ = lesson10
    expected = {"euler": 0.0, "euler_cromer": 2.0, "euler_richardson": 0.0, "rk4": 2.828,
                "verlet": 2.0, "stormer": 2.0}  # fmt: skip
    assert {m: round(f[f"limit_{m}"], 3) for m in expected} == expected
    assert f["amplification_euler_0.5"] == pytest.approx(math.sqrt(1.25), rel=1e-12)
    assert f["amplification_euler_richardson_0.5"] == pytest.approx((1 + 0.5**4 / 4) ** 0.5)
    assert f["amplification_verlet_0.5"] == pytest.approx(1.0, abs=1e-15)


def test_damped_spring(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """ζ = 0.1, ω₀ = 10: Euler's limit 2ζ/ω₀ = 0.02 s, Euler-Cromer's 2(√1.01 − 0.1)/10;
    below each the spring's energy falls, above it grows."""
    f, out = lesson10
    assert f["damped_euler_limit"] == pytest.approx(0.02, rel=1e-9)
    cromer = 2 * (math.sqrt(1.01) - 0.1) / 10
    assert f["damped_euler_cromer_limit"] == pytest.approx(cromer, rel=1e-9)
    for method in ("euler", "euler_cromer"):
        assert f[f"damped_{method}_below"] < 1 < f[f"damped_{method}_above"]
    for name in ("amplification.png", "energy.png", "damped_spring.png"):
        assert (out / name).stat().st_size > 1000


def test_rtgp_lesson_10_unknown_argument_is_a_usage_error(capsys) -> None:
    """``rtgp lesson 10`` finds the script; a bad option is argparse's exit 2, nothing run."""
    with pytest.raises(SystemExit) as info:
        rtgp(["lesson", "10", "--bogus"])
    assert info.value.code == 2
    assert "unrecognized arguments: --bogus" in capsys.readouterr().err


def test_pendulum_of_joints(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """A rod on a point joint: the physical pendulum's period within 0.2 %. On the swinging
    three-rod chain substeps, not iterations, shrink the joint error."""
    f, _ = lesson10
    assert f["pendulum_period"] == pytest.approx(f["pendulum_theory"], rel=2e-3)
    assert f["pendulum_error"] < 1e-5
    assert f["chain3_sub4_error"] < 0.5 * f["chain3_it20_error"]
    assert f["chain3_it20_error"] > 0.5 * f["chain3_it2_error"]


def test_ragdoll(lesson10: tuple[dict[str, float], pathlib.Path]) -> None:
    """The cones hold the limbs within a few degrees; drag takes energy out."""
    f, _ = lesson10
    assert f["ragdoll_cone_excess"] < math.radians(5)
    assert f["ragdoll_worst_error"] < 0.05
    assert f["ragdoll_energy_ratio"] < 1.0
