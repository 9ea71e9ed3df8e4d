"""The Textual step-through debugger over a frame's trace (``rtgp tui``).

    from rtgp_lab.tui import run
    run("default")                  # a built-in scene, a .toml file or a saved trace.npz

Modules: ``model`` (all state, no screen), ``data`` / ``views`` / ``follow`` / ``timeline``
/ ``buildup`` / ``overlays`` / ``formulas`` (what the model computes), ``app`` and
``widgets/`` / ``screens/`` (what draws it).
"""

from __future__ import annotations


def run(
    source: str = "default",
    size: tuple[int, int] = (640, 480),
    stage: str | None = None,
    cull: str = "none",
) -> int:
    """Open the debugger on ``source`` in this terminal; returns the exit status.

    Args:
        source: a scene file (.toml), a built-in scene name or a saved trace (.npz).
        size: (width, height) the scene is rendered at (a trace keeps its own).
        stage: the stage to show first (``rtgp_lab.tui.stages.STAGE_KEYS``), for lessons
            that open the debugger where they discuss.
        cull: the culling mode a scene is rendered with (``pipeline.cull.CULL_MODES``; a
            trace keeps its own).
    """
    from rtgp_lab.tui.app import DebuggerApp
    from rtgp_lab.tui.stages import stage as check_stage

    if stage is not None:
        check_stage(stage)
    app = DebuggerApp(source, size, stage=stage, cull=cull)
    app.run()
    return 1 if app.load_error else 0
