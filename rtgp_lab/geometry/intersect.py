"""Every intersection test of the notes ("Intersection tests picking"), in one namespace.

The tests live in four small modules; this one gathers them:

    rays.py       ray/sphere (algebraic, geometric, stable), ray/AABB, OBB and k-DOP by slabs,
                  ray/triangle (Möller–Trumbore, watertight), ray/polygon (crossing test)
    overlaps.py   plane/box (vertex signs, AABB extent), plane/sphere, sphere/sphere,
                  AABB/AABB, sphere/AABB (Arvo), OBB/OBB (SAT, 15 axes), triangle/triangle
                  (SAT), closest point on a triangle, frustum/sphere and frustum/AABB
    sweeps.py     dynamic sphere/plane and sphere/sphere: time of first contact in [0, 1]
    picking.py    pick_ray (inverse projection through a pixel centre) and pick (first hit)

Shapes, float64 unless a ``dtype`` argument says otherwise; all tests broadcast over leading
axes (many rays against one object, one ray against many, or pairwise):
    ray: origin (..., 3), direction (..., 3), r(t) = o + t d for t in [t_min, t_max]
    sphere: center (..., 3), radius (...)
    AABB: lo, hi (..., 3)
    OBB: center (..., 3), axes (..., 3, 3) unit axes as columns, half (..., 3)
    k-DOP: normals (k/2, 3), d_min, d_max (..., k/2)
    plane: (..., 4) (a, b, c, d) for a x + b y + c z + d = 0, positive side a x + ... + d > 0
    triangle: (..., 3, 3) corners as rows; polygon: (k, 3)
    frustum: planes (6, 4), inward unit normals (``camera.frustum_planes``)
Results: ray tests give t (...) (inf on a miss) and, for triangles, barycentrics (..., 3);
overlap tests give bool (...); side tests int8 (+1, 0, −1); frustum tests int8
``Containment`` codes; sweeps a float time or None.
"""

from rtgp_lab.geometry.overlaps import (
    INSIDE,
    INTERSECT,
    OUTSIDE,
    Containment,
    aabb_aabb,
    aabb_distance2,
    box_corners,
    closest_point_triangle,
    frustum_aabb,
    frustum_sphere,
    obb_obb,
    plane_aabb,
    plane_points_side,
    plane_sphere,
    sphere_aabb,
    sphere_sphere,
    tri_tri,
    tri_tri_batch,
)
from rtgp_lab.geometry.picking import PickHit, Ray, pick, pick_ray
from rtgp_lab.geometry.rays import (
    cross,
    dot,
    point_in_polygon_2d,
    polygon_normal,
    ray_aabb,
    ray_kdop,
    ray_obb,
    ray_polygon,
    ray_sphere_algebraic,
    ray_sphere_geometric,
    ray_sphere_stable,
    ray_triangle_mt,
    ray_triangle_watertight,
    slab_interval,
)
from rtgp_lab.geometry.sweeps import sphere_plane_sweep, sphere_sphere_sweep

__all__ = [
    "INSIDE",
    "INTERSECT",
    "OUTSIDE",
    "Containment",
    "PickHit",
    "Ray",
    "aabb_aabb",
    "aabb_distance2",
    "box_corners",
    "closest_point_triangle",
    "cross",
    "dot",
    "frustum_aabb",
    "frustum_sphere",
    "obb_obb",
    "pick",
    "pick_ray",
    "plane_aabb",
    "plane_points_side",
    "plane_sphere",
    "point_in_polygon_2d",
    "polygon_normal",
    "ray_aabb",
    "ray_kdop",
    "ray_obb",
    "ray_polygon",
    "ray_sphere_algebraic",
    "ray_sphere_geometric",
    "ray_sphere_stable",
    "ray_triangle_mt",
    "ray_triangle_watertight",
    "slab_interval",
    "sphere_aabb",
    "sphere_plane_sweep",
    "sphere_sphere",
    "sphere_sphere_sweep",
    "tri_tri",
    "tri_tri_batch",
]
