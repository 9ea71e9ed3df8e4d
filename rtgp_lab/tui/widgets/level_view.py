"""LevelView: one mip level around a texture sample's footprint, in half-block cells.

The picture (texels, footprint, taps, centre, probes, EWA ellipse) comes from
``TextureView.picture``; this widget only asks for it at its own size and paints it.
"""

from __future__ import annotations

from textual.strip import Strip

from rtgp_lab.tui.halfblock import HalfBlockPainter
from rtgp_lab.tui.texture_view import TextureView
from rtgp_lab.tui.widgets.strip_widget import StripWidget


class TextureStrips(StripWidget):
    """A StripWidget drawing from a TextureView in half-block cells (LevelView, MipChain)."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.view: TextureView | None = None
        self._painter = HalfBlockPainter()

    def show(self, view: TextureView) -> None:
        """Redraw from ``view`` (its sample, level or zoom changed)."""
        self.view = view
        self.redraw()


class LevelView(TextureStrips):
    """Draws ``TextureView.picture`` for the widget's size."""

    def build(self, width: int, height: int) -> list[Strip]:
        if self.view is None:
            return []
        return self._painter.strips(self.view.picture(width, 2 * height))
