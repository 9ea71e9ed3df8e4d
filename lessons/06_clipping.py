"""Lesson 06: clipping and back-face culling (notes: "Culling and Clipping").

Clipping happens in clip space, after the projection matrix and BEFORE the perspective
divide, against the six planes of the clip volume −w ≤ x, y, z ≤ w (x and y at ±g·w with
g = Rules.guard_band; a guard band g > 1 lets triangles slightly off screen through
unclipped, docs/conformance.md R2). The lesson:

    1. a triangle with one corner between the eye and the near plane: the signed distance of
       each corner to every plane, the t of each created vertex (P = P_out + t·(P_in − P_out),
       t = d_out / (d_out − d_in)), the new vertices and the fan of pieces;
    2. clipped pieces interpolate exactly like the whole triangle: the same wide triangle
       rendered with a guard band of 2 (not clipped) and of 1 (clipped at x = ±w);
    3. why clip before the divide: a vertex behind the camera (w < 0) divided naively lands
       on the wrong side of the screen;
    4. back-face culling in window space (signed area) and in eye space (normal · vector to
       the eye) agree on a closed mesh in perspective; normal · z alone does not;
    5. view-frustum culling of whole objects before the vertex stage (pipeline/cull.py): a
       12x12 field of boxes, each box's world AABB against the six planes one by one
       (flat) or down a BVH whose nodes pass on only the planes they straddle
       (hierarchical, plane masking): the same boxes culled, the same image, fewer tests;
    6. occlusion culling: a wall across the same field; a depth prepass of the
       nearest-looking draws, its hierarchical depth buffer (each level the max of 2x2), and
       every box whose nearest depth is behind the HZB's farthest over its screen rectangle
       is not submitted: the same image again;
    7. portal culling (pipeline/portals.py) on the built-in ``rooms``: the rooms are cells,
       the doors portals; from the eye's room the screen rectangle narrows at every door
       (R(next) = R(room) ∩ rect(door)), the rooms never reached are not drawn, nor the
       draws of reached rooms outside their room's rectangle: fewer triangles than the
       frustum alone submits, the same image.

Run: ``python lessons/06_clipping.py [--out DIR | --no-figures]`` (default folder
``./out/lesson_06``).
"""

from __future__ import annotations

import pathlib

import numpy as np

import rtgp_lab
from rtgp_lab.geometry.camera import FRUSTUM_PLANE_NAMES, frustum_corners
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.assemble import PLANES
from rtgp_lab.pipeline.cull import cull_objects
from rtgp_lab.scene.meshes import icosphere

WIDTH, HEIGHT = 160, 120
#: x/y planes are at ±G·w (Rules.guard_band), near/far exact.
G = rtgp_lab.GL.guard_band
DISTANCE_FORMULAS = {"left": "x+g·w", "right": "g·w-x", "bottom": "y+g·w", "top": "g·w-y",
                     "near": "z+w", "far": "w-z"}  # fmt: skip
#: Camera at the origin looking down −z: view space = world space, easy to read.
CAMERA = {
    "view": np.eye(4).tolist(),
    "fovy": 60.0,
    "aspect": WIDTH / HEIGHT,
    "near": 0.5,
    "far": 10.0,
}
CORNER_NAMES = ("A", "B", "C")

#: Corner C is in front of the eye (z < 0) but nearer than the near plane (|z| < 0.5).
NEAR_TRIANGLE = [[1.2, -0.5, -3.0], [-1.0, -0.6, -2.2], [0.05, -0.1, -0.25]]
#: Wider than the screen (|x| up to 1.6·w) but inside the guard band: only side planes.
WIDE_TRIANGLE = [[-2.5, -0.6, -2.0], [4.0, -0.6, -3.5], [0.3, 0.9, -5.0]]
#: A floor triangle whose corner C is BEHIND the camera (z > 0, so w = −z < 0).
BEHIND_TRIANGLE = [[1.0, -0.5, -3.0], [-1.0, -0.5, -3.0], [-0.8, -0.5, 1.5]]
RGB = [[1.0, 0.2, 0.2, 1.0], [0.2, 0.3, 1.0, 1.0], [0.2, 1.0, 0.3, 1.0]]


def triangle_scene(positions: list[list[float]], camera: dict | None = None) -> dict:
    """One unlit vertex-coloured triangle."""
    return {
        "name": "lesson06",
        "camera": camera or CAMERA,
        "mesh": [
            {"name": "tri", "positions": positions, "colors": RGB, "material": {"shading": "unlit"}}
        ],
        "state": {"clear_color": [0.12, 0.12, 0.15, 1.0]},
    }


SPHERE_EYE = np.array([0.0, 0.0, 3.0])
SPHERE_CENTRE = np.array([1.4, 0.0, 0.0])
SPHERE_RADIUS = 0.5


def sphere_faces() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-space faces (F, 3, 3) of an off-centre icosphere, and two tests per face.

    Returns the faces, ``front`` (n · (eye − p0) > 0: the true facing in perspective) and
    ``naive_front`` (n · z > 0: the view direction instead of the vector to the eye).
    """
    positions, indices, *_ = icosphere(subdivisions=2, radius=SPHERE_RADIUS)
    tri = positions[indices] + SPHERE_CENTRE
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    front = np.einsum("ij,ij->i", n, SPHERE_EYE - tri[:, 0]) > 0
    return tri, front, n[:, 2] > 0


def sphere_scene(naive: bool = False) -> dict:
    """A closed icosphere right of the view axis, seen from close by, back faces culled.

    Every face has its own three vertices so that it can have its own colour: orange for
    front faces that the naive test would drop, red for back faces it would keep, blue for
    the rest. ``naive`` draws only the faces the naive test keeps (no other culling).
    """
    tri, front, naive_front = sphere_faces()
    colors = np.tile([0.25, 0.5, 0.95, 1.0], (len(tri), 1))
    colors[front & ~naive_front] = [1.0, 0.6, 0.1, 1.0]
    colors[~front & naive_front] = [0.9, 0.15, 0.15, 1.0]
    keep = naive_front if naive else np.ones(len(tri), dtype=bool)
    return {
        "name": "sphere",
        "camera": {
            "eye": SPHERE_EYE.tolist(),
            "target": [0.0, 0.0, 0.0],
            "fovy": 60.0,
            "aspect": WIDTH / HEIGHT,
            "near": 0.5,
            "far": 10.0,
        },
        "mesh": [
            {
                "name": "sphere",
                "positions": tri[keep].reshape(-1, 3).tolist(),
                "colors": np.repeat(colors[keep], 3, axis=0).tolist(),
                "material": {"shading": "unlit"},
            }
        ],
        "state": {"cull": "none" if naive else "back", "clear_color": [0.12, 0.12, 0.15, 1.0]},
    }


def plane_distances(clip: np.ndarray, g: float = G) -> np.ndarray:
    """(n, 4) clip positions -> (n, 6) signed distances, >= 0 inside, in PLANES order."""
    x, y, z, w = clip.T.astype(np.float64)
    by_name = {"left": x + g * w, "right": g * w - x, "bottom": y + g * w, "top": g * w - y,
               "near": z + w, "far": w - z}  # fmt: skip
    return np.stack([by_name[name] for name in PLANES], axis=1)


def _fmt(v, digits: int = 4) -> str:
    return "(" + ", ".join(f"{x: .{digits}f}" for x in v) + ")"


def near_plane() -> tuple[dict[str, float], rtgp_lab.Frame]:
    """Part 1: distances, t, new vertices and fan pieces of the near-crossing triangle."""
    scene = rtgp_lab.load_scene(triangle_scene(NEAR_TRIANGLE))
    frame = rtgp_lab.render(scene, WIDTH, HEIGHT, trace="fragments")
    cv = frame.trace.table("clip_vertices")
    clip = np.stack([cv[f"clip_{c}"] for c in "xyzw"], axis=1).astype(np.float64)
    created = np.flatnonzero(cv["vertex_id"] < 0)
    names = {int(cv["cv_id"][i]): CORNER_NAMES[int(cv["vertex_id"][i])] for i in range(3)}
    names |= {int(cv["cv_id"][i]): f"P{k + 1}" for k, i in enumerate(created)}
    d = plane_distances(clip[:3])
    print("1. A triangle crossing the near plane (C is at z = -0.25, nearer than near = 0.5)")
    print(f"   signed distance to each plane (>= 0 inside; x, y planes at ±g·w, g = {G:g}):")
    print("        " + "".join(f"{n:>9}" for n in PLANES))
    print("        " + "".join(f"{DISTANCE_FORMULAS[n]:>9}" for n in PLANES))
    for k in range(3):
        print(f"   {CORNER_NAMES[k]}    " + "".join(f"{v:9.4f}" for v in d[k]))
    for k in range(3):
        print(f"   clip {CORNER_NAMES[k]} = {_fmt(clip[k])}")
    out_planes = [PLANES[j] for j in range(6) if (d[:, j] < 0).any()]
    print(f"   planes some corner is outside of: {', '.join(out_planes)}; only those are clipped")
    print("   an edge crossing a plane gets the vertex (notes)")
    print("      P = P_out + t·(P_in − P_out),  t = d_out / (d_out − d_in);")
    print("   the clipper (like Mesa's) starts from the endpoint N nearer the plane, F the other:")
    print("      P = N + t·(F − N),  t = d_N / (d_N − d_F)   (the same point)")
    out: dict[str, float] = {"near_corner_distance_C": float(d[2, PLANES.index("near")])}
    for k, i in enumerate(created):
        plane = PLANES[int(cv["plane"][i])]
        j = PLANES.index(plane)
        # The new vertex lies on the original edge whose endpoints carry its barycentrics.
        b = np.array([cv[f"b{m}"][i] for m in range(3)])
        ends = [m for m in range(3) if b[m] > 0]
        e_out, e_in = sorted(ends, key=lambda m: d[m, j])
        d_out, d_in = d[e_out, j], d[e_in, j]
        t_out = d_out / (d_out - d_in)
        p_out = clip[e_out] + t_out * (clip[e_in] - clip[e_out])
        n_end = e_out if abs(d_out) <= abs(d_in) else e_in
        f_end = e_in if n_end == e_out else e_out
        t_n = d[n_end, j] / (d[n_end, j] - d[f_end, j])
        dist = plane_distances(clip[i : i + 1])[0, j]
        name_out, name_in = CORNER_NAMES[e_out], CORNER_NAMES[e_in]
        print(f"   P{k + 1}, {plane} plane, edge {name_out} (out) - {name_in} (in):")
        print(f"      t_out = {d_out:.4f} / ({d_out:.4f} - {d_in:.4f}) = {t_out:.6f};  N = "
              f"{CORNER_NAMES[n_end]}: t = {t_n:.6f};  trace t = {cv['t'][i]:.6f}")  # fmt: skip
        print(f"      P = {_fmt(p_out)}, trace {_fmt(clip[i])}")
        print(f"      {DISTANCE_FORMULAS[plane]} at P = {dist:.1e};  barycentrics vs A, B, C "
              f"(same t) = {_fmt(b, 3)}")  # fmt: skip
        out[f"t{k + 1}"] = float(cv["t"][i])
        out[f"t{k + 1}_out"] = float(t_out)
        out[f"P{k + 1}_distance"] = float(dist)
        out[f"P{k + 1}_error"] = float(np.abs(p_out - clip[i]).max())
    s = frame.trace.table("setup")
    polygon = [names[int(i)] for i in cv["cv_id"]]
    print(f"   clip-table vertices {', '.join(polygon)}; the convex polygon is cut into a fan:")
    for p in range(len(s["piece_id"])):
        corners = [names[int(s[f"cv{k}"][p])] for k in range(3)]
        print(f"      piece {p}: {' '.join(corners)}  (setup order: counter-clockwise on screen)")
    c = frame.counters
    out.update(
        created_vertices=float(c["clip_vertices_created"]),
        pieces=float(c["pieces"]),
        near_fragments=float(c["fragments"]),
    )
    return out, frame


def _fragment_map(frame: rtgp_lab.Frame) -> dict[tuple[int, int], np.ndarray]:
    f = frame.trace.table("fragments")
    p = np.stack([f["p0"], f["p1"], f["p2"]], axis=1)
    return {(int(x), int(y)): p[k] for k, (x, y) in enumerate(zip(f["x"], f["y"], strict=True))}


def guard_band() -> tuple[dict[str, float], np.ndarray]:
    """Part 2: the same triangle whole (guard band 2) and clipped at x = ±w (guard band 1)."""
    scene = rtgp_lab.load_scene(triangle_scene(WIDE_TRIANGLE))
    whole = rtgp_lab.render(
        scene, WIDTH, HEIGHT, trace="fragments", rules=rtgp_lab.Rules(guard_band=2.0)
    )
    cut = rtgp_lab.render(
        scene, WIDTH, HEIGHT, trace="fragments", rules=rtgp_lab.Rules(guard_band=1.0)
    )
    a, b = _fragment_map(whole), _fragment_map(cut)
    common = sorted(set(a) & set(b))
    diff = np.array([np.abs(a[k] - b[k]).max() for k in common])
    worst = float(diff.max()) if len(diff) else 0.0
    image = np.full((HEIGHT, WIDTH), np.nan)
    for k, v in zip(common, diff, strict=True):
        image[HEIGHT - 1 - k[1], k[0]] = v
    cw, cc = whole.counters, cut.counters
    print("\n2. Clipped pieces interpolate like the whole triangle (docs/conformance.md R3)")
    print(
        f"   guard band 2: x, y planes at ±2w, clipped = {cw['triangles_clipped']}, pieces = "
        f"{cw['pieces']}, fragments = {cw['fragments']}"
    )
    print(
        f"   guard band 1: x, y planes at ±w,  clipped = {cc['triangles_clipped']}, pieces = "
        f"{cc['pieces']}, fragments = {cc['fragments']}\n"
        f"   ({cc['clip_vertices_created']} vertices created at x = ±w)"
    )
    print(
        f"   pixels in both = {len(common)}, only whole = {len(set(a) - set(b))}, only clipped"
        f" = {len(set(b) - set(a))}"
    )
    print(
        f"   max |p_whole - p_clipped| over the perspective-correct barycentrics = {worst:.2e}"
        f"  (tolerance 5e-5)"
    )
    return {
        "guard_pieces_whole": float(cw["pieces"]),
        "guard_pieces_clipped": float(cc["pieces"]),
        "guard_common_pixels": float(len(common)),
        "guard_only_whole": float(len(set(a) - set(b))),
        "guard_only_clipped": float(len(set(b) - set(a))),
        "guard_max_bary_diff": worst,
    }, image


def divide_first() -> tuple[dict[str, float], np.ndarray, np.ndarray]:
    """Part 3: what a naive divide does to a vertex behind the camera."""
    scene = rtgp_lab.load_scene(triangle_scene(BEHIND_TRIANGLE))
    right = rtgp_lab.render(scene, WIDTH, HEIGHT, trace="primitives")
    v = right.trace.table("vertices")
    clip = np.stack([v[f"clip_{c}"] for c in "xyzw"], axis=1).astype(np.float64)
    ndc = clip[:, :3] / clip[:, 3:]
    c = 2
    print("\n3. Clip before the divide: corner C = (-0.8, -0.5, 1.5) is BEHIND the camera")
    print(f"   clip C = {_fmt(clip[c])}: w = -z_view = {clip[c, 3]:.4f} < 0")
    print(
        f"   naive NDC = clip.xyz / w = {_fmt(ndc[c])}\n"
        f"   C is left of and below the eye, but NDC x, y > 0 puts it upper RIGHT"
    )
    # The naive pipeline: divide every corner by its own w, then draw the 2D triangle.
    naive_clip = np.column_stack([ndc[:, :2], np.zeros(3), np.ones(3)])
    naive_scene = {
        "name": "naive",
        "mesh": [
            {
                "name": "naive",
                "positions": naive_clip.tolist(),
                "colors": RGB,
                "material": {"shading": "unlit"},
            }
        ],
        "state": {"clear_color": [0.12, 0.12, 0.15, 1.0]},
    }
    wrong = rtgp_lab.render(rtgp_lab.load_scene(naive_scene), WIDTH, HEIGHT)
    covered_right = right.overdraw > 0
    covered_wrong = wrong.overdraw > 0
    differ = int((covered_right != covered_wrong).sum())
    cr = right.counters
    print(
        f"   clipped correctly: status clipped = {cr['triangles_clipped']}, created vertices = "
        f"{cr['clip_vertices_created']}, pixels = {int(covered_right.sum())}"
    )
    print(
        f"   divided naively : pixels = {int(covered_wrong.sum())}; pixels whose coverage "
        f"differs = {differ}"
    )
    return (
        {
            "naive_ndc_x": float(ndc[c, 0]),
            "naive_ndc_y": float(ndc[c, 1]),
            "behind_w": float(clip[c, 3]),
            "behind_view_x": BEHIND_TRIANGLE[c][0],
            "behind_view_y": BEHIND_TRIANGLE[c][1],
            "behind_pixels_clipped": float(covered_right.sum()),
            "behind_pixels_naive": float(covered_wrong.sum()),
            "behind_pixels_differ": float(differ),
        },
        right.color,
        wrong.color,
    )


def culling() -> tuple[dict[str, float], rtgp_lab.Frame, rtgp_lab.Frame]:
    """Part 4: window-space vs eye-space back-face culling on a closed icosphere."""
    scene = rtgp_lab.load_scene(sphere_scene())
    frames = {
        test: rtgp_lab.render(scene, WIDTH, HEIGHT, rules=rtgp_lab.Rules(cull_test=test))
        for test in ("window", "eye")
    }
    naive = rtgp_lab.render(rtgp_lab.load_scene(sphere_scene(naive=True)), WIDTH, HEIGHT)
    _, front, naive_front = sphere_faces()
    dropped = int((front & ~naive_front).sum())
    kept = int((~front & naive_front).sum())
    cw, ce = frames["window"].counters, frames["eye"].counters
    print(
        f"\n4. Back-face culling on a closed icosphere ({cw['triangles']} triangles) right of "
        f"the view axis"
    )
    print(
        f"   window space (sign of the snapped area, after the divide)       : culled = "
        f"{cw['triangles_culled']}"
    )
    print(
        f"   eye space    ((p1 - p0) x (p2 - p0) · (eye - p0) <= 0, before) : culled = "
        f"{ce['triangles_culled']}"
    )
    print(f"   fragments: window {cw['fragments']}, eye {ce['fragments']}")
    print(
        f"   the naive eye-space test n · z <= 0 (view direction, not the vector to the eye) "
        f"culls {int((~naive_front).sum())}:"
    )
    print(
        f"      front faces it drops (holes, orange) = {dropped}, back faces it keeps (wasted, "
        f"red) = {kept}\n      pixels covered {naive.counters['pixels_covered']} instead of "
        f"{cw['pixels_covered']}"
    )
    return (
        {
            "cull_window": float(cw["triangles_culled"]),
            "cull_eye": float(ce["triangles_culled"]),
            "cull_triangles": float(cw["triangles"]),
            "cull_fragments_window": float(cw["fragments"]),
            "cull_fragments_eye": float(ce["fragments"]),
            "cull_naive": float((~naive_front).sum()),
            "cull_naive_dropped_front": float(dropped),
            "cull_naive_kept_back": float(kept),
        },
        frames["window"],
        naive,
    )


FIELD = 12  # boxes per side of the frustum-culling field


def box_field() -> rtgp_lab.Scene:
    """Part 5's scene: FIELD x FIELD unit boxes 3 apart on the ground, the camera at one
    edge looking across them with a 50° field of view, far plane at 25."""
    cubes = []
    for i in range(FIELD):
        for j in range(FIELD):
            at = [3.0 * i - 1.5 * (FIELD - 1), 0.5, -3.0 * j]
            colour = [0.3 + 0.05 * (i % 8), 0.5, 0.8, 1.0]
            cubes.append({"name": f"box_{i}_{j}", "primitive": "cube", "translate": at,
                          "material": {"color": colour}})  # fmt: skip
    return rtgp_lab.load_scene({
        "name": "box field",
        "camera": {"eye": [-4.0, 2.0, 4.0], "target": [2.0, 0.0, -12.0], "fovy": 50.0,
                   "aspect": WIDTH / HEIGHT, "near": 0.5, "far": 25.0},
        "mesh": cubes,
        "light": [{"kind": "directional", "direction": [-0.3, -1.0, -0.5]}],
    })  # fmt: skip


def frustum_culling() -> tuple[dict[str, float], rtgp_lab.Scene, np.ndarray]:
    """Part 5: flat and hierarchical view-frustum culling of a field of boxes."""
    scene = box_field()
    plain = rtgp_lab.render(scene, WIDTH, HEIGHT)
    frames = {m: rtgp_lab.render(scene, WIDTH, HEIGHT, cull=m) for m in ("flat", "hierarchical")}
    records = {m: cull_objects(scene, m) for m in frames}
    flat, tree = records["flat"], records["hierarchical"]
    n = len(scene.meshes)
    print(f"\n5. View-frustum culling of {n} boxes (12 triangles each) before the vertex stage")
    by_plane = {name: int(np.sum(flat.plane == k)) for k, name in enumerate(FRUSTUM_PLANE_NAMES)}
    print("   culled by plane (flat, the first plane a box is outside): "
          + ", ".join(f"{k} {v}" for k, v in by_plane.items() if v))  # fmt: skip
    print(f"   drawn: {int(np.sum(flat.outcome == 2))} inside, "
          f"{int(np.sum(flat.outcome == 1))} intersecting a plane")  # fmt: skip
    for name, frame in frames.items():
        c = frame.counters
        print(f"   {name:<12}: {c['objects_culled']:.0f} culled, "
              f"{c['triangles_not_submitted']:.0f} triangles not submitted, "
              f"{c['cull_plane_tests']:.0f} box/plane tests, {c['cull_nodes_visited']:.0f} "
              "BVH nodes")  # fmt: skip
    same = all(np.array_equal(f.color, plain.color) for f in frames.values())
    print(f"   the same boxes culled: {bool(np.array_equal(flat.culled, tree.culled))}; "
          f"the same image as without culling: {same}")  # fmt: skip
    return (
        {
            "frustum_objects": float(n),
            "frustum_culled_flat": float(flat.culled.sum()),
            "frustum_culled_hierarchical": float(tree.culled.sum()),
            "frustum_same_culls": float(np.array_equal(flat.culled, tree.culled)),
            "frustum_same_image": float(same),
            "frustum_tests_flat": float(frames["flat"].counters["cull_plane_tests"]),
            "frustum_tests_hierarchical": float(
                frames["hierarchical"].counters["cull_plane_tests"]
            ),
            "frustum_triangles_saved": float(frames["flat"].counters["triangles_not_submitted"]),
        },
        scene,
        flat.outcome,
    )


def occlusion_culling() -> dict[str, float]:
    """Part 6: the box field behind a wall, occlusion-culled."""
    from dataclasses import replace

    from rtgp_lab.pipeline.occlusion import hzb_levels

    field = box_field()
    block = {
        "name": "wall",
        "primitive": "cube",
        "translate": [0.0, 1.0, -9.0],
        "scale": [30.0, 2.0, 0.5],
        "material": {"color": [0.6, 0.6, 0.6, 1.0]},
    }
    camera = {"eye": [0, 0, 1], "target": [0, 0, 0]}
    wall = rtgp_lab.load_scene({"camera": camera, "mesh": [block]}).meshes[0]
    scene = replace(field, meshes=(wall, *field.meshes))
    plain = rtgp_lab.render(scene, WIDTH, HEIGHT)
    hier = rtgp_lab.render(scene, WIDTH, HEIGHT, cull="hierarchical").counters
    occ = rtgp_lab.render(scene, WIDTH, HEIGHT, cull="occlusion")
    c = occ.counters
    same = bool(np.array_equal(occ.color, plain.color))
    levels = hzb_levels(plain.depth)
    print(f"\n6. Occlusion culling: the field behind a wall ({len(scene.meshes)} draws)")
    print(f"   frustum (hierarchical) keeps {c['objects'] - hier['objects_culled']:.0f}; "
          f"the prepass draws {c['occluders']:.0f} occluders "
          f"({c['occlusion_prepass_triangles']:.0f} triangles)")  # fmt: skip
    print(f"   HZB of {WIDTH}x{HEIGHT}: {len(levels)} levels, "
          f"{' '.join(f'{x.shape[1]}x{x.shape[0]}' for x in levels)}")  # fmt: skip
    print(f"   occluded: {c['objects_occluded']:.0f}; submitted in all "
          f"{c['objects'] - c['objects_culled']:.0f}; the same image: {same}")  # fmt: skip
    return {
        "occlusion_frustum_kept": float(c["objects"] - hier["objects_culled"]),
        "occlusion_occluders": float(c["occluders"]),
        "occlusion_occluded": float(c["objects_occluded"]),
        "occlusion_same_image": float(same),
        "occlusion_hzb_levels": float(len(levels)),
    }


def portal_culling() -> dict[str, float]:
    """Part 7: the rooms' cells and portals, the walk's narrowing rectangles, the rooms
    drawn and the triangles saved."""
    from rtgp_lab.scene.builtin import rooms_scene

    scene = rooms_scene()
    plain = rtgp_lab.render(scene, WIDTH, HEIGHT)
    frames = {m: rtgp_lab.render(scene, WIDTH, HEIGHT, cull=m, trace="counters")
              for m in ("hierarchical", "portals")}  # fmt: skip
    record = cull_objects(scene, "portals")
    walk = record.portal_rows
    assert walk is not None and record.portal_culled is not None and record.cell is not None
    names = [c.name for c in scene.cells]
    eye = names[int(walk["cell"][0])]
    print(f"\n7. Portal culling: {len(scene.cells)} rooms (cells), {len(scene.portals)} doors "
          f"(portals), {len(scene.meshes)} draws; the eye in {eye}")  # fmt: skip
    print("   the walk: cell <- from (door), doors crossed, NDC rectangle x0..x1, y0..y1, "
          "its share of the screen")  # fmt: skip
    for k in range(len(walk["cell"])):
        came = "the eye" if walk["from_cell"][k] < 0 else (
            f"{names[walk['from_cell'][k]]} (door {walk['portal'][k]})")  # fmt: skip
        x0, x1, y0, y1 = (float(walk[c][k]) for c in ("x0", "x1", "y0", "y1"))
        print(f"   {names[walk['cell'][k]]:<9} <- {came:<20} {walk['depth'][k]}  "
              f"{x0:+.3f}..{x1:+.3f}, {y0:+.3f}..{y1:+.3f}  "
              f"{(x1 - x0) * (y1 - y0) / 4:.1%}")  # fmt: skip
    reached = sorted({int(c) for c in walk["cell"]})
    # A room is drawn when a draw it holds is submitted (the cell that admitted it).
    submitted = ~record.culled
    drawn = sorted({int(c) for c in record.cell[submitted] if c >= 0})
    print(f"   rooms reached: {', '.join(names[c] for c in reached)}; "
          f"never reached: {len(scene.cells) - len(reached)}")  # fmt: skip
    print(f"   rooms drawn: {', '.join(names[c] for c in drawn)}")
    hier, portals = frames["hierarchical"].counters, frames["portals"].counters
    saved = hier["triangles"] - portals["triangles"]
    same = bool(np.array_equal(frames["portals"].color, plain.color))
    print(f"   submitted: the frustum alone {hier['objects'] - hier['objects_culled']:.0f} "
          f"draws ({hier['triangles']:.0f} triangles), with the portals "
          f"{portals['objects'] - portals['objects_culled']:.0f} "
          f"({portals['triangles']:.0f}): {saved:.0f} triangles saved; the same image as "
          f"without culling: {same}")  # fmt: skip
    return {
        "portal_cells": float(len(scene.cells)),
        "portal_portals": float(len(scene.portals)),
        "portal_eye_cell": float(walk["cell"][0]),
        "portal_cells_reached": float(len(reached)),
        "portal_rooms_drawn": float(len(drawn)),
        "portal_frustum_kept": float(hier["objects"] - hier["objects_culled"]),
        "portal_kept": float(portals["objects"] - portals["objects_culled"]),
        "portal_culled": float(record.portal_culled.sum()),
        "portal_triangles_saved": float(saved),
        "portal_same_image": float(same),
    }


def write_culling_figure(out: pathlib.Path, scene: rtgp_lab.Scene, outcome: np.ndarray) -> None:
    """Top view (x right, −z up) of the field: boxes by outcome, the frustum's footprint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(6, 5.5))
    colours = {0: "0.75", 1: "tab:orange", 2: "tab:green"}
    for mesh, o in zip(scene.meshes, outcome, strict=True):
        x, z = mesh.world_from_model[0, 3], mesh.world_from_model[2, 3]
        ax.add_patch(Rectangle((x - 0.5, -z - 0.5), 1, 1, color=colours[int(o)]))
    corners = frustum_corners(scene.camera.clip_from_view @ scene.camera.view_from_world)
    near, far = corners[:4], corners[4:]
    for k in range(4):  # the four side edges and the far face, seen from above
        ax.plot([near[k, 0], far[k, 0]], [-near[k, 2], -far[k, 2]], "k-", lw=0.8)
    ax.plot(far[[0, 1, 2, 3, 0], 0], -far[[0, 1, 2, 3, 0], 2], "k-", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlim(-22, 22)
    ax.set_ylim(-6, 40)
    ax.set_xlabel("x")
    ax.set_ylabel("−z")
    ax.set_title("top view: grey culled, orange straddling, green inside")
    fig.tight_layout()
    fig.savefig(out / "frustum_culling.png", dpi=90)
    plt.close(fig)


def write_figures(
    out: pathlib.Path,
    near: rtgp_lab.Frame,
    bary_diff: np.ndarray,
    right: np.ndarray,
    wrong: np.ndarray,
    sphere: rtgp_lab.Frame,
    naive: rtgp_lab.Frame,
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    # The fan pieces of the near-clipped triangle, with the polygon's vertices.
    f = near.trace.table("fragments")
    pieces = np.full((HEIGHT, WIDTH), np.nan)
    pieces[f["row"], f["x"]] = f["piece_id"]
    s = near.trace.table("setup")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    axes[0].imshow(near.color)
    axes[0].set_title("near-clipped triangle (colours: perspective-correct)")
    axes[1].imshow(pieces, cmap="Set2", vmin=0, vmax=7)
    for p in range(len(s["piece_id"])):
        xs = [s[f"wx{k}"][p] for k in (0, 1, 2, 0)]
        ys = [HEIGHT - s[f"wy{k}"][p] for k in (0, 1, 2, 0)]
        axes[1].plot(np.array(xs) - 0.5, np.array(ys) - 0.5, "k-", lw=1)
    axes[1].set_title("fan pieces after clipping")
    fig.tight_layout()
    fig.savefig(out / "near_clip.png", dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    im = ax.imshow(bary_diff, cmap="viridis")
    ax.set_title("|p_whole - p_clipped| per pixel")
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(out / "guard_band_bary_diff.png", dpi=90)
    plt.close(fig)

    for name, left, right_, titles in (
        (
            "clip_vs_naive_divide.png",
            right,
            wrong,
            ("clipped in clip space, then divided", "divided naively (C behind the camera)"),
        ),
        (
            "culling.png",
            sphere.color,
            naive.color,
            (
                "culled by the signed area (= eye-space test)",
                "culled by n · z <= 0 (orange lost, red kept)",
            ),
        ),
    ):
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        for ax, img, title in zip(axes, (left, right_), titles, strict=True):
            ax.imshow(img)
            ax.set_title(title)
        fig.tight_layout()
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
    print(f"\nfigures written to {out}")


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the lesson, print its figures, write the PNGs to ``out`` (None: no files)."""
    figures, near = near_plane()
    guard, bary_diff = guard_band()
    figures.update(guard)
    divide, right, wrong = divide_first()
    figures.update(divide)
    cull, sphere, naive = culling()
    figures.update(cull)
    frustum, field, outcome = frustum_culling()
    figures.update(frustum)
    figures.update(occlusion_culling())
    figures.update(portal_culling())
    if out is not None:
        write_figures(out, near, bary_diff, right, wrong, sphere, naive)
        write_culling_figure(out, field, outcome)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("06", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
