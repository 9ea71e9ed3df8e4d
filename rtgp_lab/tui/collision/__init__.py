"""The collision screen (``rtgp collide``): a recorded world, step by step and pair by pair.

    from rtgp_lab.tui.collision import run
    run(lambda progress: trace, "pile")       # the screen on a WorldTrace

Modules: ``model`` (all state, no screen), ``pair_table`` (the pair table's columns and
cells), ``formulas`` (the text panels), ``app`` (what draws it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rtgp_lab.tui.collision.app import Loader


def run(loader: Loader, name: str) -> int:
    """Open the collision screen in this terminal on what ``loader(progress)`` returns (run
    in a worker); the exit status is 1 when it could not be loaded."""
    from rtgp_lab.tui.collision.app import CollisionApp

    app = CollisionApp(loader=loader, name=name)
    app.run()
    return 1 if app.load_error else 0
