"""StepApp: what the step-through screens share (``rtgp physics``, ``rtgp collide``,
``rtgp simplify``).

Each is a title bar with the status, a timeline of steps (``StepStrip``) and panels that a
key redraws from a model: a key becomes a model call, then ``refresh_views`` draws every
panel again. Here, once: the CSS of the title bar, the loading panel, the timeline and the
panels (``STEP_CSS``, which a screen's CSS extends); the keys q ? n N g G (``step_keys``,
described in the screen's words); the status line; a change to the model and the redraw;
stepping and the timeline's click; the help screen. A screen gives ``refresh_views``,
``action_goto`` and ``action_snapshot``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, Generic, Protocol, TypeVar

from textual.app import App
from textual.binding import BindingType
from textual.widgets import Static

from rtgp_lab.tui.keymap import key
from rtgp_lab.tui.screens.help_screen import HelpScreen, binding_rows
from rtgp_lab.tui.widgets.step_strip import StepStrip
from rtgp_lab.tui.widgets.text_view import TextView

STEP_CSS = """
#titlebar { height: 1; background: $panel; color: $text; text-style: bold; padding: 0 1; }
#loading { height: 1fr; padding: 1 2; }
#loading-bar { width: 60; }
#strip-box { height: 4; }
#strip { height: 3; }
#totals { height: 1; color: $text-muted; }
.panel { border-top: solid $panel-lighten-2; border-title-color: $text-muted; }
.panel:focus, .panel:focus-within { border-top: solid $accent; border-title-color: $text; }
"""


class StepModel(Protocol):
    """What a step screen asks of its model to move along the timeline."""

    def step_by(self, delta: int) -> None: ...

    def step_to(self, step: int) -> None: ...


M = TypeVar("M", bound=StepModel)


def step_keys(next_step: str, previous: str, first: str, last: str) -> list[BindingType]:
    """The keys q ? n N g G of a step screen (g and G not in the footer); the four texts
    say what the next / previous / first / last step is there."""
    return [
        key("q", "quit"),
        key("question_mark", "help"),
        key("n", "step(1)", next_step),
        key("N", "step(-1)", previous),
        key("g", "goto(0)", first, show=False),
        key("G", "goto(1)", last, show=False),
    ]


class StepApp(App[None], Generic[M]):
    """A step screen on a model of type M (None while a worker loads it)."""

    #: The help screen's paragraph above the keys.
    INTRO: ClassVar[str] = ""

    def __init__(self, model: M | None) -> None:
        super().__init__()
        self.model: M | None = model
        self.status_line = ""

    def _status(self, text: str) -> None:
        """The title bar: the title, then ``text`` (a Static updated without layout, as in
        the debugger)."""
        line = f"{self.title} — {text}"
        if line != self.status_line:
            self.status_line = line
            self.query_one("#titlebar", Static).update(line, layout=False)

    def refresh_views(self) -> None:
        """Redraw every panel from the model."""
        raise NotImplementedError

    def _apply(self, change: Callable[[M], Any]) -> None:
        """``change(model)``, then redraw (nothing before the model is there)."""
        if self.model is not None:
            change(self.model)
            self.refresh_views()

    def action_step(self, delta: int) -> None:
        self._apply(lambda m: m.step_by(delta))

    def key_rows(self) -> list[tuple[str, str, str]]:
        """(where, keys, what) rows of the help screen."""
        return binding_rows([("everywhere", self.BINDINGS), ("text panels", TextView.BINDINGS)])

    def action_help(self) -> None:
        self.push_screen(HelpScreen(self.key_rows(), self.INTRO))

    def on_step_strip_chosen(self, message: StepStrip.Chosen) -> None:
        self._apply(lambda m: m.step_to(message.step))
