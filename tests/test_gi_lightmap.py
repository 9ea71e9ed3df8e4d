"""Light maps (``gi/lightmap.py``): the baked shadow of a box equals the texels whose ray to
the light meets the box (ray/AABB slabs, ``geometry/rays.py``, an independent test), lit
texels hold n·l exactly, and AO darkens only near the box."""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.geometry.rays import ray_aabb
from rtgp_lab.gi.lightmap import Chart, bake_lightmap
from rtgp_lab.scene.meshes import cube
from rtgp_lab.spatial.bvh import BVH

FLOOR = Chart(origin=(-4.0, 0.0, 4.0), u_axis=(8.0, 0.0, 0.0), v_axis=(0.0, 0.0, -8.0))
LO, HI = np.array([-0.5, 0.5, -0.5]), np.array([0.5, 1.5, 0.5])  # a unit box 0.5 above
LIGHT = (-0.4, -1.0, -0.3)


def scene() -> BVH:
    box = cube(1.0)
    p = np.asarray(box.positions, dtype=np.float64)[:, :3] + (LO + HI) / 2
    floor_tris = np.array([[[-9, 0, -9], [-9, 0, 9], [9, 0, 9]], [[-9, 0, -9], [9, 0, 9],
                                                                   [9, 0, -9]]], float)  # fmt: skip
    return BVH.from_triangles(np.concatenate([p[np.asarray(box.indices).reshape(-1, 3)],
                                              floor_tris]))  # fmt: skip


def test_shadow_and_lit_texels() -> None:
    lm = bake_lightmap(scene(), FLOOR, 64, 64, LIGHT, ambient=0.0, ao_rays=1)
    assert FLOOR.normal.tolist() == [0.0, 1.0, 0.0]
    p = FLOOR.texel_points(64, 64).reshape(-1, 3)
    l = -np.asarray(LIGHT) / np.linalg.norm(LIGHT)
    shadowed = np.isfinite(ray_aabb(p, np.broadcast_to(l, p.shape), LO, HI, 0.0, np.inf))
    cos = float(l @ [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(lm.direct.reshape(-1) == 0.0, shadowed)
    np.testing.assert_allclose(lm.direct.reshape(-1)[~shadowed], cos, rtol=0, atol=0)
    assert 20 < shadowed.sum() < 64 * 64 // 4


def test_ao_darkens_only_near_the_box() -> None:
    """The box floats 0.5 above the floor: with R = 0.4 no floor texel reaches it (AO = 0
    everywhere); with R = 2 the texels under it are occluded and the far corner is not."""
    bvh = scene()
    near = bake_lightmap(bvh, FLOOR, 32, 32, LIGHT, ao_rays=16, ao_distance=0.4)
    assert near.ao.max() == 0.0
    far = bake_lightmap(bvh, FLOOR, 32, 32, LIGHT, ao_rays=64, ao_distance=2.0)
    assert far.ao[16, 16] > 0.3 and far.ao[0, 0] == 0.0
    value = far.texture.levels[0][..., 0]
    np.testing.assert_allclose(value, far.direct + 0.3 * (1 - far.ao), rtol=1e-6)


def test_bad_input_is_one_line() -> None:
    bvh = scene()
    with pytest.raises(ValueError, match="width must be an integer in 1"):
        bake_lightmap(bvh, FLOOR, 0, 4, LIGHT)
    with pytest.raises(ValueError, match="light_direction must be a finite non-zero"):
        bake_lightmap(bvh, FLOOR, 4, 4, (0.0, np.nan, 0.0))
    with pytest.raises(ValueError, match="ambient must be finite"):
        bake_lightmap(bvh, FLOOR, 4, 4, LIGHT, ambient=-1.0)
