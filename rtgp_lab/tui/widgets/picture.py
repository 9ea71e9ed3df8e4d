"""Picture: an RGB image fitted into the widget as half-block cells (3D snapshots)."""

from __future__ import annotations

import numpy as np
from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.halfblock import HalfBlockPainter, Viewport


class Picture(Widget):
    """Draws the (H, W, 3) uint8 image it is given, fitted and centred."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.image: np.ndarray | None = None
        self._painter = HalfBlockPainter()
        self._strips: list[Strip] = []
        self._built: tuple[int, int] | None = None

    def show(self, image: np.ndarray | None) -> None:
        self.image = image
        self._redraw()

    def _ensure(self) -> None:
        size = (self.size.width, self.size.height)
        if self._built != size:
            self._build()
            self._built = size

    def _redraw(self) -> None:
        self._built = None
        self.refresh()

    def _build(self) -> None:
        cols, rows = self.size.width, self.size.height
        self._strips = []
        if self.image is not None and cols > 0 and rows > 0:
            h, w = self.image.shape[:2]
            vp = Viewport.fit(cols, rows, w, h)
            self._strips = self._painter.strips(vp.sample(self.image, pool="mean"))

    def render_line(self, y: int) -> Strip:
        self._ensure()
        if y < len(self._strips):
            return self._strips[y]
        return Strip.blank(self.size.width, self.rich_style)
