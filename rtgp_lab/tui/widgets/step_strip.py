"""StepStrip: a timeline of every step as a bar strip, the current step marked.

    ▁▁▂▅█▃▂▂▁▁▁▁▂▃▃▂▂▂▂▂▂▂          one cell per step (or per bucket of steps: its maximum)
     •  •  •   ▲    •               • a step with an event in the cell, ▲ the current step
    0                        149    (third line, when there is room: the ends)

The strip fits its width: with more steps than cells each cell shows the largest value of
its bucket; with fewer, each step spans several cells. A click posts ``StepStrip.Chosen``
with the step under the mouse.
"""

from __future__ import annotations

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.events import Click
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.widgets.lines import refresh_changed

BARS = "▁▂▃▄▅▆▇█"


def cell_steps(n_steps: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """(first, stop) (width,) the half-open step range each cell covers (never empty)."""
    c = np.arange(width)
    first = (c * n_steps) // width
    stop = np.maximum(((c + 1) * n_steps) // width, first + 1)
    return first.astype(np.int64), np.minimum(stop, n_steps).astype(np.int64)


def bar_levels(values: np.ndarray, first: np.ndarray, stop: np.ndarray) -> np.ndarray:
    """(width,) 0 for an all-zero cell, else ⌈8 · peak / max peak⌉ in 1..8, peak the
    largest value of the cell's steps."""
    # reduceat reduces over [first[c], first[c + 1]) (one value where they repeat) and the
    # last cell to the end: exactly [first, stop).
    peak = np.maximum.reduceat(values, first) if len(values) else np.zeros(len(first))
    top = float(peak.max()) if len(peak) else 0.0
    if top <= 0:
        return np.zeros(len(first), np.int64)
    return np.where(peak > 0, np.ceil(8 * peak / top).clip(1, 8), 0).astype(np.int64)


class StepStrip(Widget):
    """Draws a per-step series, its events and the current step."""

    class Chosen(Message):
        """The learner clicked the strip at ``step``."""

        def __init__(self, step: int) -> None:
            super().__init__()
            self.step = step

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.values = np.zeros(0, np.int64)
        self.events = np.zeros(0, np.int64)
        self.step = 0
        self._lines: list[Strip] = []
        self._built: tuple[int, int] | None = None

    def show(self, values: np.ndarray, events: np.ndarray, step: int) -> None:
        """Draw ``values`` (S,), mark the ``events`` steps and the current ``step``."""
        self.values = np.asarray(values)
        self.events = np.asarray(events, dtype=np.int64)
        self.step = step
        if self._built == (self.size.width, self.size.height):
            old = self._lines
            self._build()
            refresh_changed(self, old, self._lines)
        else:
            self._built = None
            self.refresh()

    def on_click(self, event: Click) -> None:
        n, width = len(self.values), self.size.width
        if n and 0 <= event.x < width:
            first, _ = cell_steps(n, width)
            self.post_message(self.Chosen(int(first[event.x])))

    def _build(self) -> None:
        width, height = self.size.width, self.size.height
        self._built = (width, height)
        n = len(self.values)
        if width <= 0 or height <= 0 or n == 0:
            self._lines = []
            return
        base = self.rich_style
        bar, zero = base + Style(color="cyan"), base + Style(color="grey35")
        here = base + Style(color="black", bgcolor="yellow", bold=True)
        mark = base + Style(color="magenta", bold=True)
        first, stop = cell_steps(n, width)
        levels = bar_levels(self.values.astype(np.float64), first, stop)
        current = (first <= self.step) & (self.step < stop)
        has_event = np.zeros(width, bool)
        if len(self.events):
            lo = np.searchsorted(self.events, first)
            hi = np.searchsorted(self.events, stop)
            has_event = hi > lo
        bars = [
            Segment(BARS[max(lv - 1, 0)], here if cur else (bar if lv else zero))
            for lv, cur in zip(levels.tolist(), current.tolist(), strict=True)
        ]
        marks = [
            Segment("▲", here) if cur else Segment("•" if ev else " ", mark if ev else base)
            for ev, cur in zip(has_event.tolist(), current.tolist(), strict=True)
        ]
        lines = [Strip(Segment.simplify(bars), width), Strip(Segment.simplify(marks), width)]
        if height >= 3:
            left, right = "0", str(n - 1)
            label = f"step {self.step}"
            at = int(np.flatnonzero(current)[0]) if current.any() else 0
            row = [" "] * width
            for i, ch in enumerate(left):
                row[i] = ch
            for i, ch in enumerate(right):
                row[width - len(right) + i] = ch
            start = min(
                max(at - len(label) // 2, len(left) + 1), width - len(right) - len(label) - 1
            )
            if start > len(left):
                for i, ch in enumerate(label):
                    row[start + i] = ch
            lines.append(Strip([Segment("".join(row), base + Style(dim=True))], width))
        self._lines = lines[:height]

    def render_line(self, y: int) -> Strip:
        if self._built != (self.size.width, self.size.height):
            self._build()
        if y < len(self._lines):
            return self._lines[y]
        return Strip.blank(self.size.width, self.rich_style)
