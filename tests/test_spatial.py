"""Spatial structures equal brute force exactly; bounding volumes contain their points."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st
from strategies import (
    dyadic_box_sets,
    dyadic_rays,
    dyadic_vectors,
    rigid_motions,
    triangles3,
    vectors3,
)

from rtgp_lab.geometry.intersect import aabb_aabb, ray_aabb, ray_triangle_watertight
from rtgp_lab.spatial import (
    BVH,
    HashGrid,
    KdTree,
    Octree,
    aabb,
    bvh_pairs,
    convex_hull,
    kdop,
    obb_pca,
    prim_boxes_in,
    sphere_ritter,
    sphere_welzl,
)
from rtgp_lab.spatial.boxtree import BoxTree, brute_distance2

Builder = Callable[..., Any]
STRUCTURES: dict[str, Builder] = {
    "bvh-sah": lambda lo, hi, tris=None: BVH.build(lo, hi, leaf_size=2, triangles=tris),
    "bvh-median": lambda lo, hi, tris=None: BVH.build(
        lo, hi, split="median", leaf_size=1, triangles=tris
    ),
    "bvh-bottom-up": lambda lo, hi, tris=None: BVH.build(
        lo, hi, method="bottom-up", leaf_size=3, triangles=tris
    ),
    "octree": lambda lo, hi, tris=None: Octree.build(lo, hi, max_items=2, triangles=tris),
    "kd-sah": lambda lo, hi, tris=None: KdTree.build(lo, hi, leaf_size=1, triangles=tris),
    "kd-middle": lambda lo, hi, tris=None: KdTree.build(
        lo, hi, split="middle", leaf_size=1, triangles=tris
    ),
    "grid": lambda lo, hi, tris=None: HashGrid.build(lo, hi, triangles=tris),
}

BoxSet = tuple[np.ndarray, np.ndarray]
Rays = tuple[np.ndarray, np.ndarray]


def brute_rays(o: np.ndarray, d: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """From the (rays, prims) table of t: nearest prim (lowest index on ties), its t, and the
    sorted (ray, prim) hits with their t."""
    best = t.min(axis=1)
    prim = np.where(np.isfinite(best), t.argmin(axis=1), -1)
    pairs = np.argwhere(np.isfinite(t))
    return prim, best, pairs, t[np.isfinite(t)]


@pytest.mark.parametrize("name", STRUCTURES)
@given(
    boxes=dyadic_box_sets(16),
    rays=dyadic_rays(),
    q_lo=dyadic_vectors(),
    q_size=dyadic_vectors(16),
    p=dyadic_vectors(48),
)
@example(
    boxes=(np.zeros((2, 3)), np.ones((2, 3))),  # duplicate boxes: ties go to index 0
    rays=(np.array([[0.5, 0.5, -2.0]] * 6), np.array([[0.0, 0, 1]] * 6)),
    q_lo=np.ones(3),
    q_size=np.ones(3),
    p=np.full(3, 2.0),
)
@example(
    boxes=(np.array([[0.0, 0, 0], [1, 0, 0]]), np.array([[1.0, 1, 1], [1, 1, 1]])),  # flat
    rays=(np.array([[-1.0, 0.5, 1.0]] * 6), np.array([[1.0, 0, 0]] * 6)),  # along a face
    q_lo=np.array([1.0, 1, 1]),
    q_size=np.zeros(3),
    p=np.array([1.0, 0.5, 0.5]),
)
def test_box_queries_equal_brute_force(
    name: str, boxes: BoxSet, rays: Rays, q_lo: np.ndarray, q_size: np.ndarray, p: np.ndarray
) -> None:
    """On dyadic boxes (shared faces, flat boxes, rays along faces and through edges), bit for
    bit: ray_cast's nearest primitive (lowest index on ties), its t and every (ray, primitive)
    hit = ray_aabb over all pairs; overlap(q) = {i : aabb_aabb(box_i, q)} (touching counts);
    nearest(p) = argmin_i dist(p, box_i) at the same distance (trees)."""
    lo, hi = boxes
    o, d = rays
    structure = STRUCTURES[name](lo, hi)
    hits = structure.ray_cast(o, d)
    prim, best, pairs, pair_t = brute_rays(
        o, d, ray_aabb(o[:, None], d[:, None], lo[None], hi[None])
    )
    assert np.array_equal(hits.prim, prim)
    assert np.array_equal(hits.t, best)
    assert np.array_equal(hits.pairs, pairs)
    assert np.array_equal(hits.pair_t, pair_t)
    assert (hits.prim_tests >= np.bincount(pairs[:, 0], minlength=len(o))).all()
    q_hi = q_lo + np.abs(q_size)
    found = structure.overlap(q_lo, q_hi)
    assert np.array_equal(found.prims, np.flatnonzero(aabb_aabb(lo, hi, q_lo, q_hi)))
    assert found.prim_tests <= len(lo)
    if isinstance(structure, BoxTree):
        nearest = structure.nearest(p)
        d2 = brute_distance2(p, lo, hi, None)
        assert nearest.prim == int(np.argmin(d2))
        assert nearest.distance == math.sqrt(float(d2.min()))


@pytest.mark.parametrize("name", STRUCTURES)
@given(tris=st.lists(triangles3(), min_size=1, max_size=16), rays=dyadic_rays(), p=vectors3(15.0))
def test_triangle_queries_equal_brute_force(
    name: str, tris: list[np.ndarray], rays: Rays, p: np.ndarray
) -> None:
    """With triangles: the nearest hit (watertight test) and all hits equal brute force, and
    nearest(p) is the argmin of the closest-point distance (trees)."""
    t3 = np.array(tris)
    o, d = rays
    structure = STRUCTURES[name](t3.min(axis=1), t3.max(axis=1), t3)
    hits = structure.ray_cast(o, d)
    t, _ = ray_triangle_watertight(o[:, None], d[:, None], t3[None])
    prim, best, pairs, _ = brute_rays(o, d, t)
    assert np.array_equal(hits.prim, prim)
    assert np.array_equal(hits.t, best)
    assert np.array_equal(hits.pairs, pairs)
    if isinstance(structure, BoxTree):
        nearest = structure.nearest(p)
        d2 = brute_distance2(p, t3.min(axis=1), t3.max(axis=1), t3)
        assert nearest.prim == int(np.argmin(d2))
        assert nearest.distance == math.sqrt(float(d2.min()))


def _brute_pairs(
    lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray
) -> np.ndarray:
    return np.argwhere(aabb_aabb(lo_a[:, None], hi_a[:, None], lo_b[None], hi_b[None]))


@pytest.mark.parametrize("method", ["top-down", "bottom-up"])
@given(a=dyadic_box_sets(16), b=dyadic_box_sets(16))
def test_overlap_bvh_equals_brute_force(method: str, a: BoxSet, b: BoxSet) -> None:
    """Simultaneous descent finds exactly the (i, j) with overlapping boxes."""
    ta = BVH.build(*a, method=method, leaf_size=2)
    tb = BVH.build(*b, method=method, leaf_size=3)
    assert np.array_equal(bvh_pairs(ta, tb), _brute_pairs(*a, *b))


@given(
    ta=st.lists(triangles3(3.0), min_size=1, max_size=16),
    tb=st.lists(triangles3(3.0), min_size=1, max_size=16),
    motion=rigid_motions(),
)
def test_bvh_pairs_with_a_transform_equals_brute_force(
    ta: list[np.ndarray], tb: list[np.ndarray], motion: np.ndarray
) -> None:
    """bvh_pairs(a, b, a_from_b) = pairs whose boxes overlap once b's triangles are moved into
    a's space (the boxes of the moved triangles)."""
    a3, b3 = np.array(ta), np.array(tb)
    motion = motion.copy()
    motion[:3, 3] *= 0.02  # keep the meshes within reach of each other
    a, b = BVH.from_triangles(a3), BVH.from_triangles(b3, leaf_size=1)
    moved_lo, moved_hi = prim_boxes_in(motion, b)
    expected = _brute_pairs(a3.min(axis=1), a3.max(axis=1), moved_lo, moved_hi)
    assert np.array_equal(bvh_pairs(a, b, motion), expected)


def _check_tree(tree: BoxTree, leaf_limit: int | None) -> None:
    covered = np.zeros(tree.n_prims, dtype=bool)
    for node in range(tree.n_nodes):
        first, count = tree.child_first[node], tree.child_count[node]
        if count:
            assert first > node  # parents precede children
            kids = slice(first, first + count)
            assert np.all(tree.node_lo[kids] >= tree.node_lo[node] - tree.pad)
            assert np.all(tree.node_hi[kids] <= tree.node_hi[node] + tree.pad)
            assert tree.item_count[node] == 0
            continue
        prims = tree.items[tree.item_start[node] : tree.item_start[node] + tree.item_count[node]]
        covered[prims] = True
        if leaf_limit is not None:
            assert len(prims) <= leaf_limit
            assert np.all(tree.prim_lo[prims] >= tree.node_lo[node])
            assert np.all(tree.prim_hi[prims] <= tree.node_hi[node])
    assert covered.all()


@given(
    boxes=dyadic_box_sets(16),
    leaf=st.integers(1, 5),
    method=st.sampled_from(["top-down", "bottom-up"]),
    split=st.sampled_from(["sah", "median"]),
)
def test_bvh_layout_invariants(boxes: BoxSet, leaf: int, method: str, split: str) -> None:
    """Parents before children, children inside their parent, every primitive in exactly one
    leaf of at most ``leaf_size``, inside that leaf's box; right = left + 1."""
    tree = BVH.build(*boxes, method=method, leaf_size=leaf, split=split)
    _check_tree(tree, leaf)
    assert np.array_equal(np.sort(tree.items), np.arange(len(boxes[0])))
    inner = tree.left >= 0
    assert np.array_equal(tree.right[inner], tree.left[inner] + 1)


@pytest.mark.parametrize("name", ["octree", "kd-sah", "kd-middle"])
@given(boxes=dyadic_box_sets(16))
def test_subdivision_covers_every_primitive(name: str, boxes: BoxSet) -> None:
    """Every primitive is in at least one leaf; cells nest."""
    _check_tree(STRUCTURES[name](*boxes), None)


# --- bounding volumes --------------------------------------------------------------------------


@st.composite
def point_clouds(draw: st.DrawFn) -> np.ndarray:
    """(n, 3) points, n in 4..40, within 100 m, full rank (a hull with volume)."""
    n = draw(st.integers(4, 40))
    p = np.array([draw(vectors3(100.0)) for _ in range(n)])
    centred = p - p.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    assume(sv[-1] > 1e-3 * max(sv[0], 1e-9))
    return p


@given(points=point_clouds())
@example(points=np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]))
def test_bounding_volumes_contain_every_point_and_nest(points: np.ndarray) -> None:
    """Every volume contains every point; the hull is the smallest; the Welzl sphere is no
    larger than Ritter's and at least half the diameter; more k-DOP slabs, less volume:
    V₂₆ ≤ V₁₈, V₁₄ ≤ V₆ = V_AABB."""
    tol = 1e-9 * (1 + np.abs(points).max())
    volumes = {
        "ritter": sphere_ritter(points),
        "welzl": sphere_welzl(points),
        "aabb": aabb(points),
        "obb": obb_pca(points),
        "k6": kdop(points, 6),
        "k14": kdop(points, 14),
        "k18": kdop(points, 18),
        "k26": kdop(points, 26),
        "hull": convex_hull(points),
    }
    for name, bv in volumes.items():
        assert bv.contains(points, tol).all(), name
    v = {name: bv.volume() for name, bv in volumes.items()}
    rel = 1e-9 * v["k6"]
    assert all(v["hull"] <= x + rel for x in v.values())
    assert v["k26"] <= v["k18"] + rel and v["k26"] <= v["k14"] + rel
    assert v["k18"] <= v["k6"] + rel and v["k14"] <= v["k6"] + rel
    assert abs(v["k6"] - v["aabb"]) <= rel
    diameter = max(np.linalg.norm(p - q) for p in points for q in points)
    welzl, ritter = volumes["welzl"], volumes["ritter"]
    assert diameter / 2 - tol <= welzl.radius <= ritter.radius + tol  # type: ignore[attr-defined]
