"""``rtgp study bounding-volumes``: how tight each bounding volume is against what it costs
(notes: "Bounding volumes", "Collision Detection : Cost function").

For each shape, N pairs of copies with random orientations, B's centre at a random direction
and at a distance uniform in [0, 2.2 ρ] from A's (ρ = √3 · the largest |coordinate| of the
body-space AABB, a bound on how far any of the volumes below reaches, so the pairs run from
deep overlap to beyond every volume's reach; the rates depend on this range, the order of
the volumes does not). Truth: the two convex
meshes share a point (their surfaces intersect, found by BVH + ``tri_tri``, or one holds the
other's centre). Every volume is built once in body space and then, per pose:

    sphere      Welzl's minimal sphere; update: rotate its centre; test: |c_a − c_b| ≤ r_a + r_b
    AABB box    the body-space AABB's 8 corners rotated, their min/max (cheap, loose)
    AABB tight  every vertex rotated, min/max (tight, O(v) per update)
    OBB         the PCA box turned with the body; test: SAT on 15 axes
    14-DOP      every vertex projected on 7 fixed directions; test: 7 interval overlaps
    26-DOP      the same on 13 directions

Measured per shape and volume: misses (truly touching pairs the test drops: must be 0, every
volume is conservative), the false-positive rate (of the truly apart pairs, the share the
test keeps: what the narrow phase must then reject), and the time per body update and per
pair test, each vectorized over the N poses (median of ``repeats``). In the cost model
t = n_v c_v + n_p c_p + n_u c_u a tighter volume lowers n_p, the pairs reaching the
primitive tests, at the price of c_v and c_u.

Where a volume fails: the sphere around an elongated shape (the plank) keeps most apart pairs;
the rotated box AABB of an elongated shape is up to √3 times too long on each axis; k-DOPs
approach the hull as k grows but cost O(v k) per update.
"""

from __future__ import annotations

import functools
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from rtgp_lab.geometry import quat_to_matrix
from rtgp_lab.geometry.intersect import aabb_aabb, obb_obb, sphere_sphere, tri_tri_batch
from rtgp_lab.spatial import BVH, aabb, bvh_pairs, convex_hull, kdop_normals, obb_pca, sphere_welzl
from rtgp_lab.study.figures import report, save_figure

VOLUMES: tuple[str, ...] = ("sphere", "AABB box", "AABB tight", "OBB", "14-DOP", "26-DOP")
SHAPES: tuple[str, ...] = ("rock", "plank")


@dataclass(frozen=True)
class BoundingVolumeStudySettings:
    """pairs: random poses per shape; repeats: timed runs of each update and test; seed."""

    pairs: int = 2000
    repeats: int = 5
    seed: int = 0


def shape(name: str) -> trimesh.Trimesh:
    """rock: a squashed icosphere (0.4 × 0.25 × 0.3 m); plank: a 2 × 0.1 × 0.2 m box."""
    if name == "rock":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale([0.4, 0.25, 0.3])
        return mesh
    if name == "plank":
        return trimesh.creation.box(extents=[2.0, 0.1, 0.2])
    raise ValueError(f"bounding-volumes study: shape must be one of {SHAPES}, got {name!r}")


def random_rotations(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 3, 3) uniformly random rotations (normalized Gaussian quaternions)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.array([quat_to_matrix(x) for x in q])


@dataclass(frozen=True)
class Poses:
    """N pairs: rotations (N, 2, 3, 3) world_from_body and B's centre (N, 3); A sits at 0."""

    rotation: np.ndarray
    offset: np.ndarray


def random_poses(reach: float, n: int, rng: np.random.Generator) -> Poses:
    """Random orientations; B's centre in a random direction at a distance uniform in
    [0, 2.2 reach] (``reach``: how far from its centre any volume of the body can extend)."""
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    distance = rng.uniform(0.0, 1.1 * 2.0 * reach, n)
    rot = np.stack([random_rotations(n, rng), random_rotations(n, rng)], axis=1)
    return Poses(rot, direction * distance[:, None])


def truth(mesh: trimesh.Trimesh, poses: Poses) -> np.ndarray:
    """(N,) bool: the posed convex meshes share a point (surfaces cross, or one holds the
    other's centre; the shapes are convex so their hull is the mesh)."""
    v = np.asarray(mesh.vertices, dtype=np.float64)
    tris = v[np.asarray(mesh.faces)]
    bvh = BVH.from_triangles(tris)
    hull = convex_hull(v)
    out = np.zeros(len(poses.offset), dtype=bool)
    for i in range(len(out)):
        ra, rb = poses.rotation[i]
        a_from_b = np.eye(4)
        a_from_b[:3, :3] = ra.T @ rb
        a_from_b[:3, 3] = ra.T @ poses.offset[i]
        pairs = bvh_pairs(bvh, bvh, a_from_b)
        tb = tris @ a_from_b[:3, :3].T + a_from_b[:3, 3]
        if len(pairs) and tri_tri_batch(tris[pairs[:, 0]], tb[pairs[:, 1]]).any():
            out[i] = True
            continue
        centre_b_in_a = a_from_b[:3, 3]
        centre_a_in_b = -(a_from_b[:3, :3].T @ a_from_b[:3, 3])
        out[i] = bool(
            hull.contains(centre_b_in_a[None])[0] or hull.contains(centre_a_in_b[None])[0]
        )
    return out


Updated = tuple[np.ndarray, ...]


def _volume_methods(
    mesh: trimesh.Trimesh,
) -> dict[str, tuple[Callable[[np.ndarray, np.ndarray], Updated], Callable[..., np.ndarray]]]:
    """Per volume: update(rotation (N, 3, 3), centre (N, 3)) -> world volume arrays, and
    test(volume_a..., volume_b...) -> (N,) bool."""
    v = np.asarray(mesh.vertices, dtype=np.float64)
    sphere = sphere_welzl(v)
    box = aabb(v)
    corners = np.array(
        [[x, y, z] for x in (box.lo[0], box.hi[0]) for y in (box.lo[1], box.hi[1])
         for z in (box.lo[2], box.hi[2])]
    )  # fmt: skip
    obb = obb_pca(v)

    def posed(points: np.ndarray, rot: np.ndarray, centre: np.ndarray) -> np.ndarray:
        return points @ rot.transpose(0, 2, 1) + centre[:, None, :]  # (N, p, 3)

    def sphere_update(rot: np.ndarray, centre: np.ndarray) -> Updated:
        return (
            np.einsum("nij,j->ni", rot, sphere.center) + centre,
            np.full(len(rot), sphere.radius),
        )

    def box_update(rot: np.ndarray, centre: np.ndarray) -> Updated:
        p = posed(corners, rot, centre)
        return p.min(axis=1), p.max(axis=1)

    def tight_update(rot: np.ndarray, centre: np.ndarray) -> Updated:
        p = posed(v, rot, centre)
        return p.min(axis=1), p.max(axis=1)

    def obb_update(rot: np.ndarray, centre: np.ndarray) -> Updated:
        c = np.einsum("nij,j->ni", rot, obb.center) + centre
        return c, rot @ obb.axes, np.broadcast_to(obb.half, c.shape)

    def kdop_update(k: int) -> Callable[[np.ndarray, np.ndarray], Updated]:
        normals = kdop_normals(k)

        def update(rot: np.ndarray, centre: np.ndarray) -> Updated:
            proj = posed(v, rot, centre) @ normals.T
            return proj.min(axis=1), proj.max(axis=1)

        return update

    return {
        "sphere": (sphere_update, sphere_sphere),
        "AABB box": (box_update, aabb_aabb),
        "AABB tight": (tight_update, aabb_aabb),
        "OBB": (obb_update, obb_obb),
        "14-DOP": (kdop_update(14), aabb_aabb),  # k/2 intervals: the same interval test
        "26-DOP": (kdop_update(26), aabb_aabb),
    }


def _median_time(call: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def measure_shape(name: str, settings: BoundingVolumeStudySettings) -> dict[str, Any]:
    """Misses, false-positive rate and per-pose costs of every volume on one shape."""
    mesh = shape(name)
    rng = np.random.default_rng(settings.seed)
    # The loosest volume, the rotated box's AABB, has half extents ≤ |farthest corner| of the
    # body-space box, so no volume reaches beyond √3 times that from the centre.
    box = aabb(np.asarray(mesh.vertices, dtype=np.float64))
    corner = np.maximum(np.abs(box.lo), np.abs(box.hi))
    reach = float(np.sqrt(3.0) * np.linalg.norm(corner))
    poses = random_poses(reach, settings.pairs, rng)
    touching = truth(mesh, poses)
    n = len(touching)
    zero = np.zeros((n, 3))
    rows: dict[str, dict[str, float]] = {}
    for volume, (update, test) in _volume_methods(mesh).items():
        a = update(poses.rotation[:, 0], zero)
        b = update(poses.rotation[:, 1], poses.offset)
        kept = np.asarray(test(*a, *b), dtype=bool)
        apart = ~touching
        update_s = _median_time(
            functools.partial(update, poses.rotation[:, 1], poses.offset), settings.repeats
        )
        test_s = _median_time(functools.partial(test, *a, *b), settings.repeats)
        rows[volume] = {
            "misses": float((touching & ~kept).sum()),
            "false_positive_rate": float((kept & apart).sum() / max(apart.sum(), 1)),
            "update_us": update_s / n * 1e6,
            "test_us": test_s / n * 1e6,
        }
    return {
        "vertices": len(mesh.vertices),
        "pairs": n,
        "touching": int(touching.sum()),
        "volumes": rows,
    }


def measure(
    settings: BoundingVolumeStudySettings = BoundingVolumeStudySettings(),
) -> dict[str, Any]:
    """Every shape, JSON-ready."""
    if settings.pairs < 10 or settings.repeats < 1:
        raise ValueError("bounding-volumes study: pairs >= 10 and repeats >= 1")
    return {
        "pairs": settings.pairs,
        "repeats": settings.repeats,
        "shapes": {name: measure_shape(name, settings) for name in SHAPES},
    }


def format_table(result: dict[str, Any]) -> str:
    lines = [
        "Bounding volumes: false positives (apart pairs the test keeps) against cost",
        "(times per pose, vectorized over all pairs; misses must be 0)",
    ]
    for name, data in result["shapes"].items():
        lines.append("")
        lines.append(f"{name}: {data['vertices']} vertices, {data['pairs']} pairs, "
                     f"{data['touching']} touching")  # fmt: skip
        lines.append(f"  {'volume':<12}{'false pos.':>11}{'misses':>8}{'update µs':>11}"
                     f"{'test µs':>9}")  # fmt: skip
        for volume, row in data["volumes"].items():
            lines.append(
                f"  {volume:<12}{row['false_positive_rate']:>10.1%}{row['misses']:>8.0f}"
                f"{row['update_us']:>11.3f}{row['test_us']:>9.3f}"
            )
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """False-positive rate against update + test time, one point per volume and shape."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, len(result["shapes"]), figsize=(12, 5))
    for ax, (name, data) in zip(np.atleast_1d(axes), result["shapes"].items(), strict=True):
        for i, (volume, row) in enumerate(data["volumes"].items()):
            cost = row["update_us"] + row["test_us"]
            ax.scatter(cost, 100 * row["false_positive_rate"], s=40)
            ax.annotate(volume, (cost, 100 * row["false_positive_rate"]), fontsize=8,
                        xytext=(4, 4 - 12 * (i % 2)), textcoords="offset points")  # fmt: skip
        ax.set_xscale("log")
        ax.set(xlabel="update + test per pose (µs, vectorized)",
               ylabel="false positives (% of apart pairs kept)",
               title=f"{name} ({data['vertices']} vertices)")  # fmt: skip
        ax.grid(True, which="both", linewidth=0.3)
    fig.tight_layout()
    path = out / "bounding_volumes.png"
    return save_figure(fig, path)


def run(
    out: Path | None, settings: BoundingVolumeStudySettings = BoundingVolumeStudySettings()
) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
