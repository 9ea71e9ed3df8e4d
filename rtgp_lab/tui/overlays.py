"""What the framebuffer view shows: the frame so far under one of the OVERLAYS.

    colour      the colour buffer
    depth       the depth buffer, near bright, far dark; untouched pixels navy
    triangle    the id of the last triangle written, one hue per triangle
    overdraw    colour writes per pixel: 0 black, 1 blue, 2 green, 3 yellow, 4+ red
    depth fail  depth-test failures in red over the dimmed colour
    culled      triangles removed by the facing test, magenta over the dimmed colour
    clipped     pieces of clipped triangles, outlined yellow, their new vertices cyan
    λ level     the λ' of the textured fragment written last: one colour per integer level
                (texture/patterns.LEVEL_RGB), blended towards the next by frac(λ'); λ' is
                clamped to the texture's last level q (what a full chain can read);
                magnified (λ' ≤ 0) white; untextured pixels the colour dimmed to a fifth
    filter width  a procedural pattern's filter width (pattern units per pixel, fwidth of
                its coordinate) of the fragment written last, by pixels per pattern cell:
                ≥ 16 blue, ≥ 4 green, ≥ 2 yellow, under 2 red (an unfiltered pattern
                aliases there); other pixels the colour dimmed to a fifth

A deferred frame's trace (``rtgp render --deferred``) adds its G-buffer's attachments, each
of the fragment the pixel holds at the step cursor when it belongs to a BRDF draw (the
lighting pass's inputs; other pixels navy):

    g albedo    the base colour ρ the geometry pass wrote (its ``color`` column)
    g normal    the (perturbed) normal n the lighting pass read, rgb = (n + 1)/2 (navy
                where the fragment was overwritten later: the trace has no lighting rows
                for it)
    g depth     the window depth z, near bright, far dark
    g material  the draw id (= material), one hue per draw

Before the first fragment (the geometry segments of the step timeline) the view draws what
the stages made so far instead: shaded vertices as dots, assembled triangles and set-up
pieces as outlines coloured by what became of them.

Images: (H, W, 3) uint8, row 0 at the top; internally flat (H·W, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.texture.patterns import LEVEL_RGB, level_rgb
from rtgp_lab.tui import wire
from rtgp_lab.tui.buildup import FrameBuildup
from rtgp_lab.tui.data import DECISIONS, FrameData

OVERLAYS: tuple[str, ...] = (
    "colour",
    "depth",
    "triangle",
    "overdraw",
    "depth fail",
    "culled",
    "clipped",
    "λ level",
    "filter width",
)
#: The overlays of a deferred frame's G-buffer (module docstring).
GBUFFER_OVERLAYS: tuple[str, ...] = ("g albedo", "g normal", "g depth", "g material")
#: What G-buffer overlays paint where the pixel holds no BRDF draw's fragment.
NO_GBUFFER_RGB = (10, 10, 50)
#: The filter width overlay's colours and the widths that start them (module docstring).
WIDTH_RGB = np.array([[50, 110, 230], [70, 190, 70], [235, 215, 40], [230, 40, 40]],
                     dtype=np.uint8)  # fmt: skip
WIDTH_EDGES = (1 / 16, 1 / 4, 1 / 2)
#: The λ level overlay's colour for magnified pixels (λ' ≤ 0).
MAGNIFIED_RGB = (225, 225, 235)

_DECISION_RGB: dict[str, tuple[int, int, int]] = {
    "raster": (220, 220, 220),
    "culled": (220, 60, 220),
    "eye-cull": (220, 60, 220),
    "rejected": (110, 110, 110),
    "non-finite": (110, 110, 110),
    "degenerate": (110, 110, 110),
    "off-screen": (80, 120, 220),
    "clipped away": (110, 110, 110),
}
_CLIPPED_RGB = (240, 210, 40)
_PIECE_RGB = {0: (60, 220, 90), 1: (220, 60, 220), 2: (110, 110, 110), 3: (80, 120, 220)}
_HEAT = np.array(
    [[0, 0, 0], [40, 70, 200], [40, 190, 80], [230, 210, 40], [230, 50, 40]], dtype=np.uint8
)
Legend = list[tuple[str, tuple[int, int, int] | None]]


def _rgb(c: np.ndarray) -> tuple[int, int, int]:
    return int(c[0]), int(c[1]), int(c[2])


#: A line under the framebuffer for each overlay (λ level's is made per frame).
_LEGENDS: dict[str, Legend] = {
    "colour": [("the colour buffer as the step cursor left it", None)],
    "depth": [("near", (255, 255, 255)), ("far", (55, 55, 55)), ("untouched", (10, 10, 50))],
    "triangle": [("one hue per id of the last triangle written; black: none", None)],
    "overdraw": [("colour writes", None)]
    + [(n, _rgb(_HEAT[k])) for k, n in enumerate(("0", "1", "2", "3", "4+"))],
    "depth fail": [("depth-test failures", None), ("1", (185, 30, 30)), ("2", (220, 30, 30)),
                   ("3+", (255, 30, 30)), ("over the dimmed colour", None)],
    "culled": [("removed by a facing test", (230, 60, 230)), ("over the dimmed colour", None)],
    "clipped": [("pieces of clipped triangles", (240, 210, 40)),
                ("vertices the clipper made", (60, 230, 240))],
    "g albedo": [("the G-buffer's base colour ρ", None), ("not a BRDF pixel", NO_GBUFFER_RGB)],
    "g normal": [("rgb = (n + 1)/2 of the lit normal", None),
                 ("not lit / not a BRDF pixel", NO_GBUFFER_RGB)],
    "g depth": [("near", (255, 255, 255)), ("far", (55, 55, 55)),
                ("not a BRDF pixel", NO_GBUFFER_RGB)],
    "g material": [("one hue per draw id (material)", None),
                   ("not a BRDF pixel", NO_GBUFFER_RGB)],
    "filter width": [("pixels per pattern cell", None), ("≥16", (50, 110, 230)),
                     ("≥4", (70, 190, 70)), ("≥2", (235, 215, 40)),
                     ("<2: aliases unfiltered", (230, 40, 40))],
}  # fmt: skip


def prim_palette(prim: np.ndarray) -> np.ndarray:
    """(n,) triangle ids -> (n, 3) uint8: a golden-ratio hue per id, black for −1."""
    h = (prim.astype(np.float64) * 0.6180339887) % 1.0
    k = (np.array([5.0, 3.0, 1.0]) + h[:, None] * 6.0) % 6.0
    rgb = 0.95 - 0.95 * 0.6 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    out = (rgb * 255).astype(np.uint8)
    out[prim < 0] = 0
    return out


class GeometryLayer:
    """Dots and outlines of the geometry stages, precomputed once per frame."""

    def __init__(self, data: FrameData):
        w, h = data.width, data.height
        self.width, self.height = w, h
        v, p, s = (data.tables[n] for n in ("vertices", "primitives", "setup"))
        front = v["clip_w"] > 0
        xy = np.stack([v["window_x"], v["window_y"]], axis=1)
        self.vertex_pix = np.where(front, wire.point_pixels(xy, w, h), -1)
        # Triangles: corners in window space where all three are in front of the eye.
        ids = np.stack([p[f"v{k}"] for k in range(3)], axis=1)
        corners = xy[ids] if len(ids) else np.zeros((0, 3, 2))
        drawable = front[ids].all(axis=1) if len(ids) else np.zeros(0, dtype=bool)
        corners = np.where(drawable[:, None, None], corners, np.nan)
        self.prim_pix, self.prim_off = wire.outlines(corners, w, h)
        self.prim_rgb = np.array(
            [_DECISION_RGB[DECISIONS[d]] for d in p["decision"]], dtype=np.uint8
        ).reshape(-1, 3)
        self.prim_rgb[p["status"] == 1] = _CLIPPED_RGB
        pc = np.stack(
            [np.stack([s[f"wx{k}"], s[f"wy{k}"]], axis=1) for k in range(3)], axis=1
        ).astype(np.float64)
        self.piece_corners = pc
        self.piece_pix, self.piece_off = wire.outlines(pc, w, h)
        self.piece_rgb = np.array(
            [_PIECE_RGB.get(int(c), (110, 110, 110)) for c in s["status"]], dtype=np.uint8
        ).reshape(-1, 3)
        self._data = data
        self._culled: np.ndarray | None = None
        self._clipped: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def _draw(self, img: np.ndarray, pix: np.ndarray, off: np.ndarray, rgb: np.ndarray, n: int):
        end = int(off[n])
        owner = np.repeat(np.arange(n), np.diff(off[: n + 1]))
        img[pix[:end]] = rgb[owner]

    def image(self, base: np.ndarray, vertices: int, prims: int, pieces: int) -> np.ndarray:
        """Flat (H·W, 3): ``base`` dimmed with the first vertices, triangles and pieces."""
        img = (base.astype(np.uint16) * 2 // 5).astype(np.uint8)
        if prims:
            self._draw(img, self.prim_pix, self.prim_off, self.prim_rgb, prims)
        if pieces:
            self._draw(img, self.piece_pix, self.piece_off, self.piece_rgb, pieces)
        dots = self.vertex_pix[:vertices]
        img[dots[dots >= 0]] = (255, 255, 255)
        return img

    def culled_mask(self) -> np.ndarray:
        """Flat mask of the pixels covered by triangles the facing tests removed."""
        if self._culled is None:
            d = self._data
            s, p, v = d.tables["setup"], d.tables["primitives"], d.tables["vertices"]
            culled = self.piece_corners[s["status"] == 1]
            eye = np.flatnonzero(p["status"] == 4)
            ids = np.stack([p[f"v{k}"][eye] for k in range(3)], axis=1)
            xy = np.stack([v["window_x"], v["window_y"]], axis=1)
            tris = np.concatenate([culled, xy[ids].reshape(-1, 3, 2)]) if len(ids) else culled
            self._culled = wire.fill_triangles(tris, self.width, self.height)
        return self._culled

    def clipped_marks(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(outline pixels of pieces of clipped triangles, pixels of the clip-made vertices,
        flat mask of the fragments of clipped triangles)."""
        if self._clipped is None:
            d = self._data
            s, p, cv = d.tables["setup"], d.tables["primitives"], d.tables["clip_vertices"]
            clipped = p["status"][s["prim_id"]] == 1 if len(s["prim_id"]) else np.zeros(0, bool)
            pix, _ = wire.outlines(self.piece_corners[clipped], self.width, self.height)
            new = (cv["vertex_id"] < 0) & (cv["clip_w"] > 0)
            w = cv["clip_w"][new].astype(np.float64)
            ndc = np.stack([cv["clip_x"][new], cv["clip_y"][new]], axis=1) / w[:, None]
            xy = (ndc + 1.0) * 0.5 * np.array([self.width, self.height])
            dots = wire.point_pixels(xy, self.width, self.height)
            f = d.tables["fragments"]
            fmask = p["status"][f["prim_id"]] == 1 if len(f["prim_id"]) else np.zeros(0, bool)
            area = np.zeros(self.width * self.height, dtype=bool)
            area[((self.height - 1 - f["y"][fmask]) * self.width + f["x"][fmask]).astype(int)] = (
                True
            )
            self._clipped = (pix, dots[dots >= 0], area)
        return self._clipped


class OverlayPainter:
    """Composes the image the framebuffer view shows for a mode and a buildup state."""

    def __init__(self, data: FrameData, buildup: FrameBuildup, geometry: GeometryLayer):
        self.buildup = buildup
        self.geometry = geometry
        d = buildup.depth_after[buildup.written] if buildup.n else np.zeros(0)
        self.depth_range = (float(d.min()), float(d.max())) if len(d) else (0.0, 1.0)
        self.clear_rgb = np.array(data.clear_rgba8[:3], dtype=np.uint8)
        self.palette = prim_palette(np.arange(data.n_rows("primitives")))
        self.lam = fragment_lods(data)
        self._lod_rgb: np.ndarray | None = None
        self._marks: list[tuple[np.ndarray, tuple[int, int, int]]] | None = None
        self.widths = fragment_widths(data)
        self.gbuffer = gbuffer_columns(data) if is_deferred(data) else None
        #: The overlays this frame has: a deferred one's G-buffer attachments too.
        self.modes = OVERLAYS + (GBUFFER_OVERLAYS if self.gbuffer is not None else ())

    def lod_rgb(self) -> np.ndarray:
        """(F, 3) uint8 λ level colour of every fragment (computed once, on first use)."""
        if self._lod_rgb is None:
            rgb = np.zeros((len(self.lam), 3), dtype=np.uint8)
            textured = np.isfinite(self.lam)
            rgb[textured] = lod_colours(self.lam[textured])
            self._lod_rgb = rgb
        return self._lod_rgb

    def legend(self, mode: str) -> list[tuple[str, tuple[int, int, int] | None]]:
        """The legend of overlay ``mode``: (label, swatch colour or None for plain text)."""
        if mode == "λ level":
            finite = self.lam[np.isfinite(self.lam)]
            last = int(np.floor(finite.max())) if len(finite) and finite.max() > 0 else 0
            levels = [(str(k), level_rgb(k)) for k in range(last + 1)]
            return [("λ'", None), ("mag", MAGNIFIED_RGB), *levels, ("blend by frac(λ')", None)]
        return _LEGENDS.get(mode, [])

    def paint(self, mode: str, geometry: tuple[int, int, int] | None) -> np.ndarray:
        """(H, W, 3) uint8 for ``mode``; ``geometry`` = (vertices, triangles, pieces) done
        while no fragment is merged yet (None once fragments are)."""
        b = self.buildup
        if geometry is not None:
            base = np.tile(self.clear_rgb, (b.width * b.height, 1))
            img = self.geometry.image(base, *geometry)
        else:
            img = self._fragment_mode(mode)
        if mode == "culled":
            img = _tint(img, self.geometry.culled_mask(), (230, 60, 230))
        elif mode == "clipped":
            outline, dots, area = self.geometry.clipped_marks()
            img = _tint(img, area, (240, 210, 40), 0.3)
            img[outline] = (240, 210, 40)
            img[dots] = (60, 230, 240)
        return img.reshape(b.height, b.width, 3)

    def marks(self, mode: str) -> list[tuple[np.ndarray, tuple[int, int, int]]]:
        """The overlay's thin markers, (flat bool mask, legend colour) each: the framebuffer
        view draws them after shrinking the picture (a marker pixel marks the whole
        terminal pixel over it), so their colours match the legend at any zoom."""
        if mode != "clipped":
            return []
        if self._marks is None:
            outline, dots, _ = self.geometry.clipped_marks()
            n = self.buildup.width * self.buildup.height
            line, dot = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
            line[outline] = True
            dot[dots] = True
            self._marks = [(line, (240, 210, 40)), (dot, (60, 230, 240))]
        return self._marks

    def _fragment_mode(self, mode: str) -> np.ndarray:
        b = self.buildup
        color = b.color[:, :3]
        if mode == "depth":
            lo, hi = self.depth_range
            t = np.clip((b.depth - lo) / max(hi - lo, 1e-12), 0.0, 1.0)
            grey = (255 - 200 * t).astype(np.uint8)
            img = np.repeat(grey[:, None], 3, axis=1)
            img[b.depth >= b.clear_depth] = (10, 10, 50)
            return img
        if mode == "triangle":
            img = self.palette[np.maximum(b.prim, 0)] if len(self.palette) else color * 0
            img[b.prim < 0] = 0
            return img
        if mode == "overdraw":
            return _HEAT[np.minimum(b.overdraw, len(_HEAT) - 1)]
        if mode == "depth fail":
            img = (color.astype(np.uint16) * 3 // 10).astype(np.uint8)
            f = b.fails > 0
            level = np.minimum(b.fails[f], 3).astype(np.uint16)
            img[f] = np.stack([150 + 35 * level, 30 + 0 * level, 30 + 0 * level], axis=1).astype(
                np.uint8
            )
            return img
        if mode in ("culled", "clipped"):
            return (color.astype(np.uint16) * 2 // 5).astype(np.uint8)
        if mode == "λ level":
            return self._lod(color)
        if mode == "filter width":
            return self._width(color)
        if mode in GBUFFER_OVERLAYS:
            return self._gbuffer(mode)
        return color.copy()

    def _gbuffer(self, mode: str) -> np.ndarray:
        """A G-buffer attachment's picture (module docstring), flat (H·W, 3)."""
        b, g = self.buildup, self.gbuffer
        img = np.tile(np.array(NO_GBUFFER_RGB, dtype=np.uint8), (b.width * b.height, 1))
        if g is None:
            return img
        pixels = np.flatnonzero(b.frag >= 0)
        frags = b.frag[pixels]
        keep = g.deferred[frags]
        pixels, frags = pixels[keep], frags[keep]
        if mode == "g albedo":
            img[pixels] = np.rint(np.clip(g.albedo[frags], 0.0, 1.0) * 255.0).astype(np.uint8)
        elif mode == "g normal":
            n = g.normal[frags]
            lit = np.isfinite(n[:, 0])
            img[pixels[lit]] = np.rint((n[lit] + 1.0) * 127.5).clip(0, 255).astype(np.uint8)
        elif mode == "g depth":
            z = g.depth[frags]
            lo, hi = g.depth_range
            t = np.clip((z - lo) / max(hi - lo, 1e-12), 0.0, 1.0)
            img[pixels] = np.repeat((255 - 200 * t).astype(np.uint8)[:, None], 3, axis=1)
        else:
            img[pixels] = prim_palette(g.draw[frags])
        return img

    def _width(self, color: np.ndarray) -> np.ndarray:
        """The filter width picture (module docstring), flat (H·W, 3)."""
        b = self.buildup
        img = (color // 5).astype(np.uint8)
        pixels = np.flatnonzero(b.frag >= 0)
        w = self.widths[b.frag[pixels]]
        shown = np.isfinite(w)
        img[pixels[shown]] = WIDTH_RGB[np.searchsorted(WIDTH_EDGES, w[shown], side="right")]
        return img

    def _lod(self, color: np.ndarray) -> np.ndarray:
        """The λ level picture (module docstring), flat (H·W, 3)."""
        b = self.buildup
        img = (color // 5).astype(np.uint8)
        pixels = np.flatnonzero(b.frag >= 0)
        frags = b.frag[pixels]
        textured = np.isfinite(self.lam[frags])
        img[pixels[textured]] = self.lod_rgb()[frags[textured]]
        return img


def fragment_lods(data: FrameData) -> np.ndarray:
    """(F,) λ' of every fragment clamped to its texture's last level; NaN where untextured."""
    f, ts = data.tables["fragments"], data.tables["texture_samples"]
    last = np.zeros(len(data.scene.meshes))
    for d in range(len(last)):
        mt = data.draw_texture(d)
        last[d] = mt.texture.n_levels - 1 if mt is not None else 0
    lam = np.full(len(f["frag_id"]), np.nan)
    lam[ts["frag_id"]] = np.minimum(ts["lam"], last[ts["draw_id"]])
    return lam


def is_deferred(data: FrameData) -> bool:
    """Whether the trace is of a deferred frame (its counters have the forward cost)."""
    return "brdf_evaluations_forward" in data.trace.counters


@dataclass(frozen=True)
class GBufferColumns:
    """Per fragment (F rows), what a deferred frame's G-buffer holds of it."""

    deferred: np.ndarray  # (F,) bool: a BRDF draw's fragment (its shading deferred)
    albedo: np.ndarray  # (F, 3) the base colour the geometry pass wrote
    normal: np.ndarray  # (F, 3) the lighting pass's n, NaN where it has no rows
    depth: np.ndarray  # (F,) window z
    draw: np.ndarray  # (F,) draw id = material id
    depth_range: tuple[float, float]


def gbuffer_columns(data: FrameData) -> GBufferColumns:
    """The G-buffer columns of a deferred trace: the BRDF draws are the lighting table's."""
    f, t = data.tables["fragments"], data.tables.get("lighting")
    n = len(f["frag_id"])
    draw = np.asarray(f["draw_id"], dtype=np.int64)
    normal = np.full((n, 3), np.nan)
    brdf_draws = np.zeros(len(data.scene.meshes), dtype=bool)
    if t is not None and len(t["frag_id"]):
        brdf_draws[np.unique(t["draw_id"])] = True
        ids, first = np.unique(t["frag_id"], return_index=True)
        normal[ids] = np.stack([t[f"n_{c}"][first] for c in "xyz"], axis=1)
    deferred = brdf_draws[draw] if n else np.zeros(0, dtype=bool)
    z = np.asarray(f["z"], dtype=np.float64)
    zs = z[deferred]
    span = (float(zs.min()), float(zs.max())) if len(zs) else (0.0, 1.0)
    albedo = np.stack([f[f"color_{c}"] for c in "rgb"], axis=1).astype(np.float64)
    return GBufferColumns(deferred, albedo, normal, z, draw, span)


def fragment_widths(data: FrameData) -> np.ndarray:
    """(F,) the procedural filter width of every fragment; NaN where its draw has none."""
    f = data.tables["fragments"]
    widths = np.full(len(f["frag_id"]), np.nan)
    t = data.tables.get("procedural_samples")
    if t is not None and len(t["frag_id"]):
        widths[t["frag_id"]] = t["width"]
    return widths


def lod_colours(lam: np.ndarray) -> np.ndarray:
    """(n,) λ' -> (n, 3) uint8: MAGNIFIED_RGB where λ' ≤ 0, else LEVEL_RGB[⌊λ'⌋] blended
    towards LEVEL_RGB[⌊λ'⌋ + 1] by frac(λ') (the palette repeats every len(LEVEL_RGB))."""
    lam = np.asarray(lam, dtype=np.float64)
    k = np.floor(np.maximum(lam, 0.0)).astype(np.int64)
    frac = (np.maximum(lam, 0.0) - k)[:, None]
    n = len(LEVEL_RGB)
    rgb = LEVEL_RGB[k % n] * (1.0 - frac) + LEVEL_RGB[(k + 1) % n] * frac
    out = np.rint(rgb).astype(np.uint8)
    out[lam <= 0.0] = MAGNIFIED_RGB
    return out


def _tint(img: np.ndarray, mask: np.ndarray, rgb: tuple[int, int, int], a: float = 0.6):
    out = img.copy()
    out[mask] = (img[mask] * (1 - a) + np.array(rgb) * a).astype(np.uint8)
    return out
