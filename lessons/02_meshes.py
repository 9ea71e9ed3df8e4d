"""Lesson 02: polygon meshes (notes: "Polygon Meshes").

An indexed mesh lists positions and, per triangle, three vertex indices. The half-edge
structure adds, for every directed edge of every face, its twin (the same edge seen from the
neighbouring face) and the next half-edge round the face, so that the neighbourhood of a
vertex or a face is a walk instead of a search. The lesson:

    1. the half-edges of a 3x2 grid: one face walked by ``next``, a vertex's one-ring walked
       by twin(prev(h)), and the boundary loop walked by the boundary half-edges' ``next``;
    2. Euler's formula V − E + F = χ = 2 − 2g − b on a sphere (g = 0), a torus (g = 1), a
       two-holed torus (g = 2), a disc (b = 1) and a tube (b = 2);
    3. consolidation: a cube as a soup of 36 corners welds into 8 vertices, a repeated face
       and a degenerate one are dropped, a flipped face is turned back;
    4. vertex normals at a cube's corner weighted uniformly, by area and by angle: only the
       angle weighting gives the diagonal, whatever the triangulation;
    5. simplification by quadric error edge collapse (Garland-Heckbert) on pyvista's nut:
       the first collapses stepped one by one (edge, cost, new position, faces removed), the
       sampled Hausdorff and RMS distance at 50 %, 25 % and 10 % of the faces, and the
       recorded collapses replayed to the same mesh;
    6. Loop subdivision of an octahedron, three levels: faces ×4 and χ kept per level, the
       stencil weights (β at valence 4 and 6), and the surface rounding: the spread of the
       surface's distances from the centre (sampled) shrinks level by level;
    7. Catmull-Clark subdivision of a cube [-1, 1]^3, four levels: 6 quads ×4 a level, the
       corner (valence 3) stepping 5/9, 0.509, ... towards its limit point 1/2, which the
       limit mask (k² v + 4 Σ e + Σ d) / (k (k + 5)) gives at every level.

Run: ``python lessons/02_meshes.py [--out DIR | --no-figures]`` (default folder
``./out/lesson_02``).
"""

from __future__ import annotations

import pathlib

import numpy as np
import trimesh

from rtgp_lab.lesson import lesson_main
from rtgp_lab.mesh import (
    HalfEdgeMesh,
    consolidate,
    loop_subdivide,
    replay,
    sample_surface,
    simplify_recorded,
    surface_error,
    vertex_normals,
    weld,
)
from rtgp_lab.mesh.shapes import torus_slab
from rtgp_lab.mesh.subdivide import catmull_clark, catmull_clark_limit, loop_beta
from rtgp_lab.scene import meshes

FRACTIONS = (0.5, 0.25, 0.1)


def half_edges() -> dict[str, float]:
    """Part 1: walks on a 3x2 grid (12 vertices, 12 triangles, one boundary loop)."""
    grid = meshes.plane((3.0, 2.0), (3, 2))
    h = HalfEdgeMesh(grid.positions, grid.indices)
    print("1. Half-edges of a 3x2 grid: h = 3f + k runs from corner k to corner k+1 of face f")
    print("   h   vertex  face  next  twin")
    for e in range(3):
        print(f"   {e:<3} {h.vertex[e]:<7} {h.face[e]:<5} {h.next[e]:<5} {h.twin[e]}")
    centre = 5  # the inner vertex of the second row
    ring = h.one_ring(centre)
    (loop,) = h.boundary_loops()
    print(f"   face 0 walked by next: {h.face_loop(0)} (= indices[0] {grid.indices[0].tolist()})")
    print(f"   one-ring of vertex {centre} by twin(prev(h)): {ring}")
    print(f"   boundary loop by the boundary half-edges' next: {loop.tolist()}")
    return {
        "grid_half_edges": float(len(h.next)),
        "grid_boundary_half_edges": float(len(h.next) - 3 * h.n_faces),
        "ring_size": float(len(ring)),
        "loop_size": float(len(loop)),
    }


def euler() -> dict[str, float]:
    """Part 2: χ and genus of closed surfaces and of surfaces with boundaries."""
    grid = meshes.plane((1.0, 1.0), (8, 3))
    angle = (grid.positions[:, 0] + 0.5) * 2 * np.pi
    tube_v, tube_f, _ = weld(np.c_[np.cos(angle), grid.positions[:, 2], np.sin(angle)],
                             grid.indices, 1e-9)  # fmt: skip
    torus = trimesh.creation.torus(1.0, 0.35)
    sphere = meshes.icosphere(3)
    shapes = {
        "sphere": (sphere.positions, sphere.indices),
        "torus": (torus.vertices, torus.faces),
        "two_holed": torus_slab(2),
        "disc": (grid.positions, grid.indices),
        "tube": (tube_v, tube_f),
    }
    print("\n2. Euler's formula V - E + F = chi = 2 - 2g - b (one piece)")
    print("   shape       V      E      F    chi  loops b  genus g")
    out: dict[str, float] = {}
    for name, (v, f) in shapes.items():
        h = HalfEdgeMesh(v, f)
        chi, b, g = h.euler_characteristic(), len(h.boundary_loops()), h.genus()
        print(f"   {name:<10} {h.n_vertices:<6} {h.n_edges:<6} {h.n_faces:<5} {chi:<4} "
              f"{b:<8} {g}")  # fmt: skip
        out[f"chi_{name}"], out[f"genus_{name}"], out[f"loops_{name}"] = chi, g, b
    return out


def consolidation() -> dict[str, float]:
    """Part 3: a cube soup welded, cleaned and oriented."""
    box = trimesh.creation.box()
    f = np.asarray(box.faces).copy()
    f[3] = f[3, ::-1]  # one face flipped
    f = np.r_[f, f[[0]], [[0, 0, 1]]]  # a repeated face and a degenerate one
    soup = np.asarray(box.vertices)[f.reshape(-1)]
    soup += np.random.default_rng(0).uniform(-1e-7, 1e-7, soup.shape)  # float noise
    c = consolidate(soup, np.arange(len(soup)).reshape(-1, 3), tol=1e-6)
    h = HalfEdgeMesh(c.vertices, c.faces)
    print(f"\n3. Consolidation of a cube given as {len(soup)} separate corners (noise 1e-7)")
    print(f"   welded within 1e-6: {len(soup)} -> {len(c.vertices)} vertices "
          f"({c.welded} merged)")  # fmt: skip
    print(
        f"   removed: {c.degenerate} degenerate, {c.duplicates} duplicate; flipped "
        f"{c.flipped} to agree with the first face; chi = {h.euler_characteristic()}"
    )
    return {
        "soup_corners": float(len(soup)),
        "welded_vertices": float(len(c.vertices)),
        "degenerate": float(c.degenerate),
        "duplicates": float(c.duplicates),
        "flipped": float(c.flipped),
        "soup_chi": float(h.euler_characteristic()),
    }


def normals() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 4: the corner (1, 1, 1)/2 of a welded unit cube under three weightings."""
    box = trimesh.creation.box()
    v, f = np.asarray(box.vertices), np.asarray(box.faces)
    corner = int(np.flatnonzero(np.all(v > 0, axis=1))[0])
    diagonal = np.ones(3) / np.sqrt(3)
    print(f"\n4. Vertex normal at the cube corner {v[corner].tolist()} (the diagonal is "
          f"{np.round(diagonal, 4).tolist()})")  # fmt: skip
    print(f"   triangles at the corner: {int(np.sum(np.any(f == corner, axis=1)))} (one face "
          "has two, the others one)")  # fmt: skip
    out, ns = {}, {}
    for w in ("uniform", "area", "angle"):
        n = vertex_normals(v, f, w)[corner]
        off = float(np.degrees(np.arccos(np.clip(n @ diagonal, -1, 1))))
        print(f"   {w:<8} {np.round(n, 4).tolist()}   {off:.2f} deg off the diagonal")
        out[f"normal_off_{w}"] = off
        ns[w] = n
    return out, ns


def simplification() -> tuple[dict[str, float], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Part 5: pyvista's nut simplified by quadric error edge collapse."""
    from pyvista import examples

    poly = examples.load_nut().triangulate()
    v = np.asarray(poly.points, dtype=np.float64)
    f = np.asarray(poly.faces).reshape(-1, 4)[:, 1:].astype(np.int64)
    print(f"\n5. Quadric error simplification of pyvista's nut ({len(f)} triangles, genus "
          f"{HalfEdgeMesh(v, f).genus()})")  # fmt: skip
    full = simplify_recorded(v, f, int(FRACTIONS[-1] * len(f)))
    print("   step  edge (keep <- remove)  cost         new position                faces")
    for k, c in enumerate(full.collapses[:5]):
        print(f"   {k:<5} ({c.keep:>4} <- {c.remove:<4})        {c.cost:<12.4g} "
              f"{np.round(c.position, 3).tolist()!s:<27} {list(c.faces_removed)}")  # fmt: skip
    out: dict[str, float] = {}
    kept: dict[str, tuple[np.ndarray, np.ndarray]] = {"100%": (v, f)}
    print("   faces   Hausdorff   RMS      (sampled, in the nut's units; its box diagonal is "
          f"{np.linalg.norm(v.max(0) - v.min(0)):.1f})")  # fmt: skip
    for fraction in FRACTIONS:
        target = int(fraction * len(f))
        steps = []
        removed = 0
        for c in full.collapses:  # the prefix of the recorded collapses that reaches target
            if len(f) - removed <= target:
                break
            steps.append(c)
            removed += len(c.faces_removed)
        s = replay(v, f, steps)
        e = surface_error(v, f, s.vertices, s.faces, count=5000)
        print(f"   {len(s.faces):<7} {e.hausdorff:<11.4f} {e.rms:.4f}")
        out[f"hausdorff_{int(fraction * 100)}"] = e.hausdorff
        out[f"rms_{int(fraction * 100)}"] = e.rms
        out[f"faces_{int(fraction * 100)}"] = float(len(s.faces))
        kept[f"{int(fraction * 100)}%"] = (s.vertices, s.faces)
    again = replay(v, f, full.collapses)
    same = np.array_equal(again.vertices, full.vertices) and np.array_equal(again.faces,
                                                                            full.faces)  # fmt: skip
    print(
        f"   {len(full.collapses)} collapses recorded; replayed: the same mesh = {same}; "
        f"genus after = {HalfEdgeMesh(full.vertices, full.faces).genus()}"
    )
    out["collapses"] = float(len(full.collapses))
    out["replay_same"] = float(same)
    out["genus_after"] = float(HalfEdgeMesh(full.vertices, full.faces).genus())
    return out, kept


def subdivision() -> dict[str, float]:
    """Part 6: Loop subdivision of an octahedron (valence 4 everywhere)."""
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5],
                  [0, 3, 5]])  # fmt: skip
    b4, b6 = loop_beta(np.array([4, 6]))
    print(f"\n6. Loop subdivision of an octahedron; neighbour weight beta: valence 4 {b4:.5f}, "
          f"valence 6 (regular) {b6:.5f} = 1/16")  # fmt: skip
    print("   level  V     F     chi  surface radius min  max    (max - min)/max")
    out: dict[str, float] = {}
    for level, step in enumerate([None, *loop_subdivide(v, f, 3)]):
        pv, pf = (v, f) if step is None else (step.vertices, step.faces)
        r = np.linalg.norm(sample_surface(pv, pf, 4000), axis=1)
        chi = HalfEdgeMesh(pv, pf).euler_characteristic()
        spread = (r.max() - r.min()) / r.max()
        print(f"   {level:<6} {len(pv):<5} {len(pf):<5} {chi:<4} {r.min():<19.4f} "
              f"{r.max():<6.4f} {spread:.4f}")  # fmt: skip
        out[f"subdiv_faces_{level}"], out[f"subdiv_chi_{level}"] = float(len(pf)), float(chi)
        out[f"subdiv_spread_{level}"] = float(spread)
    return out


def catmull_clark_cube() -> dict[str, float]:
    """Part 7: Catmull-Clark subdivision of the cube [-1, 1]^3 (quads counter-clockwise)."""
    v = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    f = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4],
                  [1, 5, 7, 3]])  # fmt: skip
    print("\n7. Catmull-Clark subdivision of the cube [-1, 1]^3, corner (1, 1, 1)")
    print("   level  V      quads  corner x   its limit (mask)   corner - limit")
    out: dict[str, float] = {}
    for level, step in enumerate([None, *catmull_clark(v, f, 4)]):
        pv, pf = (v, f) if step is None else (step.vertices, step.faces)
        corner, limit = pv[7, 0], catmull_clark_limit(pv, pf)[7, 0]
        print(f"   {level:<6} {len(pv):<6} {len(pf):<6} {corner:<10.6f} {limit:<18.6f} "
              f"{corner - limit:.2e}")  # fmt: skip
        out[f"cc_quads_{level}"], out[f"cc_corner_{level}"] = float(len(pf)), float(corner)
        out[f"cc_limit_{level}"] = float(limit)
    return out


def write_figures(out: pathlib.Path, kept: dict[str, tuple[np.ndarray, np.ndarray]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(12, 3.4))
    for k, (name, (v, f)) in enumerate(kept.items()):
        ax = fig.add_subplot(1, len(kept), k + 1, projection="3d")
        ax.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=f, color="0.75",
                        edgecolor="0.2", linewidth=0.2)  # fmt: skip
        ax.set_title(f"{name}: {len(f)} triangles")
        ax.set_axis_off()
        ax.view_init(elev=35, azim=30)
    fig.tight_layout()
    fig.savefig(out / "simplification.png", dpi=90)
    plt.close(fig)
    print(f"\nfigures written to {out}")


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the lesson, print its figures, write the PNGs to ``out`` (None: no files)."""
    figures = half_edges()
    figures.update(euler())
    figures.update(consolidation())
    normal_figures, _ = normals()
    figures.update(normal_figures)
    simp, kept = simplification()
    figures.update(simp)
    figures.update(subdivision())
    figures.update(catmull_clark_cube())
    if out is not None:
        write_figures(out, kept)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("02", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
