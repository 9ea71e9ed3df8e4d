"""Opening what the debugger shows: a scene file, a built-in scene name or a saved trace.

    load_model("default", (640, 480), progress)   render the scene, trace level fragments
    load_model("out/trace.npz", ...)              a saved trace; replayed once at level
                                                  fragments over the whole frame if it was
                                                  recorded lighter, with a region or a filter

``progress(message, done, total)`` is called before each phase; the app runs this in a
worker thread so the screen shows (and stays responsive) while numba loads and the frame
renders.
"""

from __future__ import annotations

import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rtgp_lab.tui.model import DebuggerModel

Progress = Callable[[str, int, int], None]
PHASES = 5


def is_trace(text: str) -> bool:
    """A saved trace: an existing zip file (``.npz``), not a scene."""
    path = Path(text)
    return path.suffix == ".npz" or (path.is_file() and zipfile.is_zipfile(path))


def _quiet(message: str, done: int, total: int) -> None:
    pass


def load_model(
    source: str,
    size: tuple[int, int] = (640, 480),
    progress: Progress = _quiet,
    cull: str = "none",
) -> DebuggerModel:
    """Render or load ``source`` (a scene with culling ``cull``) and build the debugger's
    model (see the module docstring).

    Raises:
        SceneError, TraceError, RenderError: a bad scene, trace file or size.
    """
    progress("loading the pipeline (numba kernels)", 0, PHASES)
    from rtgp_lab.pipeline.frame import load_trace, render, warm_up
    from rtgp_lab.tui.data import FrameData
    from rtgp_lab.tui.model import DebuggerModel

    progress("compiling or loading the kernels", 1, PHASES)
    warm_up()
    if is_trace(source):
        trace = load_trace(source)
        full = (
            trace.level == "fragments"
            and trace.meta.get("roi") is None
            and trace.meta.get("prims") is None
            and trace.meta.get("scissor") is None
        )
        title = f"{Path(source).name} ({trace.meta['scene'].get('name', '')})"
        if not full:
            progress(f"replaying {Path(source).name} at full detail", 2, PHASES)
            trace = trace.replay(level="fragments")
        else:
            progress(f"read {Path(source).name}", 2, PHASES)
    else:
        from rtgp_lab.scene import load_scene

        scene = load_scene(source)
        w, h = size
        progress(f"rendering {scene.name} at {w}x{h}", 2, PHASES)
        frame = render(scene, w, h, trace="fragments", cull=cull)
        trace = frame.trace
        title = scene.name
    progress("deriving the stage tables", 3, PHASES)
    data = FrameData.from_trace(trace, f"{title} {trace.width}x{trace.height}")
    progress("precomputing the step timeline and overlays", 4, PHASES)
    model = DebuggerModel(data)
    model.passes = list(trace.passes)
    progress("ready", PHASES, PHASES)
    return model
