"""rtgp_lab: an instrumented CPU pipeline for learning real-time graphics programming.

import rtgp_lab
scene = rtgp_lab.load_scene("default")
frame = rtgp_lab.render(scene, 640, 480, trace="fragments")
frame.color                      # (480, 640, 4) uint8, row 0 at the top
frame.trace.pixel_history(320, 240)
"""

__version__ = "0.1.0"

from rtgp_lab.pipeline import GL, RULES, Frame, RenderError, Rules, render
from rtgp_lab.scene import Scene, SceneError, load_scene
from rtgp_lab.trace import PixelEvent, Trace, TraceError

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
    "render",
]
