"""Lesson 08: intersection tests and picking (notes: "Intersection tests picking").

Every test of the chapter on the smallest example that shows it, with its numbers:

1. Ray/sphere: the algebraic, geometric and stable forms agree near the sphere; far away
   the algebraic form's discriminant cancels (float32, D/r = 1e4), and the geometric form's
   early outs reject most misses before any square root (the first rule of thumb).
2. Ray/box by slabs, safe for a direction parallel to a face (1/0 = inf, 0·inf = NaN);
   ray/OBB and ray/k-DOP are the same slabs along other normals.
3. Ray/triangle (Möller–Trumbore and watertight) and ray/polygon (drop the largest normal
   component, then the crossing test) on a non-convex L.
4. Plane/box (8 vertex signs or 1 extent), plane/sphere, sphere/sphere, AABB/AABB (three 1D
   tests, touching counts), sphere/AABB (Arvo).
5. The separating axis theorem: two OBBs only an edge/edge axis separates; triangles that
   cross, touch, and lie in one plane.
6. The view frustum against spheres and boxes: inside, outside, intersecting, and the
   conservative false "intersect" near a corner.
7. Dynamic tests: a fast sphere passes a wall between two frames; the swept test finds the
   time of contact the two static tests miss.
8. Picking in the default scene: the ray through a pixel centre by inverse projection, the
   first triangle it hits, and the rasterizer's prim_id at that pixel: they agree.

Run: ``python lessons/08_intersection.py [--out DIR | --no-figures]`` (prints only; no charts).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

import rtgp_lab
from rtgp_lab.geometry import frustum_planes, look_at, perspective, rotate_axis
from rtgp_lab.geometry.intersect import (
    INSIDE,
    INTERSECT,
    OUTSIDE,
    aabb_aabb,
    box_corners,
    frustum_aabb,
    frustum_sphere,
    obb_obb,
    pick,
    pick_ray,
    plane_aabb,
    plane_points_side,
    plane_sphere,
    ray_aabb,
    ray_kdop,
    ray_obb,
    ray_polygon,
    ray_sphere_algebraic,
    ray_sphere_geometric,
    ray_sphere_stable,
    ray_triangle_mt,
    ray_triangle_watertight,
    sphere_aabb,
    sphere_plane_sweep,
    sphere_sphere,
    sphere_sphere_sweep,
    tri_tri,
)
from rtgp_lab.lesson import lesson_main
from rtgp_lab.scene.model import Scene

PICK_SIZE = (640, 480)  # the default scene is framed for 640x480
PICK_STEP = 32  # pixels between picks in the agreement sweep


def ray_sphere() -> dict[str, float]:
    """Part 1."""
    print("1. Ray/sphere, o = 0, d = +z")
    o, d = np.zeros(3), np.array([0.0, 0.0, 1.0])
    figures: dict[str, float] = {}
    for name, form in (
        ("algebraic", ray_sphere_algebraic),
        ("geometric", ray_sphere_geometric),
        ("stable", ray_sphere_stable),
    ):
        t = float(form(o, d, [0.0, 0.0, 5.0], 1.0))
        print(f"   {name:9}: sphere c = (0, 0, 5), r = 1: t = {t:g}  (= |c| − r)")
        figures[f"sphere_t_{name}"] = t
    # Far away in float32: the hit point's error against the exact t.
    far = 1e4
    direction = np.array([0.0, 0.5, far], dtype=np.float32)  # aimed 0.5 r above the centre
    center = np.array([0.0, 0.0, far], dtype=np.float32)
    # Reference: the float32 inputs, exactly, through the stable form in float64 (its error
    # there is ~ε₆₄·D/r ≈ 1e-12).
    exact = float(
        ray_sphere_stable(o, direction.astype(np.float64), center.astype(np.float64), 1.0)
    )
    print(
        f"   float32, sphere at D/r = {far:g}, ray aimed 0.5 r off its centre: t = {exact:.6f}"
        " (float64 reference)"
    )
    for name, form in (("algebraic", ray_sphere_algebraic), ("stable", ray_sphere_stable)):
        t = float(form(o.astype(np.float32), direction, center, 1.0, dtype=np.float32))
        err = abs(t - exact) * float(np.linalg.norm(direction)) if math.isfinite(t) else math.inf
        print(f"   {name:9}: t = {t:.6f}, |Δ hit point|/r = {err:.3g}")
        figures[f"far_error_{name}"] = err
    print(
        "   (b² − 4ac cancels: its error is ε·(D/r)² ≈ 1.2e-7 · 1e8 = 12 r², see rtgp study "
        "ray-sphere)"
    )
    # Early outs of the geometric form, over random spheres around a ray.
    rng = np.random.default_rng(8)
    centers = rng.uniform(-10.0, 10.0, (10000, 3))
    radius = 1.0
    l_vec = centers - o
    s_all = l_vec @ d
    l2 = (l_vec * l_vec).sum(1)
    behind = (l2 > radius**2) & (s_all < 0)
    m2 = l2 - s_all**2
    wide = ~behind & (m2 > radius**2)
    hits = ~behind & ~wide
    assert np.array_equal(hits, np.isfinite(ray_sphere_geometric(o, d, centers, radius)))
    print(
        f"   rule of thumb: of {len(centers)} random spheres, {behind.mean():.1%} are rejected "
        f"by s < 0 (behind), {wide.mean():.1%} by m² > r², and only {hits.mean():.1%} hit "
        "and need the square root\n"
    )
    figures["early_out_behind"] = float(behind.mean())
    figures["early_out_wide"] = float(wide.mean())
    figures["early_out_hit"] = float(hits.mean())
    return figures


def slabs() -> dict[str, float]:
    """Part 2."""
    print("2. Ray/box by slabs")
    lo, hi = np.array([1.0, -1.0, -1.0]), np.array([3.0, 1.0, 1.0])
    t = float(ray_aabb([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], lo, hi))
    print(f"   AABB [1,3]×[−1,1]², ray +x from 0: t = {t:g} (d_y = d_z = 0: those slabs are all t)")
    t_face = float(ray_aabb([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], lo, hi))
    t_out = float(ray_aabb([0.0, 1.5, 0.0], [1.0, 0.0, 0.0], lo, hi))
    print(
        f"   along the face y = 1: t = {t_face:g} (0·inf would be NaN; the box is closed); "
        f"at y = 1.5: {t_out}"
    )
    axes = rotate_axis([0.0, 0.0, 1.0], math.pi / 4)[:3, :3]
    t_obb = float(
        ray_obb([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], axes, [1.0, 1.0, 1.0])
    )
    print(
        f"   OBB: unit cube turned 45° about z, ray +x from (−5, 0, 0): t = {t_obb:.6f} "
        f"(= 5 − √2 = {5 - math.sqrt(2):.6f})"
    )
    normals = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 0]])
    t_dop = float(
        ray_kdop(
            [-5.0, -5.0, 0.0],
            [1.0, 1.0, 0.0],
            normals,
            [-1.0, -1.0, -1.0, -1.0],
            [1.0, 1.0, 1.0, 1.0],
        )
    )
    print(
        f"   8-DOP: the cube cut by |x + y| ≤ 1, diagonal ray from (−5, −5, 0): t = {t_dop:g} "
        "(the diagonal slab is entered last)\n"
    )
    return {
        "slab_t": t,
        "slab_face_t": t_face,
        "slab_miss_t": t_out,
        "obb_t": t_obb,
        "kdop_t": t_dop,
    }


def triangles_and_polygons() -> dict[str, float]:
    """Part 3."""
    print("3. Ray/triangle and ray/polygon")
    tri = np.array([[0.0, 0.0, 2.0], [2.0, 0.0, 2.0], [0.0, 2.0, 2.0]])
    o, d = np.array([0.5, 0.5, 0.0]), np.array([0.0, 0.0, 1.0])
    t_mt, b_mt = ray_triangle_mt(o, d, tri)
    t_wt, b_wt = ray_triangle_watertight(o, d, tri)
    print(f"   Möller–Trumbore: t = {float(t_mt):g}, barycentrics {np.round(b_mt, 6).tolist()}")
    print(
        f"   watertight:      t = {float(t_wt):g}, barycentrics {np.round(b_wt, 6).tolist()}"
        "  (p = Σ b_i v_i = (0.5, 0.5, 2))"
    )
    ell = np.array([[0, 0, 1], [2, 0, 1], [2, 1, 1], [1, 1, 1], [1, 2, 1], [0, 2, 1]], dtype=float)
    inside = float(ray_polygon([0.5, 1.5, 0.0], d, ell))
    notch = float(ray_polygon([1.5, 1.5, 0.0], d, ell))
    print(
        f"   L-shaped hexagon in z = 1 (drop z, the largest normal component): ray at "
        f"(0.5, 1.5): t = {inside:g}; at the notch (1.5, 1.5): t = {notch} (even crossings)\n"
    )
    return {
        "tri_t": float(t_wt),
        "tri_bary_agree": float(np.abs(b_mt - b_wt).max()),
        "polygon_t": inside,
        "polygon_notch_t": notch,
    }


def static_volumes() -> dict[str, float]:
    """Part 4."""
    print("4. Planes, spheres and boxes (touching counts as intersecting)")
    plane = np.array([0.0, 0.0, 1.0, -1.0])  # z = 1
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 0.5])
    vertex = int(plane_points_side(plane, box_corners(lo, hi)))
    extent = int(plane_aabb(plane, lo, hi))
    cut = int(plane_aabb(plane, lo, hi + np.array([0.0, 0.0, 1.0])))
    print(
        f"   plane z = 1, box [0,1]²×[0,0.5]: 8 vertex signs -> {vertex}, extent form "
        f"(s = {0.25 - 1:g}, e = 0.25) -> {extent}; box up to z = 1.5 -> {cut} (cut)"
    )
    sph = [int(plane_sphere(plane, [0.0, 0.0, z], 0.5)) for z in (2.0, 1.5, 0.2)]
    print(f"   plane z = 1, r = 0.5 spheres at z = 2, 1.5 (touching), 0.2: {sph}")
    touch = bool(sphere_sphere([0, 0, 0], 1.0, [2, 0, 0], 1.0))
    apart = bool(sphere_sphere([0, 0, 0], 1.0, [2.001, 0, 0], 1.0))
    print(f"   spheres r = 1 at distance 2: {touch}; at 2.001: {apart} (|Δc|² ≤ (r1 + r2)², no √)")
    boxes = bool(aabb_aabb([0, 0, 0], [1, 1, 1], [1, 0.5, 0.5], [2, 2, 2]))
    boxes_y = bool(aabb_aabb([0, 0, 0], [1, 1, 1], [0.5, 1.01, 0.5], [2, 2, 2]))
    print(f"   AABBs sharing the face x = 1: {boxes}; apart on y only: {boxes_y} (3 × 1D tests)")
    corner = bool(sphere_aabb([1.5, 1.5, 0.5], 0.8, [0, 0, 0], [1, 1, 1]))
    corner_far = bool(sphere_aabb([1.5, 1.5, 0.5], 0.8, [0, 0, 0], [0.8, 1, 1]))
    print(
        f"   Arvo: sphere at (1.5, 1.5, 0.5), r = 0.8, unit cube: d² = 0.5² + 0.5² + 0 = 0.5 ≤ "
        f"0.64: {corner}; box [0,0.8]×[0,1]²: d² = 0.49 + 0.25 = 0.74 > 0.64: {corner_far}\n"
    )
    return {
        "plane_box_vertex": vertex,
        "plane_box_extent": extent,
        "plane_box_cut": cut,
        "spheres_touch": float(touch),
        "aabb_touch": float(boxes),
        "sphere_aabb_corner": float(corner),
    }


def _face_axes_overlap(
    axes_a: np.ndarray,
    half_a: np.ndarray,
    center_b: np.ndarray,
    axes_b: np.ndarray,
    half_b: np.ndarray,
) -> bool:
    """Do the projections overlap on all 6 face normals (A at the origin)? r(L) = Σ h_i |a_i·L|."""
    for axis in [*axes_a.T, *axes_b.T]:
        r_a = float(np.sum(half_a * np.abs(axes_a.T @ axis)))
        r_b = float(np.sum(half_b * np.abs(axes_b.T @ axis)))
        if abs(float(center_b @ axis)) > r_a + r_b:
            return False
    return True


def separating_axes() -> dict[str, float]:
    """Part 5."""
    print("5. Separating axis theorem")
    axes_b = (
        rotate_axis([1.0, 0, 0], math.pi / 4)[:3, :3]
        @ rotate_axis([0, 1.0, 0], math.pi / 4)[:3, :3]
    )
    half = np.ones(3)
    diagonal = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    results = {}
    for gap in (2.6, 3.0, 3.3):
        center_b = gap * diagonal
        sat = bool(obb_obb(np.zeros(3), np.eye(3), half, center_b, axes_b, half))
        faces = _face_axes_overlap(np.eye(3), half, center_b, axes_b, half)
        results[gap] = (sat, faces)
        verdict = "overlap" if sat else "separated"
        how = (
            ""
            if sat
            else (
                " by a face axis"
                if not faces
                else " only by an edge × edge axis (all 6 face axes overlap)"
            )
        )
        print(
            f"   cubes of half-size 1, B turned 45° about y then x, centres {gap} apart along "
            f"(1, 1, 0): {verdict}{how}"
        )
    a = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]])
    crossing = tri_tri(a, np.array([[0.5, 0.5, -1], [0.5, 0.5, 1], [1.5, 1.5, 0.5]]))
    touching = tri_tri(a, np.array([[2.0, 0, 0], [3, 0, 1], [3, 1, -1]]))
    coplanar = tri_tri(a, np.array([[1.0, 1.0, 0], [3, 1, 0], [1, 3, 0]]))
    apart = tri_tri(a, np.array([[1.1, 1.1, 0], [3, 1, 0], [1, 3, 0]]))
    print(
        f"   triangles: crossing {crossing}, touching at a vertex {touching}, coplanar sharing "
        f"a point {coplanar}, coplanar 0.1 apart {apart}\n"
    )
    return {
        "obb_gap_2.6": float(results[2.6][0]),
        "obb_gap_3.0": float(results[3.0][0]),
        "obb_gap_3.0_faces_overlap": float(results[3.0][1]),
        "obb_gap_3.3": float(results[3.3][0]),
        "tri_crossing": float(crossing),
        "tri_touching": float(touching),
        "tri_coplanar": float(coplanar),
        "tri_coplanar_apart": float(apart),
    }


def frustum() -> dict[str, float]:
    """Part 6."""
    print("6. The view frustum (camera at the origin looking down −z, 90° fov, near 1, far 10)")
    planes = frustum_planes(
        perspective(math.pi / 2, 1.0, 1.0, 10.0) @ look_at([0, 0, 0], [0, 0, -1], [0, 1, 0])
    )
    names = {OUTSIDE: "OUTSIDE", INTERSECT: "INTERSECT", INSIDE: "INSIDE"}
    cases = {
        "inside": ([0, 0, -5], 1.0),
        "outside": ([0, 0, 5], 1.0),
        "cut by near": ([0, 0, -1], 0.5),
        "corner": ([7.0, 7.0, -5], 1.5),
    }
    figures = {}
    for name, (c, r) in cases.items():
        code = int(frustum_sphere(planes, c, r))
        figures[f"frustum_sphere_{name}"] = code
        print(f"   sphere {name:12} c = {c}, r = {r}: {names[code]}")
    # The edge x = y = −z of the frustum: distance from the corner sphere's centre to it.
    c = np.array(cases["corner"][0], dtype=np.float64)
    edge = np.array([1.0, 1.0, -1.0]) / math.sqrt(3)
    to_edge = float(np.linalg.norm(c - (c @ edge) * edge))
    to_plane = float((c[0] + c[2]) / math.sqrt(2))
    print(
        f"   (the corner sphere is outside: its centre is {to_edge:.3f} from the frustum's "
        f"edge, more than r; but only {to_plane:.3f} from the right and top planes, so no "
        "plane has it wholly behind: a conservative INTERSECT)"
    )
    figures["frustum_corner_distance"] = to_edge
    code = int(frustum_aabb(planes, [-1, -1, -6], [1, 1, -4]))
    figures["frustum_aabb_inside"] = code
    print(f"   AABB [−1,1]²×[−6,−4]: {names[code]}\n")
    return figures


def dynamic() -> dict[str, float]:
    """Part 7."""
    print("7. Dynamic tests over one frame, p(t) = p₀ + t v, t ∈ [0, 1]")
    wall = np.array([1.0, 0.0, 0.0, -5.0])  # x = 5
    start, end = np.array([2.0, 0, 0]), np.array([8.0, 0, 0])
    static = (int(plane_sphere(wall, start, 0.5)), int(plane_sphere(wall, end, 0.5)))
    t = sphere_plane_sweep(start, end, 0.5, wall)
    print(
        f"   sphere r = 0.5 from x = 2 to 8 through the wall x = 5: static tests at the "
        f"frame ends {static} (no contact seen: tunnelling); swept: first contact at "
        f"t = {t} (x = {2 + 6 * (t or 0):g} = 5 − r)"
    )
    t2 = sphere_sphere_sweep([0, 0, 0], [10, 0, 0], 1.0, [6, 0.5, 0], [-2, 0, 0], 1.0)
    print(
        f"   spheres r = 1: A from 0 by +10, B from (6, 0.5, 0) by −2: relative motion "
        f"(12, 0, 0) against a sphere of r = 2: contact at t = {t2:.6f}\n"
    )
    return {"sweep_plane_t": float(t or -1), "sweep_spheres_t": float(t2 or -1)}


def scene_triangles(scene: Scene) -> list[np.ndarray]:
    """World-space (m, 3, 3) triangles of every mesh of ``scene``, in draw order."""
    out = []
    for mesh in scene.meshes:
        p = np.asarray(mesh.positions, dtype=np.float64)
        if p.shape[1] == 3:
            p = np.c_[p, np.ones(len(p))]
        world = p @ np.asarray(mesh.world_from_model, dtype=np.float64).T
        world = world[:, :3] / world[:, 3:]
        out.append(world[np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)])
    return out


def pick_agreement(scene: Scene, step: int = PICK_STEP) -> dict[str, float]:
    """Pick on a grid of pixels and compare with the rasterizer's prim_id."""
    width, height = PICK_SIZE
    frame = rtgp_lab.render(scene, width, height)
    clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
    meshes = scene_triangles(scene)
    prim_base = np.r_[0, np.cumsum([len(m) for m in meshes])]
    culls = [scene.draw_state(i).cull for i in range(len(meshes))]

    def picked_prim(x: int, y: int) -> int:
        hit = pick(pick_ray(x, y, width, height, clip_from_world), meshes, cull=culls)
        return -1 if hit is None else int(prim_base[hit.mesh] + hit.triangle)

    # The pixel under the sphere's centre, as the lesson's worked example.
    centre = clip_from_world @ np.array([-1.6, 0.3, 0.0, 1.0])
    x = int((centre[0] / centre[3] + 1) / 2 * width)
    y = int((1 - centre[1] / centre[3]) / 2 * height)
    ray = pick_ray(x, y, width, height, clip_from_world)
    hit = pick(ray, meshes, cull=culls)
    assert hit is not None
    print(
        f"   pixel ({x}, {y}): ray from {np.round(ray.origin, 4).tolist()} along "
        f"{np.round(ray.direction, 4).tolist()}"
    )
    print(
        f"   first hit: mesh {hit.mesh} ({scene.meshes[hit.mesh].name}), triangle "
        f"{hit.triangle}, t = {hit.t:.4f}, barycentrics {np.round(hit.barycentrics, 4).tolist()}"
        f" ({hit.box_tests} box tests, {hit.triangle_tests} triangle tests)"
    )
    pid = int(prim_base[hit.mesh] + hit.triangle)
    print(
        f"   global primitive id {prim_base[hit.mesh]} + {hit.triangle} = {pid}; the "
        f"rasterizer's prim_id[{y}, {x}] = {int(frame.prim_id[y, x])}"
    )
    agree = total = 0
    for yy in range(step // 2, height, step):
        for xx in range(step // 2, width, step):
            total += 1
            agree += picked_prim(xx, yy) == int(frame.prim_id[yy, xx])
    print(
        f"   one pixel in every {step} × {step} block: {agree} of {total} picks equal the "
        "rasterizer's prim_id\n"
    )
    return {
        "pick_pixel_x": x,
        "pick_pixel_y": y,
        "pick_prim": pid,
        "raster_prim": int(frame.prim_id[y, x]),
        "pick_agree": agree,
        "pick_total": total,
    }


def picking() -> dict[str, float]:
    """Part 8."""
    print("8. Picking in the default scene at 640x480 (window → NDC → world: inverse projection)")
    return pick_agreement(rtgp_lab.load_scene("default"))


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the eight parts (``out`` is unused: this lesson prints only).

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= ray_sphere()
    figures |= slabs()
    figures |= triangles_and_polygons()
    figures |= static_volumes()
    figures |= separating_axes()
    figures |= frustum()
    figures |= dynamic()
    figures |= picking()
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("08", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
