"""Lessons 05 and 08 and the ray-sphere / ray-triangle studies print the figures theory
predicts (the lesson files start with digits, so they are imported by path)."""

from __future__ import annotations

import math
import pathlib
from typing import Any

import numpy as np
import pytest

from lessons import load_lesson
from rtgp_lab.cli import main as rtgp_main
from rtgp_lab.study.ray_sphere import RaySphereSettings
from rtgp_lab.study.ray_sphere import run as run_ray_sphere
from rtgp_lab.study.ray_triangle import PRECISIONS, TARGETS, TESTS, RayTriangleSettings
from rtgp_lab.study.ray_triangle import run as run_ray_triangle


@pytest.fixture(scope="module")
def lesson05(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_05")
    return load_lesson("05_spatial.py").run(out), out


@pytest.fixture(scope="module")
def lesson08() -> dict[str, float]:
    return load_lesson("08_intersection.py").run(None)


# --- lesson 05 ---------------------------------------------------------------------------------


def test_05_bounding_volumes_nest(lesson05: tuple[dict[str, float], pathlib.Path]) -> None:
    """All contain the capsule; hull = the capsule's own volume (it is convex) ≤ 26-DOP ≤
    18-DOP ≤ 14-DOP ≤ 6-DOP = AABB; the OBB follows the 35° turn (< AABB/3); Welzl ≤ Ritter."""
    f, out = lesson05
    v = {k.removeprefix("volume_"): x for k, x in f.items() if k.startswith("volume_")}
    assert f["contains_all"] == 1.0
    assert v["convex hull"] == pytest.approx(f["mesh_volume"], rel=1e-9)
    assert v["convex hull"] <= v["26-DOP"] <= v["18-DOP"] <= v["14-DOP"] <= v["6-DOP"]
    assert v["6-DOP"] == pytest.approx(v["AABB"], rel=1e-12)
    assert v["OBB (PCA)"] < v["AABB"] / 3
    assert v["sphere (Welzl)"] <= v["sphere (Ritter)"] * (1 + 1e-9)
    assert (out / "bounding_volumes.png").stat().st_size > 0


def test_05_structures_equal_brute_force_with_less_work(
    lesson05: tuple[dict[str, float], pathlib.Path],
) -> None:
    """Every structure finds the same nearest hit for every ray as brute force, with fewer
    tests; the SAH BVH needs under 1/20 of brute force's tests, and SAH beats the middle split
    of the kd-tree and the median split of the BVH in triangle tests."""
    f, out = lesson05
    names = [
        "BVH_top-down_SAH",
        "BVH_top-down_median",
        "BVH_bottom-up",
        "hashed_grid",
        "octree",
        "kd-tree_SAH",
        "kd-tree_middle",
    ]
    for name in names:
        assert f[f"{name}_same_as_brute"] == 1.0, name
        assert f[f"{name}_tests_per_ray"] < f["brute_tests_per_ray"], name
    assert f["BVH_top-down_SAH_tests_per_ray"] < f["brute_tests_per_ray"] / 20
    assert f["BVH_top-down_SAH_prim_tests_per_ray"] < f["BVH_top-down_median_prim_tests_per_ray"]
    assert f["kd-tree_SAH_prim_tests_per_ray"] < f["kd-tree_middle_prim_tests_per_ray"]
    assert f["nearest_same_as_brute"] == 1.0
    assert f["nearest_prim_tests"] < f["brute_tests_per_ray"] / 10
    assert (out / "ray_tests.png").stat().st_size > 0


def test_05_scene_graph_is_not_spatial(lesson05: tuple[dict[str, float], pathlib.Path]) -> None:
    """The BVH pairs o1 with o3, though the graph groups o2 with o3."""
    assert lesson05[0]["bvh_pairs_o1_o3"] == 1.0


# --- lesson 08 ---------------------------------------------------------------------------------


def test_08_ray_sphere(lesson08: dict[str, float]) -> None:
    """t = |c| − r = 4 by all three forms; at D/r = 1e4 in float32 the algebraic hit point is
    off by most of the radius, the stable one by ~ε·D/r; the early outs reject ~all misses."""
    f = lesson08
    for name in ("algebraic", "geometric", "stable"):
        assert f[f"sphere_t_{name}"] == 4.0
    assert f["far_error_stable"] < 1e-4 < 0.1 < f["far_error_algebraic"]
    assert f["early_out_behind"] + f["early_out_wide"] + f["early_out_hit"] == pytest.approx(1.0)
    assert f["early_out_hit"] < 0.05


def test_08_slabs_triangles_polygons(lesson08: dict[str, float]) -> None:
    """Slab t's with zero direction components (1, on a face 1, beside it a miss), the turned
    cube at 5 − √2, the 8-DOP at 4.5; triangle t = 2 with equal barycentrics from both tests;
    the L polygon hit at 1 and missed at its notch."""
    f = lesson08
    assert (f["slab_t"], f["slab_face_t"], f["slab_miss_t"]) == (1.0, 1.0, math.inf)
    assert f["obb_t"] == pytest.approx(5 - math.sqrt(2), abs=1e-12)
    assert f["kdop_t"] == pytest.approx(4.5, abs=1e-12)
    assert f["tri_t"] == 2.0 and f["tri_bary_agree"] < 1e-15
    assert (f["polygon_t"], f["polygon_notch_t"]) == (1.0, math.inf)


def test_08_static_and_sat(lesson08: dict[str, float]) -> None:
    """Plane/box −1 both ways and 0 when cut; touching spheres, boxes and the Arvo corner
    overlap; the OBB pair at 3.0 is separated though every face axis overlaps (an edge/edge
    axis separates); triangles crossing, touching and coplanar overlap, coplanar apart not."""
    f = lesson08
    assert (f["plane_box_vertex"], f["plane_box_extent"], f["plane_box_cut"]) == (-1, -1, 0)
    assert f["spheres_touch"] == f["aabb_touch"] == f["sphere_aabb_corner"] == 1.0
    assert (f["obb_gap_2.6"], f["obb_gap_3.0"], f["obb_gap_3.3"]) == (1.0, 0.0, 0.0)
    assert f["obb_gap_3.0_faces_overlap"] == 1.0
    assert f["tri_crossing"] == f["tri_touching"] == f["tri_coplanar"] == 1.0
    assert f["tri_coplanar_apart"] == 0.0


def test_08_frustum_and_sweeps(lesson08: dict[str, float]) -> None:
    """Frustum codes INSIDE 2, OUTSIDE 0, INTERSECT 1, and the corner sphere INTERSECT although
    1.633 > r = 1.5 from the frustum; sweeps at (5 − ½ − 2)/6 = 5/12 and
    (6 − √3.75)/12 (|(−6, −0.5) + t (12, 0)| = 2)."""
    f = lesson08
    assert f["frustum_sphere_inside"] == 2 and f["frustum_sphere_outside"] == 0
    assert f["frustum_sphere_cut by near"] == 1 and f["frustum_sphere_corner"] == 1
    assert f["frustum_corner_distance"] > 1.5
    assert f["frustum_aabb_inside"] == 2
    assert f["sweep_plane_t"] == pytest.approx(5 / 12, abs=1e-12)
    assert f["sweep_spheres_t"] == pytest.approx((6 - math.sqrt(3.75)) / 12, abs=1e-12)


def test_08_pick_agrees_with_the_rasterizer(lesson08: dict[str, float]) -> None:
    """The picked triangle is the rasterizer's prim_id at the sphere's centre pixel, and at
    every sampled pixel."""
    f = lesson08
    assert f["pick_prim"] == f["raster_prim"] >= 0
    assert f["pick_agree"] == f["pick_total"] > 0


# --- studies -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ray_sphere(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_ray_sphere")
    return run_ray_sphere(out, RaySphereSettings()), out


def test_ray_sphere_stable_beats_algebraic_far_away(
    ray_sphere: tuple[dict[str, Any], pathlib.Path],
) -> None:
    """At D/r = 1e6 in float32 the algebraic hit point is off by far more than the radius and
    the stable one by a few per cent (ε·D/r ≈ 0.12); in float64 the stable form never fails
    (error < 1% up to 1e8)."""
    result, out = ray_sphere
    i = result["ratios"].index(1e6)
    err = result["median_error"]["float32"]
    assert err["stable"][i] < 0.2 < 1.0 < err["algebraic"][i]
    assert result["threshold"]["float64"]["stable"] == math.inf
    assert (out / "ray_sphere.png").stat().st_size > 0


def test_ray_sphere_thresholds_follow_theory(
    ray_sphere: tuple[dict[str, Any], pathlib.Path],
) -> None:
    """The cancelling forms fail (1% of r) within a factor 4 of D/r = √(0.01/ε), in both
    precisions; their error grows like (D/r)² (log-log slope 2 ± 0.3), the stable form's like
    D/r (slope 1 ± 0.3), and it fails at least 100 times farther away in float32."""
    result, _ = ray_sphere
    for p in ("float32", "float64"):
        predicted = result["predicted_threshold"][p]
        for form in ("algebraic", "geometric"):
            assert predicted / 4 <= result["threshold"][p][form] <= predicted * 4, (p, form)
            assert result["slope"][p][form] == pytest.approx(2.0, abs=0.3)
        assert result["slope"][p]["stable"] == pytest.approx(1.0, abs=0.3)
    assert (
        result["threshold"]["float32"]["stable"]
        >= 100 * result["threshold"]["float32"]["algebraic"]
    )


def test_ray_triangle_watertight_does_not_leak(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Rays aimed exactly at shared edges and vertices: the watertight test leaks 0 in float32
    and float64; Möller–Trumbore leaks (≥ 0 by definition; with this seed some rays do)."""
    result = run_ray_triangle(tmp_path, RayTriangleSettings(rays=3000, timing_rays=100, repeats=2))
    mt_leaks = 0
    for p in PRECISIONS:
        for kind in TARGETS:
            assert result["counts"][f"{p}/watertight/{kind}"]["leaks"] == 0
            mt_leaks += result["counts"][f"{p}/moller_trumbore/{kind}"]["leaks"]
    assert mt_leaks > 0
    for p in PRECISIONS:
        for t in TESTS:
            assert result["timing"][f"{p}/{t}"]["ns_per_test"] > 0
    printed = capsys.readouterr().out
    assert "watertight" in printed and "leaks" in printed
    assert (tmp_path / "ray_triangle.png").stat().st_size > 0


def test_study_command_lists_and_rejects(capsys: pytest.CaptureFixture[str]) -> None:
    """``rtgp study --list`` names the studies; an unknown name is a one-line error, status 2."""
    assert rtgp_main(["study", "--list"]) == 0
    listed = capsys.readouterr().out.split()
    assert {"ray-sphere", "ray-triangle"} <= set(listed)
    assert rtgp_main(["study", "no-such-study"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ray-sphere" in err and "ray-triangle" in err


def test_lesson_pick_helper_matches_scene_meshes() -> None:
    """scene_triangles gives one (m, 3, 3) array per mesh, in draw order."""
    import rtgp_lab

    scene = rtgp_lab.load_scene("default")
    tris = load_lesson("08_intersection.py").scene_triangles(scene)
    assert [len(t) for t in tris] == [
        len(np.asarray(m.indices).reshape(-1, 3)) for m in scene.meshes
    ]
