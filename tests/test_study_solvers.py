"""``rtgp study solvers`` run small: the figures behave as the theory says (counts and errors
only; wall times are printed, never asserted)."""

from __future__ import annotations

import contextlib
import io
from typing import Any

import pytest

from rtgp_lab.study.registry import STUDIES
from rtgp_lab.study.solvers import LINK, SolverStudySettings, run

SMALL = SolverStudySettings(
    iterations=(2, 16),
    substeps=(1, 4),
    frames=120,
    stack_iterations=(4,),
    stack_substeps=(1,),
    stack_frames=20,
    stack_height=3,
    pyramid_base=3,
)


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Any, str]:
    out = tmp_path_factory.mktemp("study_solvers") / "not" / "yet"  # made by the study
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        result = run(out, SMALL)
    return result, out, buffer.getvalue()


def by_value(result: dict[str, Any], case: str, family: str) -> dict[int, dict[str, Any]]:
    return {r["value"]: r for r in result["cases"][case][family]}


def test_registered_and_charted(study):
    _, out, text = study
    assert "solvers" in STUDIES
    assert (out / "solvers.png").stat().st_size > 0
    assert "FAIL" in text and "chain 1:100" in text


def test_cost_is_iterations_times_substeps_times_joints(study):
    result, _, _ = study
    for name, case in result["cases"].items():
        if name in ("pyramid", "stack"):
            continue
        for family, runs in case.items():
            for r in runs:
                n = r["value"] if family != "substeps" else SMALL.substep_iterations * r["value"]
                assert r["updates"] == SMALL.links * n


def test_more_iterations_less_error_on_the_equal_chain(study):
    result, _, _ = study
    for family in ("warm", "cold", "split", "relax"):
        runs = by_value(result, "chain", family)
        assert runs[16]["error"] < runs[2]["error"]


def test_the_heavy_chain_fails_in_one_step_and_substeps_rescue_it(study):
    """1:100: sequential impulses in one step per frame leave rods stretched by more than a
    tenth of their length whatever the iterations; four substeps hold them."""
    result, _, _ = study
    for family in ("warm", "cold", "split"):
        assert all(r["failed"] for r in result["cases"]["chain 1:100"][family])
    sub = by_value(result, "chain 1:100", "substeps")
    assert sub[1]["failed"] and not sub[4]["failed"]
    assert sub[4]["error"] < 0.1 * LINK < sub[1]["error"]


def test_piles_are_measured(study):
    result, _, text = study
    for case in ("pyramid", "stack"):
        for runs in result["cases"][case].values():
            for r in runs:
                assert r["updates"] > 0 and r["error"] >= 0.0
    assert "contact points × iterations × substeps" in text
