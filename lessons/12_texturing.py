"""Lesson 12: texturing (notes: "Texture mapping & procedural textures").

Six small experiments, each printing its numbers with the formula behind them:

1. Magnification vs minification: λ = log2 ρ on a ground plane, near (λ < 0) and far.
2. Mip chains cost 4/3 of the base level; gamma-correct filtering keeps a checker's mean.
3. Coloured mip levels: the pipeline's texture_samples trace tells which level each pixel
   read; every pixel of the grazing plane is within 2/255 of what llvmpipe draws.
4. Aliasing without mipmaps: the study's grazing checkerboard, error against 16x SSAA, for
   nearest, bilinear, trilinear, anisotropic probes and llvmpipe's anisotropic EWA.
5. Wrap modes: which texel each mode reads for i = −5 .. 8 on a 4-texel row (R11).
6. The mapping techniques: projectors, tangent frames, bump, normal, parallax, displacement.

Run: ``python lessons/12_texturing.py [--out DIR | --no-figures]``; images and the chart go
to ``DIR`` (default folder ``./out/lesson_12``).
"""

from __future__ import annotations

import pathlib

import numpy as np

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.frame import render
from rtgp_lab.scene.meshes import icosphere, vertex_normals
from rtgp_lab.scene.model import Camera, Material, MaterialTexture, Mesh, Scene
from rtgp_lab.study.texture_filtering import FilteringSettings
from rtgp_lab.study.texture_filtering import run as run_study
from rtgp_lab.texture import (
    WRAP_MODES,
    Sampler,
    Texture,
    mapping,
    projector,
    srgb_to_linear,
    wrap,
    write_image,
)

W, H = 128, 96
LEVEL_COLOURS = np.array(
    [[230, 25, 75], [60, 180, 75], [255, 225, 25], [0, 130, 200], [245, 130, 48],
     [145, 30, 180], [70, 240, 240], [240, 50, 230], [128, 128, 128]], dtype=np.uint8,
)  # fmt: skip


def coloured_levels(n: int = 256) -> Texture:
    """Solid, distinct colours per level: the colour on screen names the level read."""
    levels = []
    for k in range(n.bit_length()):
        rgba = np.append(LEVEL_COLOURS[k % len(LEVEL_COLOURS)], 255).astype(np.uint8)
        levels.append(np.broadcast_to(rgba, (max(1, n >> k),) * 2 + (4,)).copy())
    return Texture.from_levels(levels, name="coloured levels")


def ground_scene(texture: Texture, sampler: Sampler, repeats: float = 8.0) -> Scene:
    """A 40 × 62 ground plane seen at a grazing angle; uvs repeat repeats × 1.5·repeats."""
    pos = np.array([[-20, 0, -60], [20, 0, -60], [20, 0, 2], [-20, 0, 2]], dtype=float)
    uvs = np.array([[0, 0], [1, 0], [1, 1.5], [0, 1.5]], dtype=float) * repeats
    mat = Material(shading="unlit", texture=MaterialTexture(texture, sampler))
    mesh = Mesh("ground", pos, np.array([[0, 2, 1], [0, 3, 2]]), uvs=uvs, material=mat)
    view = look_at(np.array([0, 2.0, 4]), np.array([0, 0, -10.0]), np.array([0, 1.0, 0]))
    cam = Camera(view, perspective(np.radians(60), W / H, 0.1, 100))
    return Scene("ground", cam, (mesh,))


def magnification_minification() -> dict[str, float]:
    """Part 1: ρ and λ of the nearest and the farthest textured fragment."""
    scene = ground_scene(coloured_levels(), Sampler(min_filter="linear_mipmap_linear"), 1.0)
    t = render(scene, W, H, trace="fragments").trace.table("texture_samples")
    near, far = int(np.argmin(t["lam"])), int(np.argmax(t["lam"]))
    print("1. Magnification vs minification (ρ in level-0 texels per pixel, λ = log2 ρ)")
    for name, k in (("nearest", near), ("farthest", far)):
        kind = "magnified" if t["magnified"][k] else "minified"
        print(f"   {name:8} fragment: ∂uv/∂x = ({t['dudx'][k]:.4f}, {t['dvdx'][k]:.4f}), "
              f"∂uv/∂y = ({t['dudy'][k]:.4f}, {t['dvdy'][k]:.4f}) → ρ = {t['rho'][k]:.3f}, "
              f"λ = {t['lam'][k]:+.3f} ({kind})")  # fmt: skip
    print(f"   {int(t['magnified'].sum())} of {len(t['lam'])} fragments are magnified "
          f"(λ ≤ 0: mag_filter on level 0)\n")  # fmt: skip
    return {
        "lam_min": float(t["lam"][near]),
        "lam_max": float(t["lam"][far]),
        "magnified_fraction": float(t["magnified"].mean()),
    }


def mip_memory_and_gamma() -> dict[str, float]:
    """Part 2: Σ |level k| / |level 0| → 4/3, and the gamma-correct average of a checker."""
    i, j = np.meshgrid(np.arange(256), np.arange(256))
    checker = np.where((i + j) % 2 == 0, 255, 0).astype(np.uint8)
    naive, srgb = Texture.from_array(checker), Texture.from_array(checker, srgb=True)
    ratio = naive.memory()["ratio"]
    lin_naive = float(srgb_to_linear(naive.levels[-1][0, 0, 0] / 255))
    lin_srgb = float(srgb_to_linear(srgb.levels[-1][0, 0, 0] / 255))
    print("2. Mip chain memory and gamma")
    print(
        f"   256² chain of {naive.n_levels} levels: Σ texels / base = {ratio:.5f} "
        f"(1 + 1/4 + 1/16 + ... → 4/3 = 1.33333)"
    )
    print(
        f"   1×1 level of a black/white checker: averaging sRGB codes gives linear "
        f"{lin_naive:.3f}, decode → average → encode gives {lin_srgb:.3f} (true mean 0.5)\n"
    )
    return {"mip_memory_ratio": ratio, "checker_linear_naive": lin_naive,
            "checker_linear_srgb": lin_srgb}  # fmt: skip


def coloured_mip_levels(out: pathlib.Path | None) -> dict[str, float]:
    """Part 3: which level each pixel read (trace), and the frame against llvmpipe."""
    scene = ground_scene(coloured_levels(), Sampler(min_filter="linear_mipmap_nearest"))
    frame = render(scene, W, H, trace="fragments")
    t = frame.trace.table("texture_samples")
    counts = np.bincount(t["level_a"], minlength=9)
    print("3. Coloured mip levels (LINEAR_MIPMAP_NEAREST: level ⌈λ + ½⌉ − 1)")
    print("   pixels per level: " + ", ".join(f"{k}: {c}" for k, c in enumerate(counts) if c))
    figures = {"levels_used": float((counts > 0).sum()), "deepest_level": float(t["level_a"].max())}
    try:
        from rtgp_lab.reference.gl_texture import render_textured_gl

        ref = render_textured_gl(scene, W, H)
        covered = ref.uv[..., 0] != -1
        diff = np.abs(frame.color.astype(int) - ref.color.astype(int)).max(axis=-1)
        within = float((diff[covered] <= 2).mean())
        print(f"   against llvmpipe: {100 * within:.2f} % of {int(covered.sum())} pixels within "
              f"2/255, max difference {int(diff.max())}/255")  # fmt: skip
        figures["gl_within_2"] = within
    except Exception as exc:  # the lesson still teaches without the reference
        print(f"   (OpenGL reference unavailable: {exc})")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_image(out / "coloured_levels.png", frame.color[::-1])
    print()
    return figures


def aliasing(out: pathlib.Path | None) -> dict[str, float]:
    """Part 4: the texture-filtering study on a small frame."""
    print("4. Aliasing without mipmaps (rtgp study texture-filtering)")
    result = run_study(out, FilteringSettings(width=96, height=72, repeats=1))
    m = result["methods"]
    print("   without mipmaps the far rows alias; trilinear blurs along the short axis;")
    print("   anisotropic probes recover the detail; llvmpipe's anisotropic filter, an EWA")
    print("   (every texel in the footprint's ellipse, weighted by exp(−2r²), the level from")
    print("   the minor axis), never aliases but blurs more than the pixel's box: near the")
    print(f"   camera RMSE {m['ewa llvmpipe']['rmse_bands'][0]:.1f} against the probes' "
          f"{m['anisotropic x4']['rmse_bands'][0]:.1f}, at the horizon "
          f"{m['ewa llvmpipe']['rmse_bands'][3]:.1f} against trilinear's "
          f"{m['trilinear']['rmse_bands'][3]:.1f}\n")  # fmt: skip
    return {f"rmse_{k.replace(' ', '_')}": float(v["rmse"]) for k, v in m.items()}


def wrap_modes() -> dict[str, float]:
    """Part 5: the texel each wrap mode reads for i = −5 .. 8, n = 4 (R11)."""
    i = np.arange(-5, 9)
    print("5. Wrap modes on a row of n = 4 texels (−1: the border colour)")
    print("   i                     " + " ".join(f"{v:3d}" for v in i))
    figures = {}
    for mode in WRAP_MODES:
        row = wrap(i, 4, mode)
        print(f"   {mode:<21} " + " ".join(f"{v:3d}" for v in row))
        figures[f"wrap_{mode}_at_minus_1"] = float(row[4])
    print()
    return figures


def mapping_techniques() -> dict[str, float]:
    """Part 6: projector uvs, tangent frames, bump, normal, parallax, displacement."""
    data = icosphere(2, 1.0)
    pos = data.positions * np.array([1.5, 0.7, 1.0])  # an ellipsoid: normals are not radial
    normals = vertex_normals(pos, data.indices)
    uv = projector.spherical(data.positions, np.zeros(3))
    cyl = projector.intermediate_uv(pos, normals, "cylinder", "object_normal", np.zeros(3))
    cen = projector.intermediate_uv(pos, normals, "cylinder", "centroid", np.zeros(3))
    t = mapping.tangent_frames(pos, normals, uv, data.indices)
    m = mapping.tbn(normals, t)
    ortho = float(np.abs(np.einsum("nji,njk->nik", m, m) - np.eye(3)).max())
    bumped = mapping.bump_normals(normals, t, np.full(len(pos), 0.3), np.zeros(len(pos)))
    tilt = float(
        np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", bumped, normals), -1, 1))).mean()
    )
    view = np.array([[0.6, 0.0, 0.8]])
    shift = mapping.parallax_uv(np.zeros((1, 2)), np.array([1.0]), view, 0.05)[0, 0]
    height = Texture.from_array(np.full((8, 8), 1.0, dtype=np.float32), mipmaps=False)
    sphere_n = data.normals if data.normals is not None else data.positions
    moved = mapping.displace(data.positions, sphere_n, uv, height, 0.1)
    print("6. Mapping techniques on an icosphere (an ellipsoid 1.5 × 0.7 × 1 for the O-maps)")
    print(
        f"   spherical projector: u ∈ [{uv[:, 0].min():.3f}, {uv[:, 0].max():.3f}], "
        f"v ∈ [{uv[:, 1].min():.3f}, {uv[:, 1].max():.3f}]"
    )
    print(
        f"   cylinder, object normal vs centroid O-mapping: mean |Δv| = "
        f"{np.abs(cyl[:, 1] - cen[:, 1]).mean():.4f}"
    )
    print(
        f"   tangent frames: max |TBNᵀTBN − I| = {ortho:.2e} (Gram-Schmidt), "
        f"handedness +1 on {int((t[:, 3] > 0).sum())} of {len(t)} vertices"
    )
    print(f"   bump ∂h/∂u = 0.3: normals tilt by {tilt:.2f}° (atan 0.3 = 16.70°)")
    print(f"   parallax: h = 1, scale 0.05, V_ts = (0.6, 0, 0.8) → Δu = 0.05·0.6/0.8 = {shift:.4f}")
    print(
        f"   displacement: h = 1, scale 0.1 → radius 1 → "
        f"{np.linalg.norm(moved, axis=1).mean():.4f}\n"
    )
    return {"tangent_orthonormality": ortho, "bump_tilt_deg": tilt, "parallax_shift": float(shift),
            "displaced_radius": float(np.linalg.norm(moved, axis=1).mean())}  # fmt: skip


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the six parts; write the figures to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= magnification_minification()
    figures |= mip_memory_and_gamma()
    figures |= coloured_mip_levels(out)
    figures |= aliasing(out)
    figures |= wrap_modes()
    figures |= mapping_techniques()
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("12", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
