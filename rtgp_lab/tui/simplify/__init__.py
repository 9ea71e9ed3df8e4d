"""The simplification screen (``rtgp simplify``): a recorded quadric-error simplification,
collapse by collapse, forward and back.

    from rtgp_lab.tui.simplify import run
    run(SimplifyModel(vertices, faces, simplify_recorded(vertices, faces, 500), "nut"))

Modules: ``model`` (all state and texts, no screen), ``app`` (what draws it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rtgp_lab.tui.simplify.model import SimplifyModel


def run(model: SimplifyModel) -> int:
    """Open the simplification screen on ``model``; the exit status is 0."""
    from rtgp_lab.tui.simplify.app import SimplifyApp

    SimplifyApp(model).run()
    return 0
