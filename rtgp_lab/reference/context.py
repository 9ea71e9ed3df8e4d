"""The reference's OpenGL context: one headless EGL context on Mesa llvmpipe per process,
shared by ``reference/gl.py`` and ``reference/gl_texture.py``."""

from __future__ import annotations

import functools

import moderngl


class GLUnavailable(RuntimeError):
    """The headless EGL context on Mesa llvmpipe could not be created."""


@functools.lru_cache(maxsize=1)
def gl_context() -> moderngl.Context:
    """The process's standalone EGL context on Mesa llvmpipe, created on first call.

    Raises:
        GLUnavailable: EGL could not create a context, or it is not llvmpipe (the reference is
            defined as llvmpipe; on a machine with a GPU driver set LIBGL_ALWAYS_SOFTWARE=1).
    """
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)  # type: ignore[arg-type]
    except Exception as exc:
        raise GLUnavailable(
            f"could not create a headless EGL OpenGL context on Mesa llvmpipe: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    make_current(ctx)
    renderer = str(ctx.info["GL_RENDERER"])
    if "llvmpipe" not in renderer:
        ctx.release()
        raise GLUnavailable(
            f"the EGL context is {renderer!r}, not Mesa llvmpipe, so it could not serve as the "
            "reference; set LIBGL_ALWAYS_SOFTWARE=1 to get llvmpipe"
        )
    return ctx


def make_current(ctx: moderngl.Context) -> None:
    """Make ``ctx`` the thread's current context (raw GL calls go to the current one)."""
    ctx.__enter__()
