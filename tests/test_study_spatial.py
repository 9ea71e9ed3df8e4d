"""``rtgp study spatial`` runs headless; its counts show what theory predicts.

Counts (tests per ray) are deterministic for a seed, so they are asserted; times are only
printed (docs/design.md). At these small sizes (at most ~1800 triangles) the curves are short,
so the thresholds are about orders: adaptive hierarchies grow far slower than linearly, and
the fixed-schedule subdivisions fail on the teapot in a stadium.
"""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.study.registry import STUDIES
from rtgp_lab.study.spatial import BUILDERS, SpatialStudySettings, run

SMALL = SpatialStudySettings(spheres=(4, 8, 16), subdivisions=(1, 2, 3), rays=120, repeats=1)


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_spatial")
    return run(out, SMALL), out


def test_every_structure_finds_the_brute_force_hits(study) -> None:
    """nearest(tree, ray) = nearest(brute force, ray) for every ray, structure and size."""
    result, _ = study
    for scene in result["scenes"].values():
        for name in BUILDERS:
            assert min(scene["structures"][name]["same_as_brute"]) == 1.0, name


def test_adaptive_hierarchies_grow_sublinearly(study) -> None:
    """The SAH BVH's tests per ray grow with an exponent well below 1 in both scenes, and at
    the largest size it tests under 10 % of what brute force does."""
    result, _ = study
    for scene in result["scenes"].values():
        row = scene["structures"]["BVH SAH"]
        assert row["tests_exponent"] < 0.6
        assert row["tests_per_ray"][-1] < 0.1 * scene["sizes"][-1]


def test_fixed_subdivisions_fail_in_the_stadium(study) -> None:
    """Teapot in a stadium: the grid and the octree crowd the sphere's triangles into a few
    cells, so their tests per ray grow much faster than the SAH BVH's (exponent above its by
    more than 0.4; measured 2.28 and 0.66 against 0.14 at these sizes, where the floor's 512
    fixed triangles still dilute the growth) and end up over 5 times the BVH's, while on the
    uniform scene they stay within 10 times it."""
    result, _ = study
    stadium = result["scenes"]["stadium"]["structures"]
    uniform = result["scenes"]["uniform"]["structures"]
    for name in ("grid", "octree"):
        assert stadium[name]["tests_exponent"] > stadium["BVH SAH"]["tests_exponent"] + 0.4
        assert stadium[name]["tests_per_ray"][-1] > 5 * stadium["BVH SAH"]["tests_per_ray"][-1]
        assert uniform[name]["tests_per_ray"][-1] < 10 * uniform["BVH SAH"]["tests_per_ray"][-1]


def test_study_outputs(study, capsys) -> None:
    _, out = study
    assert (out / "spatial.png").stat().st_size > 1000
    assert "spatial" in STUDIES
