"""StripWidget: a Line-API widget that builds all its lines at once for its size.

Subclasses implement ``build(width, height) -> list[Strip]``; ``redraw()`` rebuilds at the
same size and repaints only the lines that changed (``lines.refresh_changed``), a new size
rebuilds on the next paint.
"""

from __future__ import annotations

from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.widgets.lines import refresh_changed


class StripWidget(Widget):
    """Lines built by ``build`` for the widget's size, kept until ``redraw``."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._strips: list[Strip] = []
        self._built: tuple[int, int] | None = None

    def build(self, width: int, height: int) -> list[Strip]:
        """The widget's lines for a width × height cell area (both > 0)."""
        raise NotImplementedError

    def redraw(self) -> None:
        """Rebuild the lines (what they show changed)."""
        size = (self.size.width, self.size.height)
        if self._built == size:
            old = self._strips
            self._strips = self._build_for(size)
            refresh_changed(self, old, self._strips)
        else:
            self._built = None
            self.refresh()

    def _build_for(self, size: tuple[int, int]) -> list[Strip]:
        return self.build(*size) if size[0] > 0 and size[1] > 0 else []

    def render_line(self, y: int) -> Strip:
        size = (self.size.width, self.size.height)
        if self._built != size:
            self._strips = self._build_for(size)
            self._built = size
        if y < len(self._strips):
            return self._strips[y]
        return Strip.blank(self.size.width, self.rich_style)
