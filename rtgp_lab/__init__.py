"""rtgp_lab: an instrumented CPU pipeline for learning real-time graphics programming.

    import rtgp_lab
    scene = rtgp_lab.load_scene("default")
    frame = rtgp_lab.render(scene, 640, 480, trace="fragments")
    frame.color                      # (480, 640, 4) uint8, row 0 at the top
    frame.trace.pixel_history(320, 240)

The names below load lazily, so ``import rtgp_lab.geometry`` does not pull in numba.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS: dict[str, str] = {
    "GL": "rtgp_lab.pipeline.rules",
    "RULES": "rtgp_lab.pipeline.rules",
    "Rules": "rtgp_lab.pipeline.rules",
    "Frame": "rtgp_lab.pipeline.frame",
    "RenderError": "rtgp_lab.pipeline.frame",
    "render": "rtgp_lab.pipeline.frame",
    "load_trace": "rtgp_lab.pipeline.frame",
    "Scene": "rtgp_lab.scene.model",
    "SceneError": "rtgp_lab.scene.errors",
    "load_scene": "rtgp_lab.scene.load",
    "PixelEvent": "rtgp_lab.trace.trace",
    "Trace": "rtgp_lab.trace.trace",
    "TraceError": "rtgp_lab.trace.store",
}

__all__ = [
    "GL",
    "RULES",
    "Frame",
    "PixelEvent",
    "RenderError",
    "Rules",
    "Scene",
    "SceneError",
    "Trace",
    "TraceError",
    "__version__",
    "load_scene",
    "load_trace",
    "render",
]

if TYPE_CHECKING:
    from rtgp_lab.pipeline.frame import Frame, RenderError, load_trace, render
    from rtgp_lab.pipeline.rules import GL, RULES, Rules
    from rtgp_lab.scene.errors import SceneError
    from rtgp_lab.scene.load import load_scene
    from rtgp_lab.scene.model import Scene
    from rtgp_lab.trace.store import TraceError
    from rtgp_lab.trace.trace import PixelEvent, Trace


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'rtgp_lab' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
