"""Lesson 14 (environment maps and ambient occlusion; notes: "Shadows and global illumination").

Five small experiments, each printing its numbers with the formula behind them:

1. A cube-map lookup by hand: the major axis, sc, tc, ma of GL's Table 8.19 and (s, t);
   then the same lookup beside an edge with and without seamless filtering.
2. Reflection and refraction vectors (GLSL reflect / refract, Snell's law, total internal
   reflection) and the sphere map's texgen.
3. Diffuse image-based lighting with nine spherical-harmonic coefficients against Monte Carlo:
   exact for a constant sky, within 1 % for a soft one, failing as the sun sharpens; and the
   hemisphere light, exact for a sky-and-ground environment.
4. Ambient occlusion: ray-cast AO against its closed forms, then SSAO on a rendered frame's
   depth and normals against ray-cast AO, with a halo pixel's sample counts.
5. A light map: direct light with its shadow and ambient occlusion baked into the floor's
   texels.

Run: ``python lessons/14_environment_ao.py [--out DIR | --no-figures]``; images go to ``DIR``
(default folder ``./out/lesson_14``).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from rtgp_lab.gi.ao import SsaoSettings, raycast_ao, ssao
from rtgp_lab.gi.cubemap import FACE_NAMES, CubeMap, face_coords_one, sample_cube, st_one
from rtgp_lab.gi.envmap import reflect, refract, sphere_map_st, sphere_map_texgen
from rtgp_lab.gi.lightmap import Chart, bake_lightmap
from rtgp_lab.gi.sh import irradiance_mc, irradiance_sh, project_cube
from rtgp_lab.lesson import lesson_main
from rtgp_lab.scene.model import Light
from rtgp_lab.shading.lights import hemisphere_weight
from rtgp_lab.spatial.bvh import BVH
from rtgp_lab.study.ao import ao_buffers, ao_scene, halo_band
from rtgp_lab.texture import Sampler, Texture, write_image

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
    """Part 1: Table 8.19 by hand, then seamless against clamped filtering at an edge."""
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
    """Part 2: reflect, refract, total internal reflection and sphere-map texgen."""
    print("\n2. Reflection and refraction (GLSL reflect / refract) and sphere maps")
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
    """Part 3: nine SH coefficients against Monte Carlo, and the hemisphere light."""
    print("\n3. Diffuse image-based lighting: E(n) = ∫ L(ω) max(n·ω, 0) dω with 9 SH "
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
    """Part 4: ray-cast AO's closed forms, then SSAO against it on a rendered frame."""
    print("\n4. Ambient occlusion: the cosine-weighted fraction of the hemisphere blocked "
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
    """Part 5: bake the ao scene's floor under its directional light."""
    print("\n5. A light map: texel = direct (n·l, shadow ray) + ambient·(1 − AO), baked offline")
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


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the five parts; write the images to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    figures: dict[str, float] = {}
    figures |= cube_lookup_by_hand(out)
    figures |= reflection_and_refraction()
    figures |= sh_irradiance()
    figures |= ambient_occlusion(out)
    figures |= light_map(out)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("14", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
