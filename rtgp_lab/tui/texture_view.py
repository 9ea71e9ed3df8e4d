"""The texture screen's state and geometry: a sample's footprint drawn on a mip level.

Plain Python (no widget): the screen and the tests call it directly.

Texel space of level k (size w_k × h_k): X = u·w_k along u, Y = v·h_k along v (Y up; texel
(i, j) covers [i, i+1) × [j, j+1), its centre at (i + ½, j + ½)). The view shifts X (and Y)
by whole periods of the wrap mode so that the sample's centre lies in the level
(REPEAT: period w_k; MIRRORED_REPEAT: 2·w_k; the clamp modes: no shift), and fetches every
texel it shows through the sampler's wrap (R11), so copies outside the level read as the
sampler reads them (drawn dimmed).

    centre      c = (u·w_k, v·h_k) − shift
    footprint   the pixel's image in texel space, the parallelogram c ± ½·a ± ½·b with
                a = (∂u/∂x·w_k, ∂v/∂x·h_k), b = (∂u/∂y·w_k, ∂v/∂y·h_k)   (corners (4, 2))
    probes      N > 1 anisotropic probes at c + ((k + ½)/N − ½)·m, m = a or b, whichever is
                longer in level-0 texels (``texture/sample.py``)
    taps        the 2 × 2 bilinear texels (NEAREST: 1) of the level: their lower-left texel
                ⌊tap − ½⌋ in view coordinates (tap: the centre, or with probes the probe
                ⌊N/2⌋, whose taps the trace records), and the recorded wrapped i0, j0, i1, j1
    ellipse     llvmpipe's EWA filter (``texture/ewa.py``): the outline c + p of
                pᵀ·[[A, B/2], [B/2, C]]·p = F from the recorded coefficients, and as taps
                the texels it visits, its bounding box ⌊x − b_u⌋ .. ⌈x + b_u⌉ (likewise j),
                x = c_X − ½

Pictures are (2·rows, cols, 3) uint8 for half-block cells, row 0 at the top (highest Y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.texture.image import Texture, level_size
from rtgp_lab.texture.lod import compute_lod
from rtgp_lab.texture.sample import level_filter_linear, probe_offsets
from rtgp_lab.texture.sampler import Sampler, wrap
from rtgp_lab.tui import wire
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.halfblock import Viewport

FOOTPRINT_RGB = (40, 230, 250)
TAP_RGB = (255, 60, 200)
CENTRE_RGB = (255, 255, 60)
PROBE_RGB = (60, 255, 90)
ELLIPSE_RGB = (255, 160, 40)
#: Whole-level display needs at least this many terminal pixels per texel, else it zooms.
MIN_WHOLE_SCALE = 6.0


@dataclass(frozen=True)
class Footprint:
    """A sample's footprint on one level, in that level's (shifted) texel coordinates.

    Attributes:
        level: the level k; size: (w_k, h_k).
        centre: (2,) c; corners: (4, 2) c − ½a − ½b, c + ½a − ½b, c + ½a + ½b, c − ½a + ½b.
        axes: (2, 2) rows a and b.
        probes: (N, 2) anisotropic probe positions (N = 1: the centre).
        tap: (2,) where the recorded taps were read.
        cell: (i0, j0) lower-left tap texel in view coordinates; ``linear``: 2 × 2 taps,
            else 1; ``span``: the taps' width and height in texels (EWA: its box).
        ellipse: (K, 2) the EWA ellipse's outline (empty without EWA).
        read: ``a`` or ``b`` when the sample read this level (its recorded taps in
            ``wrapped``: i0, j0, i1, j1), else "".
        wrapped: the recorded (i0, j0, i1, j1) of the level read, or None.
    """

    level: int
    size: tuple[int, int]
    centre: np.ndarray
    corners: np.ndarray
    axes: np.ndarray
    probes: np.ndarray
    tap: np.ndarray
    cell: tuple[int, int]
    linear: bool
    read: str
    wrapped: tuple[int, int, int, int] | None
    span: tuple[int, int]
    ellipse: np.ndarray


def period_shift(x: float, n: int, mode: str) -> float:
    """The whole number of wrap periods to subtract from texel coordinate x (module doc)."""
    if mode == "repeat":
        return float(np.floor(x / n) * n)
    if mode == "mirrored_repeat":
        return float(np.floor(x / (2 * n)) * 2 * n)
    return 0.0


def probe_uvs(
    uv: np.ndarray, derivs: np.ndarray, n: int, texture: Texture, sampler: Sampler
) -> np.ndarray:
    """(n, 2) uv of the anisotropic probes uv + ((k + ½)/n − ½)·axis (the centre if n ≤ 1),
    the axis as ``texture/lod.py`` picks it."""
    if n <= 1:
        return np.asarray(uv, dtype=np.float64).reshape(1, 2)
    lod = compute_lod(
        derivs.reshape(1, 4), texture.width, texture.height, texture.n_levels, sampler
    )
    return uv[None, :] + probe_offsets(n)[:, None] * lod.axis[0][None, :]


def tap_uv(uv: np.ndarray, derivs: np.ndarray, n: int, texture: Texture, s: Sampler) -> np.ndarray:
    """(2,) uv where the recorded taps were read: the probe ⌊N/2⌋ (the centre if N = 1)."""
    return probe_uvs(uv, derivs, n, texture, s)[n // 2 if n > 1 else 0]


def ellipse_outline(coefficients: np.ndarray, centre: np.ndarray, k: int = 48) -> np.ndarray:
    """(k, 2) points c + p with pᵀ·M·p = F, M = [[A, B/2], [B/2, C]] (A, B, C, F given)."""
    a, b, c, f = (float(x) for x in coefficients)
    m = np.array([[a, b / 2.0], [b / 2.0, c]])
    eig, vec = np.linalg.eigh(m)  # M = R·diag(λ)·Rᵀ, λ > 0 for a real ellipse
    t = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    radii = np.sqrt(f / eig)
    local = np.stack([radii[0] * np.cos(t), radii[1] * np.sin(t)], axis=1)
    return np.asarray(centre, dtype=np.float64) + local @ vec.T


def ewa_box(coefficients: np.ndarray, x: float, y: float) -> tuple[int, int, int, int]:
    """(i_lo, j_lo, i_hi, j_hi): the texels the EWA filter visits around (x, y), the
    centre with texel centres at integers (``texture/ewa.py``; float64 here)."""
    a, b, c, f = (float(v) for v in coefficients)
    delta = 4.0 * a * c - b * b
    box_u = 2.0 / delta * np.sqrt(delta * c * f)
    box_v = 2.0 / delta * np.sqrt(a * delta * f)
    return (int(np.floor(x - box_u)), int(np.floor(y - box_v)),
            int(np.ceil(x + box_u)), int(np.ceil(y + box_v)))  # fmt: skip


def level_is_linear(sampler: Sampler, magnified: bool) -> bool:
    """The within-level filter: mag_filter when magnified, else min_filter's first part."""
    return bool(level_filter_linear(sampler, np.array([magnified]))[0])


class TextureView:
    """The texture screen's state: which sample, which level, zoomed or whole.

    Args:
        data: the frame.
        row: the texture sample shown (a row of texture_samples).
    """

    def __init__(self, data: FrameData, row: int):
        self.data = data
        self.row = 0
        self.level = 0
        self.zoom: bool | None = None  # None: zoom when the level does not fit
        self.set_row(row)

    # Which sample and level -----------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        return self.data.n_rows("texture_samples")

    def set_row(self, row: int) -> None:
        """Show sample ``row`` on the first level it read."""
        self.row = min(max(int(row), 0), self.n_samples - 1)
        self.level = int(self._t["level_a"][self.row])
        self._cache: dict[int, Footprint] = {}

    def step_sample(self, delta: int) -> None:
        self.set_row(self.row + delta)

    def step_level(self, delta: int) -> None:
        self.level = min(max(self.level + delta, 0), self.texture.n_levels - 1)

    def reset_level(self) -> None:
        self.level = int(self._t["level_a"][self.row])

    @property
    def _t(self) -> dict[str, np.ndarray]:
        return self.data.tables["texture_samples"]

    @property
    def draw(self) -> int:
        return int(self._t["draw_id"][self.row])

    @property
    def frag(self) -> int:
        return int(self._t["frag_id"][self.row])

    @property
    def texture(self) -> Texture:
        mt = self.data.draw_texture(self.draw)
        assert mt is not None, "a texture sample of an untextured draw"
        return mt.texture

    @property
    def sampler(self) -> Sampler:
        mt = self.data.draw_texture(self.draw)
        assert mt is not None
        return mt.sampler

    def levels_read(self) -> dict[int, str]:
        """{level: "a" or "b"} of the levels the sample read."""
        a, b = int(self._t["level_a"][self.row]), int(self._t["level_b"][self.row])
        return {a: "a"} if a == b else {a: "a", b: "b"}

    # Geometry -----------------------------------------------------------------------------
    def footprint(self, level: int | None = None) -> Footprint:
        """The sample's footprint on ``level`` (default: the level shown)."""
        k = self.level if level is None else level
        if k not in self._cache:
            self._cache[k] = self._footprint(k)
        return self._cache[k]

    def _footprint(self, k: int) -> Footprint:
        t, i, tex, s = self._t, self.row, self.texture, self.sampler
        w, h = level_size(tex.width, tex.height, k)
        uv = np.array([float(t["u"][i]), float(t["v"][i])])
        d = np.array([float(t[c][i]) for c in ("dudx", "dvdx", "dudy", "dvdy")])
        size = np.array([w, h], dtype=np.float64)
        shift = np.array(
            [period_shift(uv[0] * w, w, s.wrap_s), period_shift(uv[1] * h, h, s.wrap_t)]
        )
        centre = uv * size - shift
        a, b = d[0:2] * size, d[2:4] * size
        corners = centre + np.array([-a - b, a - b, a + b, -a + b]) / 2.0
        n = int(t["n_probes"][i])
        probes = probe_uvs(uv, d, n, tex, s) * size - shift
        tap = tap_uv(uv, d, n, tex, s) * size - shift
        linear = level_is_linear(s, bool(t["magnified"][i]))
        cell = np.floor(tap - (0.5 if linear else 0.0)).astype(np.int64)
        span = (2, 2) if linear else (1, 1)
        read = self.levels_read().get(k, "")
        wrapped = None
        if read:
            wrapped = tuple(int(t[f"{c}_{read}"][i]) for c in ("i0", "j0", "i1", "j1"))
        ellipse = np.zeros((0, 2))
        coefficients = np.array([float(t[f"ewa_{c}"][i]) for c in "abcf"])
        if s.ewa and read and coefficients[3] > 0:
            ellipse = ellipse_outline(coefficients, centre)
            lo_i, lo_j, hi_i, hi_j = ewa_box(coefficients, centre[0] - 0.5, centre[1] - 0.5)
            cell, span = np.array([lo_i, lo_j]), (hi_i - lo_i + 1, hi_j - lo_j + 1)
        return Footprint(
            k, (w, h), centre, corners, np.stack([a, b]), probes, tap,
            (int(cell[0]), int(cell[1])), linear, read, wrapped,  # type: ignore[arg-type]
            span, ellipse,
        )  # fmt: skip

    # Pictures -----------------------------------------------------------------------------
    def zoomed(self, cols: int, rows2: int) -> bool:
        """Whether the level is drawn zoomed around the footprint in a cols × rows2 view."""
        if self.zoom is not None:
            return self.zoom
        w, h = self.footprint().size
        return min(cols / w, rows2 / h) < MIN_WHOLE_SCALE

    def toggle_zoom(self, cols: int, rows2: int) -> None:
        self.zoom = not self.zoomed(cols, rows2)

    def window(self, cols: int, rows2: int) -> tuple[float, float, float]:
        """(x0, y_top, scale): texel coordinates of the view's top-left corner and terminal
        pixels per texel, for a cols × rows2 picture."""
        fp = self.footprint()
        w, h = fp.size
        if self.zoomed(cols, rows2):
            extent = np.abs(np.concatenate([fp.corners, fp.ellipse]) - fp.centre).max() * 2.0
            span = max(extent * 1.6, 4.0, float(np.abs(fp.probes - fp.centre).max()) * 2.4)
            scale = min(cols, rows2) / span
            cx, cy = fp.centre
        else:
            scale = min(cols / w, rows2 / h)
            cx, cy = w / 2.0, h / 2.0
        return cx - cols / scale / 2.0, cy + rows2 / scale / 2.0, scale

    def picture(self, cols: int, rows2: int) -> np.ndarray:
        """(rows2, cols, 3) uint8: the level around the footprint, with the footprint, the
        taps, the centre and the probes drawn over it (module docstring)."""
        fp = self.footprint()
        x0, y_top, scale = self.window(cols, rows2)
        # Texel under each terminal pixel's centre, fetched through the wrap modes.
        xs = x0 + (np.arange(cols) + 0.5) / scale
        ys = y_top - (np.arange(rows2) + 0.5) / scale
        ii, jj = np.floor(xs).astype(np.int64), np.floor(ys).astype(np.int64)
        img = self._texels(fp.level, ii, jj)
        w, h = fp.size
        outside = ((ii < 0) | (ii >= w))[None, :] | ((jj < 0) | (jj >= h))[:, None]
        img[outside] = img[outside] // 2
        if scale >= 6:  # texel edges, so texels can be counted
            edge_x = np.floor(xs - 0.5 / scale) != ii
            edge_y = np.floor(ys + 0.5 / scale) != jj
            grid = edge_x[None, :] | edge_y[:, None]
            img[grid] = (img[grid].astype(np.uint16) * 3 // 5).astype(np.uint8)

        def to_px(p: np.ndarray) -> np.ndarray:
            return np.stack([(p[..., 0] - x0) * scale, (y_top - p[..., 1]) * scale], axis=-1)

        i0, j0 = fp.cell
        sw, sh = fp.span
        box = np.array([[i0, j0], [i0 + sw, j0], [i0 + sw, j0 + sh], [i0, j0 + sh]])
        if fp.read:
            _polygon(img, to_px(box.astype(np.float64)), TAP_RGB)
        _polygon(img, to_px(fp.corners), FOOTPRINT_RGB)
        if len(fp.ellipse):
            _polygon(img, to_px(fp.ellipse), ELLIPSE_RGB)
        if len(fp.probes) > 1:
            for p in to_px(fp.probes):
                _dot(img, p, PROBE_RGB)
        _dot(img, to_px(fp.centre), CENTRE_RGB)
        return img

    def _texels(self, k: int, ii: np.ndarray, jj: np.ndarray) -> np.ndarray:
        """(len(jj), len(ii), 3) uint8 of level k at texel columns ii, rows jj, wrapped."""
        tex, s = self.texture, self.sampler
        w, h = level_size(tex.width, tex.height, k)
        wi, wj = wrap(ii, w, s.wrap_s), wrap(jj, h, s.wrap_t)
        level = _rgb8(tex, k)
        img = np.ascontiguousarray(level[np.maximum(wj, 0)][:, np.maximum(wi, 0)])
        border = (wi < 0)[None, :] | (wj < 0)[:, None]
        if border.any():
            bc = np.rint(np.clip(s.border_color[:3], 0, 1) * 255).astype(np.uint8)
            img[border] = bc
        return img

    def chain(self, cols: int, rows: int) -> list[tuple[int, np.ndarray]]:
        """Thumbnails of every level at their relative sizes, the base ``cols`` pixels wide
        at most and all of them within ``rows`` cell rows: [(level, (2r, c, 3) uint8)]."""
        tex = self.texture
        n = tex.n_levels
        base = max(cols, 1)
        while True:
            sizes = []
            for k in range(n):
                w, h = level_size(tex.width, tex.height, k)
                c = max(1, round(base * w / tex.width))
                r = max(1, round(base * h / tex.width / 2))
                sizes.append((c, r))
            if sum(r for _, r in sizes) <= rows or base <= 1:
                break
            base -= 1
        out = []
        for k, (c, r) in enumerate(sizes):
            image = _rgb8(tex, k)[::-1]  # row 0 at the top for the picture
            w, h = level_size(tex.width, tex.height, k)
            pic = Viewport.fit(c, r, w, h).sample(image, pool="mean")
            out.append((k, pic))
        return out

    def memory_lines(self) -> list[str]:
        """One line per level (size and memory) and the chain's total against level 0."""
        tex = self.texture
        per = 4 if tex.format == "rgba8" else 16
        lines = []
        for k in range(tex.n_levels):
            w, h = level_size(tex.width, tex.height, k)
            lines.append(f"{w}×{h} {_bytes(w * h * per)}")
        m = tex.memory()
        lines.append(f"Σ {_bytes(int(m['total_bytes']))} = {m['ratio']:.3f}× level 0")
        return lines


def _bytes(n: int) -> str:
    return (
        f"{n} B"
        if n < 1024
        else f"{n / 1024:.1f} KiB"
        if n < 1 << 20
        else f"{n / (1 << 20):.1f} MiB"
    )


def _rgb8(tex: Texture, k: int) -> np.ndarray:
    """Level k as (h, w, 3) uint8 (float textures clipped to [0, 1])."""
    lv = tex.levels[k]
    if tex.format == "rgba8":
        return lv[..., :3]
    return np.rint(np.clip(lv[..., :3], 0.0, 1.0) * 255).astype(np.uint8)


def _polygon(img: np.ndarray, corners: np.ndarray, rgb: tuple[int, int, int]) -> None:
    """The closed outline through ``corners`` (k, 2) terminal pixels (y down), one pixel wide."""
    h, w = img.shape[:2]
    up = np.column_stack([corners[:, 0], h - corners[:, 1]])  # wire's window space is y up
    seg = np.concatenate([up, np.roll(up, -1, axis=0)], axis=1)
    pix, _ = wire.segment_pixels(seg, w, h)
    img[pix // w, pix % w] = rgb


def _dot(img: np.ndarray, p: np.ndarray, rgb: tuple[int, int, int]) -> None:
    """The terminal pixel holding p = (x, y) (terminal pixels, y down)."""
    h, w = img.shape[:2]
    x, y = int(np.floor(p[0])), int(np.floor(p[1]))
    if 0 <= x < w and 0 <= y < h:
        img[y, x] = rgb
