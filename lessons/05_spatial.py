"""Lesson 05: spatial data structures and the scene graph (notes: "Spatial Data Structures").

1. Bounding volumes of one mesh (a capsule turned off the axes), loosest to tightest: the
   Ritter and Welzl spheres, the AABB, the PCA OBB, the 6-, 14-, 18- and 26-DOPs and the
   convex hull, as volumes and as multiples of the hull's.
2. Ray casting a small scene (two spheres and a floor, ~2100 triangles) by brute force and
   through BVHs (top-down SAH, top-down median, bottom-up): the tests each makes, and the
   same nearest hit for every ray.
3. The space subdivisions on the same rays and one box query: the hashed uniform grid, the
   octree, and the kd-tree with the SAH split and with the middle split: nodes (cells)
   visited and primitive tests; the nearest-point query through the BVH.
4. The scene graph is a logical hierarchy, not a spatial one: the notes' example of CTMs,
   and the different grouping a BVH finds for the same objects.

The studies chart the same choices over sizes and layouts: ``rtgp study spatial`` (tests
per ray and time against n, and the "teapot in a stadium" where the grid and the octree fail)
and ``rtgp study bounding-volumes`` (false positives against update and test cost).

Run: ``python lessons/05_spatial.py [--out DIR | --no-figures]``; charts go to
``DIR/bounding_volumes.png`` and ``DIR/ray_tests.png`` (default folder ``./out/lesson_05``).
"""

from __future__ import annotations

import math
import pathlib
import time

import numpy as np
import trimesh

from rtgp_lab.geometry import compose, rotate_axis, transform_points, translate
from rtgp_lab.geometry.intersect import aabb_aabb, ray_triangle_watertight
from rtgp_lab.lesson import lesson_main
from rtgp_lab.scene.graph import NodeSpec, build_graph, world_from_node
from rtgp_lab.scene.meshes import icosphere, plane
from rtgp_lab.spatial import (
    BVH,
    HashGrid,
    KdTree,
    Octree,
    aabb,
    convex_hull,
    kdop,
    obb_pca,
    sphere_ritter,
    sphere_welzl,
)
from rtgp_lab.spatial.boxtree import brute_distance2

RAYS = 2000  # rays cast in parts 2 and 3
SEED = 5


def capsule_points() -> tuple[np.ndarray, float]:
    """Vertices of a capsule (radius 0.5, 3 long) turned 35° about (1, 1, 0), and its volume."""
    mesh = trimesh.creation.capsule(height=3.0, radius=0.5, count=[24, 24])
    world_from_model = compose(
        translate([1.0, 2.0, -1.0]), rotate_axis([1.0, 1.0, 0.0], math.radians(35))
    )
    return transform_points(world_from_model, np.asarray(mesh.vertices)), float(mesh.volume)


def bounding_volumes(out: pathlib.Path | None) -> dict[str, float]:
    """Part 1."""
    points, mesh_volume = capsule_points()
    volumes = {
        "sphere (Ritter)": sphere_ritter(points),
        "sphere (Welzl)": sphere_welzl(points),
        "AABB": aabb(points),
        "OBB (PCA)": obb_pca(points),
        "6-DOP": kdop(points, 6),
        "14-DOP": kdop(points, 14),
        "18-DOP": kdop(points, 18),
        "26-DOP": kdop(points, 26),
        "convex hull": convex_hull(points),
    }
    hull = volumes["convex hull"].volume()
    print(f"1. Bounding volumes of a capsule (r = 0.5, 3 long, {len(points)} vertices) turned 35°")
    print(f"   {'volume':16} {'size':>8} {'÷ hull':>7}   (the mesh itself: {mesh_volume:.4f})")
    figures: dict[str, float] = {"mesh_volume": mesh_volume}
    contains_all = True
    for name, bv in volumes.items():
        v = bv.volume()
        contains_all &= bool(bv.contains(points, 1e-9).all())
        print(f"   {name:16} {v:8.4f} {v / hull:7.3f}")
        figures[f"volume_{name}"] = v
    print(
        f"   every vertex inside every volume: {contains_all}; the hull is the tightest convex "
        "volume, the OBB follows the turn, the AABB does not\n"
    )
    figures["contains_all"] = float(contains_all)
    if out is not None:
        _chart_volumes(out, {n: figures[f"volume_{n}"] / hull for n in volumes})
    return figures


def _chart_volumes(out: pathlib.Path, ratios: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.barh(list(ratios), list(ratios.values()))
    ax.set(xlabel="volume ÷ convex hull volume", title="Bounding volume tightness (capsule)")
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(out / "bounding_volumes.png", dpi=100)
    plt.close(fig)
    print(f"   chart: {out / 'bounding_volumes.png'}\n")


def scene_triangles() -> np.ndarray:
    """Two icospheres and a floor grid: (m, 3, 3) world-space triangles."""
    parts = []
    for data, world_from_model in (
        (icosphere(3, 1.0), translate([0.0, 0.0, 0.0])),
        (icosphere(2, 0.6), translate([2.5, 0.4, -0.5])),
        (plane((10.0, 10.0), (16, 16)), translate([0.0, -1.2, 0.0])),
    ):
        p = transform_points(world_from_model, data.positions)
        parts.append(p[data.indices])
    return np.concatenate(parts)


def random_rays(
    tris: np.ndarray, n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Rays from points around the scene towards random points of its bounding box."""
    lo, hi = tris.min(axis=(0, 1)), tris.max(axis=(0, 1))
    centre, size = (lo + hi) / 2, hi - lo
    origins = centre + rng.uniform(-1.0, 1.0, (n, 3)) * size
    origins[:, 1] = np.abs(origins[:, 1]) + hi[1]  # from above the floor
    targets = rng.uniform(lo, hi, (n, 3))
    return origins, targets - origins


def brute_force(tris: np.ndarray, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest (prim, t) per ray testing every triangle: the oracle."""
    t = np.concatenate(
        [
            ray_triangle_watertight(o[s : s + 256, None], d[s : s + 256, None], tris[None])[0]
            for s in range(0, len(o), 256)
        ]
    )
    best = t.min(axis=1)
    return np.where(np.isfinite(best), t.argmin(axis=1), -1), best


def ray_casting(out: pathlib.Path | None) -> dict[str, float]:
    """Parts 2 and 3."""
    tris = scene_triangles()
    rng = np.random.default_rng(SEED)
    o, d = random_rays(tris, RAYS, rng)
    brute_prim, brute_t = brute_force(tris, o, d)
    lo, hi = tris.min(axis=1), tris.max(axis=1)
    n = len(tris)
    print(f"2. Ray casting {RAYS} rays into {n} triangles ({int((brute_prim >= 0).sum())} hit)")
    print(f"   brute force: {RAYS * n} ray/triangle tests ({n} per ray)")
    builders = {
        "BVH top-down SAH": lambda: BVH.from_triangles(tris, split="sah"),
        "BVH top-down median": lambda: BVH.from_triangles(tris, split="median"),
        "BVH bottom-up": lambda: BVH.from_triangles(tris, method="bottom-up"),
        "hashed grid": lambda: HashGrid.build(lo, hi, triangles=tris),
        "octree": lambda: Octree.build(lo, hi, triangles=tris),
        "kd-tree SAH": lambda: KdTree.build(lo, hi, split="sah", triangles=tris),
        "kd-tree middle": lambda: KdTree.build(lo, hi, split="middle", triangles=tris),
    }
    figures: dict[str, float] = {"brute_tests_per_ray": float(n)}
    per_ray: dict[str, float] = {"brute force": float(n)}
    query_lo, query_hi = np.array([-0.4, 0.6, -0.4]), np.array([0.4, 1.2, 0.4])
    brute_box = np.flatnonzero(aabb_aabb(lo, hi, query_lo, query_hi))
    header = (
        f"   {'structure':20} {'build':>7} {'nodes/ray':>9} {'tris/ray':>8} {'tests/ray':>9}"
        f" {'same hits':>9} {'box query: nodes, tests':>24}"
    )
    for name, build in builders.items():
        if name == "hashed grid":
            print(
                "3. Space subdivisions on the same rays; box query "
                f"[−0.4, 0.4]×[0.6, 1.2]×[−0.4, 0.4] ({len(brute_box)} triangle boxes overlap "
                f"it, brute force tests {n})"
            )
            print(header)
        elif name == "BVH top-down SAH":
            print(header)
        start = time.perf_counter()
        tree = build()
        build_s = time.perf_counter() - start
        hits = tree.ray_cast(o, d)
        same = bool(np.array_equal(hits.prim, brute_prim) and np.array_equal(hits.t, brute_t))
        box = tree.overlap(query_lo, query_hi)
        same &= bool(np.array_equal(box.prims, brute_box))
        nodes, prims = hits.nodes_visited.mean(), hits.prim_tests.mean()
        print(
            f"   {name:20} {build_s * 1e3:5.0f}ms {nodes:9.1f} {prims:8.1f} {nodes + prims:9.1f}"
            f" {same!s:>9} {box.nodes_visited:>14d}, {box.prim_tests:d}"
        )
        key = name.replace(" ", "_")
        figures[f"{key}_tests_per_ray"] = float(nodes + prims)
        figures[f"{key}_prim_tests_per_ray"] = float(prims)
        figures[f"{key}_same_as_brute"] = float(same)
        figures[f"{key}_box_prim_tests"] = float(box.prim_tests)
        per_ray[name] = float(nodes + prims)
    print(
        "   (a tree tests node boxes first and triangles only in the leaves the ray reaches; "
        "the grid steps cell by cell (3D-DDA))"
    )
    # Nearest point through the BVH against brute force.
    bvh = BVH.from_triangles(tris)
    p = np.array([0.3, 1.4, 0.2])
    nearest = bvh.nearest(p)
    d2 = brute_distance2(p, lo, hi, tris)
    print(
        f"   nearest triangle to {p.tolist()}: {nearest.prim} at {nearest.distance:.6f} "
        f"({nearest.nodes_visited} nodes, {nearest.prim_tests} triangle tests; brute force "
        f"{int(np.argmin(d2))} at {math.sqrt(d2.min()):.6f} with {n})\n"
    )
    figures["nearest_same_as_brute"] = float(nearest.prim == int(np.argmin(d2)))
    figures["nearest_prim_tests"] = float(nearest.prim_tests)
    if out is not None:
        _chart_tests(out, per_ray)
    return figures


def _chart_tests(out: pathlib.Path, per_ray: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.barh(list(per_ray), list(per_ray.values()))
    ax.set_xscale("log")
    ax.set(xlabel="tests per ray (node boxes + triangles), log", title="Ray casting work")
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(out / "ray_tests.png", dpi=100)
    plt.close(fig)
    print(f"   chart: {out / 'ray_tests.png'}\n")


def scene_graph() -> dict[str, float]:
    """Part 4: the notes' CTM example, and a BVH's grouping of the same objects."""
    t = {
        name: translate(v)
        for name, v in {
            "T1": [4.0, 0, 0],
            "T2": [-4.0, 0, 0],
            "T3": [0, 3.0, 0],
            "T4": [6.0, 0, 0],
            "T5": [0, 0, 1.0],
        }.items()
    }
    roots = build_graph(
        [
            NodeSpec("o1", None, t["T1"], "o1"),
            NodeSpec("g2", None, t["T2"]),
            NodeSpec("o2", "g2", t["T3"], "o2"),
            NodeSpec("g4", "g2", t["T4"]),
            NodeSpec("o3", "g4", t["T5"], "o3"),
        ]
    )
    ctm = world_from_node(roots)
    print("4. The scene graph: logical, not spatial")
    for name, path in (("o1", "T1"), ("o2", "T2·T3"), ("o3", "T2·T4·T5")):
        print(f"   {name}: CTM = {path:9} places it at {ctm[name][:3, 3].tolist()}")
    centres = np.array([ctm[k][:3, 3] for k in ("o1", "o2", "o3")])
    bvh = BVH.build(centres - 0.5, centres + 0.5, method="bottom-up", leaf_size=1)
    first = int(bvh.child_first[0])
    groups = []
    for c in (first, first + 1):
        leaves = (
            [c]
            if bvh.child_count[c] == 0
            else [int(bvh.child_first[c]), int(bvh.child_first[c]) + 1]
        )
        groups.append(sorted(f"o{int(bvh.items[bvh.item_start[x]]) + 1}" for x in leaves))
    print(
        f"   the graph groups o2 and o3 (both under T2); a bottom-up BVH of their boxes groups "
        f"{groups[0] if len(groups[0]) > 1 else groups[1]}: they are the close pair"
    )
    print(
        "   the graph says what moves together (edit T2 and o2, o3 follow); the BVH says what is"
        " near, and is rebuilt or refitted when things move\n"
    )
    together = groups[0] if len(groups[0]) > 1 else groups[1]
    return {"bvh_pairs_o1_o3": float(together == ["o1", "o3"])}


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the four parts; write the charts to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= bounding_volumes(out)
    figures |= ray_casting(out)
    figures |= scene_graph()
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("05", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
