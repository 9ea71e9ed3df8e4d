"""FramebufferView: the frame in half-block cells with a pixel cursor, zoom and pan.

It draws the (H, W, 3) picture it is given (the model composes it for the overlay and step
cursor) through a half-block Viewport, the selection's pixels tinted (``SELECTION``; a
terminal pixel is tinted when any image pixel under it is selected, so the tint survives
zooming out). Zoom is 2^k times the fitted size; when zoomed in, the view pans to keep the
pixel cursor on screen. Arrow keys move the pixel cursor by one terminal pixel (half a cell:
at 1:10, ten image pixels), shift+arrow by one image pixel; arrows and clicks post
``PixelMoved`` / ``PixelPicked``; ``enter`` picks the pixel under the cursor.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from textual.binding import Binding, BindingType
from textual.events import Click
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.halfblock import HalfBlockPainter, Viewport
from rtgp_lab.tui.widgets.lines import refresh_changed

MAX_ZOOM = 6
# The selection is lightened (towards white): no overlay or legend uses white for a meaning.
SELECTION = np.array([255, 255, 255], dtype=np.float32)


class FramebufferView(Widget, can_focus=True):
    """Half-block picture of the framebuffer; view state (zoom, pan) lives here."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up,k", "move(0, -1, 1)", "terminal pixel up", show=False),
        Binding("down,j", "move(0, 1, 1)", "terminal pixel down", show=False),
        Binding("left,h", "move(-1, 0, 1)", "terminal pixel left", show=False),
        Binding("right,l", "move(1, 0, 1)", "terminal pixel right", show=False),
        Binding("shift+up", "move(0, -1)", "image pixel up", show=False),
        Binding("shift+down", "move(0, 1)", "image pixel down", show=False),
        Binding("shift+left", "move(-1, 0)", "image pixel left", show=False),
        Binding("shift+right", "move(1, 0)", "image pixel right", show=False),
        Binding("plus,equals_sign", "zoom(1)", "zoom in"),
        Binding("minus", "zoom(-1)", "zoom out"),
        # z, not 0: the number keys choose stages everywhere, the framebuffer included.
        Binding("z", "zoom(0)", "fit", show=False),
        Binding("enter", "pick", "select pixel"),
    ]

    class PixelMoved(Message):
        def __init__(self, dx: int, dy: int) -> None:
            super().__init__()
            self.dx, self.dy = dx, dy

    class Resized(Message):
        """The view's size changed (its zoom label with it)."""

    class PixelPicked(Message):
        """Select image pixel (x, row)."""

        def __init__(self, x: int, row: int) -> None:
            super().__init__()
            self.x, self.row = x, row

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.image: np.ndarray | None = None
        self.cursor = (0, 0)
        self.zoom = 0
        self.viewport: Viewport | None = None
        self._painter = HalfBlockPainter()
        self._strips: list[Strip] = []
        self._built: tuple[int, int] | None = None
        self._centre: tuple[float, float] | None = None
        self.pool = "mean"
        self.mask: np.ndarray | None = None
        self.marks: list[tuple[np.ndarray, tuple[int, int, int]]] = []
        self._mark_ids: list[int] = []

    def show(
        self,
        image: np.ndarray | None,
        cursor: tuple[int, int],
        pool: str = "mean",
        mask: np.ndarray | None = None,
        marks: list[tuple[np.ndarray, tuple[int, int, int]]] | None = None,
    ) -> None:
        """Draw ``image`` (H, W, 3) with the pixel cursor and the selection ``mask`` (H, W)
        tinted; ``pool``: how zooming out shrinks it (``mean``, or ``max`` to keep the dots
        and lines of the geometry stages)."""
        same = image is self.image and cursor == self.cursor and pool == self.pool
        marks = marks or []
        if same and mask is self.mask and [id(m) for m, _ in marks] == self._mark_ids:
            return
        self.marks = marks
        self._mark_ids = [id(m) for m, _ in marks]
        self.image = image
        self.cursor = cursor
        self.pool = pool
        self.mask = mask
        self._redraw()

    def _ensure(self) -> None:
        size = (self.size.width, self.size.height)
        if self._built != size:
            self._build()
            self._built = size

    def _redraw(self) -> None:
        size = (self.size.width, self.size.height)
        if self._built == size:
            # Same size: rebuild now and repaint only the lines that changed.
            old = self._strips
            self._build()
            refresh_changed(self, old, self._strips)
        else:
            self._built = None
            self.refresh()

    def _build(self) -> None:
        cols, rows = self.size.width, self.size.height
        if self.image is None or cols <= 0 or rows <= 0:
            self._strips = []
            return
        h, w = self.image.shape[:2]
        vp = self.viewport
        if vp is None or (vp.cols, vp.rows) != (cols, rows) or not vp.contains(*self.cursor):
            self._centre = (self.cursor[0] + 0.5, self.cursor[1] + 0.5)
        vp = Viewport.fit(cols, rows, w, h, self.zoom, self._centre)
        self.viewport = vp
        out = vp.sample(self.image, None, self.pool)
        if self.mask is not None:
            hit = vp.sample_mask(self.mask)
            out[hit] = (0.6 * out[hit] + 0.4 * SELECTION).astype(np.uint8)
        for flat, rgb in self.marks:  # markers keep their legend colour at any zoom
            out[vp.sample_mask(flat.reshape(h, w))] = rgb
        vp.mark_cursor(out, self.image, self.cursor)
        self._strips = self._painter.strips(out)

    def action_move(self, dx: int, dy: int, cells: int = 0) -> None:
        """Move the pixel cursor by (dx, dy) image pixels, or (``cells``) terminal pixels."""
        if cells and self.viewport is not None and self.viewport.scale < 1:
            step = max(round(1 / self.viewport.scale), 1)
            dx, dy = dx * step, dy * step
        self.post_message(self.PixelMoved(dx, dy))

    def on_resize(self) -> None:
        self.post_message(self.Resized())

    def action_zoom(self, direction: int) -> None:
        self.zoom = 0 if direction == 0 else min(max(self.zoom + direction, 0), MAX_ZOOM)
        self._centre = (self.cursor[0] + 0.5, self.cursor[1] + 0.5)
        self.viewport = None
        self._redraw()

    def action_pick(self) -> None:
        self.post_message(self.PixelPicked(*self.cursor))

    def on_click(self, event: Click) -> None:
        if self.viewport is None or self.image is None:
            return
        h, w = self.image.shape[:2]
        # A cell is two pixels high: the click lands on its upper pixel.
        x, row = self.viewport.image_pixel(event.x, 2 * event.y)
        if 0 <= x < w and 0 <= row < h:
            self.post_message(self.PixelPicked(x, row))

    def render_line(self, y: int) -> Strip:
        self._ensure()
        if y < len(self._strips):
            return self._strips[y]
        return Strip.blank(self.size.width, self.rich_style)

    def zoom_label(self) -> str:
        """The scale the next draw uses: ``×2`` or ``1:4`` (terminal pixels per pixel)."""
        if self.image is None or self.size.width <= 0:
            return ""
        h, w = self.image.shape[:2]
        s = Viewport.fit(self.size.width, self.size.height, w, h, self.zoom).scale
        return f"×{s:.2g}" if s >= 1 else f"1:{1 / s:.2g}"
