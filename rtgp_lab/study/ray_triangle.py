"""``rtgp study ray-triangle``: do rays slip through the edges of a mesh?

The mesh: a planar grid of (n−1)² quads, two triangles each, its vertices jittered in the
plane (by up to 0.1 of the spacing, so every quad stays convex) and the whole turned and
moved away from the origin so that no coordinate is round. Rays are aimed *exactly* at
shared features: at random points of interior edges (shared by two triangles) and at
interior vertices (shared by six), from origins 1 to 10 units away on the front side
within ~73° of the normal. Every ray is tested against every triangle, with Möller–Trumbore
and with the watertight test (geometry/rays.py), in float32 and float64, and counted:

    leak     the ray hits no triangle: it passed through a closed surface
    double   it hits two or more (harmless for a closest-hit caster)

The watertight test evaluates each edge function of a shared edge with the same operands in
both triangles, so its leaks are 0 by construction; Möller–Trumbore computes u and v from each
triangle's own edge vectors and leaks. Times are medians of warm repeats of a rays ×
triangles batch; the first call is reported apart (numpy's one-time costs).
"""

from __future__ import annotations

import functools
import statistics
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.geometry.rays import ray_triangle_mt, ray_triangle_watertight
from rtgp_lab.geometry.transforms import rotate_axis
from rtgp_lab.study.figures import report, save_figure

TESTS: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "moller_trumbore": ray_triangle_mt,
    "watertight": ray_triangle_watertight,
}
PRECISIONS: dict[str, type[np.floating[Any]]] = {"float32": np.float32, "float64": np.float64}
TARGETS = ("edge", "vertex")


@dataclass(frozen=True)
class RayTriangleSettings:
    """grid: vertices per side; rays: rays per target kind; timing_rays, repeats: the timed
    batch (timing_rays × triangles tests) and its warm repeats."""

    grid: int = 9
    rays: int = 20000
    timing_rays: int = 2000
    repeats: int = 5
    seed: int = 0


@dataclass(frozen=True, eq=False)
class GridMesh:
    """positions (v, 3) float64, triangles (m, 3) int64, interior edges (e, 2), interior
    vertices (k,), normal (3,)."""

    positions: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    vertices: np.ndarray
    normal: np.ndarray


def grid_mesh(n: int, rng: np.random.Generator) -> GridMesh:
    """The jittered, turned planar grid of the module docstring."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    p = np.stack([i, j, np.zeros_like(i)], axis=-1).reshape(-1, 3).astype(np.float64)
    p[:, :2] += rng.uniform(-0.1, 0.1, (len(p), 2))
    world_from_grid = rotate_axis([0.3, 0.5, 0.8], 0.9)
    p = p @ world_from_grid[:3, :3].T + np.array([100.3, -50.7, 20.1])
    tris = []
    for a_i in range(n - 1):
        for a_j in range(n - 1):
            a, b, c, d = (
                a_i * n + a_j,
                (a_i + 1) * n + a_j,
                (a_i + 1) * n + a_j + 1,
                a_i * n + a_j + 1,
            )
            tris += [(a, b, c), (a, c, d)]
    triangles = np.array(tris, dtype=np.int64)
    uses = Counter(
        tuple(sorted((int(t[k]), int(t[(k + 1) % 3])))) for t in triangles for k in range(3)
    )
    edges = np.array(sorted(e for e, count in uses.items() if count == 2), dtype=np.int64)
    inner = np.array([a * n + b for a in range(1, n - 1) for b in range(1, n - 1)], dtype=np.int64)
    normal = world_from_grid[:3, 2].copy()
    return GridMesh(p, triangles, edges, inner, normal)


def aimed_rays(
    mesh: GridMesh, kind: str, count: int, dtype: type, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """(origins, directions) in ``dtype`` through points of interior edges or vertices of the
    mesh as stored in ``dtype``."""
    p = mesh.positions.astype(dtype).astype(np.float64)
    if kind == "edge":
        e = mesh.edges[rng.integers(0, len(mesh.edges), count)]
        s = rng.uniform(0.0, 1.0, (count, 1))
        target = p[e[:, 0]] + s * (p[e[:, 1]] - p[e[:, 0]])
    else:
        target = p[mesh.vertices[rng.integers(0, len(mesh.vertices), count)]]
    away = rng.normal(size=(count, 3))
    away /= np.linalg.norm(away, axis=1, keepdims=True)
    away[away @ mesh.normal < 0] *= -1
    away += 0.3 * mesh.normal  # keep clear of grazing rays (the surface would fold in view)
    away /= np.linalg.norm(away, axis=1, keepdims=True)
    origins = target + away * rng.uniform(1.0, 10.0, (count, 1))
    return origins.astype(dtype), (target - origins).astype(dtype)


def count_hits(
    test: Callable[..., tuple[np.ndarray, np.ndarray]],
    origins: np.ndarray,
    directions: np.ndarray,
    triangles: np.ndarray,
    dtype: type,
) -> np.ndarray:
    """(rays,) number of triangles each ray hits (in chunks, to bound memory)."""
    out = []
    for s in range(0, len(origins), 2048):
        t, _ = test(
            origins[s : s + 2048, None],
            directions[s : s + 2048, None],
            triangles[None],
            dtype=dtype,
        )
        out.append(np.isfinite(t).sum(axis=1))
    return np.concatenate(out)


def _timing(fn: Callable[[], Any], repeats: int) -> dict[str, float]:
    start = time.perf_counter()
    fn()
    first = time.perf_counter() - start
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return {"first_s": first, "median_s": statistics.median(samples)}


def measure(settings: RayTriangleSettings = RayTriangleSettings()) -> dict[str, Any]:
    """Leaks, doubles and times per precision, test and target kind."""
    rng = np.random.default_rng(settings.seed)
    mesh = grid_mesh(settings.grid, rng)
    result: dict[str, Any] = {
        "triangles": len(mesh.triangles),
        "rays": settings.rays,
        "counts": {},
        "timing": {},
    }
    for pname, dtype in PRECISIONS.items():
        tris = mesh.positions.astype(dtype)[mesh.triangles]
        for kind in TARGETS:
            o, d = aimed_rays(mesh, kind, settings.rays, dtype, rng)
            for tname, test in TESTS.items():
                hits = count_hits(test, o, d, tris, dtype)
                result["counts"][f"{pname}/{tname}/{kind}"] = {
                    "leaks": int((hits == 0).sum()),
                    "doubles": int((hits >= 2).sum()),
                }
        o, d = aimed_rays(mesh, "edge", settings.timing_rays, dtype, rng)
        batch = (o[:, None], d[:, None], tris[None])
        for tname, test in TESTS.items():
            t = _timing(functools.partial(test, *batch, dtype=dtype), settings.repeats)
            t["ns_per_test"] = t["median_s"] / (len(o) * len(tris)) * 1e9
            result["timing"][f"{pname}/{tname}"] = t
    return result


def format_table(result: dict[str, Any]) -> str:
    lines = [
        f"Ray/triangle: {result['rays']} rays per target kind aimed exactly at shared edges and "
        f"vertices of a {result['triangles']}-triangle grid",
        f"{'precision':10} {'test':16} {'target':7} {'leaks':>7} {'doubles':>8}"
        f" {'ns/test':>8} {'first call':>11}",
    ]
    for key, c in result["counts"].items():
        pname, tname, kind = key.split("/")
        t = result["timing"][f"{pname}/{tname}"]
        lines.append(
            f"{pname:10} {tname:16} {kind:7} {c['leaks']:7d} {c['doubles']:8d}"
            f" {t['ns_per_test']:8.1f} {t['first_s'] * 1e3:9.1f}ms"
        )
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Leak rate against time per test, per method and precision: ``out/ray_triangle.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for pname in PRECISIONS:
        for tname in TESTS:
            leaks = sum(result["counts"][f"{pname}/{tname}/{k}"]["leaks"] for k in TARGETS)
            rate = leaks / (len(TARGETS) * result["rays"])
            ns = result["timing"][f"{pname}/{tname}"]["ns_per_test"]
            ax.scatter([ns], [max(rate, 1e-6)], s=40, label=f"{tname} {pname} ({leaks} leaks)")
    ax.set_yscale("log")
    ax.set(
        xlabel="median time per ray/triangle test (ns, numpy batch)",
        ylabel="leak rate (rays through shared edges/vertices missing every triangle;"
        " 0 drawn at 1e-6)",
        title="Ray/triangle: accuracy against speed",
    )
    ax.yaxis.label.set_fontsize(7)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "ray_triangle.png"
    return save_figure(fig, path)


def run(out: Path | None, settings: RayTriangleSettings = RayTriangleSettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
