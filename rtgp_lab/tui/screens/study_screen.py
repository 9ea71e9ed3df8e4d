"""StudyScreen: the speed-versus-accuracy studies, run from the TUI (``y`` in ``rtgp`` and
``rtgp collide``).

    ┌ caption: the study, running / done in s ───────────────────────────────────────────┐
    │ studies           │ the study's table, then its charts drawn in characters (the    │
    │ ▶ bounding-volumes│ figures ``rtgp study NAME --plot DIR`` writes as PNGs)         │
    └ footer ────────────────────────────────────────────────────────────────────────────┘

Enter runs the highlighted study in a worker thread (an indeterminate progress bar while it
measures: the studies time themselves, so nothing else should compete for the cores); its
printed report is captured and shown, and kept while the screen is open. Escape goes back,
q quits. Over the debugger, the debugger's keys do nothing here (``DebuggerApp.check_action``);
over ``rtgp collide``, its step keys still step the world below, as they do under its
snapshot screen.
"""

from __future__ import annotations

import io
import time
from contextlib import redirect_stdout
from typing import ClassVar

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer, OptionList, ProgressBar, Static

from rtgp_lab.tui.widgets.text_view import TextView

HINT = (
    "Enter runs the highlighted study: its table and its charts (speed against accuracy, and "
    "the stability sweep where it has one) appear here; rtgp study NAME --plot DIR writes "
    "the same charts as PNG files."
)


class StudyScreen(Screen[None]):
    """The list of studies and the last run's report."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "app.pop_screen", "back", tooltip="back to the screen below"),
        Binding("q", "app.quit", "quit", tooltip="quit"),
        Binding("r", "run", "run", tooltip="run the highlighted study (as Enter does)"),
    ]

    DEFAULT_CSS = """
    StudyScreen #study-caption { height: 1; background: $panel; padding: 0 1; }
    StudyScreen #study-list { width: 24; height: 1fr; }
    StudyScreen #study-bar { display: none; height: 1; }
    StudyScreen #study-bar.-running { display: block; }
    StudyScreen #study-text { height: 1fr; }
    """

    def __init__(self) -> None:
        super().__init__()
        self.reports: dict[str, str] = {}
        self.running: str | None = None
        self._started = 0.0

    def compose(self) -> ComposeResult:
        from rtgp_lab.study.registry import STUDIES

        yield Static("studies · Enter runs one", id="study-caption")
        with Horizontal():
            yield OptionList(*STUDIES, id="study-list")
            with Vertical():
                yield ProgressBar(total=None, show_eta=False, id="study-bar")
                yield TextView(id="study-text")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one(TextView).show(Text(HINT))
        self.query_one(OptionList).focus()

    def _caption(self, text: str) -> None:
        self.query_one("#study-caption", Static).update(text)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.start(str(event.option.prompt))

    def action_run(self) -> None:
        options = self.query_one(OptionList)
        if options.highlighted is not None:
            self.start(str(options.get_option_at_index(options.highlighted).prompt))

    def start(self, name: str) -> None:
        """Run study ``name`` (or show its report, when it already ran)."""
        if name in self.reports:
            self._show(name, self.reports[name])
            return
        if self.running is not None:
            self.notify(f"{self.running} is still running")
            return
        self.running = name
        self._started = time.perf_counter()
        self.query_one("#study-bar").add_class("-running")
        self._caption(f"study {name} · running (the study times itself: wait for it)…")
        self.query_one(TextView).show(Text(f"running {name}…"))
        self._run(name)

    @work(thread=True, exclusive=True, group="study")
    def _run(self, name: str) -> None:
        from rtgp_lab.study.registry import STUDIES

        out = io.StringIO()
        try:
            with redirect_stdout(out):
                STUDIES[name](None)
        except Exception as exc:  # a study's failure is shown, the TUI stays up
            self.app.call_from_thread(self._finished, name, f"{name} failed: {exc}", False)
            return
        self.app.call_from_thread(self._finished, name, out.getvalue(), True)

    def _finished(self, name: str, report: str, ok: bool) -> None:
        self.running = None
        self.query_one("#study-bar").remove_class("-running")
        if ok:
            self.reports[name] = report
        seconds = time.perf_counter() - self._started
        self._show(name, report, f"done in {seconds:.1f} s" if ok else "failed")

    def _show(self, name: str, report: str, how: str = "done") -> None:
        self._caption(f"study {name} · {how} · rtgp study {name} --plot DIR writes the PNGs")
        self.query_one(TextView).show(Text(report, no_wrap=True, overflow="crop"))
