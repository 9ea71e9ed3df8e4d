"""RowTable: a virtual table over millions of trace rows, formatting only the rows on screen.

    ┌ gutter: ▶ the row the step cursor just did, ● a row related to the selection
    │ fixed id columns │ value columns (scroll sideways with the column cursor)
    ─────────────────────────────────────────────────────────────────────────────
     group headers over their columns, then column headers, then one line per row

Rows the step cursor has not reached yet are dimmed. Keys and clicks post ``RowTable.Moved``
and ``RowTable.ColumnMoved``; the app moves the model's cursor and calls ``refresh``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar, Protocol

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.binding import Binding, BindingType
from textual.events import Click, MouseScrollDown, MouseScrollUp
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from rtgp_lab.tui.widgets.lines import refresh_changed

GUTTER = 2


class ColumnLike(Protocol):
    @property
    def header(self) -> str: ...
    @property
    def width(self) -> int: ...
    @property
    def group(self) -> str: ...


class RowSource(Protocol):
    """What the table draws: columns, the rows' cells and marks, the cursors."""

    @property
    def fixed(self) -> Sequence[ColumnLike]: ...
    @property
    def columns(self) -> Sequence[ColumnLike]: ...
    @property
    def n_rows(self) -> int: ...
    @property
    def cursor(self) -> int: ...
    @property
    def column(self) -> int: ...
    def cells(self, column: ColumnLike, rows: np.ndarray) -> list[str]: ...
    def marks(self, rows: np.ndarray) -> tuple[np.ndarray, int | None, int | None]: ...


class RowTable(Widget, can_focus=True):
    """Draws a RowSource; keeps its own scroll position (the first row and column shown)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up,k", "move(-1)", "row up", show=False),
        Binding("down,j", "move(1)", "row down", show=False),
        Binding("pageup", "page(-1)", "page up", show=False),
        Binding("pagedown", "page(1)", "page down", show=False),
        Binding("home", "edge(0)", "first row", show=False),
        Binding("end", "edge(1)", "last row", show=False),
        Binding("left,h", "column(-1)", "column left", show=False),
        Binding("right,l", "column(1)", "column right", show=False),
        Binding("enter", "choose", "follow", show=False,
                tooltip="follow the row (a draw: the frame after it)"),
    ]  # fmt: skip

    class Chosen(Message):
        """Enter on the cursor row."""

    class Moved(Message):
        """Move the table cursor by ``delta`` rows, or to row ``to``."""

        def __init__(self, delta: int = 0, to: int | None = None) -> None:
            super().__init__()
            self.delta = delta
            self.to = to

    class ColumnMoved(Message):
        def __init__(self, delta: int) -> None:
            super().__init__()
            self.delta = delta

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.source: RowSource | None = None
        self.top = 0
        self.left = 0
        self._lines: list[Strip] = []
        self._built: tuple[int, int] | None = None  # the size the lines were built for

    @property
    def header_lines(self) -> int:
        """Column headers, plus a line of group names when any column has a group."""
        src = self.source
        if src is not None and any(c.group for c in (*src.fixed, *src.columns)):
            return 2
        return 1

    @property
    def page(self) -> int:
        return max(self.size.height - self.header_lines, 1)

    def show(self, source: RowSource | None) -> None:
        self.source = source
        size = (self.size.width, self.size.height)
        if self._built == size:
            # Same size: rebuild now and repaint only the lines that changed.
            old = self._lines
            self._layout()
            refresh_changed(self, old, self._lines)
        else:
            self._built = None
            self.refresh()

    # Intents ------------------------------------------------------------------------------
    def action_move(self, delta: int) -> None:
        self.post_message(self.Moved(delta))

    def action_page(self, direction: int) -> None:
        self.post_message(self.Moved(direction * self.page))

    def action_edge(self, end: int) -> None:
        n = self.source.n_rows if self.source else 0
        self.post_message(self.Moved(to=n - 1 if end else 0))

    def action_choose(self) -> None:
        self.post_message(self.Chosen())

    def action_column(self, delta: int) -> None:
        self.post_message(self.ColumnMoved(delta))

    def on_click(self, event: Click) -> None:
        if self.source is None or event.y < self.header_lines:
            return
        row = self.top + event.y - self.header_lines
        if row < self.source.n_rows:
            self.post_message(self.Moved(to=row))

    def on_mouse_scroll_down(self, event: MouseScrollDown) -> None:
        event.stop()
        self.post_message(self.Moved(3))

    def on_mouse_scroll_up(self, event: MouseScrollUp) -> None:
        event.stop()
        self.post_message(self.Moved(-3))

    # Drawing ------------------------------------------------------------------------------
    def _layout(self) -> None:
        """Scroll so the cursor row and column are visible, then build the visible lines."""
        src = self.source
        width, height = self.size.width, self.size.height
        if src is None or width <= 0 or height <= 0:
            self._lines = []
            return
        page = self.page
        cur = src.cursor
        if cur < self.top:
            self.top = cur
        elif cur >= self.top + page:
            self.top = cur - page + 1
        self.top = min(max(self.top, 0), max(src.n_rows - page, 0))
        fixed_w = GUTTER + sum(c.width + 1 for c in src.fixed) + 1
        # The column cursor counts fixed columns first.
        col = src.column - len(src.fixed)
        if col >= 0:
            if col < self.left:
                self.left = col
            while self.left < col and (
                fixed_w + sum(c.width + 1 for c in src.columns[self.left : col + 1]) > width
            ):
                self.left += 1
        self.left = min(max(self.left, 0), max(len(src.columns) - 1, 0))
        rows = np.arange(self.top, min(self.top + page, src.n_rows))
        self._lines = self._build(src, rows, width)

    def _visible_columns(self, src: RowSource, width: int) -> list[ColumnLike]:
        used = GUTTER + sum(c.width + 1 for c in src.fixed) + 1
        out: list[ColumnLike] = []
        for c in src.columns[self.left :]:
            if used + c.width > width:
                break
            out.append(c)
            used += c.width + 1
        return out

    def _build(self, src: RowSource, rows: np.ndarray, width: int) -> list[Strip]:
        base = self.rich_style
        head = base + Style(bold=True)
        dim = base + Style(dim=True)
        cols = self._visible_columns(src, width)
        fixed = list(src.fixed)
        cur_col = src.column
        col_index = {id(c): k for k, c in enumerate(fixed)}
        col_index.update({id(c): len(fixed) + self.left + k for k, c in enumerate(cols)})
        shown = fixed + cols

        def cell_text(c: ColumnLike, text: str) -> str:
            return text[: c.width].rjust(c.width) + " "

        # Group line and header line.
        group_segs = [Segment(" " * GUTTER, head)]
        header_segs = [Segment(" " * GUTTER, head)]
        # A group's name spans the run of adjacent columns that share it.
        spans: list[tuple[str, int]] = []
        for k, c in enumerate(shown):
            width_k = c.width + 1 + (1 if k == len(fixed) - 1 else 0)
            if spans and spans[-1][0] == c.group and k != len(fixed):
                spans[-1] = (c.group, spans[-1][1] + width_k)
            else:
                spans.append((c.group, width_k))
        for group, span in spans:
            group_segs.append(Segment(group[: span - 1].ljust(span), head + Style(color="cyan")))
        for k, c in enumerate(shown):
            is_cur = col_index[id(c)] == cur_col
            hstyle = head + Style(underline=True, reverse=True) if is_cur else head
            header_segs.append(Segment(c.header[: c.width].rjust(c.width), hstyle))
            header_segs.append(Segment(" ", head))
            if k == len(fixed) - 1:
                header_segs.append(Segment("│", dim))
        lines = [Strip(Segment.simplify(header_segs)).crop_extend(0, width, base)]
        if self.header_lines == 2:
            lines.insert(0, Strip(Segment.simplify(group_segs)).crop_extend(0, width, base))
        if len(rows) == 0:
            return lines
        related, step_row, done = src.marks(rows)
        values = [src.cells(c, rows) for c in shown]
        for r, row in enumerate(rows.tolist()):
            is_cursor = row == src.cursor
            style = base
            if done is not None and row >= done:
                style = dim
            if related[r]:
                style = style + Style(color="bright_green")
            if is_cursor:
                style = style + Style(reverse=True, bold=True)
            mark = ("▶" if row == step_row else " ") + ("●" if related[r] else " ")
            segs = [Segment(mark, base + Style(color="yellow", bold=True))]
            for k, c in enumerate(shown):
                s = style
                if is_cursor and col_index[id(c)] == cur_col:
                    s = style + Style(underline=True)
                segs.append(Segment(cell_text(c, values[k][r]), s))
                if k == len(fixed) - 1:
                    segs.append(Segment("│", style if is_cursor else dim))
            # One segment per run of equal style: Textual's per-line work grows with segments.
            merged = Segment.simplify(segs)
            lines.append(Strip(merged).crop_extend(0, width, style if is_cursor else base))
        return lines

    def visible_rows(self) -> range:
        """The rows on screen (after the next draw)."""
        self._ensure()
        n = self.source.n_rows if self.source else 0
        return range(self.top, min(self.top + self.page, n))

    def _ensure(self) -> None:
        size = (self.size.width, self.size.height)
        if self._built != size:
            self._layout()
            self._built = size

    def render_line(self, y: int) -> Strip:
        self._ensure()
        if y < len(self._lines):
            return self._lines[y]
        return Strip.blank(self.size.width, self.rich_style)
