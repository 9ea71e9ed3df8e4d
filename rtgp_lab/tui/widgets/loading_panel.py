"""LoadingPanel: what the screen shows while a worker renders or replays the frame."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from textual.app import App, ComposeResult
from textual.containers import Vertical
from textual.widgets import ProgressBar, Static

T = TypeVar("T")


class LoadingPanel(Vertical):
    """A message and a progress bar over the phases of loading."""

    def compose(self) -> ComposeResult:
        yield Static("", id="loading-text")
        yield ProgressBar(total=1, show_eta=False, id="loading-bar")

    def progress(self, message: str, done: int, total: int) -> None:
        self.query_one("#loading-text", Static).update(message)
        self.query_one("#loading-bar", ProgressBar).update(total=total, progress=done)


def load_then_install(
    app: App[Any],
    label: str,
    load: Callable[[Callable[[str, int, int], None]], T],
    install: Callable[[T], None],
    errors: tuple[type[BaseException], ...],
) -> None:
    """The body of an app's load worker (run in its thread): ``load(progress)`` with the
    LoadingPanel showing each phase, then ``install(result)`` on the UI thread. A failure
    of one of ``errors`` sets ``app.load_error``, says so on the panel and in the status
    (``app._status``), and installs nothing.
    """
    panel = app.query_one(LoadingPanel)

    def progress(message: str, done: int, total: int) -> None:
        app.call_from_thread(panel.progress, f"{label}: {message}…", done, total)

    def failed(message: str) -> None:
        app.load_error = message  # type: ignore[attr-defined]
        panel.progress(f"cannot open {label}: {message}", 0, 1)
        app._status("error (q quits)")  # type: ignore[attr-defined]

    try:
        result = load(progress)
    except errors as exc:
        message = str(exc.args[0]) if isinstance(exc, KeyError) else str(exc)
        app.call_from_thread(failed, message)
        return
    app.call_from_thread(install, result)
