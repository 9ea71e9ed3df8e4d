"""Ray tracing over a two-level BVH (``gi/raytrace.py``): the closest hit against brute force
over every triangle of every instance, the primary rays' triangles against the rasterizer's
prim id image, the shadow rays' verdicts against brute-force shadow rays, and the instance
transform."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import rtgp_lab
from rtgp_lab.geometry.rays import ray_triangle_watertight
from rtgp_lab.geometry.shadow_rays import first_hits
from rtgp_lab.geometry.transforms import compose, rotate_axis, scale, transform_points, translate
from rtgp_lab.gi import raytrace
from rtgp_lab.gi.raytrace import TwoLevel
from rtgp_lab.scene.load import load_scene


def world_triangles(accel: TwoLevel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All triangles of all instances in world space, with their instance and row."""
    tris, inst, row = [], [], []
    for i, b in enumerate(accel.blas_of):
        t = accel.blas[b].triangles
        assert t is not None
        tris.append(transform_points(accel.world_from_model[i], t.reshape(-1, 3)).reshape(-1, 3, 3))
        inst.append(np.full(len(t), i))
        row.append(np.arange(len(t)))
    return np.concatenate(tris), np.concatenate(inst), np.concatenate(row)


def random_scene(seed: int) -> tuple[TwoLevel, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    meshes = [
        rng.uniform(-1, 1, (int(rng.integers(1, 12)), 3, 3)) for _ in range(rng.integers(1, 4))
    ]
    instances = []
    for _ in range(int(rng.integers(1, 6))):
        axis = rng.normal(size=3)
        m = compose(translate(rng.uniform(-3, 3, 3)), rotate_axis(axis, float(rng.uniform(0, 6))),
                    scale(rng.uniform(0.5, 2.0, 3)))  # fmt: skip
        instances.append((int(rng.integers(0, len(meshes))), m))
    accel = TwoLevel.build(meshes, instances)
    origins = rng.uniform(-6, 6, (64, 3))
    targets = rng.uniform(-3, 3, (64, 3))
    return accel, origins, targets - origins


@given(st.integers(0, 2**32 - 1))
def test_closest_hit_equals_brute_force(seed: int) -> None:
    """The TLAS + BLAS closest hit is the nearest of all triangles of all instances in world
    space: the same t (to round-off of the instance transform) and, where the nearest is
    clear of the second by more than that, the same instance and triangle."""
    accel, o, d = random_scene(seed)
    hits = accel.trace(o, d)
    tris, inst, row = world_triangles(accel)
    t_all, _ = ray_triangle_watertight(o[:, None], d[:, None], tris[None], 0.0, np.inf)
    order = np.sort(np.c_[t_all, np.full(len(o), np.inf)], axis=1)
    best = order[:, 0]
    with np.errstate(invalid="ignore"):
        clear = ~np.isfinite(order[:, 1]) | (order[:, 1] - best > 1e-7 * (1 + best))
    missed = ~np.isfinite(best)
    np.testing.assert_array_equal(hits.instance[missed & clear], -1)
    both = np.isfinite(best) & np.isfinite(hits.t)
    np.testing.assert_allclose(hits.t[both], best[both], rtol=1e-9, atol=1e-12)
    k = np.argmin(t_all, axis=1)
    sure = clear & ~missed
    np.testing.assert_array_equal(hits.instance[sure], inst[k[sure]])
    np.testing.assert_array_equal(hits.triangle[sure], row[k[sure]])
    assert np.all(hits.tlas_nodes >= 1)
    # Any-hit: the same rays hit something, and the traversal never does more BLAS work.
    first = accel.trace(o, d, any_hit=True)
    np.testing.assert_array_equal(first.instance >= 0, hits.instance >= 0)
    assert np.all(first.blas_nodes <= hits.blas_nodes)


def test_translated_instance_hit_where_expected() -> None:
    """One BLAS (a triangle at z = 0), two instances: as is and moved by (10, 0, −2). A ray
    down −z at x = 10.2 hits the moved one at t = 7, one at x = 0.2 the other at t = 5, one at
    x = 5 nothing; the moved instance's barycentrics are those of the unmoved one."""
    tri = np.array([[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]])
    accel = TwoLevel.build([tri], [(0, np.eye(4)), (0, translate([10.0, 0.0, -2.0]))])
    o = np.array([[10.2, 0.0, 5.0], [0.2, 0.0, 5.0], [5.0, 0.0, 5.0]])
    hits = accel.trace(o, np.tile([0.0, 0.0, -1.0], (3, 1)))
    np.testing.assert_array_equal(hits.instance, [1, 0, -1])
    np.testing.assert_array_equal(hits.triangle, [0, 0, -1])
    np.testing.assert_allclose(hits.t[:2], [7.0, 5.0])
    np.testing.assert_allclose(hits.bary[0], hits.bary[1])
    assert accel.blas_of.tolist() == [0, 0]


@pytest.fixture(scope="module")
def floor_scene() -> tuple[object, np.ndarray, dict[str, dict[str, np.ndarray]]]:
    scene = load_scene("shadow_floor")
    image, records = raytrace.render(scene, 80, 60)
    return scene, image, records


def test_primary_hits_equal_the_rasterizers_prim_ids(floor_scene) -> None:  # type: ignore[no-untyped-def]
    """Wherever the pixel centre is more than 1e-4 (barycentric) inside the ray's triangle,
    the rasterizer drew that triangle there (its global prim id)."""
    scene, _, records = floor_scene
    rays = records["rays"]
    frame = rtgp_lab.render(scene, 80, 60)
    raster = frame.prim_id.reshape(-1)
    inside = np.nan_to_num(rays["bary"], nan=-1.0).min(axis=1) > 1e-4
    assert inside.sum() > 0.5 * len(raster)
    np.testing.assert_array_equal(rays["prim"][inside], raster[inside])


def test_orthographic_camera_rays_are_parallel_and_match_the_rasterizer() -> None:
    """The ``triangles`` scene's camera is the identity (orthographic): every primary ray
    has the same direction, and the ray's triangle is the rasterizer's away from edges."""
    scene = load_scene("triangles")
    _, records = raytrace.render(scene, 40, 30)
    rays = records["rays"]
    np.testing.assert_allclose(rays["direction"], np.tile(rays["direction"][0], (1200, 1)))
    inside = np.nan_to_num(rays["bary"], nan=-1.0).min(axis=1) > 1e-4
    assert inside.sum() > 100
    raster = rtgp_lab.render(scene, 40, 30).prim_id.reshape(-1)
    np.testing.assert_array_equal(rays["prim"][inside], raster[inside])


def test_shadow_verdicts_equal_brute_force(floor_scene) -> None:  # type: ignore[no-untyped-def]
    """Each shadow ray's verdict is the brute-force one over all world triangles
    (``shadow_rays.first_hits``) on the same segment; some rays are shadowed, some lit."""
    scene, _, records = floor_scene
    sh = records["shadow"]
    tris, _, _ = world_triangles(TwoLevel.from_scene(scene))
    t_max = float(sh["t_max"][0])
    assert np.all(sh["t_max"] == t_max)  # the scene's one shadowing light is directional
    t, _ = first_hits(sh["origin"], sh["direction"], tris, t_max)
    np.testing.assert_array_equal(sh["occluded"], np.isfinite(t) & (t <= t_max))
    assert 0 < sh["occluded"].sum() < len(sh["occluded"])


def test_image_is_miss_colour_where_no_hit_and_deterministic(floor_scene) -> None:  # type: ignore[no-untyped-def]
    scene, image, records = floor_scene
    missed = (records["rays"]["instance"] < 0).reshape(image.shape[:2])
    np.testing.assert_array_equal(
        image[missed], np.tile(scene.state.clear_color, (missed.sum(), 1))
    )
    again, rec2 = raytrace.render(scene, 80, 60)
    assert again.tobytes() == image.tobytes()
    for table in ("rays", "shadow"):
        for key, col in records[table].items():
            assert rec2[table][key].tobytes() == col.tobytes(), (table, key)


@pytest.mark.parametrize("size", [(0, 4), (4, -1), (4, 10**6), (2.5, 4), (True, 4)])
def test_bad_sizes_are_one_clear_line(size: tuple[object, object]) -> None:
    scene = load_scene("triangles")
    with pytest.raises(ValueError, match=r"raytrace.render: (width|height) must be") as e:
        raytrace.render(scene, *size)  # type: ignore[arg-type]
    assert "\n" not in str(e.value)
