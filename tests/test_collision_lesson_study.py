"""Lesson 09 and ``rtgp study broad-phase`` run headless and print the figures theory predicts.

Only counts are asserted (box tests, swaps, contacts, heights), never times (DESIGN §6): the
study's time exponents are printed, the assertions are on the exponents of the tests counted.
"""

from __future__ import annotations

import math
import pathlib
from typing import Any

import pytest

from lessons import load_lesson as _load
from rtgp_lab.cli import main as rtgp
from rtgp_lab.study.broad_phase import THEORY, BroadPhaseStudySettings
from rtgp_lab.study.broad_phase import run as run_study
from rtgp_lab.study.registry import STUDIES


@pytest.fixture(scope="module")
def lesson09(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_09")
    return _load("09_collision.py").run(out), out


def test_09_chain_counts(lesson09: tuple[dict[str, float], pathlib.Path]) -> None:
    """11 bodies: 55 brute-force tests, 8 AABB pairs; one dropped by the spheres, one by the
    OBBs, one untested (the static post on the static ground); 5 kept, of which 4 touch (one
    ball is 5 cm from the beam's edge)."""
    f, _ = lesson09
    assert f["chain_bodies"] == 11 and f["chain_brute_tests"] == 55
    assert f["chain_sap_tests"] < f["chain_brute_tests"]
    assert f["chain_broad_pairs"] == 8
    assert (f["chain_dropped_sphere"], f["chain_dropped_obb"], f["chain_dropped_static"]) == (
        1, 1, 1)  # fmt: skip
    assert f["chain_kept"] == 5
    assert f["chain_pairs_in_contact"] == 4
    assert f["chain_crate_depth"] == pytest.approx(0.02, abs=1e-12)  # exact box–box
    # The rock mesh is sunk 2 cm; its pole vertex is a triangle corner, so the estimate is 2 cm.
    assert f["chain_rock_depth"] == pytest.approx(0.02, abs=1e-9)
    assert 0 < f["chain_triangle_hits"] <= f["chain_triangle_pairs"]


def test_09_sap_coherence(lesson09: tuple[dict[str, float], pathlib.Path]) -> None:
    """A few swaps per box per frame when moving slowly; a teleport ≈ a random permutation's
    m(m − 1)/4 inversions, m = 2n endpoints."""
    f, _ = lesson09
    n = f["sap_boxes"]
    assert f["sap_swaps_slow"] < 10 * n
    assert f["sap_swaps_teleport"] == pytest.approx(f["sap_swaps_random_inversions"], rel=0.1)
    assert f["sap_tests_per_frame"] < n * (n - 1) / 2 / 5


def test_09_cost_model_counts(lesson09: tuple[dict[str, float], pathlib.Path]) -> None:
    """n_u = all 13 bodies on the first step, then the 12 dynamic ones each step."""
    f, _ = lesson09
    assert f["cost_n_u"] == f["cost_bodies"] + (f["cost_bodies"] - 1) * (f["cost_steps"] - 1)
    assert f["cost_n_v"] > f["cost_n_p"] > 0
    for c in ("cost_c_v_s", "cost_c_p_s", "cost_c_u_s"):
        assert math.isfinite(f[c]) and f[c] > 0  # measured, never bounded (timing)


def test_09_restitution_measured_back(lesson09: tuple[dict[str, float], pathlib.Path]) -> None:
    """−v_after/v_before = e exactly; √(h/H) = e within the discretization bound printed."""
    f, out = lesson09
    assert f["ball_cr_velocity"] == pytest.approx(f["ball_e"], abs=1e-12)
    assert abs(f["ball_cr_first"] - f["ball_e"]) <= f["ball_cr_error_bound"]
    assert f["ball_cr_error_bound"] < 0.01
    assert f["ball_bounces"] >= 3
    for name in ("sap_coherence.png", "bounce.png"):
        assert (out / name).stat().st_size > 1000


# --- the study --------------------------------------------------------------------------------

SMALL = BroadPhaseStudySettings(sizes=(100, 200, 400, 800), repeats=1)
# Loose bounds around the theory of each case's box-test exponent (module docstring of the
# study); at these small sizes boundary effects bend the curves by a few hundredths.
TEST_EXPONENT_BOUNDS = {
    "brute": (1.95, 2.05),
    "sap": (1.45, 1.85),
    "sap-corridor": (0.8, 1.2),
    "sap-clustered": (1.9, 2.05),
    "sap-auto": (1.3, 1.7),
    "grid": (0.8, 1.25),
}


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_broad_phase")
    return run_study(out, SMALL), out


def test_study_tests_exponents(study: tuple[dict[str, Any], pathlib.Path]) -> None:
    """Fitted log-log slopes of box tests: brute 2, SAP 5/3 (cube), 1 (corridor), 2
    (clustered on the sweep axis), 3/2 (the variance axis), grid 1."""
    result, _ = study
    for case, (low, high) in TEST_EXPONENT_BOUNDS.items():
        r = result["cases"][case]
        assert low <= r["tests_exponent"] <= high, (case, r["tests_exponent"])
        assert r["tests_exponent_theory"] == THEORY[case]
        assert math.isfinite(r["time_exponent"])  # reported, not asserted
    brute = result["cases"]["brute"]["tests"]
    assert brute == [n * (n - 1) / 2 for n in SMALL.sizes]
    assert result["cases"]["sap-clustered"]["tests"] == brute  # the worst case is brute force


def test_study_outputs(study: tuple[dict[str, Any], pathlib.Path], capsys) -> None:
    result, out = study
    assert (out / "broad_phase.png").stat().st_size > 1000
    assert set(result["first_call_s"]) == {"brute", "sap", "grid"}
    assert "broad-phase" in STUDIES
    assert rtgp(["study", "--list"]) == 0
    assert "broad-phase" in capsys.readouterr().out
