"""Independent oracles for the pipeline: OpenGL through moderngl (headless EGL, Mesa llvmpipe).

Used by tests, ``rtgp compare``, benchmarks and studies; never by the pipeline itself.
"""

from rtgp_lab.reference.context import GLUnavailable, gl_context
from rtgp_lab.reference.gl import GLFrame, gl_info, render_gl
from rtgp_lab.reference.tolerances import CONFORMANCE, Tolerances

__all__ = [
    "CONFORMANCE",
    "GLFrame",
    "GLUnavailable",
    "Tolerances",
    "gl_context",
    "gl_info",
    "render_gl",
]
