"""SnapshotScreen: a pyvista picture of the frame in half-block cells, made in a worker.

``v`` switches between world space (meshes, frustum, selection) and NDC (canonical view
volume, the triangle before and after clipping); ``w`` writes the picture as a PNG in the
current folder; escape goes back, q quits. The debugger's keys do nothing here.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

import numpy as np
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.screen import Screen
from textual.widgets import Footer, LoadingIndicator, Static
from textual.worker import get_current_worker

from rtgp_lab.tui.widgets.picture import Picture

Render = Callable[[str], np.ndarray]


class SnapshotScreen(Screen[None]):
    """Shows ``render(view)``; the picture is made in a thread so the UI never freezes."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "app.pop_screen", "back", tooltip="back to the debugger"),
        Binding("q", "app.quit", "quit", tooltip="quit"),
        Binding("v", "toggle_view", "world / NDC"),
        Binding("w", "write", "write PNG"),
    ]

    DEFAULT_CSS = """
    SnapshotScreen #snap-caption { height: 1; background: $panel; padding: 0 1; }
    SnapshotScreen #snap-picture { height: 1fr; }
    SnapshotScreen LoadingIndicator { height: 1fr; }
    """

    def __init__(self, render: Render, name: str, view: str = "world") -> None:
        super().__init__()
        self.render_view = render
        self.scene_name = name
        self.view = view
        self.images: dict[str, np.ndarray] = {}

    def compose(self) -> ComposeResult:
        yield Static("", id="snap-caption")
        yield LoadingIndicator(id="snap-loading")
        yield Picture(id="snap-picture")
        yield Footer()

    def on_mount(self) -> None:
        self._show()

    def _caption(self, text: str) -> None:
        self.query_one("#snap-caption", Static).update(text)

    def _show(self) -> None:
        picture = self.query_one(Picture)
        loading = self.query_one(LoadingIndicator)
        if self.view in self.images:
            loading.display = False
            picture.display = True
            picture.show(self.images[self.view])
            self._caption(f"3D snapshot · {self.view} · v: switch view · w: write PNG")
        else:
            loading.display = True
            picture.display = False
            self._caption(f"rendering the {self.view} picture with pyvista (off-screen)…")
            self._make_picture(self.view)

    @work(thread=True, exclusive=True, group="snapshot")
    def _make_picture(self, view: str) -> None:
        try:
            image = self.render_view(view)
        except Exception as exc:  # a missing GPU context or VTK error: say so, stay alive
            self.app.call_from_thread(self._caption, f"snapshot failed: {exc}")
            return
        if not get_current_worker().is_cancelled:
            self.app.call_from_thread(self._done, view, image)

    def _done(self, view: str, image: np.ndarray) -> None:
        self.images[view] = image
        if view == self.view:
            self._show()

    def action_toggle_view(self) -> None:
        self.view = "ndc" if self.view == "world" else "world"
        self._show()

    def action_write(self) -> None:
        from rtgp_lab.snapshot import save_png

        image = self.images.get(self.view)
        if image is None:
            self.notify("the picture is not ready yet")
            return
        path = Path(f"rtgp-{self.scene_name}-{self.view}.png")
        try:
            save_png(image, path)
        except OSError as exc:
            self.notify(f"{exc.filename}: {exc.strerror}", severity="error")
            return
        self.notify(f"wrote {path}")
