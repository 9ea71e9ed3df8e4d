"""``rtgp study spatial``: ray casting through the spatial structures against scene size and
layout (notes: "Spatial Data Structures").

Two scene families of n triangles (at each size every structure gets the same triangles and
the same rays):

    uniform   k icospheres of 80 triangles (radius 0.5) scattered at constant density,
              0.01 spheres per m³, in a cube; n = 80 k
    stadium   the "teapot in a stadium": a 200 m × 200 m floor of 2·16² triangles (12.5 m
              cells) and at its centre one icosphere of radius 0.5 m holding the other
              triangles (20·4^s for subdivisions s); n = 512 + 20·4^s

Rays go from random points above the scene to random points of its dense part (uniform: the
spheres' box; stadium: the sphere's box grown 2×), so most of them hit.

Structures (``rtgp_lab.spatial``, default parameters): BVH top-down with the SAH and with
median splits, BVH bottom-up (greedy nearest-pair merging), the hashed uniform grid (cell =
the mean largest box side, at least extent / ∛(64 n)), the octree (≤ 8 primitives per leaf,
depth ≤ 8), the kd-tree with the SAH and with middle splits; brute force is the oracle: every
structure's nearest hit must equal it, ray for ray.

Measured per structure and size: the build time (one build), the median over ``repeats`` of
the warm ray-cast time of all rays (the first cast, which includes numba's JIT compile or its
cache load, is timed apart), and the tests per ray (node boxes or grid cells visited, plus
exact triangle tests). Exponents are least-squares slopes of log(tests per ray) and log(time)
against log(n).

Theory: a hierarchy that adapts to the primitives visits O(log n) nodes per ray, so its tests
grow more slowly than any power (exponent near 0). On the uniform scene the grid's cells stay
the spheres' size while the cube grows as n^(1/3), so a ray crosses ~n^(1/3) cells. In the
stadium the structures that subdivide space on a fixed schedule fail: the grid's cells are
sized for the whole floor, the octree stops at depth 8 (0.8 m cells), so the sphere's
triangles crowd into a few cells and every ray through them tests a fixed fraction of all n
(exponent → 1). The SAH trees (BVH and kd) adapt and stay logarithmic. Bottom-up BVH building
by nearest-pair merging costs O(n²) per build, which the build times show.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.geometry import transform_points, translate
from rtgp_lab.geometry.intersect import ray_triangle_watertight
from rtgp_lab.scene.meshes import icosphere, plane
from rtgp_lab.spatial import BVH, BoxTree, HashGrid, KdTree, Octree
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.fit import slope

Structure = BoxTree | HashGrid
BUILDERS: dict[str, Callable[[np.ndarray], Structure]] = {
    "BVH SAH": lambda tris: BVH.from_triangles(tris, split="sah"),
    "BVH median": lambda tris: BVH.from_triangles(tris, split="median"),
    "BVH bottom-up": lambda tris: BVH.from_triangles(tris, method="bottom-up"),
    "grid": lambda tris: HashGrid.build(tris.min(axis=1), tris.max(axis=1), triangles=tris),
    "octree": lambda tris: Octree.build(tris.min(axis=1), tris.max(axis=1), triangles=tris),
    "kd SAH": lambda tris: KdTree.build(
        tris.min(axis=1), tris.max(axis=1), split="sah", triangles=tris
    ),
    "kd middle": lambda tris: KdTree.build(
        tris.min(axis=1), tris.max(axis=1), split="middle", triangles=tris
    ),
}
SCENES: tuple[str, ...] = ("uniform", "stadium")
SPHERE_DENSITY = 0.01  # uniform: spheres per m³
STADIUM = 200.0  # floor side, m
STADIUM_CELLS = 16  # floor quads per side


@dataclass(frozen=True)
class SpatialStudySettings:
    """Sizes of the two scene families, rays per size, timed warm casts, seed.

    Attributes:
        spheres: uniform scene: numbers k of 80-triangle spheres.
        subdivisions: stadium scene: icosphere subdivisions s of the dense sphere.
        rays: rays cast per scene.
        repeats: timed warm ray casts per structure and scene.
        seed: random seed of the sphere positions and the rays.
    """

    spheres: tuple[int, ...] = (8, 16, 32, 64)
    subdivisions: tuple[int, ...] = (1, 2, 3, 4)
    rays: int = 500
    repeats: int = 3
    seed: int = 0


def uniform_scene(k: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n, 3, 3) triangles of k scattered spheres, and the (lo, hi) box rays aim into."""
    ball = icosphere(1, 0.5)
    side = (k / SPHERE_DENSITY) ** (1.0 / 3.0)
    centres = rng.uniform(0.0, side, (k, 3))
    tris = np.concatenate(
        [transform_points(translate(c), ball.positions)[ball.indices] for c in centres]
    )
    return tris, np.zeros(3), np.full(3, side)


def stadium_scene(s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n, 3, 3) triangles of the floor and the dense sphere, and the box rays aim into."""
    floor = plane((STADIUM, STADIUM), (STADIUM_CELLS, STADIUM_CELLS))
    ball = icosphere(s, 0.5)
    centre = np.array([0.0, 0.5, 0.0])
    tris = np.concatenate(
        [
            floor.positions[floor.indices],
            transform_points(translate(centre), ball.positions)[ball.indices],
        ]
    )
    return tris, centre - 1.0, centre + 1.0


def scene_rays(
    tris: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """n rays from above the scene (y above its top by its size) to points of [lo, hi]."""
    top = float(tris[..., 1].max())
    size = hi - lo
    origins = (lo + hi) / 2 + rng.uniform(-1.0, 1.0, (n, 3)) * size
    origins[:, 1] = top + rng.uniform(0.5, 1.5, n) * float(size.max())
    return origins, rng.uniform(lo, hi, (n, 3)) - origins


def brute_force(tris: np.ndarray, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest (prim, t) per ray, testing every triangle (the oracle; lowest index on ties)."""
    prim = np.full(len(o), -1, dtype=np.int64)
    best = np.full(len(o), np.inf)
    step = max(1, 2_000_000 // max(len(tris), 1))
    for s in range(0, len(o), step):
        t = ray_triangle_watertight(o[s : s + step, None], d[s : s + step, None], tris[None])[0]
        best[s : s + step] = t.min(axis=1)
        prim[s : s + step] = np.where(np.isfinite(best[s : s + step]), t.argmin(axis=1), -1)
    return prim, best


def measure_scene(
    tris: np.ndarray, o: np.ndarray, d: np.ndarray, repeats: int
) -> dict[str, dict[str, float]]:
    """Build, cast and count for every structure on one scene; checks against brute force."""
    brute_prim, brute_t = brute_force(tris, o, d)
    rows: dict[str, dict[str, float]] = {}
    for name, build in BUILDERS.items():
        start = time.perf_counter()
        tree = build(tris)
        build_s = time.perf_counter() - start
        hits = tree.ray_cast(o, d)  # warm: compiled (or cache-loaded) by first_casts
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            tree.ray_cast(o, d)
            times.append(time.perf_counter() - start)
        same = np.array_equal(hits.prim, brute_prim) and np.array_equal(hits.t, brute_t)
        rows[name] = {
            "build_s": build_s,
            "cast_s": statistics.median(times),
            "tests_per_ray": float(hits.nodes_visited.mean() + hits.prim_tests.mean()),
            "prim_tests_per_ray": float(hits.prim_tests.mean()),
            "same_as_brute": float(same),
        }
    rows["brute force"] = {
        "build_s": 0.0,
        "cast_s": float("nan"),
        "tests_per_ray": float(len(tris)),
        "prim_tests_per_ray": float(len(tris)),
        "same_as_brute": 1.0,
    }
    return rows


def first_casts() -> dict[str, float]:
    """Seconds of each structure's first build and cast in this process (JIT or cache)."""
    tris, lo, hi = uniform_scene(2, np.random.default_rng(0))
    o, d = scene_rays(tris, lo, hi, 4, np.random.default_rng(0))
    out = {}
    for name, build in BUILDERS.items():
        start = time.perf_counter()
        build(tris).ray_cast(o, d)
        out[name] = time.perf_counter() - start
    return out


def measure(settings: SpatialStudySettings = SpatialStudySettings()) -> dict[str, Any]:
    """The sweep over both scene families, JSON-ready."""
    if settings.repeats < 1 or settings.rays < 1:
        raise ValueError("spatial study: repeats >= 1 and rays >= 1")
    if len(settings.spheres) < 2 or len(settings.subdivisions) < 2:
        raise ValueError("spatial study: at least two sizes of each scene")
    first = first_casts()
    result: dict[str, Any] = {
        "rays": settings.rays,
        "repeats": settings.repeats,
        "first_call_s": first,
        "first_call_what": "each structure's first build and ray cast in this process: "
        "numba JIT compile or loading its on-disk cache included",
        "scenes": {},
    }
    for scene in SCENES:
        rng = np.random.default_rng(settings.seed)
        made = (
            [uniform_scene(k, rng) for k in settings.spheres]
            if scene == "uniform"
            else [stadium_scene(s) for s in settings.subdivisions]
        )
        sizes, per_size = [], []
        for tris, lo, hi in made:
            o, d = scene_rays(tris, lo, hi, settings.rays, rng)
            sizes.append(len(tris))
            per_size.append(measure_scene(tris, o, d, settings.repeats))
        names = list(per_size[0])
        table: dict[str, dict[str, Any]] = {
            name: {key: [row[name][key] for row in per_size] for key in per_size[0][name]}
            for name in names
        }
        for name in names:
            table[name]["tests_exponent"] = slope(sizes, table[name]["tests_per_ray"])
            table[name]["time_exponent"] = slope(sizes, table[name]["cast_s"])
            table[name]["build_exponent"] = slope(sizes, table[name]["build_s"])
        result["scenes"][scene] = {"sizes": sizes, "structures": table}
    return result


def format_table(result: dict[str, Any]) -> str:
    """Per scene: tests per ray at each n, the exponents, build and cast time at the largest n."""
    lines = [f"Ray casting {result['rays']} rays: tests per ray (node boxes or cells + triangles)"]
    for scene, data in result["scenes"].items():
        sizes, table = data["sizes"], data["structures"]
        lines.append("")
        lines.append(f"{scene}: n = " + ", ".join(str(n) for n in sizes))
        lines.append(
            f"  {'structure':<14}" + "".join(f"{n:>9}" for n in sizes)
            + f"{'exp.':>7}{'build ms':>10}{'cast ms':>9}{'= brute':>9}"
        )  # fmt: skip
        for name, row in table.items():
            cast = row["cast_s"][-1]
            lines.append(
                f"  {name:<14}" + "".join(f"{v:>9.1f}" for v in row["tests_per_ray"])
                + f"{row['tests_exponent']:>7.2f}{row['build_s'][-1] * 1e3:>10.0f}"
                + (f"{cast * 1e3:>9.2f}" if np.isfinite(cast) else f"{'-':>9}")
                + f"{'yes' if min(row['same_as_brute']) == 1.0 else 'NO':>9}"
            )  # fmt: skip
    first = ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in result["first_call_s"].items())
    lines.append("")
    lines.append(f"first build + cast (JIT compile or cache load, not in the medians): {first}")
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Tests per ray and cast time against n, per scene, as ``out/spatial.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    for col, (scene, data) in enumerate(result["scenes"].items()):
        sizes = np.asarray(data["sizes"])
        ax_n, ax_t = axes[0, col], axes[1, col]
        for name, row in data["structures"].items():
            ax_n.loglog(sizes, row["tests_per_ray"], marker="o",
                        label=f"{name} (slope {row['tests_exponent']:.2f})")  # fmt: skip
            if name != "brute force":
                ax_t.loglog(sizes, np.asarray(row["cast_s"]) * 1e3, marker="o",
                            label=f"{name} (build at n={sizes[-1]}: "
                                  f"{row['build_s'][-1] * 1e3:.0f} ms)")  # fmt: skip
        ax_n.set(xlabel="triangles n", ylabel="tests per ray", title=f"{scene}: tests per ray")
        ax_t.set(xlabel="triangles n", ylabel=f"cast time of {result['rays']} rays (ms)",
                 title=f"{scene}: ray-cast time")  # fmt: skip
        for ax in (ax_n, ax_t):
            ax.legend(fontsize=7)
            ax.grid(True, which="both", linewidth=0.3)
    fig.tight_layout()
    path = out / "spatial.png"
    return save_figure(fig, path)


def run(
    out: Path | None, settings: SpatialStudySettings = SpatialStudySettings()
) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
