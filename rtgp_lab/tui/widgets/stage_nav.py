"""StageNavigator: the pipeline's stages grouped as the notes group them, with counters.

    Application
      draw calls            5
    Geometry processing
    ▶ vertex shading      654
      ...

``▶`` marks the stage segment the step cursor is in; the highlighted line is the stage whose
table is shown. Up / down (or a click) post ``StageNavigator.Chosen``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from rich.segment import Segment
from rich.style import Style
from textual.binding import Binding, BindingType
from textual.events import Click
from textual.geometry import Size
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget


@dataclass(frozen=True)
class NavLine:
    """One line: a group header (key None) or a stage with its counter text."""

    text: str
    key: str | None = None
    counter: str = ""
    stepping: bool = False


class StageNavigator(Widget, can_focus=True):
    """The stage list; the app supplies the lines and the current stage."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up,k", "move(-1)", "prev stage", show=False),
        Binding("down,j", "move(1)", "next stage", show=False),
    ]

    class Chosen(Message):
        """The user picked a stage."""

        def __init__(self, key: str) -> None:
            super().__init__()
            self.key = key

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.lines: list[NavLine] = []
        self.current: str | None = None

    def show(self, lines: list[NavLine], current: str | None) -> None:
        if lines == self.lines and current == self.current:
            return
        self.lines = lines
        self.current = current
        self.refresh()

    def _stage_keys(self) -> list[str]:
        return [line.key for line in self.lines if line.key is not None]

    def action_move(self, delta: int) -> None:
        keys = self._stage_keys()
        if not keys:
            return
        k = keys.index(self.current) if self.current in keys else 0
        self.post_message(self.Chosen(keys[(k + delta) % len(keys)]))

    def on_click(self, event: Click) -> None:
        y = event.y
        if 0 <= y < len(self.lines) and self.lines[y].key is not None:
            self.post_message(self.Chosen(str(self.lines[y].key)))

    def render_line(self, y: int) -> Strip:
        width = self.size.width
        if y >= len(self.lines):
            return Strip.blank(width, self.rich_style)
        line = self.lines[y]
        base = self.rich_style
        if line.key is None:
            style = base + Style(bold=True)
            return Strip([Segment(line.text[:width].ljust(width), style)], width)
        marker = "▶" if line.stepping else " "
        room = max(width - 3 - len(line.counter), 1)
        text = f"{marker} {line.text[:room].ljust(room)}{line.counter} "[:width].ljust(width)
        style = base
        if line.key == self.current:
            style = base + Style(reverse=True, bold=self.has_focus)
        elif line.stepping:
            style = base + Style(bold=True)
        return Strip([Segment(text, style)], width)

    def get_content_height(self, container: Size, viewport: Size, width: int) -> int:
        return max(len(self.lines), 1)
