"""Spatial data structures (notes: "Spatial Data Structures"): bounding volumes, the BVH, the
hashed uniform grid, the octree and the kd-tree, each with ray and overlap queries that
count their work. Traversal loops are numba kernels (``_kernels``); exact primitive tests are
``rtgp_lab.geometry``'s, so every query equals brute force.
"""

from rtgp_lab.spatial.boxtree import BoxHits, BoxTree, NearestHit, PairHits, RayHits
from rtgp_lab.spatial.bvh import BVH, bvh_pairs, prim_boxes_in, surface_area, transform_boxes
from rtgp_lab.spatial.grid import HashGrid
from rtgp_lab.spatial.subdivide import KdTree, Octree
from rtgp_lab.spatial.tolerances import SPATIAL, SpatialTolerances
from rtgp_lab.spatial.volumes import (
    AABB,
    KDOP,
    OBB,
    Hull,
    Sphere,
    aabb,
    convex_hull,
    kdop,
    kdop_normals,
    obb_pca,
    sphere_ritter,
    sphere_welzl,
)

__all__ = [
    "AABB",
    "BVH",
    "KDOP",
    "OBB",
    "SPATIAL",
    "BoxHits",
    "BoxTree",
    "HashGrid",
    "Hull",
    "KdTree",
    "NearestHit",
    "Octree",
    "PairHits",
    "RayHits",
    "SpatialTolerances",
    "Sphere",
    "aabb",
    "bvh_pairs",
    "convex_hull",
    "kdop",
    "kdop_normals",
    "obb_pca",
    "prim_boxes_in",
    "sphere_ritter",
    "sphere_welzl",
    "surface_area",
    "transform_boxes",
]
