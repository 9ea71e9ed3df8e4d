"""LoadingPanel: what the screen shows while a worker renders or replays the frame."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import ProgressBar, Static


class LoadingPanel(Vertical):
    """A message and a progress bar over the phases of loading."""

    def compose(self) -> ComposeResult:
        yield Static("", id="loading-text")
        yield ProgressBar(total=1, show_eta=False, id="loading-bar")

    def progress(self, message: str, done: int, total: int) -> None:
        self.query_one("#loading-text", Static).update(message)
        self.query_one("#loading-bar", ProgressBar).update(total=total, progress=done)
