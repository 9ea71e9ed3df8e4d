"""``rtgp study ao`` runs headless (small sizes) and shows SSAO failing where theory says:
its error concentrates in the halo band around depth discontinuities, and kernel points
that leave the screen miss their occluders. Times are printed, never asserted."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.study.ao import AoStudySettings, run
from rtgp_lab.study.registry import STUDIES


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_ao")
    settings = AoStudySettings(width=64, height=48, radii=(0.5, 1.0), kernels=(8, 32),
                               truth_rays=64, ray_counts=(4, 16), repeats=1)  # fmt: skip
    return run(out, settings), out


def test_registered_and_charted(study) -> None:
    result, out = study
    assert "ao" in STUDIES
    assert (out / "ao.png").is_file()
    assert result["settings"]["covered"] == 64 * 48  # the floor and wall fill the view


def test_ssao_fails_at_halos_and_off_screen_occluders(study) -> None:
    """In every configuration the halo band's mean error exceeds the rest's, and where the
    truth's occluders are off-screen (the box the left edge cuts) SSAO misses them: that
    band fails (> 0.1 and > twice the rest); kernel points leave the screen and the range
    check rejects some samples. Ray-cast AO's error falls with the ray count."""
    for r in study[0]["radii"].values():
        for row in r["ssao"]:
            assert row["error_halo"] > row["error_rest"]
            assert row["fails_off_screen"] and row["edge_pixels"] > 0
            assert row["halo_pixels"] > 0 and row["off_screen"] > 0 and row["rejected"] > 0
        errors = [row["error_all"] for row in r["raycast"]]
        assert errors[1] < errors[0]
