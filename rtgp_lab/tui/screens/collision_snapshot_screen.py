"""CollisionSnapshotScreen: the 3D picture of a collision step (``snapshot.collision``).

The debugger's SnapshotScreen (worker thread, half-block picture, ``w`` writes a PNG) with
the collision views: ``v`` switches between the whole world and the selected pair. The
app's step keys still work here: ``show_step`` renders the new step's picture (a picture
still being made for the old step is dropped).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

import numpy as np
from textual.binding import Binding, BindingType

from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

#: picture(step, pair or None, view) -> (H, W, 3) uint8
Picture = Callable[[int, "tuple[int, int] | None", str], np.ndarray]


class CollisionSnapshotScreen(SnapshotScreen):
    """Shows ``picture(step, pair, view)`` for the views ``world`` and ``pair``."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "app.pop_screen", "back", tooltip="back to the collision screen"),
        Binding("q", "app.quit", "quit", tooltip="quit"),
        Binding("v", "toggle_view", "world / pair",
                tooltip="the whole world, or framed on the selected pair"),
        Binding("w", "write", "write PNG", tooltip="write the picture as a PNG in this folder"),
    ]  # fmt: skip

    def __init__(
        self, picture: Picture, world: str, step: int, pair: tuple[int, int] | None
    ) -> None:
        self.picture = picture
        self.world = world
        self.step = step
        self.pair = pair
        super().__init__(self._picture_of, f"{world}-step{step}", "world")

    def _picture_of(self, view: str) -> np.ndarray:
        return self.picture(self.step, self.pair, view)

    def show_step(self, step: int, pair: tuple[int, int] | None) -> None:
        """Show the picture of another step (or pair), made afresh."""
        if (step, pair) == (self.step, self.pair):
            return
        self.step, self.pair = step, pair
        self.scene_name = f"{self.world}-step{step}"
        self.images.clear()
        self._show()

    def action_toggle_view(self) -> None:
        self.view = "pair" if self.view == "world" else "world"
        self._show()
