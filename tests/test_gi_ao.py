"""Ambient occlusion (``gi/ao.py``): ray-cast AO against closed forms, SSAO against depth
buffers made analytically (a wall, a foreground slab in front of it)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.geometry.camera import perspective
from rtgp_lab.gi.ao import SsaoSettings, raycast_ao, ssao
from rtgp_lab.spatial.bvh import BVH

BIG = 1e4


def quad(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    return np.array([[a, b, c], [a, c, d]], dtype=np.float64)


def floor(size: float = BIG) -> np.ndarray:
    """The plane y = 0 as two triangles."""
    s = size
    return quad(np.array([-s, 0, -s]), np.array([-s, 0, s]), np.array([s, 0, s]),
                np.array([s, 0, -s]))  # fmt: skip


def wall(x: float = 0.0, size: float = BIG) -> np.ndarray:
    """The plane x = ``x`` as two triangles."""
    s = size
    return quad(np.array([x, -s, -s]), np.array([x, s, -s]), np.array([x, s, s]),
                np.array([x, -s, s]))  # fmt: skip


def test_a_plane_occludes_nothing() -> None:
    """A point of an infinite plane with its normal: AO = 0, no ray hits."""
    bvh = BVH.from_triangles(floor())
    p = np.random.default_rng(0).uniform(-5, 5, (50, 3)) * [1, 0, 1]
    ao = raycast_ao(bvh, p, np.tile([0.0, 1.0, 0.0], (50, 1)), 64, 10.0)
    assert ao.occluded.sum() == 0


@pytest.mark.parametrize("x", [0.1, 0.25, 0.5, 0.8])
def test_floor_by_a_wall_closed_form(x: float) -> None:
    """A point of the floor at distance d = x·R from an infinite wall: AO = (acos x −
    x·√(1 − x²)) / π (module docstring), within 3 standard errors of 4096 stratified rays
    averaged over 16 points."""
    r = 2.0
    bvh = BVH.from_triangles(np.concatenate([floor(), wall(x * r)]))
    z = np.linspace(-3.0, 3.0, 16)
    p = np.stack([np.zeros(16), np.zeros(16), z], axis=1)
    ao = raycast_ao(bvh, p, np.tile([0.0, 1.0, 0.0], (16, 1)), 4096, r)
    exact = (math.acos(x) - x * math.sqrt(1 - x * x)) / math.pi
    sigma = math.sqrt(exact * (1 - exact) / (4096 * 16))
    assert ao.occlusion.mean() == pytest.approx(exact, abs=3 * sigma + 1e-3)


def test_inside_a_closed_box_everything_is_occluded() -> None:
    """The centre of the floor inside a unit box: every ray hits a wall within R = 2."""
    lo, hi = np.zeros(3), np.ones(3)
    c = [np.array([x, y, z]) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.concatenate([quad(*(c[i] for i in f)) for f in faces])
    assert np.all(tris >= lo) and np.all(tris <= hi)
    ao = raycast_ao(BVH.from_triangles(tris), [[0.5, 0.0, 0.5]], [[0.0, 1.0, 0.0]], 256, 2.0)
    assert ao.occluded[0] == 256


# SSAO on analytic depth buffers: a camera at the origin looking down −z at a wall z = −5.
W, H = 64, 48
PROJ = perspective(math.radians(60.0), W / H, 0.5, 50.0)


def window_depth(view_z: np.ndarray) -> np.ndarray:
    """Window depth of view-space z (< 0) through PROJ: ½·(z_ndc + 1)."""
    ndc = (PROJ[2, 2] * view_z + PROJ[2, 3]) / -view_z
    return 0.5 * (ndc + 1.0)


def wall_and_slab(slab_z: float | None) -> tuple[np.ndarray, np.ndarray]:
    """(depth, normals) y up: the wall at z = −5, and where x < W/2 a slab facing the eye at
    ``slab_z`` (None: no slab). Normals (0, 0, 1) everywhere."""
    z = np.full((H, W), -5.0)
    if slab_z is not None:
        z[:, : W // 2] = slab_z
    n = np.zeros((H, W, 3))
    n[..., 2] = 1.0
    return window_depth(z), n


def test_ssao_of_a_flat_wall_is_zero() -> None:
    depth, n = wall_and_slab(None)
    result = ssao(depth, n, PROJ, SsaoSettings(samples=32, radius=0.5))
    assert result.occluded.sum() == 0 and result.rejected.sum() == 0
    assert result.occlusion.max() == 0.0


def test_range_check_turns_the_halo_into_rejections() -> None:
    """Wall pixels beside a slab 3 units in front: without the range check their kernel
    points behind the slab's pixels count as occluded (a halo on the wall); with it the same
    samples are rejected (|Δz| = 3 ≥ R) and the wall away from the edge stays at 0."""
    depth, n = wall_and_slab(-2.0)
    plain = ssao(depth, n, PROJ, SsaoSettings(samples=32, radius=0.5, range_check=False))
    checked = ssao(depth, n, PROJ, SsaoSettings(samples=32, radius=0.5))
    edge = slice(W // 2, W // 2 + 2)
    assert plain.occluded[:, edge].sum() > 0
    assert checked.occluded[:, edge].sum() == 0
    assert checked.rejected[:, edge].sum() == plain.occluded[:, edge].sum()
    assert plain.occluded[:, W // 2 + 8 :].sum() == 0  # far from the edge: nothing


def test_kernel_points_off_screen_are_counted() -> None:
    """A radius larger than the view: pixels at the border lose samples off-screen."""
    depth, n = wall_and_slab(None)
    result = ssao(depth, n, PROJ, SsaoSettings(samples=16, radius=3.0))
    assert result.off_screen[:, 0].sum() > 0 and result.off_screen[H // 2, W // 2] == 0
    assert np.all(result.occluded + result.rejected + result.off_screen <= 16)


def test_bad_input_is_one_line() -> None:
    depth, n = wall_and_slab(None)
    with pytest.raises(ValueError, match="normals \\(H, W, 3\\)"):
        ssao(depth, n[:, :, :2], PROJ, SsaoSettings())
    with pytest.raises(ValueError, match="depth must be finite"):
        ssao(np.where(depth > 0, np.nan, depth), n, PROJ, SsaoSettings())
    for field, value in (("samples", 0), ("radius", -1.0), ("radius", math.inf), ("blur", 0)):
        with pytest.raises(ValueError, match=f"SsaoSettings.{field} must be"):
            SsaoSettings(**{field: value})  # type: ignore[arg-type]
    bvh = BVH.from_triangles(floor())
    with pytest.raises(ValueError, match="samples must be a positive square"):
        raycast_ao(bvh, [[0, 0, 0]], [[0, 1, 0]], 10, 1.0)
    with pytest.raises(ValueError, match="max_distance must be finite and > 0"):
        raycast_ao(bvh, [[0, 0, 0]], [[0, 1, 0]], 16, -1.0)
    with pytest.raises(ValueError, match="finite \\(n, 3\\)"):
        raycast_ao(bvh, [[0, np.nan, 0]], [[0, 1, 0]], 16, 1.0)
