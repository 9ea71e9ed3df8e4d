"""Deferred shading: the geometry pass keeps, per pixel, the inputs of the last fragment
written there (the G-buffer); the lighting pass shades each of those pixels once per light.

    geometry pass   every draw rasterized, tested and merged as in the forward frame; a
                    BRDF draw (pipeline/lighting.py) writes its base colour and leaves its
                    shading for later: G-buffer = (albedo, normal, world position, depth,
                    draw id = material id) of the last fragment written per pixel
    lighting pass   colour = shade_brdf(G-buffer) per pixel, unorm8, into the colour buffer

The equations are the forward frame's, on the same inputs, point by point, so the opaque
image is the forward one bit for bit (tests/test_deferred.py). The costs: forward shades
every fragment of a BRDF draw (depth-test losers and overdraw included) once per light
sample, O(fragments·lights); deferred shades each covered pixel once, O(resolution·lights).
Blending needs the shaded colour of what lies below at merge time, so a deferred frame takes
opaque scenes only (``check_deferred``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline import merge as mg
from rtgp_lab.pipeline.lighting import LightingSamples, shade_brdf
from rtgp_lab.pipeline.texturing import samples_table
from rtgp_lab.scene.model import Scene


@dataclass(frozen=True, eq=False)
class GBuffer:
    """The G-buffer as one row per pixel a BRDF draw wrote last (P pixels, by pixel index).

    Attributes:
        width: the frame's width (pixel = y·width + x, window y up).
        pixel: (P,) int64 window pixel index.
        frag_id: (P,) int64 the fragment's id.
        prim_id: (P,) int64 its triangle.
        draw_id: (P,) int64 the draw, whose material is the pixel's material.
        albedo: (P, 4) float64 base colour (vertex colour · texel).
        normal: (P, 3) float64 interpolated world normal (not renormalized).
        position: (P, 3) float64 interpolated world position.
        depth: (P,) float32 window depth.
    """

    width: int
    pixel: np.ndarray
    frag_id: np.ndarray
    prim_id: np.ndarray
    draw_id: np.ndarray
    albedo: np.ndarray
    normal: np.ndarray
    position: np.ndarray
    depth: np.ndarray

    @property
    def x(self) -> np.ndarray:
        return self.pixel % self.width

    @property
    def y(self) -> np.ndarray:
        return self.pixel // self.width

    def images(self, height: int) -> dict[str, np.ndarray]:
        """Each attachment as an (H, W, k) image, row 0 the top; NaN (draw −1) elsewhere."""
        out: dict[str, np.ndarray] = {}
        rows, cols = height - 1 - self.y, self.x
        for name in ("albedo", "normal", "position", "depth", "draw_id"):
            a = getattr(self, name).astype(np.float64)
            a = a[:, None] if a.ndim == 1 else a
            fill = -1.0 if name == "draw_id" else np.nan
            image = np.full((height, self.width, a.shape[1]), fill)
            image[rows, cols] = a
            out[name] = image
        return out


class GBufferBuilder:
    """The geometry pass's dense attachments (one slot per pixel), updated run by run of
    the recording driver with each run's last written fragments (``update``)."""

    def __init__(self, width: int, height: int) -> None:
        n = width * height
        self.width = width
        self.draw_id = np.full(n, -1, dtype=np.int64)  # −1: not a BRDF draw's pixel
        self.frag_id = np.zeros(n, dtype=np.int64)
        self.prim_id = np.zeros(n, dtype=np.int64)
        self.albedo = np.zeros((n, 4))
        self.normal = np.zeros((n, 3))
        self.position = np.zeros((n, 3))
        self.depth = np.zeros(n, dtype=np.float32)

    def update(self, pixel, written, deferred, draw_of_frag, frag_id, prim_id, color, normal,
               position, z) -> None:  # fmt: skip
        """A run merged: its last written fragment per pixel replaces what the pixel held
        (a fragment of a draw that is not ``deferred`` clears the pixel)."""
        pixels, frag = last_written(pixel, written)
        keep = deferred[frag]
        self.draw_id[pixels[~keep]] = -1
        p, f = pixels[keep], frag[keep]
        self.draw_id[p] = draw_of_frag[f]
        self.frag_id[p], self.prim_id[p], self.depth[p] = frag_id[f], prim_id[f], z[f]
        self.albedo[p], self.normal[p], self.position[p] = color[f], normal[f], position[f]

    def build(self) -> GBuffer:
        p = np.flatnonzero(self.draw_id >= 0)
        return GBuffer(self.width, p, self.frag_id[p], self.prim_id[p], self.draw_id[p],
                       self.albedo[p], self.normal[p], self.position[p], self.depth[p])  # fmt: skip


def check_deferred(scene: Scene) -> str | None:
    """Why ``scene`` cannot be shaded deferred (a blending or environment-mapped draw),
    or None."""
    for d, mesh in enumerate(scene.meshes):
        if mesh.material.environment is not None:  # mixed after the forward shading
            return (f"deferred shading does not mix environment maps: mesh {mesh.name!r} "
                    "has one; render it forward")  # fmt: skip
        if scene.draw_state(d).blend != "none":
            return (f"deferred shading takes opaque scenes: mesh {mesh.name!r} blends "
                    f"({scene.draw_state(d).blend}); render it forward")  # fmt: skip
    return None


def last_written(pixel: np.ndarray, written: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(pixels, the index of the last fragment written to each), fragments in merge order."""
    order = np.flatnonzero(written)[::-1]
    pixels, first = np.unique(pixel[order], return_index=True)
    return pixels, order[first]


def lighting_pass(
    scene: Scene, modes: list[str], g: GBuffer, back: np.ndarray, record: bool
) -> tuple[list[tuple[np.ndarray, int, LightingSamples, np.ndarray]], int]:
    """Shade every G-buffer pixel with its draw's material and write it into ``back``
    (the (W·H, 4) uint8 colour buffer); the lighting records (G-buffer rows, draw,
    samples, helpers: ``texturing.samples_table`` takes the G-buffer for the fragments)
    and the number of BRDF evaluations."""
    eye = scene.camera.eye
    records: list[tuple[np.ndarray, int, LightingSamples, np.ndarray]] = []
    evaluations = 0
    for draw_id in np.unique(g.draw_id):
        at = np.flatnonzero(g.draw_id == draw_id)
        d = int(draw_id)
        rgba, lit, n = shade_brdf(scene.meshes[d].material, modes[d], g.albedo[at],
                                  g.normal[at], g.position[at], scene.lights, eye,
                                  record)  # fmt: skip
        back[g.pixel[at]] = mg.to_unorm8(rgba)
        evaluations += n
        records.extend((at, d, r, np.zeros(len(at))) for _, r in lit)
    return records, evaluations


@dataclass(frozen=True)
class _Rows:
    """The G-buffer's rows as the fragments ``samples_table`` reads (frag_id: row)."""

    frag_id: np.ndarray
    prim_id: np.ndarray
    x: np.ndarray
    y: np.ndarray


def deferred_table(
    records: list[tuple[np.ndarray, int, LightingSamples, np.ndarray]],
    g: GBuffer,
    height: int,
    roi: tuple[int, int, int, int] | None,
    prim_filter: tuple[int, ...] | None,
) -> dict[str, np.ndarray]:
    """The lighting table of a deferred frame: one row per G-buffer pixel and light
    sample, ROI / prims applied, frag_id the pixel's fragment."""
    rows = _Rows(np.arange(len(g.pixel)), g.prim_id, g.x, g.y)
    table = samples_table(records, rows, height, roi, prim_filter)
    table["frag_id"] = g.frag_id[table["frag_id"]]
    return table
