"""StageNavigator: the pipeline's stages grouped as the notes group them, with counters.

    Application
      draw calls            5
    Geometry processing
    ▶ vertex shading      654
      ...

``▶`` marks the stage segment the step cursor is in; the highlighted line is the stage whose
table is shown. Up / down (or a click) post ``StageNavigator.Chosen``. When the layout has
no room beside the table (``strip``), the list folds into one line of numbered short names:

    1 draws 2 vertex 3 proj [4 clip] 5 screen 6 setup 7 trav 8 tex 9 shade 0 merge

Each key press moves from the stage the last press chose, so a burst of presses moves as
many stages as there were presses, before the app has redrawn.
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

from rtgp_lab.tui.stages import STAGE_KEYS


@dataclass(frozen=True)
class NavLine:
    """One line: a group header (key None) or a stage with its counter text."""

    text: str
    key: str | None = None
    counter: str = ""
    stepping: bool = False


#: The strip's names of the stages.
SHORT: dict[str, str] = {
    "application": "draws",
    "vertex": "vertex",
    "projection": "proj",
    "clipping": "clip",
    "screen": "screen",
    "setup": "setup",
    "traversal": "trav",
    "texturing": "tex",
    "shading": "shade",
    "merge": "merge",
    "culling": "cul",
}


class StageNavigator(Widget, can_focus=True):
    """The stage list; the app supplies the lines and the current stage."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up,k", "move(-1)", "prev stage", show=False),
        Binding("down,j", "move(1)", "next stage", show=False),
        Binding("left", "move(-1)", "prev stage", show=False),
        Binding("right", "move(1)", "next stage", show=False),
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
        self.strip = False
        self._spans: list[tuple[int, int, str]] = []  # the strip's (start, end, key)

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
        # Move from this press's stage at once: the next press of a burst starts from it.
        self.current = keys[(k + delta) % len(keys)]
        self.refresh()
        self.post_message(self.Chosen(self.current))

    def on_click(self, event: Click) -> None:
        if self.strip:
            for start, end, key in self._spans:
                if start <= event.x < end:
                    self.post_message(self.Chosen(key))
            return
        y = event.y
        if 0 <= y < len(self.lines) and self.lines[y].key is not None:
            self.post_message(self.Chosen(str(self.lines[y].key)))

    def _strip_line(self, width: int) -> Strip:
        base = self.rich_style
        segs: list[Segment] = []
        self._spans = []
        x = 0
        for line in self.lines:
            if line.key is None:
                continue
            # The stage's number key (STAGES order; the ones past ten have none).
            k = STAGE_KEYS.index(line.key) if line.key in STAGE_KEYS else 10
            number = f"{(k + 1) % 10} " if k < 10 else ""
            text = f"{number}{SHORT.get(line.key, line.key)}"
            style = base
            if line.key == self.current:
                style = base + Style(reverse=True, bold=True)
            elif line.stepping:
                style = base + Style(underline=True)
            if segs:
                segs.append(Segment(" ", base))
                x += 1
            segs.append(Segment(text, style))
            self._spans.append((x, x + len(text), line.key))
            x += len(text)
        return Strip(segs).crop_extend(0, width, base)

    def render_line(self, y: int) -> Strip:
        width = self.size.width
        if self.strip:
            return self._strip_line(width) if y == 0 else Strip.blank(width, self.rich_style)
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
        return 1 if self.strip else max(len(self.lines), 1)
