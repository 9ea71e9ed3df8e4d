"""Prompt: the one-line goto (``:``) and find (``/``) prompt above the footer.

    : pixel 320,240▏                      pixel X,Y · tri N · vertex N · … (Enter, Esc)
    / depth_pass == false and x > 300▏    no column 'dpeth_pass' in this table; columns: …

Enter posts ``Prompt.Submitted``; the app runs it and either closes the prompt or shows the
one-line error beside the text, which stays for the user to fix. Escape closes it. The
prompt remembers each kind's last text.
"""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal
from textual.message import Message
from textual.widgets import Input, Static

SIGILS = {"goto": ":", "find": "/"}
HINTS = {
    "goto": "pixel X,Y · tri N · vertex N · frag N · draw N · a stage · Enter go · Esc cancel",
    "find": "column op value [and|or …] · e.g. status == clipped · Enter find · Esc cancel",
}


class Prompt(Horizontal):
    """A sigil, an Input and a message line; hidden until ``open``."""

    DEFAULT_CSS = """
    Prompt { height: 1; display: none; background: $panel; }
    Prompt.-open { display: block; }
    Prompt #prompt-sigil { width: 2; padding: 0 0 0 1; text-style: bold; }
    Prompt Input { width: 1fr; height: 1; border: none; padding: 0; background: $panel; }
    Prompt Input:focus { border: none; }
    Prompt #prompt-message { width: 2fr; height: 1; color: $text-muted; text-wrap: nowrap;
        text-overflow: ellipsis; }
    Prompt #prompt-message.-error { color: $error; }
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "cancel", show=False),
    ]

    class Submitted(Message):
        def __init__(self, kind: str, text: str) -> None:
            super().__init__()
            self.kind = kind
            self.text = text

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.kind = "goto"
        self.history: dict[str, str] = {}

    def compose(self) -> ComposeResult:
        yield Static(":", id="prompt-sigil")
        yield Input(id="prompt-input")
        yield Static("", id="prompt-message")

    @property
    def is_open(self) -> bool:
        return self.has_class("-open")

    def open(self, kind: str) -> None:
        self.kind = kind
        self.query_one("#prompt-sigil", Static).update(SIGILS[kind])
        field = self.query_one(Input)
        field.value = ""
        self._message(HINTS[kind], error=False)
        self.add_class("-open")
        # Focus now, not after the next refresh (Widget.focus): the keys typed right after
        # the sigil are already queued and must reach the field, not the debugger's bindings.
        self.screen.set_focus(field)

    def close(self) -> None:
        self.remove_class("-open")

    def error(self, text: str) -> None:
        """Show ``text`` (one line) beside the prompt, which stays open."""
        self._message(text, error=True)

    def _message(self, text: str, error: bool) -> None:
        message = self.query_one("#prompt-message", Static)
        message.set_class(error, "-error")
        message.update(text)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.history[self.kind] = event.value
        self.post_message(self.Submitted(self.kind, event.value))

    def action_cancel(self) -> None:
        self.close()
        self.app.query_one("#table").focus()
