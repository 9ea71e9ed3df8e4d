"""HelpScreen: every key binding, grouped by where it works (``?`` opens it, escape or ``?``
closes it, ``q`` quits as everywhere)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

_KEY_NAMES = {
    "up": "↑",
    "down": "↓",
    "left": "←",
    "right": "→",
    "shift+up": "⇧↑",
    "shift+down": "⇧↓",
    "shift+left": "⇧←",
    "shift+right": "⇧→",
    "pageup": "PgUp",
    "pagedown": "PgDn",
    "home": "Home",
    "end": "End",
    "enter": "Enter",
    "escape": "Esc",
    "question_mark": "?",
    "right_square_bracket": "]",
    "left_square_bracket": "[",
    "plus": "+",
    "equals_sign": "=",
    "minus": "-",
    "tab": "Tab",
    "shift+tab": "⇧Tab",
    "ctrl+p": "^p",
}


def key_display(keys: str) -> str:
    """``up,k`` -> ``↑ k``."""
    return " ".join(_KEY_NAMES.get(k.strip(), k.strip()) for k in keys.split(","))


def binding_rows(groups: Sequence[tuple[str, Sequence[BindingType]]]) -> list[tuple[str, str, str]]:
    """(where, keys, what) for every Binding in ``groups`` of (where, BINDINGS)."""
    rows = []
    for where, bindings in groups:
        for b in bindings:
            if isinstance(b, Binding):
                rows.append((where, key_display(b.key), b.tooltip or b.description or b.action))
            elif isinstance(b, tuple) and len(b) >= 2:
                rows.append((where, key_display(str(b[0])), str(b[2] if len(b) > 2 else b[1])))
    return rows


class HelpScreen(ModalScreen[None]):
    """A scrolling table of (where, keys, what)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,question_mark", "dismiss", "close help"),
        Binding("q", "app.quit", "quit"),
    ]

    DEFAULT_CSS = """
    HelpScreen { align: center middle; }
    HelpScreen > VerticalScroll {
        width: 90%; max-width: 100; height: 90%;
        border: round $accent; background: $surface; padding: 0 1;
    }
    """

    def __init__(self, rows: Sequence[tuple[str, str, str]], intro: str = "") -> None:
        super().__init__()
        self.rows = list(rows)
        self.intro = intro

    def compose(self) -> ComposeResult:
        table = Table(box=None, expand=True, show_edge=False, pad_edge=False)
        table.add_column("where", style="dim", no_wrap=True)
        table.add_column("keys", style="bold yellow", no_wrap=True)
        table.add_column("what")
        last = None
        for where, keys, what in self.rows:
            table.add_row(where if where != last else "", keys, what)
            last = where
        with VerticalScroll():
            yield Static(Text(self.intro + "\n", style="bold"), id="help-intro")
            yield Static(table, id="help-table")
