"""Lesson 14: shadows and global illumination (notes: "Shadow map", "Percentage Closer
Filtering", and the chapter around them).

Shadow maps (rtgp_lab/pipeline/shadow.py), four experiments, each printing its numbers
with the formula behind them:

1. Two passes: the ``shadow_floor`` frame draws the scene from the light first (a
   depth-only pass into a 512² map, the light's orthographic box fitted to the scene),
   then from the camera; the trace holds both, one section per pass.
2. One fragment's lookup, from the trace's shadow table: its light-space position, the
   texel, the stored and the compared depth, and the verdict d ≤ D redone by hand.
3. Acne and its cures, against ray-traced truth (the spatial module's BVH): the sloped
   receiver of ``shadow_acne`` with no bias, with glPolygonOffset's slope-scaled bias and
   with a normal offset; too much bias detaches the shadow (peter-panning).
4. Filters: nearest, the hardware's 2×2 bilinear comparisons (GL_LINEAR), 3×3 PCF and an
   8-tap Poisson disc: the width of the penumbra each draws, and the hardware's weights
   redone by hand.

Stencil shadows (rtgp_lab/geometry/planar_shadow.py, shadow_volume.py), four more:

5. The planar shadow matrix S = (P·L) I − L Pᵀ: a box corner flattened onto the floor, and
   the pixels a blended shadow darkens twice without the stencil (none with it).
6. A shadow volume built: the box's light-facing triangles, its silhouette edges and the
   volume's caps and sides, every corner at infinity (w = 0).
7. Two pixels (truly lit, truly shadowed) counted by z-pass and by z-fail, with the eye
   inside the volume: the volume's fragments at each pixel in merge order, their facing,
   depth verdict and the stencil before and after (two-sided stencil).
8. Both counts against ray-traced truth over the whole floor, eye outside and inside.

Environment maps and ambient occlusion (rtgp_lab/gi/), five more:

9. A cube-map lookup by hand: the major axis, sc, tc, ma of GL's Table 8.19 and (s, t);
   then the same lookup beside an edge with and without seamless filtering.
10. Reflection and refraction vectors (GLSL reflect / refract, Snell's law, total internal
    reflection) and the sphere map's texgen.
11. Diffuse image-based lighting with nine spherical-harmonic coefficients against Monte
    Carlo: exact for a constant sky, within 1 % for a soft one, failing as the sun
    sharpens; and the hemisphere light, exact for a sky-and-ground environment.
12. Ambient occlusion: ray-cast AO against its closed forms, then SSAO on a rendered frame's
    depth and normals against ray-cast AO, with a halo pixel's sample counts.
13. A light map: direct light with its shadow and ambient occlusion baked into the floor's
    texels.

Ray tracing as the hybrid pipeline has it (rtgp_lab/gi/raytrace.py), one more:

14. Ray generation, closest-hit, any-hit (shadow rays) and miss over a BLAS per mesh and a
    TLAS over the instances: the ray's triangle against the rasterizer's primitive, the
    nodes each level visits, and one pixel's rays.

Passes a scene declares (rtgp_lab/pipeline/passes.py), one more:

15. ``render_to_texture``: a colour pass from a second camera, its attachments the
    textures of a monitor (minified through the mip chain built from it) and a depth
    screen, then a fog post pass; the trace's section per pass, and one pixel's fog redone
    by hand from its window depth (and how little of [0, 1] the far distances get).
    Then ``spheres`` with a gbuffer pass from its own camera (a deferred frame of its own:
    the BRDF evaluations it takes against forward's) and an ssao post pass reading that
    G-buffer's depth and normals (how dark its contacts get).

Run: ``python lessons/14_shadows_gi.py [--out DIR | --no-figures]``; images go to ``DIR``
(default folder ``./out/lesson_14``).
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import replace

import numpy as np

import rtgp_lab
from rtgp_lab.geometry.planar_shadow import plane_from_point_normal, shadow_matrix
from rtgp_lab.geometry.shadow_volume import homogeneous_light
from rtgp_lab.gi import raytrace
from rtgp_lab.gi.ao import SsaoSettings, raycast_ao, ssao
from rtgp_lab.gi.cubemap import FACE_NAMES, CubeMap, face_coords_one, sample_cube, st_one
from rtgp_lab.gi.envmap import reflect, refract, sphere_map_st, sphere_map_texgen
from rtgp_lab.gi.lightmap import Chart, bake_lightmap
from rtgp_lab.gi.sh import irradiance_mc, irradiance_sh, project_cube
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.frame import render
from rtgp_lab.pipeline.shadow import MRD_D24, light_camera
from rtgp_lab.png import encode_png, write_png
from rtgp_lab.scene import load_scene, shadows
from rtgp_lab.scene.model import Light, RenderPass
from rtgp_lab.shading.lights import hemisphere_weight
from rtgp_lab.spatial.bvh import BVH
from rtgp_lab.study.ao import ao_buffers, ao_scene, halo_band
from rtgp_lab.study.shadow_bias import classify, with_shadow
from rtgp_lab.texture import Sampler, Texture, write_image

SIZE = (320, 240)

# ---------------------------------------------------------------------------------------
# Shadow maps


def two_passes(out: pathlib.Path | None) -> dict[str, float]:
    print("1. Two passes: the depth from the light, then the frame from the camera")
    scene = load_scene("shadow_floor")
    frame = rtgp_lab.render(scene, *SIZE, trace="fragments")
    depth_pass = frame.trace.passes[0]
    cam = light_camera(scene, scene.lights[0])
    width = 2.0 / cam.clip_from_view[0, 0]
    texel = width / depth_pass.width
    shadow = scene.lights[0].shadow
    assert shadow is not None
    factor, units = shadow.slope_bias
    print(f"   pass 0: {depth_pass.width}x{depth_pass.height} depth only, "
          f"{depth_pass.counters['fragments']} fragments, polygon offset factor {factor:g}, "
          f"units {units:g} (r = 1/(2^24 − 1) = {MRD_D24:.3g})")  # fmt: skip
    print(f"   the light's box: {width:.3f} world units wide, one texel = {texel:.4f} units")
    print(f"   pass 1: {frame.width}x{frame.height} from the camera, "
          f"{frame.counters['shadow_lookups']} shadow lookups (one per lit fragment)")  # fmt: skip
    shadowed = float(np.mean(frame.trace.table("shadow")["visibility"] == 0))
    print(f"   {100 * shadowed:.1f} % of the looked-up fragments are in shadow\n")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        encode_png(frame.color, out / "shadow_floor.png")
        depth = np.asarray(depth_pass.table("merge")["depth"], np.float64) * MRD_D24
        image = np.ones((depth_pass.height, depth_pass.width))
        m = depth_pass.table("merge")
        image[depth_pass.height - 1 - m["y"], m["x"]] = depth
        grey = (255 * (1 - image)).astype(np.uint8)
        encode_png(np.dstack([grey, grey, grey, np.full_like(grey, 255)]), out / "shadow_map.png")
    return {"pass_width": float(depth_pass.width), "texel": texel,
            "lookups": float(frame.counters["shadow_lookups"]),
            "fragments": float(frame.counters["fragments"]), "shadowed": shadowed}  # fmt: skip


def one_lookup() -> dict[str, float]:
    print("2. One fragment's lookup: (u, v, r) = window(clip_from_world · x) / size, "
          "d = clamp(r − bias, 0, 1), lit = d ≤ D[⌊v·S⌋, ⌊u·S⌋]")  # fmt: skip
    frame = rtgp_lab.render(load_scene("shadow_floor"), *SIZE, trace="fragments")
    t = frame.trace.table("shadow")
    i = int(np.flatnonzero(t["visibility"] == 0)[0])
    row = {k: float(v[i]) for k, v in t.items()}
    size = frame.trace.passes[0].width
    print(f"   fragment {int(row['frag_id'])}: u = {row['u']:.5f}, v = {row['v']:.5f}, "
          f"r = {row['ref']:.7f}")  # fmt: skip
    print(f"   texel (⌊u·S⌋, ⌊v·S⌋) = ({int(row['texel_i'])}, {int(row['texel_j'])}) "
          f"(u·S = {row['u'] * size:.2f}), stored D = {row['stored']:.7f}")  # fmt: skip
    lit = row["compared"] <= row["stored"]
    print(f"   d = {row['compared']:.7f} {'≤' if lit else '>'} D: "
          f"{'lit' if lit else 'in shadow'} (traced visibility {row['visibility']:g}); "
          f"the occluder is {row['compared'] - row['stored']:.4f} nearer the light\n")  # fmt: skip
    return {"lookup_texel_i": row["texel_i"], "lookup_u_texels": row["u"] * size,
            "lookup_lit_by_hand": float(lit), "lookup_visibility": row["visibility"]}  # fmt: skip


def _fractions(scene: rtgp_lab.Scene) -> tuple[float, float]:
    """(acne, peter-panning) over every light-facing pixel (study/shadow_bias.py)."""
    return classify(scene, rtgp_lab.render(scene, *SIZE, trace="fragments")).fractions()


def acne_and_cures(out: pathlib.Path | None) -> dict[str, float]:
    print("3. Acne and its cures on a receiver sloped towards a grazing light "
          "(fractions misclassified against ray-traced truth)")  # fmt: skip
    base = load_scene("shadow_acne")
    cases = {
        "no bias": base,
        "slope bias factor 2, units 2": with_shadow(base, slope_bias=(2.0, 2.0)),
        "normal offset 1 texel": with_shadow(base, normal_offset=1.0),
        "slope bias factor 64, units 64": with_shadow(base, slope_bias=(64.0, 64.0)),
    }
    figures: dict[str, float] = {}
    for k, (name, scene) in enumerate(cases.items()):
        acne, peter = _fractions(scene)
        print(f"   {name:<32} acne {100 * acne:6.2f} %   peter-panning {100 * peter:6.2f} %")
        figures[f"acne_{k}"], figures[f"peter_{k}"] = acne, peter
        if out is not None and k in (0, 3):
            frame = rtgp_lab.render(scene, *SIZE)
            encode_png(frame.color, out / f"shadow_acne_{k}.png")
    print("   A texel's one depth covers a strip of the slope, half of it below the stored "
          "depth:\n   without bias half the receiver shadows itself. The offset "
          "factor·max(|∂z/∂x|, |∂z/∂y|) cures it;\n   far too much pushes the compared "
          "depth past the cube's foot and the shadow leaks light.\n")  # fmt: skip
    return figures


def filters() -> dict[str, float]:
    print("4. Filters: the fraction of looked-up fragments in penumbra (0 < s < 1)")
    base = load_scene("shadow_floor")
    figures: dict[str, float] = {}
    for name, kernel, factor in (("nearest", 1, 2.0), ("hardware", 1, 2.0), ("pcf", 3, 2.0),
                                 ("poisson", 8, 2.0), ("poisson", 8, 5.0)):  # fmt: skip
        scene = with_shadow(base, filter=name, kernel=kernel, slope_bias=(factor, factor))
        t = rtgp_lab.render(scene, *SIZE, trace="fragments").trace.table("shadow")
        soft = float(np.mean((t["visibility"] > 0) & (t["visibility"] < 1)))
        print(f"   {name:<9} {int(t['taps'][0]):2d} taps, slope factor {factor:g}: "
              f"{100 * soft:5.2f} % in penumbra")  # fmt: skip
        figures[f"penumbra_{name}_{factor:g}"] = soft
        if name == "hardware":
            i = int(np.argmax((t["visibility"] > 0.2) & (t["visibility"] < 0.8)))
            a, b = t["u"][i] * 512 - 0.5, t["v"][i] * 512 - 0.5
            alpha, beta = a - math.floor(a), b - math.floor(b)
            print(f"     a penumbra fragment: α = {alpha:.4f}, β = {beta:.4f}, weights "
                  f"(1−α)(1−β) = {(1 - alpha) * (1 - beta):.4f}, α(1−β) = "
                  f"{alpha * (1 - beta):.4f}, (1−α)β = {(1 - alpha) * beta:.4f}, "
                  f"αβ = {alpha * beta:.4f}; s = {t['visibility'][i]:.4f} "
                  f"({int(t['lit_taps'][i])} of 4 taps lit)")  # fmt: skip
            weights = ((1 - alpha) * (1 - beta), alpha * (1 - beta), (1 - alpha) * beta,
                       alpha * beta)  # fmt: skip
            for k, w in enumerate(weights):
                figures[f"hardware_w{k}"] = w
            figures["hardware_s"] = float(t["visibility"][i])
            figures["hardware_lit_taps"] = float(t["lit_taps"][i])
    print("   Nearest is hard and blocky (one texel decides); GL_LINEAR blends the four "
          "verdicts around the point\n   over one texel; a wider kernel widens the "
          "penumbra. A tap k texels away needs about k texels' worth of slope bias:\n   "
          "the Poisson disc's taps 4 texels out shadow the lit floor itself (acne "
          "everywhere) until the factor reaches ~5.\n")  # fmt: skip
    return figures


# ---------------------------------------------------------------------------------------
# Stencil shadows

W, H = 160, 120


def _save(out: pathlib.Path | None, name: str, rgba8: np.ndarray) -> None:
    """Write a frame's colour (row 0 at the top) as ``out/name.png`` unless out is None."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_png(rgba8, out / f"{name}.png")


def planar_shadow(out: pathlib.Path | None) -> dict[str, float]:
    """Part 5: the matrix, one corner, and double blending counted."""
    print("5. Projected planar shadows: S = (P·L) I − L Pᵀ")
    plane = plane_from_point_normal([0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    light = homogeneous_light("point", shadows.LIGHT)
    s = shadow_matrix(plane, light)
    corner = shadows.BOX_FROM_MODEL @ np.array([0.5, 0.5, 0.5, 1.0])
    flat = s @ corner
    print(f"   P = {plane.round(3).tolist()}, L = {light.tolist()}, P·L = {plane @ light:.3f}")
    print(f"   box corner X = {corner[:3].round(3).tolist()} -> S X / w = "
          f"{(flat[:3] / flat[3]).round(3).tolist()} (P·S X = {plane @ flat:.1e})")  # fmt: skip
    figures = {"planar_corner_y": float(flat[1] / flat[3])}
    for stencil in (False, True):
        scene = shadows.planar_shadow_scene(stencil)
        frame = render(scene, W, H, trace="fragments")
        f, m = frame.trace.table("fragments"), frame.trace.table("merge")
        draw = [mesh.name for mesh in scene.meshes].index("box shadow")
        rows = (f["draw_id"] == draw) & m["written"]
        per_pixel = np.bincount(m["y"][rows] * W + m["x"][rows], minlength=W * H)
        twice = int((per_pixel >= 2).sum())
        label = "with" if stencil else "without"
        print(f"   {label:7} the stencil: {int((per_pixel > 0).sum())} pixels darkened, "
              f"{twice} of them more than once (the most: {per_pixel.max()}×)")  # fmt: skip
        figures[f"planar_twice_{label}"] = float(twice)
        _save(out, f"planar_shadow_{label}_stencil", frame.color)
    return figures


def build_volume() -> dict[str, float]:
    """Part 6: facing, silhouette and the volume's parts."""
    print("6. A shadow volume: π·L > 0 faces the light; silhouette = lit next to unlit")
    vol = shadows.box_volume()
    near, far, sides = vol.parts
    print(f"   {int(vol.facing.sum())} of {len(vol.facing)} box triangles face the light; "
          f"{len(vol.silhouette)} silhouette edges")  # fmt: skip
    print(f"   volume: near cap {near} + far cap {far} (at infinity) + sides {sides} = "
          f"{len(vol.indices)} triangles; {int((vol.positions[:, 3] == 0).sum())} corners "
          f"with w = 0")  # fmt: skip
    return {"volume_silhouette": float(len(vol.silhouette)),
            "volume_triangles": float(len(vol.indices))}  # fmt: skip


def one_pixel(out: pathlib.Path | None) -> dict[str, float]:
    """Part 7: a lit and a shadowed floor pixel, eye inside the volume, counted both ways."""
    print("7. Two pixels, eye inside the volume (front +1 / back −1 where the depth test")
    print("   passes: z-pass; back +1 / front −1 where it fails: z-fail)")
    truth = shadows.shadow_truth("inside", W, H)
    pixels = {}
    for kind, mask in (("lit", truth.floor & ~truth.shadowed), ("shadowed", truth.shadowed)):
        found = np.argwhere(mask)
        pixels[kind] = tuple(int(v) for v in found[len(found) // 2])
    figures: dict[str, float] = {}
    for method in ("zpass", "zfail"):
        scene = shadows.volume_scene(method, "inside")
        frame = render(scene, W, H, trace="fragments")
        f, m = frame.trace.table("fragments"), frame.trace.table("merge")
        setup = frame.trace.table("setup")
        facing = dict(zip(setup["piece_id"].tolist(), setup["facing"].tolist(), strict=True))
        draw = [mesh.name for mesh in scene.meshes].index("box shadow volume")
        for kind, (row, x) in pixels.items():
            at = np.flatnonzero((f["draw_id"] == draw) & (m["x"] == x) & (m["y"] == H - 1 - row))
            print(f"   {method}: pixel ({x}, {row}) from the top, truly {kind}")
            for i in at.tolist():
                side = "front" if facing[int(f["piece_id"][i])] > 0 else "back"
                verdict = "passes" if m["depth_pass"][i] else "fails"
                print(f"     {side:5} face, depth test {verdict}: stencil "
                      f"{m['stencil_before'][i]} -> {m['stencil_after'][i]}")  # fmt: skip
            value = int(frame.stencil[row, x])
            right = (value != 0) == (kind == "shadowed")
            print(f"     final stencil {value}: {'in shadow' if value else 'lit'} "
                  f"({'right' if right else 'wrong'})")  # fmt: skip
            figures[f"pixel_{kind}_stencil_{method}"] = float(value)
        _save(out, f"{method}_inside", frame.color)
    return figures


def against_truth() -> dict[str, float]:
    """Part 8: mismatched floor pixels against the rays."""
    print("8. Floor pixels whose stencil verdict differs from a ray to the light")
    figures: dict[str, float] = {}
    for view in ("outside", "inside"):
        truth = shadows.shadow_truth(view, W, H)
        counts = []
        for method in ("zpass", "zfail"):
            scene = shadows.volume_scene(method, view)
            frame = render(scene, W, H)
            wrong = truth.mismatches(scene, frame.stencil, frame.prim_id)
            figures[f"mismatch_{view}_{method}"] = float(wrong)
            counts.append(f"{method} {wrong}")
        print(f"   eye {view:7}: {', '.join(counts)} of {int(truth.floor.sum())} floor pixels "
              f"({int(truth.shadowed.sum())} in shadow)")  # fmt: skip
    return figures


# ---------------------------------------------------------------------------------------
# Environment maps and ambient occlusion

FACE_COLOURS = np.array([[255, 0, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255], [0, 0, 255],
                         [255, 255, 0]], dtype=np.uint8)  # fmt: skip
LINEAR = Sampler(mag_filter="linear", min_filter="linear")


def _grey(values: np.ndarray) -> np.ndarray:
    """(h, w) in [0, 1] (row 0 at the bottom) → (h, w, 4) RGBA floats for write_image."""
    v = np.clip(values, 0.0, 1.0)[..., None]
    return np.concatenate([v, v, v, np.ones_like(v)], axis=-1)


def colour_cube(n: int) -> CubeMap:
    """Each face one colour (FACE_COLOURS), n × n texels."""
    faces = []
    for k in range(6):
        img = np.zeros((n, n, 4), np.uint8)
        img[..., :3], img[..., 3] = FACE_COLOURS[k], 255
        faces.append(Texture((img,), "rgba8", FACE_NAMES[k]))
    return CubeMap(tuple(faces))


def panorama_directions(width: int, height: int) -> np.ndarray:
    """(height·width, 3) directions of a longitude-latitude panorama, row 0 at the bottom."""
    lon = (np.arange(width) + 0.5) / width * 2 * math.pi - math.pi
    lat = (np.arange(height) + 0.5) / height * math.pi - math.pi / 2
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    return np.stack([np.cos(la) * np.sin(lo), np.sin(la), -np.cos(la) * np.cos(lo)],
                    -1).reshape(-1, 3)  # fmt: skip


def cube_lookup_by_hand(out: pathlib.Path | None) -> dict[str, float]:
    """Part 9: Table 8.19 by hand, then seamless against clamped filtering at an edge."""
    r = (0.3, -0.8, 0.5)
    print("1. A cube-map lookup by hand (GL 4.6 §8.13, Table 8.19)")
    face, sc, tc, ma = face_coords_one(*r)
    s, t = st_one(sc, tc, ma)
    print(f"   r = {r}: the major axis is the largest |component|, |r_y| = 0.8 < 0 → face "
          f"{FACE_NAMES[face]} (index {face})")  # fmt: skip
    print(f"   −y row of the table: sc = +r_x = {sc:g}, tc = −r_z = {tc:g}, ma = {ma:g}")
    print(f"   s = ½(sc/|ma| + 1) = {s:.4f}, t = ½(tc/|ma| + 1) = {t:.4f} (float32, as llvmpipe)")
    cube = colour_cube(4)
    edge = np.array([[0.98, 0.2, 1.0]])  # just on the +z side of the +x / +z edge
    seam = sample_cube(cube, LINEAR, edge, seamless=True).rgba[0, :3] * 255
    clamp = sample_cube(cube, LINEAR, edge, seamless=False).rgba[0, :3] * 255
    f = int(sample_cube(cube, LINEAR, edge).face[0])
    print(f"   beside an edge, r = {edge[0].tolist()} on face {FACE_NAMES[f]} (blue), "
          f"its neighbour +x is red:")  # fmt: skip
    print(f"   seamless LINEAR reads taps from +x: rgb = {np.round(seam, 1).tolist()}; "
          f"clamped to the face: {np.round(clamp, 1).tolist()}")  # fmt: skip
    if out is not None:
        d = panorama_directions(256, 128)
        smooth = CubeMap.from_function(lambda v: 0.5 + 0.5 * v, 4)
        for name, seamless in (("seamless", True), ("clamped", False)):
            rgba = sample_cube(smooth, LINEAR, d, seamless=seamless).rgba.reshape(128, 256, 4)
            write_image(out / f"cube_panorama_{name}.png", rgba)
    return {"cube_face": float(face), "cube_s": s, "cube_t": t, "seam_red": float(seam[0]),
            "seam_blue": float(seam[2]), "clamp_red": float(clamp[0])}  # fmt: skip


def reflection_and_refraction() -> dict[str, float]:
    """Part 10: reflect, refract, total internal reflection and sphere-map texgen."""
    print("\n10. Reflection and refraction (GLSL reflect / refract) and sphere maps")
    i = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
    n = np.array([0.0, 1.0, 0.0])
    r = reflect(i, n)
    print(f"   I = {np.round(i, 4).tolist()} (45° onto a floor), N = {n.tolist()}: reflect = "
          f"I − 2(N·I)N = {np.round(r, 4).tolist()}")  # fmt: skip
    t = refract(i, n, 1.0 / 1.5)
    theta_t = math.degrees(math.asin(np.linalg.norm(np.cross(t, n))))
    print(f"   into glass, η = 1/1.5: k = 1 − η²(1 − (N·I)²) = "
          f"{1 - (1 / 1.5) ** 2 * 0.5:.4f}, refract = {np.round(t, 4).tolist()}, "
          f"θ_t = {theta_t:.2f}° (Snell: asin(sin 45° / 1.5) = "
          f"{math.degrees(math.asin(math.sin(math.pi / 4) / 1.5)):.2f}°)")  # fmt: skip
    tir = refract(i, n, 1.5)
    print(f"   out of glass, η = 1.5: k = 1 − 2.25·0.5 = −0.125 < 0: total internal "
          f"reflection, refract = {tir.tolist()} (critical angle asin(1/1.5) = "
          f"{math.degrees(math.asin(1 / 1.5)):.2f}°)")  # fmt: skip
    centre = sphere_map_texgen([0.0, 0.0, -3.0], [0.0, 0.0, 1.0])
    side = sphere_map_st(np.array([1.0, 0.0, 0.0]))
    print(f"   sphere map: a normal facing the eye reflects the view back, r = (0, 0, 1), "
          f"m = 2√(0 + 0 + (1 + 1)²) = 4, (s, t) = {centre.tolist()};\n   the direction +x "
          f"(seen at the ball's side, m = 2√2) is at {np.round(side, 4).tolist()}")  # fmt: skip
    return {"reflect_y": float(r[1]), "refract_theta": theta_t, "tir_norm": float(
        np.linalg.norm(tir)), "sphere_side_s": float(side[0])}  # fmt: skip


def sh_irradiance() -> dict[str, float]:
    """Part 11: nine SH coefficients against Monte Carlo, and the hemisphere light."""
    print("\n11. Diffuse image-based lighting: E(n) = ∫ L(ω) max(n·ω, 0) dω with 9 SH "
          "coefficients\n   (Ramamoorthi-Hanrahan: E ≈ Σ Â_l L_lm Y_lm(n), Â = π, 2π/3, π/4) "
          "against 128² stratified cosine samples")  # fmt: skip
    rng = np.random.default_rng(0)
    n = rng.normal(size=(24, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    const = CubeMap.from_function(lambda d: np.full((len(d), 3), 0.625), 16, rgba8=False)
    e_const = irradiance_sh(project_cube(const), n)
    err_const = float(np.abs(e_const / (math.pi * 0.625) - 1).max())
    print(f"   constant sky L = 0.625: E = πL, SH error {err_const:.1e} (exact: the texel solid "
          f"angles sum to 4π)")  # fmt: skip
    sky = np.array([0.3, 0.5, 0.9])
    sun = np.array([0.5, 0.7, 0.2]) / np.linalg.norm([0.5, 0.7, 0.2])
    figures = {"sh_const_error": err_const}
    print("   sky gradient + a sun max(ω·s, 0)^p: max |SH/MC − 1| over 24 normals")
    for p in (2, 4, 8):
        cube = CubeMap.from_function(lambda d, p=p: (0.4 + 0.3 * d[:, 1:2]) * sky
                                     + 0.5 * np.maximum(d @ sun, 0.0)[:, None] ** p, 32,
                                     rgba8=False)  # fmt: skip
        err = float(np.abs(irradiance_sh(project_cube(cube), n)
                           / irradiance_mc(cube, n, side=128) - 1).max())  # fmt: skip
        verdict = "within 1 %" if err < 0.01 else "fails 1 %: the sun needs bands above l = 2"
        print(f"     p = {p}: {100 * err:.2f} %  ({verdict})")
        figures[f"sh_sun{p}_error"] = err
    ground = np.array([0.3, 0.2, 0.1])
    step = CubeMap.from_function(lambda d: np.where(d[:, 1:2] > 0, sky, ground), 32,
                                 rgba8=False)  # fmt: skip
    exact = math.pi * (sky * (1 + n[:, 1:2]) / 2 + ground * (1 - n[:, 1:2]) / 2)
    light = Light("hemisphere", (0.0, 1.0, 0.0), tuple(sky), ground=tuple(ground))
    err_hemi = float(np.abs(math.pi * hemisphere_weight(light, n) / exact - 1).max())
    err_step = float(np.abs(irradiance_sh(project_cube(step), n) / exact - 1).max())
    print(f"   hemisphere lighting: sky above, ground below has E = π(sky(1 + cos θ)/2 + "
          f"ground(1 − cos θ)/2),\n   the hemisphere light's mix(ground, sky, ½(1 + n·up)) "
          f"× π: error {err_hemi:.1e}; SH of the same step: {100 * err_step:.3f} %")  # fmt: skip
    return figures | {"hemisphere_error": err_hemi, "sh_step_error": err_step}


def ambient_occlusion(out: pathlib.Path | None) -> dict[str, float]:
    """Part 12: ray-cast AO's closed forms, then SSAO against it on a rendered frame."""
    print("\n12. Ambient occlusion: the cosine-weighted fraction of the hemisphere blocked "
          "within R")  # fmt: skip
    s = 1e4
    floor = np.array([[[-s, 0, -s], [-s, 0, s], [s, 0, s]], [[-s, 0, -s], [s, 0, s], [s, 0, -s]]])
    wall = np.array([[[1, -s, -s], [1, s, -s], [1, s, s]], [[1, -s, -s], [1, s, s], [1, -s, s]]])
    up = [[0.0, 1.0, 0.0]]
    plane = raycast_ao(BVH.from_triangles(floor), [[0.0, 0.0, 0.0]], up, 1024, 2.0)
    corner = raycast_ao(BVH.from_triangles(np.concatenate([floor, wall])), [[0.0, 0.0, 0.0]],
                        up, 4096, 2.0)  # fmt: skip
    x = 0.5
    closed = (math.acos(x) - x * math.sqrt(1 - x * x)) / math.pi
    print(f"   a point of an infinite floor: {int(plane.occluded[0])} of 1024 rays blocked, "
          f"AO = {plane.occlusion[0]:g}")  # fmt: skip
    print(f"   1 from a wall, R = 2 (x = d/R = 0.5): AO = (acos x − x√(1 − x²))/π = "
          f"{closed:.4f}; 4096 rays: {corner.occlusion[0]:.4f}")  # fmt: skip
    w, h, radius = 96, 72, 0.5
    buf = ao_buffers(ao_scene(), w, h)
    ys, xs = np.divmod(buf.pixel, w)
    truth = np.zeros((h, w))
    truth[ys, xs] = raycast_ao(buf.bvh, buf.position, buf.normal, 64, radius).occlusion
    result = ssao(buf.depth, buf.view_normal, buf.clip_from_view,
                  SsaoSettings(samples=16, radius=radius))  # fmt: skip
    band = halo_band(buf.view_z, buf.covered, radius, 2)
    err = np.abs(result.occlusion - truth)
    halo_err, rest_err = float(err[band].mean()), float(err[buf.covered & ~band].mean())
    print(f"   SSAO (16 samples, R = {radius}) against ray-cast AO (64 rays) on the {w}x{h} "
          f"ao scene:\n   mean |error| {rest_err:.4f} away from depth edges, {halo_err:.4f} "
          f"in the {int(band.sum())}-pixel halo band")  # fmt: skip
    k = int(np.argmax(np.where(band, err, -1.0)))
    py, px = divmod(k, w)
    print(f"   the worst pixel of the band ({px}, {py}) (y up): {result.samples} samples, "
          f"{result.occluded[py, px]} occluded, {result.rejected[py, px]} rejected by the "
          f"range check, {result.off_screen[py, px]} off-screen; ray-cast AO "
          f"{truth[py, px]:.3f}, SSAO {result.raw[py, px]:.3f} (blurred "
          f"{result.occlusion[py, px]:.3f})")  # fmt: skip
    print(f"   samples that left the screen: {int(result.off_screen.sum())}; the occluders "
          f"they would have found are missed")  # fmt: skip
    if out is not None:
        write_image(out / "ao_raycast.png", _grey(1 - truth))
        write_image(out / "ao_ssao.png", _grey(1 - result.occlusion))
        write_image(out / "ao_error.png", _grey(4 * err))
    return {"ao_plane": float(plane.occlusion[0]), "ao_wall": float(corner.occlusion[0]),
            "ao_wall_exact": closed, "ssao_halo_error": halo_err, "ssao_rest_error": rest_err,
            "ssao_rejected": float(result.rejected.sum()),
            "ssao_off_screen": float(result.off_screen.sum())}  # fmt: skip


def light_map(out: pathlib.Path | None) -> dict[str, float]:
    """Part 13: bake the ao scene's floor under its directional light."""
    print("\n13. A light map: texel = direct (n·l, shadow ray) + ambient·(1 − AO), baked offline")
    buf = ao_buffers(ao_scene(), 8, 6)  # only its BVH is needed
    light = ao_scene()["light"][0]["direction"]
    chart = Chart(origin=(-5.0, 0.0, 5.0), u_axis=(10.0, 0.0, 0.0), v_axis=(0.0, 0.0, -10.0))
    lm = bake_lightmap(buf.bvh, chart, 64, 64, tuple(light), ambient=0.3, ao_rays=16,
                       ao_distance=0.5)  # fmt: skip
    l = -np.asarray(light) / np.linalg.norm(light)
    cos = float(l[1])
    shadow = float((lm.direct == 0).mean())
    print(f"   64 x 64 texels over the 10 x 10 floor: lit texels hold n·l = {cos:.4f}, "
          f"{100 * shadow:.1f} % are in shadow (their ray to the light hits a box, the ball "
          f"or the wall),\n   the darkest AO {lm.ao.max():.3f}; the frame pays one texture "
          f"read for all of it, and nothing may move")  # fmt: skip
    if out is not None:
        write_image(out / "lightmap.png", np.clip(lm.texture.levels[0], 0.0, 1.0))
    return {"lightmap_lit": float(lm.direct.max()), "lightmap_cos": cos,
            "lightmap_shadow": shadow, "lightmap_ao_max": float(lm.ao.max())}  # fmt: skip


def ray_shaders(out: pathlib.Path | None) -> dict[str, float]:
    """Part 14: the hybrid pipeline's ray shaders over a two-level BVH, one pixel's rays."""
    print("\n14. Ray tracing: ray generation, closest-hit, any-hit (shadow rays), miss over a "
          "BLAS per mesh and a TLAS over the instances")  # fmt: skip
    scene = rtgp_lab.load_scene("shadow_floor")
    w, h = 80, 60
    image, rec = raytrace.render(scene, w, h)
    rays, shadow = rec["rays"], rec["shadow"]
    hit = rays["instance"] >= 0
    raster = rtgp_lab.render(scene, w, h).prim_id.reshape(-1)
    inside = np.nan_to_num(rays["bary"], nan=-1.0).min(axis=1) > 1e-4
    agree = float((rays["prim"][inside] == raster[inside]).mean())
    print(f"   {w}x{h} primary rays: {int(hit.sum())} hit, {int((~hit).sum())} miss (the clear "
          f"colour); {len(scene.meshes)} instances, "
          f"{sum(len(m.indices) for m in scene.meshes)} triangles")  # fmt: skip
    print(f"   nodes per primary ray: TLAS {rays['tlas_nodes'].mean():.1f}, BLAS "
          f"{rays['blas_nodes'].mean():.1f}; the ray's triangle is the rasterizer's on "
          f"{100 * agree:.2f} % of the pixels whose centre is not on an edge")  # fmt: skip
    k = int(np.flatnonzero(hit & np.isin(np.arange(w * h), shadow["ray"][shadow["occluded"]]))[0])
    s = int(np.flatnonzero(shadow["ray"] == k)[0])
    print(f"   pixel ({rays['x'][k]}, {rays['y'][k]}): hits instance "
          f"{scene.meshes[rays['instance'][k]].name} triangle {rays['triangle'][k]} at t = "
          f"{rays['t'][k]:.4f} after {rays['tlas_nodes'][k]} TLAS and {rays['blas_nodes'][k]} "
          f"BLAS nodes;\n   its shadow ray is stopped by "
          f"{scene.meshes[shadow['instance'][s]].name} (any-hit: the first hit ends it, "
          f"{shadow['blas_nodes'][s]} BLAS nodes)")  # fmt: skip
    occluded = float(shadow["occluded"].mean())
    print(f"   {len(shadow['ray'])} shadow rays, {100 * occluded:.1f} % occluded")
    if out is not None:
        write_image(out / "raytrace.png", np.clip(image[::-1], 0.0, 1.0))  # rows from the top
    return {"rt_agree": agree, "rt_tlas_nodes": float(rays["tlas_nodes"].mean()),
            "rt_blas_nodes": float(rays["blas_nodes"].mean()), "rt_occluded": occluded}  # fmt: skip


def declared_passes(out: pathlib.Path | None) -> dict[str, float]:
    """Part 15: a colour pass drawn into a texture, then a post pass over the frame."""
    print("\n15. Declared passes: a second camera's view on a monitor, then fog from depth")
    scene = load_scene("render_to_texture")
    frame = rtgp_lab.render(scene, *SIZE, trace="fragments")
    trace = frame.trace
    for k, section in enumerate(trace.passes):
        p = section.meta["pass"]
        print(f"   section {k}: {p['kind']} pass {p['name']!r}, {section.width}x{section.height}, "
              f"{section.counters['fragments']} fragments")  # fmt: skip
    monitor = [m.name for m in scene.meshes].index("monitor")
    t = trace.table("texture_samples")
    on = np.asarray(t["draw_id"]) == monitor
    lam = float(np.mean(np.asarray(t["lam"])[on]))
    levels = sorted(
        {*np.asarray(t["level_a"])[on].tolist(), *np.asarray(t["level_b"])[on].tolist()}
    )
    print(f"   the monitor samples camera.color ({trace.passes[0].width} texels wide) at mean "
          f"λ = {lam:.2f}: levels {levels} of the "
          f"chain built from the attachment")  # fmt: skip
    post = trace.passes[1].table("post")
    fog = scene.passes[1]
    n, f = 0.5, 30.0  # the scene camera's near and far
    r = int(np.argmax(np.asarray(post["depth"]) < 1.0))
    z = float(post["depth"][r])
    d = 2.0 * n * f / (f + n - (2.0 * z - 1.0) * (f - n))
    by_hand = math.exp(-fog.density * d)
    print(f"   a fragment of the post pass: window depth z = {z:.7f} -> d = 2nf/(f + n − "
          f"(2z − 1)(f − n)) = {d:.4f}, f = exp(−{fog.density:g}·d) = {by_hand:.6f} "
          f"(table: {float(post['factor'][r]):.6f})")  # fmt: skip
    near_tenth = n + 0.1 * (f - n)
    z_tenth = 0.5 + 0.5 * ((f + n) / (f - n) - 2.0 * f * n / ((f - n) * near_tenth))
    print(f"   the first tenth of [near, far] takes z in [0, {z_tenth:.3f}]: "
          f"{100 * z_tenth:.1f} % of the depth range\n")  # fmt: skip
    if out is not None:
        encode_png(frame.color, out / "render_to_texture.png")
    return {"passes": float(len(trace.passes)), "monitor_lambda": lam,
            "fog_by_hand": by_hand, "fog_table": float(post["factor"][r]),
            "z_first_tenth": z_tenth} | gbuffer_and_ssao(out)  # fmt: skip


def gbuffer_and_ssao(out: pathlib.Path | None) -> dict[str, float]:
    """Part 15 (end): a gbuffer pass from the frame's camera, then SSAO from it."""
    w, h = SIZE[0] // 2, SIZE[1] // 2
    passes = (RenderPass("g", "gbuffer", size=(w, h)),
              RenderPass("ao", "post", effect="ssao", gbuffer="g", radius=0.5))  # fmt: skip
    scene = replace(load_scene("spheres"), passes=passes)
    frame = rtgp_lab.render(scene, w, h, trace="fragments")
    g, ao = frame.trace.passes
    deferred, forward = g.counters["brdf_evaluations"], g.counters["brdf_evaluations_forward"]
    print(f"   spheres' gbuffer pass g: {deferred} BRDF evaluations (one per covered pixel "
          f"and light sample) against forward's {forward}")  # fmt: skip
    f = np.asarray(ao.table("post")["factor"])
    print(f"   the ssao post pass over it: f = 1 − AO down to {f.min():.3f}; "
          f"{np.mean(f < 0.95) * 100:.1f} % of the pixels darkened by more than 5 %\n")  # fmt: skip
    if out is not None:
        encode_png(frame.color, out / "spheres_ssao.png")
    darkened = float(np.mean(f < 0.95))
    return {"gbuffer_evaluations": float(deferred), "forward_evaluations": float(forward),
            "ssao_min_factor": float(f.min()), "ssao_darkened": darkened}  # fmt: skip


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the parts; write the images to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    figures: dict[str, float] = {}
    # Shadow maps
    figures |= two_passes(out)
    figures |= one_lookup()
    figures |= acne_and_cures(out)
    figures |= filters()
    # Stencil shadows
    figures |= planar_shadow(out)
    figures |= build_volume()
    figures |= one_pixel(out)
    figures |= against_truth()
    # Environment maps and ambient occlusion
    figures |= cube_lookup_by_hand(out)
    figures |= reflection_and_refraction()
    figures |= sh_irradiance()
    figures |= ambient_occlusion(out)
    figures |= light_map(out)
    # Ray tracing
    figures |= ray_shaders(out)
    # Declared passes
    figures |= declared_passes(out)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("14", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
