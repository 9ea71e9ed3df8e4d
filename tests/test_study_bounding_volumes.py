"""``rtgp study bounding-volumes`` runs headless; its rates obey the volumes' containments.

The oracle of "touching" is exact (BVH + tri_tri on the convex meshes, and centre-in-hull);
the assertions are on counts, never on times (docs/design.md).
"""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.study.bounding_volumes import VOLUMES, BoundingVolumeStudySettings, run
from rtgp_lab.study.registry import STUDIES

SMALL = BoundingVolumeStudySettings(pairs=300, repeats=1)


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_bv")
    return run(out, SMALL), out


def test_every_volume_is_conservative(study) -> None:
    """No volume test drops a pair whose meshes touch."""
    result, _ = study
    for name, data in result["shapes"].items():
        assert 0 < data["touching"] < data["pairs"], name
        for volume in VOLUMES:
            assert data["volumes"][volume]["misses"] == 0, (name, volume)


def test_nested_volumes_keep_nested_pair_sets(study) -> None:
    """26-DOP ⊆ 14-DOP ⊆ tight AABB ⊆ the rotated box's AABB (each adds slab directions to
    the one before, or bounds the vertices more closely), so their false-positive rates can
    only fall in that order."""
    result, _ = study
    for data in result["shapes"].values():
        fp = {v: data["volumes"][v]["false_positive_rate"] for v in VOLUMES}
        assert fp["26-DOP"] <= fp["14-DOP"] <= fp["AABB tight"] <= fp["AABB box"]


def test_where_the_sphere_and_the_obb_fail_or_shine(study) -> None:
    """The plank (a box) is its own OBB: no false positive; its bounding sphere keeps far
    more apart pairs than the rock's, since the plank is elongated (10 : 1 : 2)."""
    result, _ = study
    plank, rock = result["shapes"]["plank"]["volumes"], result["shapes"]["rock"]["volumes"]
    assert plank["OBB"]["false_positive_rate"] == 0.0
    assert plank["sphere"]["false_positive_rate"] > 2 * rock["sphere"]["false_positive_rate"]
    assert plank["sphere"]["false_positive_rate"] > 0.3


def test_study_outputs(study) -> None:
    _, out = study
    assert (out / "bounding_volumes.png").stat().st_size > 1000
    assert "bounding-volumes" in STUDIES
