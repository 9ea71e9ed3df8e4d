"""Pictures in a terminal: two image pixels per cell with the upper half block ``▀``.

The cell's foreground colour is the upper pixel, its background the lower one, so a view of
C columns and R rows shows C × 2R pixels. ``Viewport`` maps between image pixels and those
terminal pixels for a zoom and a pan; ``HalfBlockPainter`` turns an (2R, C, 3) uint8 picture
into one Strip per terminal row, merging runs of equal cells and caching styles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

UPPER_HALF = "▀"
BACKGROUND = (18, 18, 18)


@dataclass(frozen=True)
class Viewport:
    """Which image pixels a view of ``cols`` × ``2·rows`` terminal pixels shows.

    Attributes:
        scale: terminal pixels per image pixel (< 1 shrinks the image).
        x0, y0: image coordinates (x from the left, row from the top) at the view's
            top-left corner.
    """

    cols: int
    rows: int
    scale: float
    x0: float
    y0: float

    @classmethod
    def fit(
        cls,
        cols: int,
        rows: int,
        width: int,
        height: int,
        zoom: int = 0,
        centre: tuple[float, float] | None = None,
    ) -> Viewport:
        """The whole image fitted into the view, times 2^zoom, centred on ``centre``."""
        cols, rows = max(cols, 1), max(rows, 1)
        scale = min(cols / width, 2 * rows / height) * (2.0**zoom)
        span_x, span_y = cols / scale, 2 * rows / scale
        cx, cy = centre if centre is not None and zoom > 0 else (width / 2, height / 2)
        x0 = cx - span_x / 2
        y0 = cy - span_y / 2
        # Keep the image on screen when it is larger than the view.
        if span_x < width:
            x0 = min(max(x0, 0.0), width - span_x)
        else:
            x0 = (width - span_x) / 2
        if span_y < height:
            y0 = min(max(y0, 0.0), height - span_y)
        else:
            y0 = (height - span_y) / 2
        return cls(cols, rows, scale, x0, y0)

    def contains(self, x: int, row: int) -> bool:
        """Whether image pixel (x, row) is inside the view."""
        tx = (x + 0.5 - self.x0) * self.scale
        ty = (row + 0.5 - self.y0) * self.scale
        return 0 <= tx < self.cols and 0 <= ty < 2 * self.rows

    def image_pixel(self, cx: int, cy: int) -> tuple[int, int]:
        """Image pixel (x, row) under terminal pixel (cx, cy) (may be outside the image)."""
        return (
            int(np.floor(self.x0 + (cx + 0.5) / self.scale)),
            int(np.floor(self.y0 + (cy + 0.5) / self.scale)),
        )

    def terminal_pixel(self, x: int, row: int) -> tuple[int, int]:
        """Terminal pixel (cx, cy) holding the centre of image pixel (x, row)."""
        return (
            int(np.floor((x + 0.5 - self.x0) * self.scale)),
            int(np.floor((row + 0.5 - self.y0) * self.scale)),
        )

    def sample(
        self, image: np.ndarray, cursor: tuple[int, int] | None = None, pool: str = "mean"
    ) -> np.ndarray:
        """(2·rows, cols, 3) uint8: the view of ``image`` (H, W, 3), the cursor pixel marked.

        Zoomed in (scale ≥ 1) each terminal pixel shows the image pixel under its centre.
        Zoomed out, it takes k × k image pixels spread over the area it covers (k up to 4)
        and shows their ``mean`` (a box filter) or their ``max`` (keeps thin lines and dots,
        for wireframes): a few gathers, not a pass over the whole image.
        """
        h, w = image.shape[:2]
        rows2 = 2 * self.rows
        k = 1 if self.scale >= 1 else min(int(np.ceil(1 / self.scale)), 4)
        offsets = (np.arange(k) + 0.5) / k
        xs = np.floor(self.x0 + (np.arange(self.cols)[:, None] + offsets) / self.scale)
        ys = np.floor(self.y0 + (np.arange(rows2)[:, None] + offsets) / self.scale)
        xs, ys = xs.astype(np.int64).ravel(), ys.astype(np.int64).ravel()
        # Gather the (rows2·k, cols·k) sample grid with two takes, then pool each k × k block.
        grid = image.take(np.clip(ys, 0, h - 1), axis=0).take(np.clip(xs, 0, w - 1), axis=1)
        blocks = grid.reshape(rows2, k, self.cols, k, 3)
        # Pool the k² strided views (numpy's reductions over two strided axes are slow).
        views = [blocks[:, i, :, j] for i in range(k) for j in range(k)]
        if pool == "max":
            out = np.maximum.reduce(views) if k > 1 else views[0]
        else:
            total = views[0].astype(np.uint16)
            for v in views[1:]:
                total += v
            out = (total // (k * k)).astype(np.uint8)
        out = np.ascontiguousarray(out, dtype=np.uint8)
        # Terminal pixels whose samples all fall outside the image show the background.
        out[~((ys >= 0) & (ys < h)).reshape(rows2, k).any(axis=1)] = BACKGROUND
        out[:, ~((xs >= 0) & (xs < w)).reshape(self.cols, k).any(axis=1)] = BACKGROUND
        if cursor is not None:
            self._mark(out, image, cursor)
        return out

    def sample_mask(self, mask: np.ndarray) -> np.ndarray:
        """(2·rows, cols) bool: the terminal pixels whose area holds any pixel of ``mask``
        (H, W) (any-pooling, so one selected pixel stays visible at every zoom)."""
        h, w = mask.shape
        rows2 = 2 * self.rows
        k = 1 if self.scale >= 1 else int(np.ceil(1 / self.scale))
        offsets = (np.arange(k) + 0.5) / k
        xs = np.floor(self.x0 + (np.arange(self.cols)[:, None] + offsets) / self.scale)
        ys = np.floor(self.y0 + (np.arange(rows2)[:, None] + offsets) / self.scale)
        xs, ys = xs.astype(np.int64).ravel(), ys.astype(np.int64).ravel()
        inside_x = (xs >= 0) & (xs < w)
        inside_y = (ys >= 0) & (ys < h)
        grid = mask.take(np.clip(ys, 0, h - 1), axis=0).take(np.clip(xs, 0, w - 1), axis=1)
        grid &= inside_y[:, None] & inside_x[None, :]
        return np.asarray(grid.reshape(rows2, k, self.cols, k).any(axis=(1, 3)))

    def mark_cursor(self, out: np.ndarray, image: np.ndarray, cursor: tuple[int, int]) -> None:
        """Mark image pixel ``cursor`` on a sampled view ``out`` (see ``sample``)."""
        self._mark(out, image, cursor)

    def _mark(self, out: np.ndarray, image: np.ndarray, cursor: tuple[int, int]) -> None:
        """Paint the terminal pixels showing image pixel ``cursor`` in a contrasting colour."""
        h, w = image.shape[:2]
        cx, cy = cursor
        if self.scale >= 1:
            # The cells whose centres fall inside the pixel.
            x_lo = int(np.ceil((cx - self.x0) * self.scale - 0.5))
            x_hi = int(np.ceil((cx + 1 - self.x0) * self.scale - 0.5))
            y_lo = int(np.ceil((cy - self.y0) * self.scale - 0.5))
            y_hi = int(np.ceil((cy + 1 - self.y0) * self.scale - 0.5))
        else:
            # The one cell whose box holds the pixel's centre.
            x_lo, y_lo = self.terminal_pixel(cx, cy)
            x_hi, y_hi = x_lo + 1, y_lo + 1
        x_lo, x_hi = max(x_lo, 0), min(x_hi, self.cols)
        y_lo, y_hi = max(y_lo, 0), min(y_hi, 2 * self.rows)
        if x_hi <= x_lo or y_hi <= y_lo:
            return
        colour = image[cy, cx] if 0 <= cx < w and 0 <= cy < h else np.zeros(3)
        lum = 0.3 * float(colour[0]) + 0.6 * float(colour[1]) + 0.1 * float(colour[2])
        out[y_lo:y_hi, x_lo:x_hi] = (255, 40, 200) if lum > 160 else (255, 255, 0)


class HalfBlockPainter:
    """Turns pictures into Strips of ``▀`` cells, caching one Style per colour pair and one
    Strip per distinct row (a step changes few rows of the picture)."""

    def __init__(self) -> None:
        self._styles: dict[tuple[int, ...], Style] = {}
        self._rows: dict[bytes, Strip] = {}

    def _style(self, top: tuple[int, ...], bottom: tuple[int, ...]) -> Style:
        key = top + bottom
        style = self._styles.get(key)
        if style is None:
            if len(self._styles) > 65536:
                self._styles.clear()
            style = Style(color=Color.from_rgb(*top), bgcolor=Color.from_rgb(*bottom))
            self._styles[key] = style
        return style

    def strips(self, picture: np.ndarray) -> list[Strip]:
        """(2R, C, 3) uint8 -> R strips of C cells."""
        rows = picture.shape[0] // 2
        out: list[Strip] = []
        if len(self._rows) > 4096:
            self._rows.clear()
        for r in range(rows):
            key = picture[2 * r : 2 * r + 2].tobytes()
            cached = self._rows.get(key)
            if cached is not None:
                out.append(cached)
                continue
            top = picture[2 * r].tolist()
            bottom = picture[2 * r + 1].tolist()
            segments: list[Segment] = []
            run, start = None, 0
            for c in range(len(top)):
                cell = (*top[c], *bottom[c])
                if cell != run:
                    if run is not None:
                        segments.append(
                            Segment(UPPER_HALF * (c - start), self._style(run[:3], run[3:]))
                        )
                    run, start = cell, c
            if run is not None:
                segments.append(
                    Segment(UPPER_HALF * (len(top) - start), self._style(run[:3], run[3:]))
                )
            strip = Strip(segments, len(top))
            self._rows[key] = strip
            out.append(strip)
        return out
