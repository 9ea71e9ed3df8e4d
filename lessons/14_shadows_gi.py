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

(The other techniques of the chapter, stencil shadows, environment maps and ambient
occlusion, have their own sections below as they land.)

Run: ``python lessons/14_shadows_gi.py [--out DIR | --no-figures]``; images go to ``DIR``
(default folder ``./out/lesson_14``).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

import rtgp_lab
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.shadow import MRD_D24, light_camera
from rtgp_lab.png import encode_png
from rtgp_lab.scene import load_scene
from rtgp_lab.study.shadow_bias import classify, with_shadow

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


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the parts; write the images to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    # Shadow maps
    figures |= two_passes(out)
    figures |= one_lookup()
    figures |= acne_and_cures(out)
    figures |= filters()
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("14", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
