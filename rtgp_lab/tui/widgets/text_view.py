"""TextView: a scrolling panel of rich Text drawn with the Line API.

The text is wrapped to the panel's width once per change and kept as strips; a new text
repaints only the lines that differ. The panel scrolls itself (↑ ↓, page keys, the wheel)
and says how much is below: Textual's own scrolling would lay the screen out again whenever
the text's length changes, which on a key press costs more than everything else.
"""

from __future__ import annotations

from typing import ClassVar

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.binding import Binding, BindingType
from textual.events import MouseScrollDown, MouseScrollUp
from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.widgets.lines import refresh_changed


class TextView(Widget, can_focus=True):
    """Shows a rich Text, wrapped, scrolling vertically."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up,k", "scroll_text(-1)", "scroll up", show=False),
        Binding("down,j", "scroll_text(1)", "scroll down", show=False),
        Binding("pageup", "scroll_text(-10)", "page up", show=False),
        Binding("pagedown", "scroll_text(10)", "page down", show=False),
    ]

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.text = Text()
        self.top = 0
        self._wrapped: list[list[Segment]] = []
        self._wrapped_for: tuple[int, int] | None = None  # (width, id of the text)
        self._lines: list[Strip] = []
        self._built: tuple[int, int, int] | None = None  # (width, height, top)

    @property
    def plain(self) -> str:
        return self.text.plain

    def show(self, text: Text) -> None:
        if text == self.text:
            return
        self.text = text
        self.top = 0
        self._update()

    def action_scroll_text(self, delta: int) -> None:
        self.top = max(min(self.top + delta, len(self._wrapped) - 1), 0)
        self._update()

    def on_mouse_scroll_down(self, event: MouseScrollDown) -> None:
        event.stop()
        self.action_scroll_text(3)

    def on_mouse_scroll_up(self, event: MouseScrollUp) -> None:
        event.stop()
        self.action_scroll_text(-3)

    def on_focus(self) -> None:
        self._built = None
        self.refresh()

    def on_blur(self) -> None:
        self._built = None
        self.refresh()

    def _update(self) -> None:
        if self._built is not None and self._built[:2] == (self.size.width, self.size.height):
            old = self._lines
            self._build()
            refresh_changed(self, old, self._lines)
        else:
            self._built = None
            self.refresh()

    def _build(self) -> None:
        width, height = self.size.width, self.size.height
        self._built = (width, height, self.top)
        if width <= 0 or height <= 0:
            self._lines = []
            return
        if self._wrapped_for != (width, id(self.text)):
            console = self.app.console
            options = console.options.update_width(width)
            self._wrapped = console.render_lines(self.text, options, pad=False)
            self._wrapped_for = (width, id(self.text))
        lines = self._wrapped[self.top : self.top + height]
        below = len(self._wrapped) - self.top - height
        strips = [Strip(Segment.simplify(line)).crop_extend(0, width, None) for line in lines]
        if below > 0 and strips:
            # ↓ scrolls this panel only when it has the focus (elsewhere it moves the table).
            how = "↓ to scroll" if self.has_focus else "Tab here, then ↓; or the wheel"
            more = f"… {below + 1} more line{'s' * (below > 0)} ({how})"
            strips[-1] = Strip([Segment(more[:width].ljust(width), Style(dim=True))], width)
        self._lines = strips

    def render_line(self, y: int) -> Strip:
        if self._built != (self.size.width, self.size.height, self.top):
            self._build()
        if y < len(self._lines):
            return self._lines[y]
        return Strip.blank(self.size.width, self.rich_style)
