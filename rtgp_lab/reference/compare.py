"""One frame drawn by the CPU pipeline and by OpenGL (Mesa llvmpipe), compared pixel by pixel.

Shapes (H rows, W columns; row 0 is the top row; every location is (x from the left, y from
the top), the image convention of the whole program):
    Comparison.ours, Comparison.opengl: (H, W, 4) uint8 RGBA of each renderer
    Comparison.diff_image: (H, W, 4) uint8, see DIFF_COLORS
    last_written(frame)["p" | "b"]: (H, W, 3) float64 barycentrics, NaN where nothing written

What is compared, following the gates of docs/conformance.md (and tests/test_conformance.py):
    coverage      pixels covered by one renderer and not the other             exact
    prim ids      pixels both cover whose last written primitive differs        exact
    stencil       pixels whose stencil value differs (after the resolve)        exact
    colour        |rgba_ours − rgba_gl| at every pixel                          ≤ color LSB
    depth         |z_ours − z_gl| at pixels both cover with the same primitive:
                  every pixel of an unclipped triangle ≤ depth; pixels of clipped
                  triangles (R3) ≤ clipped at the 99.9th percentile
    barycentrics  max over k of |b_k ours − b_k gl| of the last written fragment, same
                  pixels: perspective ≤ bary_persp (clipped: ≤ clipped), screen-space
                  ≤ bary_screen on unclipped triangles only, both at the 99.9th percentile
A percentile gate on n values allows at most ⌈(1 − 0.999)·n⌉ values above the tolerance.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from rtgp_lab.files import write_files
from rtgp_lab.pipeline.frame import Frame, render
from rtgp_lab.pipeline.multisample import sample_prim_ids
from rtgp_lab.pipeline.rules import GL, RULES, Rules
from rtgp_lab.png import encode_png
from rtgp_lab.reference.gl import GL_SAMPLE_COUNTS, render_gl, samples_gl
from rtgp_lab.reference.tolerances import CONFORMANCE, Tolerances
from rtgp_lab.scene.model import Scene

#: Pixels listed per kind of mismatch.
MAX_EXAMPLES = 20
#: One step of the D24 depth buffer OpenGL draws into.
D24_LSB = 1.0 / ((1 << 24) - 1)

#: Colours of the diff image (name, RGB), later entries painted over earlier ones.
DIFF_COLORS: dict[str, tuple[str, tuple[int, int, int]]] = {
    "barycentrics over tolerance": ("orange", (255, 128, 0)),
    "depth over tolerance": ("cyan", (0, 255, 255)),
    "prim id mismatch": ("yellow", (255, 255, 0)),
    "coverage mismatch": ("magenta", (255, 0, 255)),
}
#: Where nothing differs the diff image shows our colour times this factor.
DIM = 0.3


@dataclass(frozen=True)
class Where:
    """A largest difference and the pixel it is at (x from the left, y from the top)."""

    value: float
    x: int
    y: int


@dataclass(frozen=True)
class Mismatch:
    """A pixel where the renderers disagree, with each one's primitive id (−1 none)."""

    x: int
    y: int
    prim_ours: int
    prim_gl: int


@dataclass(frozen=True, eq=False)
class Comparison:
    """The differences between our frame and OpenGL's (module docstring for the gates).

    Attributes:
        scene, width, height: what was drawn.
        rules: name of our rules in RULES (``custom`` for another Rules value).
        renderer: GL_RENDERER of the reference.
        tolerances: the record the gates used.
        ours, opengl: (H, W, 4) uint8 colour images.
        covered_ours, covered_gl: pixels each renderer wrote.
        coverage_mismatches: pixels covered by exactly one; ``only_ours`` + ``only_gl``.
        coverage_examples: up to MAX_EXAMPLES of them, in raster order from the top.
        prim_mismatches: pixels both cover whose last written primitive differs.
        prim_examples: up to MAX_EXAMPLES of them.
        stencil_mismatches: pixels whose stencil values differ; ``stencil_examples`` up
            to MAX_EXAMPLES of them (with each renderer's primitive id).
        compared: pixels both cover with the same primitive (depth and barycentrics).
        clipped: of those, pixels of triangles that need clipping at ±w (R3 bound).
        color_max: per channel r, g, b, a: largest |difference| in LSB over all pixels.
        color_pixels: pixels with any channel different; ``color_over`` above tolerance
            (``color`` at untextured pixels).
        textured_pixels: pixels (of either renderer) whose last written fragment is from a
            draw with a texture; ``textured_over``: of those, beyond ``texture_color``.
        depth_max, depth_p999: window depth difference, largest and 99.9th percentile over
            the compared pixels of unclipped triangles.
        depth_pixels: of those, the pixels whose depth differs at all.
        depth_steps: of those, the largest difference in D24 steps (both depths back to
            the integers of the depth buffer, round(z·(2^24 − 1))).
        depth_clipped_max, depth_clipped_p999, depth_clipped_steps: the same over the
            compared pixels of clipped triangles.
        bary_persp_max, bary_persp_p999: perspective-correct barycentrics, compared pixels of
            unclipped triangles.
        bary_screen_max, bary_screen_p999: screen-space ones, the same pixels.
        bary_clipped_max, bary_clipped_p999: perspective-correct ones, compared pixels of
            clipped triangles (the R3 bound).
        failures: one line per gate that failed; empty when within tolerance.
        within_tolerance: every gate passed (``failures`` is empty).
        diff_image: (H, W, 4) uint8 (DIFF_COLORS; colour differences in grey, brighter
            for larger ones; elsewhere our colour dimmed by DIM).
        samples: samples per pixel. Multisampled, coverage and prim ids are compared at
            every sample (a pixel mismatches when one of its samples does), colour after
            the resolve; depth and barycentrics are not compared (GL's resolve averages
            the float records), so ``compared`` is 0.
        both_cover: pixels both renderers cover (at the same samples).
    """

    scene: str
    width: int
    height: int
    rules: str
    renderer: str
    tolerances: Tolerances
    ours: np.ndarray
    opengl: np.ndarray
    covered_ours: int
    covered_gl: int
    coverage_mismatches: int
    only_ours: int
    only_gl: int
    coverage_examples: tuple[Mismatch, ...]
    prim_mismatches: int
    prim_examples: tuple[Mismatch, ...]
    compared: int
    clipped: int
    color_max: tuple[Where, Where, Where, Where]
    color_pixels: int
    color_over: int
    textured_pixels: int
    textured_over: int
    depth_max: Where
    depth_p999: float
    depth_pixels: int
    depth_steps: int
    depth_clipped_max: Where
    depth_clipped_p999: float
    depth_clipped_steps: int
    bary_persp_max: Where
    bary_persp_p999: float
    bary_screen_max: Where
    bary_screen_p999: float
    bary_clipped_max: Where
    bary_clipped_p999: float
    failures: tuple[str, ...]
    within_tolerance: bool
    diff_image: np.ndarray
    samples: int = 1
    both_cover: int = 0
    stencil_mismatches: int = 0
    stencil_examples: tuple[Mismatch, ...] = ()


def rules_name(rules: Rules) -> str:
    """The name of ``rules`` in RULES, or ``custom``."""
    return next((name for name, r in RULES.items() if r == rules), "custom")


def clipped_primitives(scene: Scene) -> np.ndarray:
    """Global ids of the triangles with a vertex outside −w ≤ x, y, z ≤ w (float64 clip).

    Independent of our pipeline's rules (OpenGL clips x and y at ±w here, no guard band);
    a non-finite vertex counts as outside.
    """
    cam = scene.camera
    ids: list[np.ndarray] = []
    base = 0
    for mesh in scene.meshes:
        p = np.asarray(mesh.positions, dtype=np.float64)
        model = np.ones((len(p), 4))
        model[:, : p.shape[1]] = p
        clip_from_model = cam.clip_from_view @ cam.view_from_world @ mesh.world_from_model
        with np.errstate(invalid="ignore", over="ignore"):
            clip = model @ clip_from_model.T
            tris = clip[np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)]
            w = tris[..., 3:4]
            inside = np.all((tris[..., :3] >= -w) & (tris[..., :3] <= w), axis=(1, 2))
        ids.append(base + np.flatnonzero(~inside))
        base += len(tris)
    return np.concatenate(ids) if ids else np.zeros(0, dtype=np.int64)


def last_written(frame: Frame) -> dict[str, np.ndarray]:
    """Barycentrics of the last fragment written at each pixel, from a ``fragments`` trace.

    Returns:
        ``p`` (perspective-correct) and ``b`` (screen-space): (H, W, 3) float64 against the
        original triangle's corners, NaN where nothing was written.
    """
    frags = frame.trace.table("fragments")
    merge = frame.trace.table("merge")
    out = {k: np.full((frame.height, frame.width, 3), np.nan) for k in ("p", "b")}
    out["piece"] = np.full((frame.height, frame.width), -1, dtype=np.int64)
    sel = np.flatnonzero(merge["written"])
    sel = sel[np.argsort(frags["frag_id"][sel], kind="stable")]  # merge order
    rows, cols = frags["row"][sel], frags["x"][sel]
    for k in ("p", "b"):
        values = np.stack([frags[f"{k}{i}"][sel] for i in range(3)], axis=1)
        out[k][rows, cols] = values  # later writes overwrite earlier ones
    out["piece"][rows, cols] = frags["piece_id"][sel]
    return out


def float32_slack(
    frame: Frame, piece: np.ndarray, conditioning: float
) -> tuple[np.ndarray, np.ndarray]:
    """How far GL's float32 barycentrics and depth may stray at each pixel, beyond the flat
    tolerances of docs/conformance.md.

    llvmpipe evaluates each interpolant as a float32 plane a0 + a_x·x + a_y·y anchored at
    the framebuffer origin. For a barycentric |a_x|, |a_y| ≤ 1/h (h the triangle's smallest
    height in pixels), so its rounding error is about ε32·((|x| + |y|)/h + 1), times up to
    w_max/w_min after the perspective division; for window depth the slope is at most
    Δz/h (Δz the depth range of the corners). Ours are float64 and exact by comparison, so
    on a sliver (h ≪ 1 px) GL's own error exceeds the flat gates; ``conditioning`` times
    these estimates is what the comparison allows on top.

    Args:
        frame: our frame with a ``primitives``-or-higher trace (the setup table).
        piece: (H, W) the piece that wrote each pixel (−1: none), from ``last_written``.
        conditioning: the multiplier of the estimates (Tolerances.conditioning).

    Returns:
        (H, W) float64 slack for barycentrics and for depth, 0 where nothing was written.
    """
    st = frame.trace.table("setup")
    x = np.stack([st[f"wx{k}"] for k in range(3)], axis=1).astype(np.float64)
    y = np.stack([st[f"wy{k}"] for k in range(3)], axis=1).astype(np.float64)
    z = np.stack([st[f"wz{k}"] for k in range(3)], axis=1).astype(np.float64)
    iw = np.abs(np.stack([st[f"iw{k}"] for k in range(3)], axis=1))
    area2 = np.abs(
        (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    )
    longest = np.max([np.hypot(x[:, a] - x[:, b], y[:, a] - y[:, b])
                      for a, b in ((0, 1), (1, 2), (2, 0))], axis=0)  # fmt: skip
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_h = np.where(area2 > 0, longest / area2, np.inf)  # 1 / smallest height
        w_ratio = iw.max(axis=1) / iw.min(axis=1)
    dz = z.max(axis=1) - z.min(axis=1)
    rows, cols = np.nonzero(piece >= 0)
    k = piece[rows, cols]
    reach = (cols + 0.5) + ((frame.height - 1 - rows) + 0.5)  # |x| + |y| of the centre
    eps = conditioning * float(np.finfo(np.float32).eps)
    bary, depth = np.zeros(piece.shape), np.zeros(piece.shape)
    bary[rows, cols] = eps * (reach * inv_h[k] + 1.0) * w_ratio[k]
    depth[rows, cols] = eps * (reach * inv_h[k] * dz[k] + 1.0)
    return bary, depth


def _largest(diff: np.ndarray, mask: np.ndarray) -> Where:
    """The largest value of ``diff`` inside ``mask`` and where it is (0 at (0, 0) if none)."""
    if not mask.any():
        return Where(0.0, 0, 0)
    masked = np.where(mask, diff, -np.inf)
    row, col = np.unravel_index(int(np.argmax(masked)), masked.shape)
    return Where(float(masked[row, col]), int(col), int(row))


def _d24(depth: np.ndarray) -> np.ndarray:
    """Float window depth back to the integer of a D24 buffer."""
    return np.rint(depth.astype(np.float64) / D24_LSB).astype(np.int64)


def _quantile(values: np.ndarray, q: float) -> float:
    return float(np.quantile(values, q)) if values.size else 0.0


def _over_quantile(values: np.ndarray, tol: float, q: float) -> int:
    """How many values exceed ``tol`` beyond the ⌈(1 − q)·n⌉ the percentile gate allows."""
    allowed = int(np.ceil((1.0 - q) * values.size))
    return max(0, int((values > tol).sum()) - allowed)


def _examples(mask: np.ndarray, ours: np.ndarray, gl: np.ndarray) -> tuple[Mismatch, ...]:
    rows, cols = np.nonzero(mask)
    return tuple(
        Mismatch(int(c), int(r), int(ours[r, c]), int(gl[r, c]))
        for r, c in zip(rows[:MAX_EXAMPLES], cols[:MAX_EXAMPLES], strict=True)
    )


def compare(
    scene: Scene,
    width: int,
    height: int,
    rules: Rules | str = GL,
    tolerances: Tolerances = CONFORMANCE,
    samples: int = 1,
    centroid: bool = False,
) -> Comparison:
    """Draw ``scene`` with our pipeline (``rules``) and with OpenGL, and compare the frames.

    Args:
        scene: the frame to draw (at most MAX_LIGHTS lights, see reference/gl.py).
        width, height: frame size in pixels.
        rules: our rasterization rules, a Rules value or a name in RULES.
        tolerances: the gates (default CONFORMANCE).
        samples: samples per pixel, 1 or 4 (llvmpipe's counts, GL_SAMPLE_COUNTS).
        centroid: centroid interpolation on both sides (multisampled frames).

    Raises:
        KeyError: ``rules`` is a name not in RULES.
        ValueError: a sample count llvmpipe does not have.
        GLUnavailable: no llvmpipe context.
    """
    if isinstance(rules, str):
        if rules not in RULES:
            raise KeyError(f"rules {rules!r}: expected one of {', '.join(RULES)}")
        rules = RULES[rules]
    tol = tolerances
    if samples not in GL_SAMPLE_COUNTS:
        raise ValueError(f"compare: samples must be one of "
                         f"{', '.join(map(str, GL_SAMPLE_COUNTS))}, got {samples!r}")  # fmt: skip
    frame = render(scene, width, height, trace="fragments", rules=rules, samples=samples,
                   centroid=centroid)  # fmt: skip
    gl = render_gl(scene, width, height, fragments=True, samples=samples, centroid=centroid)
    assert gl.prim_id is not None and gl.bary_persp is not None and gl.bary_screen is not None
    failures: list[str] = []

    # Coverage and primitive ids (exact), at every sample.
    if samples == 1:
        ours_s, gl_s = frame.prim_id.astype(np.int64)[..., None], gl.prim_id[..., None]
    else:
        ours_s = sample_prim_ids(frame.trace, samples)
        gl_s = samples_gl(scene, width, height, samples).astype(np.int64)
    ours_id, gl_id = ours_s.max(axis=-1), gl_s.astype(np.int64).max(axis=-1)
    ours_cov, gl_cov = ours_id >= 0, gl_id >= 0
    cov_bad = ((ours_s >= 0) != (gl_s >= 0)).any(axis=-1)
    both = ours_cov & gl_cov & ~cov_bad
    prim_bad = both & (ours_s != gl_s).any(axis=-1)
    same = both & ~prim_bad & (samples == 1)
    clipped = same & np.isin(gl_id, clipped_primitives(scene))
    plain = same & ~clipped
    n_cov, n_prim = int(cov_bad.sum()), int(prim_bad.sum())
    if n_cov:
        failures.append(f"coverage: {n_cov} pixels covered by only one renderer")
    if n_prim:
        failures.append(f"prim ids: {n_prim} pixels with a different last primitive")

    # Stencil at every pixel (exact: the stencil ops are integer arithmetic).
    stencil_bad = frame.stencil != gl.stencil
    if n_stencil := int(stencil_bad.sum()):
        failures.append(f"stencil: {n_stencil} pixels with a different stencil value")

    # Colour at every pixel.
    cdiff = np.abs(frame.color.astype(np.int64) - gl.color.astype(np.int64))
    everywhere = np.ones(cdiff.shape[:2], dtype=bool)
    color_max = tuple(_largest(cdiff[..., k].astype(np.float64), everywhere) for k in range(4))
    cmax = cdiff.max(axis=-1)
    textured = _textured_pixels(scene, ours_id) | _textured_pixels(scene, gl_id)
    color_over = int((~textured & (cmax > tol.color)).sum())
    if color_over:
        failures.append(f"colour: {color_over} pixels differ by more than {tol.color} LSB")
    n_tex = int(textured.sum())
    textured_over = int((textured & (cmax > tol.texture_color)).sum())
    if textured_over > (1.0 - tol.texture_quantile) * n_tex:
        failures.append(
            f"textured colour: {textured_over} of {n_tex} pixels differ by more than "
            f"{tol.texture_color} LSB (at most {1.0 - tol.texture_quantile:.0%} may)"
        )

    # Depth where both drew the same primitive (GL's float32 error on thin triangles off
    # first; the report shows the raw differences).
    bary = last_written(frame)
    slack, depth_slack = float32_slack(frame, bary["piece"], tol.conditioning)
    ddiff = np.abs(frame.depth.astype(np.float64) - gl.depth.astype(np.float64))
    steps = np.abs(_d24(frame.depth) - _d24(gl.depth))
    depth_bad = plain & (ddiff - depth_slack > tol.depth)
    if depth_bad.any():
        failures.append(
            f"depth: {int(depth_bad.sum())} pixels of unclipped triangles beyond {tol.depth:g}"
        )
    if (over := _over_quantile(ddiff[clipped], tol.clipped, tol.quantile)) > 0:
        failures.append(
            f"depth of clipped triangles: {over} pixels too many beyond {tol.clipped:g}"
        )

    # Barycentrics of the last written fragment, same pixels.
    with np.errstate(invalid="ignore"):
        ep = np.abs(bary["p"] - gl.bary_persp.astype(np.float64)).max(axis=-1)
        eb = np.abs(bary["b"] - gl.bary_screen.astype(np.float64)).max(axis=-1)
    missing = same & np.isnan(ep)
    if missing.any():
        failures.append(f"{int(missing.sum())} covered pixels have no written fragment of ours")
    ep, eb = np.nan_to_num(ep, nan=np.inf), np.nan_to_num(eb, nan=np.inf)
    # GL's float32 error on thin triangles comes off the measured differences first.
    # (The report shows the raw differences; the gates judge what is left.)
    gp, gb = np.maximum(ep - slack, 0.0), np.maximum(eb - slack, 0.0)
    bary_masks = (
        ("perspective barycentrics", gp, plain, tol.bary_persp),
        ("screen-space barycentrics", gb, plain, tol.bary_screen),
        ("perspective barycentrics of clipped triangles", gp, clipped, tol.clipped),
    )
    bary_bad = np.zeros_like(same)
    for what, err, mask, limit in bary_masks:
        if (over := _over_quantile(err[mask], limit, tol.quantile)) > 0:
            failures.append(f"{what}: {over} pixels too many beyond {limit:g}")
            bary_bad |= mask & (err > limit)

    diff = _diff_image(
        frame.color,
        cmax,
        cov_bad,
        prim_bad,
        depth_bad | (clipped & (ddiff > tol.clipped)),
        bary_bad,
    )
    return Comparison(
        scene=scene.name,
        width=width,
        height=height,
        rules=rules_name(rules),
        renderer=gl.renderer,
        tolerances=tol,
        ours=frame.color,
        opengl=gl.color,
        covered_ours=int(ours_cov.sum()),
        covered_gl=int(gl_cov.sum()),
        coverage_mismatches=n_cov,
        only_ours=int((ours_cov & ~gl_cov).sum()),
        only_gl=int((gl_cov & ~ours_cov).sum()),
        coverage_examples=_examples(cov_bad, ours_id, gl_id),
        prim_mismatches=n_prim,
        prim_examples=_examples(prim_bad, ours_id, gl_id),
        compared=int(same.sum()),
        clipped=int(clipped.sum()),
        color_max=color_max,  # type: ignore[arg-type]
        color_pixels=int((cmax > 0).sum()),
        color_over=color_over,
        textured_pixels=n_tex,
        textured_over=textured_over,
        depth_max=_largest(ddiff, plain),
        depth_p999=_quantile(ddiff[plain], tol.quantile),
        depth_pixels=int((plain & (ddiff > 0)).sum()),
        depth_steps=int(steps[plain].max(initial=0)),
        depth_clipped_max=_largest(ddiff, clipped),
        depth_clipped_p999=_quantile(ddiff[clipped], tol.quantile),
        depth_clipped_steps=int(steps[clipped].max(initial=0)),
        bary_persp_max=_largest(ep, plain),
        bary_persp_p999=_quantile(ep[plain], tol.quantile),
        bary_screen_max=_largest(eb, plain),
        bary_screen_p999=_quantile(eb[plain], tol.quantile),
        bary_clipped_max=_largest(ep, clipped),
        bary_clipped_p999=_quantile(ep[clipped], tol.quantile),
        failures=tuple(failures),
        within_tolerance=not failures,
        diff_image=diff,
        samples=samples,
        both_cover=int(both.sum()),
        stencil_mismatches=n_stencil,
        stencil_examples=_examples(stencil_bad, ours_id, gl_id),
    )


def _textured_pixels(scene: Scene, prim_id: np.ndarray) -> np.ndarray:
    """(H, W) bool: the pixel's primitive (−1: none) belongs to a draw with a texture."""
    counts = np.array([len(m.indices) for m in scene.meshes], dtype=np.int64)
    has_texture = np.array([m.material.texture is not None for m in scene.meshes] + [False])
    draw = np.searchsorted(np.cumsum(counts), prim_id, side="right")
    return (prim_id >= 0) & has_texture[np.minimum(draw, len(counts))]


def _diff_image(
    ours: np.ndarray,
    color_diff: np.ndarray,
    coverage: np.ndarray,
    prim: np.ndarray,
    depth: np.ndarray,
    bary: np.ndarray,
) -> np.ndarray:
    """(H, W, 4) uint8: our colour dimmed, colour differences in grey, then DIFF_COLORS."""
    img = np.empty_like(ours)
    img[..., :3] = (ours[..., :3].astype(np.float64) * DIM).astype(np.uint8)
    img[..., 3] = 255
    img[bary, :3] = DIFF_COLORS["barycentrics over tolerance"][1]
    differs = color_diff > 0
    if differs.any():
        # On a fixed log scale, not relative to the largest difference (which made a 1-LSB
        # difference white when it was the largest): 1 LSB is 102, 15 LSB 168, 255 white.
        grey = np.minimum(80.0 + 175.0 * np.log2(1.0 + color_diff.astype(np.float64)) / 8.0, 255)
        img[differs, :3] = np.round(grey[differs]).astype(np.uint8)[:, None]
    img[depth, :3] = DIFF_COLORS["depth over tolerance"][1]
    img[prim, :3] = DIFF_COLORS["prim id mismatch"][1]
    img[coverage, :3] = DIFF_COLORS["coverage mismatch"][1]
    return img


def write_images(cmp: Comparison, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write ours.png, opengl.png and diff.png into ``out_dir`` (created if needed).

    All three or none (``rtgp_lab.files.write_files``): the folder never holds a partial
    set.

    Returns:
        The three paths written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    images = {"ours.png": cmp.ours, "opengl.png": cmp.opengl, "diff.png": cmp.diff_image}
    return write_files(out, {name: partial(encode_png, image) for name, image in images.items()})
