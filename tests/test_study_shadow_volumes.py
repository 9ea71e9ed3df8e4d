"""``rtgp study shadow-volumes`` runs headless (small frames) and shows where z-pass fails;
times are printed, never asserted (docs/design.md)."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.study.registry import STUDIES
from rtgp_lab.study.shadow_volumes import ShadowVolumeStudySettings, run


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_shadow_volumes")
    settings = ShadowVolumeStudySettings(width=80, height=60, steps=3, repeats=1)
    return run(out, settings), out


def test_registered_and_charted(study) -> None:
    assert "shadow-volumes" in STUDIES
    assert (study[1] / "shadow_volumes.png").is_file()


def test_zpass_fails_only_near_and_inside_the_volume(study) -> None:
    """Far from the box every method equals the rays; with the eye inside the volume
    z-pass misclassifies every floor pixel and z-fail none; the caps cost fill."""
    far, _, inside = study[0]["rows"]
    assert not far["inside"] and inside["inside"]
    assert all(m["mismatched"] == 0 for m in far["methods"].values())
    assert inside["methods"]["zpass"]["mismatched"] == inside["floor"] > 0
    assert inside["methods"]["zpass+caps"]["failed"]
    assert all(r["methods"]["zfail"]["mismatched"] == 0 for r in study[0]["rows"])
    extra = (
        far["methods"]["zfail"]["volume_fragments"] - far["methods"]["zpass"]["volume_fragments"]
    )
    assert extra > 0
