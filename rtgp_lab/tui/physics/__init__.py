"""The physics screen (``rtgp physics``): a recorded physics world, frame by frame, body by
body and joint by joint.

    from rtgp_lab.tui.physics import run
    run(lambda progress: trace, "ragdoll")    # the screen on a PhysicsTrace

Modules: ``model`` (all state and texts, no screen), ``app`` (what draws it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rtgp_lab.tui.physics.app import Loader


def run(loader: Loader, name: str) -> int:
    """Open the physics screen on what ``loader(progress)`` returns (run in a worker); the
    exit status is 1 when it could not be loaded."""
    from rtgp_lab.tui.physics.app import PhysicsApp

    app = PhysicsApp(loader=loader, name=name)
    app.run()
    return 1 if app.load_error else 0
