"""Lesson 14 (stencil shadows part): planar shadows and shadow volumes (notes: "Shadows").

Four small experiments, each printing its numbers with the formula behind them:

1. The planar shadow matrix S = (P·L) I − L Pᵀ: a box corner flattened onto the floor, and
   the pixels a blended shadow darkens twice without the stencil (none with it).
2. A shadow volume built: the box's light-facing triangles, its silhouette edges and the
   volume's caps and sides, every corner at infinity (w = 0).
3. Two pixels (truly lit, truly shadowed) counted by z-pass and by z-fail, with the eye
   inside the volume: the volume's fragments at each pixel in merge order, their facing,
   depth verdict and the stencil before and after (two-sided stencil).
4. Both counts against ray-traced truth over the whole floor, eye outside and inside.

Run: ``python lessons/14_stencil_shadows.py [--out DIR | --no-figures]``; images go to
``DIR`` (default folder ``./out/lesson_14``).
"""

from __future__ import annotations

import pathlib

import numpy as np

from rtgp_lab.geometry.planar_shadow import plane_from_point_normal, shadow_matrix
from rtgp_lab.geometry.shadow_volume import homogeneous_light
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.frame import render
from rtgp_lab.png import write_png
from rtgp_lab.scene import shadows

W, H = 160, 120


def _save(out: pathlib.Path | None, name: str, rgba8: np.ndarray) -> None:
    """Write a frame's colour (row 0 at the top) as ``out/name.png`` unless out is None."""
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_png(rgba8, out / f"{name}.png")


def planar_shadow(out: pathlib.Path | None) -> dict[str, float]:
    """Part 1: the matrix, one corner, and double blending counted."""
    print("1. Projected planar shadows: S = (P·L) I − L Pᵀ")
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
    """Part 2: facing, silhouette and the volume's parts."""
    print("2. A shadow volume: π·L > 0 faces the light; silhouette = lit next to unlit")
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
    """Part 3: a lit and a shadowed floor pixel, eye inside the volume, counted both ways."""
    print("3. Two pixels, eye inside the volume (front +1 / back −1 where the depth test")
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
    """Part 4: mismatched floor pixels against the rays."""
    print("4. Floor pixels whose stencil verdict differs from a ray to the light")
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


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the four parts; write the images to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= planar_shadow(out)
    figures |= build_volume()
    figures |= one_pixel(out)
    figures |= against_truth()
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("14", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
