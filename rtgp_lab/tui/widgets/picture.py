"""Picture: an RGB image fitted into the widget as half-block cells (3D snapshots)."""

from __future__ import annotations

import numpy as np
from textual.strip import Strip

from rtgp_lab.tui.halfblock import HalfBlockPainter, Viewport
from rtgp_lab.tui.widgets.strip_widget import StripWidget


class Picture(StripWidget):
    """Draws the (H, W, 3) uint8 image it is given, fitted and centred."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.image: np.ndarray | None = None
        self._painter = HalfBlockPainter()

    def show(self, image: np.ndarray | None) -> None:
        self.image = image
        self.redraw()

    def build(self, width: int, height: int) -> list[Strip]:
        if self.image is None:
            return []
        h, w = self.image.shape[:2]
        vp = Viewport.fit(width, height, w, h)
        return self._painter.strips(vp.sample(self.image, pool="mean"))
