"""Lesson 13: procedural textures and noise (notes: "Procedural textures").

Six small experiments, each printing its numbers with the formula behind them:

1. A stripe that aliases and its aastep twin: a grazing ground plane, error against 64x
   supersampling near and far, for step, aastep and the exact box filter.
2. The derivatives of one 2 × 2 quad with numbers: dFdx, dFdy (fine, as llvmpipe's shaders
   compute them; coarse, as its texture unit does for λ), fwidth, and aastep's width.
3. Perlin's improved noise step by step at (3.14, 42, 7): the lattice cell, the fade, the
   eight hashed gradients and their ramps, the blend; then the fades' second derivatives at
   the cell's faces, the reason classic noise creases and improved noise does not.
4. An fBm sum octave by octave: each term, the running sum, and the spread of the sum.
5. Worley's cells: F1, F2, F2 − F1 at a point, and the seams a 2 × 2 search leaves.
6. Marble and wood: a noise-driven mask mixing two colours.

Run: ``python lessons/13_procedural.py [--out DIR | --no-figures]``; images go to ``DIR``
(default folder ``./out/lesson_13``).
"""

from __future__ import annotations

import itertools
import pathlib

import numpy as np

from rtgp_lab.lesson import lesson_main
from rtgp_lab.procedural import (
    aastep,
    colourize,
    derivatives,
    fbm,
    filtered_stripe,
    fwidth,
    marble,
    octave_terms,
    perlin,
    stripe,
    wood,
    worley,
)
from rtgp_lab.procedural.lattice import lattice_hash, quintic
from rtgp_lab.procedural.materials import MARBLE_COLOURS, WOOD_COLOURS
from rtgp_lab.procedural.perlin import IMPROVED_GRADIENTS
from rtgp_lab.study.procedural_aa import AaSettings, pattern_map, supersampled, triangle
from rtgp_lab.study.procedural_aa import measure as measure_aa
from rtgp_lab.texture import write_image

W, H = 160, 120


def _grey(values: np.ndarray) -> np.ndarray:
    """(h, w) in [0, 1] (row 0 at the bottom) → (h, w, 4) RGBA floats for write_image."""
    v = np.clip(values, 0.0, 1.0)[..., None]
    return np.concatenate([v, v, v, np.ones_like(v)], axis=-1)


def aliasing_stripe(out: pathlib.Path | None) -> dict[str, float]:
    """Part 1: step vs aastep vs box filter on the grazing plane."""
    print("1. A stripe that aliases (step) and its antialiased twins (rtgp study procedural-aa)")
    rows = measure_aa(AaSettings(width=W, height=H, repeats=1))["patterns"]["stripes"]
    for name, r in rows.items():
        near, mid, far, horizon = r["rmse_bands"]
        print(f"   {name:<11} RMSE vs 64x SSAA (unorm8 steps): near {near:6.2f}  mid {mid:6.2f}  "
              f"far {far:6.2f}  horizon {horizon:6.2f}")  # fmt: skip
    print("   aastep smooths each edge over the pixel's footprint, so the near rows lose their "
          "jaggies;\n   once a band is thinner than a pixel a smoothstep cannot average "
          "bands: far rows alias like step.\n   The box filter integrates the stripe over the "
          "footprint and tends to the mean, ½.")  # fmt: skip
    if out is not None:
        q = pattern_map(W, H, 32.0)
        y, x = np.mgrid[0:H, 0:W]
        x, y = x.reshape(-1), y.reshape(-1)
        c = q(x + 0.5, y + 0.5)[:, 1]
        t = triangle(c)
        tdx, tdy = derivatives(x, y, lambda px, py: triangle(q(px, py)[:, 1]))
        vdx, vdy = derivatives(x, y, lambda px, py: q(px, py)[:, 1])
        pictures = {
            "stripe_step": stripe(c),
            "stripe_aastep": 1.0 - aastep(0.25, t, tdx, tdy),
            "stripe_box": filtered_stripe(c, fwidth(vdx, vdy)),
            "stripe_ssaa64": supersampled(lambda p: stripe(p[:, 1]), q, x, y),
        }
        out.mkdir(parents=True, exist_ok=True)
        for name, v in pictures.items():
            write_image(out / f"{name}.png", _grey(v.reshape(H, W)))
    print()
    return {f"stripe_{k.replace(' ', '_')}_{band}": r["rmse_bands"][i]
            for k, r in rows.items() for band, i in (("near", 0), ("far", 2))}  # fmt: skip


def quad_derivatives_with_numbers() -> dict[str, float]:
    """Part 2: one quad of the plane, its four values and GL's differences."""
    print("2. The derivatives of one 2 × 2 quad (v = q_u + q_v, a diagonal stripe's argument)")
    pq = pattern_map(W, H, 32.0)

    def q(px: np.ndarray, py: np.ndarray) -> np.ndarray:
        c = pq(px, py)
        return np.stack([c[:, 0], c[:, 0] + c[:, 1]], axis=1)

    ox, oy = 120, 60  # the quad's lower-left pixel (window coordinates, y up)
    x = np.array([ox, ox + 1, ox, ox + 1])
    y = np.array([oy, oy, oy + 1, oy + 1])
    v = q(x + 0.5, y + 0.5)[:, 1]
    print(f"   v at the pixel centres: lower row ({v[0]:.5f}, {v[1]:.5f}), upper row "
          f"({v[2]:.5f}, {v[3]:.5f})")  # fmt: skip
    dx, dy = derivatives(x, y, lambda px, py: q(px, py)[:, 1], mode="coarse")
    fdx, fdy = derivatives(x, y, lambda px, py: q(px, py)[:, 1])
    print(f"   coarse (one pair per quad; llvmpipe's texture LOD): dFdx = v(1,0) − v(0,0) = "
          f"{dx[0]:.5f}, dFdy = v(0,1) − v(0,0) = {dy[0]:.5f}")  # fmt: skip
    print(f"   fine (llvmpipe's dFdx, dFdy): on the upper row dFdx = v(1,1) − v(0,1) = "
          f"{fdx[3]:.5f}; on the right column dFdy = v(1,1) − v(1,0) = {fdy[3]:.5f}")  # fmt: skip
    width = fwidth(dx[0], dy[0])
    print(f"   fwidth = |dFdx| + |dFdy| = {width:.5f} stripe periods per pixel; aastep's "
          f"half-width 0.7·‖(dFdx, dFdy)‖ = {0.7 * np.hypot(dx[0], dy[0]):.5f}\n")  # fmt: skip
    return {"quad_v00": float(v[0]), "quad_v10": float(v[1]), "quad_v01": float(v[2]),
            "quad_v11": float(v[3]), "quad_dfdx": float(dx[0]), "quad_dfdy": float(dy[0]),
            "quad_fine_dfdx_upper": float(fdx[3]), "quad_fine_dfdy_right": float(fdy[3]),
            "quad_fwidth": float(width)}  # fmt: skip


def perlin_step_by_step() -> dict[str, float]:
    """Part 3: improved Perlin noise at (3.14, 42, 7) by hand, then the fades' s''."""
    print("3. Perlin's improved noise at p = (3.14, 42.71, 7.35), step by step")
    p = np.array([3.14, 42.71, 7.35])
    cell = np.floor(p).astype(np.int64)
    f = p - cell
    s = quintic(f)
    print(f"   lattice cell {tuple(int(c) for c in cell)}, fraction f = ({f[0]:.2f}, "
          f"{f[1]:.2f}, {f[2]:.2f}), fade s(f) = 6f⁵ − 15f⁴ + 10f³ = ({s[0]:.5f}, "
          f"{s[1]:.5f}, {s[2]:.5f})")  # fmt: skip
    total = 0.0
    for c in itertools.product((0, 1), repeat=3):
        corner = cell + np.array(c)
        h = int(lattice_hash(corner[None, :])[0])
        g = IMPROVED_GRADIENTS[h & 15]
        ramp = float(g @ (f - np.array(c)))
        weight = float(np.prod([s[k] if c[k] else 1 - s[k] for k in range(3)]))
        total += weight * ramp
        print(f"   corner {tuple(int(k) for k in corner)}: hash {h:3d} → gradient "
              f"({g[0]:+.0f}, {g[1]:+.0f}, {g[2]:+.0f}), ramp g·(p − c) = {ramp:+.3f}, "
              f"weight {weight:.5f}")  # fmt: skip
    library = float(perlin(p[None, :])[0])
    published = float(perlin(np.array([[3.14, 42.0, 7.0]]))[0])
    print(f"   Σ weight · ramp = {total:.15f}; perlin() = {library:.15f}")
    print(f"   at (3.14, 42, 7) perlin() = {published!r}; Perlin's Java reference prints "
          "0.13691995878400012")  # fmt: skip

    def cubic_s2(t: float) -> float:  # (3t² − 2t³)'' = 6 − 12t
        return 6.0 - 12.0 * t

    def quintic_s2(t: float) -> float:  # (6t⁵ − 15t⁴ + 10t³)'' = 30t(1 − t)(1 − 2t)
        return 30.0 * t * (1.0 - t) * (1.0 - 2.0 * t)

    c0, c1 = cubic_s2(0.0), cubic_s2(1.0)
    q0, q1 = quintic_s2(0.0) + 0.0, quintic_s2(1.0) + 0.0  # + 0.0: no −0
    print(f"   s''(0), s''(1): classic 3t² − 2t³ → {c0:+.0f}, {c1:+.0f}: leaving a cell at f = 1 "
          "and entering the next at f = 0, the second derivative jumps (creases);\n   "
          f"improved 6t⁵ − 15t⁴ + 10t³ → {q0:+.0f}, {q1:+.0f} (continuous)")  # fmt: skip
    # The jump measured on the noise itself, across the plane x = 4 at this y, z.
    h = 1e-5
    jumps = {}
    for version in ("classic", "improved"):
        pts = np.array([[4 - h, 42.71, 7.35], [4.0, 42.71, 7.35], [4 + h, 42.71, 7.35]])
        g = perlin(pts, version, gradient=True)[1][:, 0]
        jumps[version] = float(abs((g[2] - g[1]) / h - (g[1] - g[0]) / h))
    print(f"   measured |Δ ∂²n/∂x²| across x = 4 at (y, z) = (42.71, 7.35): classic "
          f"{jumps['classic']:.4f}, improved {jumps['improved']:.2e}\n")  # fmt: skip
    return {"perlin_by_hand": total, "perlin_library": library, "perlin_published": published,
            "cubic_s2_0": c0,
            "cubic_s2_1": c1, "quintic_s2_0": q0, "quintic_s2_1": q1,
            "jump_classic": jumps["classic"], "jump_improved": jumps["improved"]}  # fmt: skip


def fbm_octave_by_octave(out: pathlib.Path | None) -> dict[str, float]:
    """Part 4: the fBm terms at one point, and the sum's spread per octave count."""
    print("4. fBm octave by octave: Σ gainⁱ · noise(lacunarityⁱ · p), lacunarity 2, gain ½")
    p = np.array([[0.3, 0.7]])
    terms = octave_terms(p, 6)[:, 0]
    running = np.cumsum(terms)
    for i, (t, r) in enumerate(zip(terms, running, strict=True)):
        print(f"   octave {i}: frequency {2**i:2d}, amplitude {0.5**i:.4f}, term {t:+.5f}, "
              f"sum {r:+.5f}")  # fmt: skip
    pts = np.random.default_rng(13).uniform(0, 64, (100_000, 2))
    spread = [float(fbm(pts, k).std()) for k in (1, 2, 4, 6)]
    limit = spread[0] / np.sqrt(1 - 0.25)
    print("   std of the sum over 10⁵ points with 1, 2, 4, 6 octaves: "
          + ", ".join(f"{s:.4f}" for s in spread)
          + f";\n   octaves nearly uncorrelated, each adds gain² = ¼ of the previous variance:"
          f" σ₁/√(1 − ¼) = {limit:.4f}\n")  # fmt: skip
    if out is not None:
        y, x = np.mgrid[0:128, 0:128] / 32.0
        img = fbm(np.stack([x.ravel(), y.ravel()], axis=1), 6).reshape(128, 128)
        write_image(out / "fbm.png", _grey(0.5 + 0.5 * img))
    return {"fbm_final_sum": float(running[-1]), "fbm_octave0": float(terms[0]),
            "fbm_std_1": spread[0], "fbm_std_6": spread[3],
            "fbm_std_limit": float(limit)}  # fmt: skip


def worley_cells(out: pathlib.Path | None) -> dict[str, float]:
    """Part 5: F1, F2 at a point; the 2 × 2 window's seams on a grid."""
    print("5. Worley's cells: one feature point per cell, F1 / F2 = nearest / second nearest")
    p = np.array([[2.3, 5.6]])
    c = worley(p, 3)
    print(f"   at p = (2.3, 5.6): F1 = {c.f1[0]:.4f} (nearest feature point in cell "
          f"{tuple(int(k) for k in c.nearest[0])}), F2 = {c.f2[0]:.4f}, F2 − F1 = "
          f"{c.f2_minus_f1[0]:.4f}")  # fmt: skip
    y, x = np.mgrid[0:256, 0:256] / 32.0
    grid = np.stack([x.ravel(), y.ravel()], axis=1)
    five, two = worley(grid, 5), worley(grid, 2)
    seams = int(np.sum(np.abs(two.f1 - five.f1) > 1e-12))
    print(
        f"   on a 256² grid over 8 × 8 cells, the 2 × 2 search gets F1 wrong at {seams} "
        "pixels (seams along the cell borders; 3 × 3 and wider: see rtgp study noise)\n"
    )
    if out is not None:
        write_image(out / "worley_f1.png", _grey(five.f1.reshape(256, 256)))
        write_image(out / "worley_f2_minus_f1.png", _grey(3 * five.f2_minus_f1.reshape(256, 256)))
        write_image(out / "worley_f1_2x2_seams.png", _grey(two.f1.reshape(256, 256)))
    return {"worley_f1": float(c.f1[0]), "worley_f2": float(c.f2[0]), "worley_2x2_seams": seams}


def marble_and_wood(out: pathlib.Path | None) -> dict[str, float]:
    """Part 6: the layered materials on a slice z = 0.5 of object space."""
    print("6. Marble (½ + ½ sin(8x + 3·turbulence)) and wood (fract(8·r + 0.6·fbm)², r = ‖yz‖)")
    y, x = np.mgrid[0:128, 0:128] / 64.0
    pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, 0.5)], axis=1)
    m, w = marble(pts), wood(pts)
    print(f"   marble mask mean {m.mean():.3f}, std {m.std():.3f}; wood mask mean {w.mean():.3f}"
          f", std {w.std():.3f}\n")  # fmt: skip
    if out is not None:
        for name, mask, colours in (("marble", m, MARBLE_COLOURS), ("wood", w, WOOD_COLOURS)):
            rgb = colourize(mask, colours).reshape(128, 128, 3)
            write_image(out / f"{name}.png", np.concatenate([rgb, np.ones((128, 128, 1))], -1))
    return {"marble_mean": float(m.mean()), "wood_mean": float(w.mean()),
            "marble_std": float(m.std()), "wood_std": float(w.std())}  # fmt: skip


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the six parts; write the images to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= aliasing_stripe(out)
    figures |= quad_derivatives_with_numbers()
    figures |= perlin_step_by_step()
    figures |= fbm_octave_by_octave(out)
    figures |= worley_cells(out)
    figures |= marble_and_wood(out)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("13", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
