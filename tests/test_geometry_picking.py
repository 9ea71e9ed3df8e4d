"""Picking: the ray through a pixel centre, and the first hit against the rasterizer."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from strategies import camera_positions, perspective_params, unit_axes

import rtgp_lab
from rtgp_lab.geometry import look_at, perspective
from rtgp_lab.geometry.intersect import Ray, pick, pick_ray

WIDTH, HEIGHT = 640, 480


@st.composite
def cameras(draw: st.DrawFn) -> np.ndarray:
    """(4, 4) clip_from_world of a perspective camera."""
    eye, target = draw(camera_positions()), draw(camera_positions())
    look = target - eye
    assume(np.linalg.norm(look) > 1e-2)
    up = draw(unit_axes())
    assume(np.linalg.norm(np.cross(look / np.linalg.norm(look), up)) > 1e-2)
    fovy, aspect, near, _ = draw(perspective_params())
    # far/near up to 1e4: beyond it float64 NDC z of the near plane loses the 1e-6 checked.
    far = near * draw(st.floats(1.5, 1e4))
    return perspective(fovy, aspect, near, far) @ look_at(eye, target, up)


def _window(clip_from_world: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Image coordinates (x from the left, y from the top, in pixels) and NDC z of p."""
    c = clip_from_world @ np.r_[p, 1.0]
    ndc = c[:3] / c[3]
    return np.array([(ndc[0] + 1) / 2 * WIDTH, (1 - ndc[1]) / 2 * HEIGHT, ndc[2]])


@given(
    clip_from_world=cameras(),
    x=st.integers(0, WIDTH - 1),
    y=st.integers(0, HEIGHT - 1),
    t=st.floats(0.0, 1.0),
)
@example(
    clip_from_world=perspective(1.0, 4 / 3, 0.5, 50.0) @ look_at([0, 0, 5.0], [0, 0, 0], [0, 1, 0]),
    x=0,
    y=0,
    t=0.5,
)
def test_pick_ray_passes_through_the_pixel_centre(
    clip_from_world: np.ndarray, x: int, y: int, t: float
) -> None:
    """Every point of the ray between the near and far planes projects to the pixel centre
    (x + ½, y + ½) in image coordinates; the origin is on the near plane (NDC z = −1) and the
    direction is unit length."""
    ray = pick_ray(x, y, WIDTH, HEIGHT, clip_from_world)
    assert abs(np.linalg.norm(ray.direction) - 1.0) < 1e-12
    origin_w = _window(clip_from_world, ray.origin)
    assert abs(origin_w[2] + 1.0) < 1e-6
    # A point a fraction t of the way to the far plane.
    far_point = np.linalg.inv(clip_from_world) @ np.array(
        [2 * (x + 0.5) / WIDTH - 1, 1 - 2 * (y + 0.5) / HEIGHT, 1.0, 1.0]
    )
    far_point = far_point[:3] / far_point[3]
    p = ray.origin + t * float(np.linalg.norm(far_point - ray.origin)) * ray.direction
    w = _window(clip_from_world, p)
    note(f"window {w}")
    assert np.allclose(w[:2], [x + 0.5, y + 0.5], atol=1e-4)


def test_pick_ray_broadcasts_over_pixels() -> None:
    """Arrays of pixels give arrays of rays equal to the one-by-one rays."""
    m = perspective(1.0, 4 / 3, 0.5, 50.0) @ look_at([0, 0, 5.0], [0, 0, 0], [0, 1, 0])
    xs, ys = np.array([0, 100, 639]), np.array([0, 240, 479])
    rays = pick_ray(xs, ys, WIDTH, HEIGHT, m)
    for i in range(3):
        one = pick_ray(int(xs[i]), int(ys[i]), WIDTH, HEIGHT, m)
        assert np.array_equal(rays.origin[i], one.origin)
        assert np.array_equal(rays.direction[i], one.direction)


def test_pick_ties_go_to_the_first_mesh_and_triangle() -> None:
    """Two identical triangles in two meshes: the first drawn wins, as with depth test LESS."""
    tri = np.array([[[-1.0, -1, 0], [1, -1, 0], [0, 1, 0]]])
    ray = Ray(np.array([0.0, 0, 5]), np.array([0.0, 0, -1]))
    hit = pick(ray, [np.r_[tri, tri], tri])
    assert hit is not None and (hit.mesh, hit.triangle, hit.t) == (0, 0, 5.0)
    assert pick(ray, [tri], cull="front") is None  # counter-clockwise towards the ray


@pytest.fixture(scope="module")
def default_frame() -> tuple[rtgp_lab.Scene, np.ndarray, list[np.ndarray]]:
    scene = rtgp_lab.load_scene("default")
    frame = rtgp_lab.render(scene, WIDTH, HEIGHT)
    meshes = []
    for mesh in scene.meshes:
        p = np.c_[np.asarray(mesh.positions)[:, :3], np.ones(len(mesh.positions))]
        world = (p @ np.asarray(mesh.world_from_model).T)[:, :3]
        meshes.append(world[np.asarray(mesh.indices).reshape(-1, 3)])
    return scene, frame.prim_id, meshes


def _plane_barycentrics(ray: Ray, tri: np.ndarray) -> np.ndarray:
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    u, v, _ = np.linalg.solve(np.stack([e1, e2, -ray.direction], axis=1), ray.origin - tri[0])
    return np.array([1 - u - v, u, v])


@given(x=st.integers(0, WIDTH - 1), y=st.integers(0, HEIGHT - 1))
@example(x=186, y=215)  # the sphere's centre pixel of lesson 08: triangle 1022 of the sphere
@example(x=420, y=260)  # near_red in front of far_green
@example(x=320, y=470)  # the floor, clipped against the near plane
@example(x=320, y=110)  # the culled back face: background behind it
def test_pick_agrees_with_the_rasterizer(
    default_frame: tuple[rtgp_lab.Scene, np.ndarray, list[np.ndarray]], x: int, y: int
) -> None:
    """pick(pick_ray(x, y)) is the triangle the rasterizer wrote at pixel (x, y) (prim_id =
    first primitive id of the mesh + triangle index, −1 for none); they may differ only where
    the ray passes within 1e-4 (barycentric) of an edge of one of the two triangles, where the
    rasterizer's float32 snapped edge functions decide otherwise."""
    scene, prim_id, meshes = default_frame
    clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
    base = np.r_[0, np.cumsum([len(m) for m in meshes])]
    ray = pick_ray(x, y, WIDTH, HEIGHT, clip_from_world)
    hit = pick(ray, meshes, cull=[scene.draw_state(i).cull for i in range(len(meshes))])
    picked = -1 if hit is None else int(base[hit.mesh] + hit.triangle)
    raster = int(prim_id[y, x])
    if picked == raster:
        return
    flat = np.concatenate(meshes)
    near_edge = [
        np.abs(_plane_barycentrics(ray, flat[p])).min() < 1e-4 for p in (picked, raster) if p >= 0
    ]
    note(f"picked {picked}, raster {raster}, near an edge {near_edge}")
    assert any(near_edge)
