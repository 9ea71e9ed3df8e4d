"""The few raw OpenGL calls moderngl does not expose, through ctypes and eglGetProcAddress.

moderngl has no stencil state and no depth-stencil attachment, and its per-attachment clear
and blend handling is coarser than the reference needs, so the reference owns its framebuffer
and fixed-function state: this module loads those entry points from the current EGL context
and names the GL enums they take (values from the OpenGL 4.6 core headers).
"""

from __future__ import annotations

import ctypes
import ctypes.util
from typing import Any

import numpy as np

# GL enums (glcorearb.h).
NEVER, LESS, EQUAL, LEQUAL, GREATER, NOTEQUAL, GEQUAL, ALWAYS = range(0x0200, 0x0208)
ZERO, ONE = 0, 1
SRC_ALPHA, ONE_MINUS_SRC_ALPHA = 0x0302, 0x0303
FUNC_ADD = 0x8006
FRONT, BACK = 0x0404, 0x0405
CCW = 0x0901
CULL_FACE, DEPTH_TEST, STENCIL_TEST, BLEND = 0x0B44, 0x0B71, 0x0B90, 0x0BE2
SCISSOR_TEST, DEPTH_CLAMP, RASTERIZER_DISCARD = 0x0C11, 0x864F, 0x8C89
POLYGON_OFFSET_FILL, MULTISAMPLE, FRAMEBUFFER_SRGB = 0x8037, 0x809D, 0x8DB9
KEEP, REPLACE, INCR, DECR, INVERT = 0x1E00, 0x1E01, 0x1E02, 0x1E03, 0x150A
INCR_WRAP, DECR_WRAP = 0x8507, 0x8508
LAST_VERTEX_CONVENTION = 0x8E4E
FRAMEBUFFER, RENDERBUFFER = 0x8D40, 0x8D41
READ_FRAMEBUFFER = 0x8CA8
FRAMEBUFFER_COMPLETE = 0x8CD5
COLOR_ATTACHMENT0, DEPTH_STENCIL_ATTACHMENT = 0x8CE0, 0x821A
RGBA8, RGBA32F, DEPTH24_STENCIL8 = 0x8058, 0x8814, 0x88F0
COLOR, DEPTH, DEPTH_STENCIL = 0x1800, 0x1801, 0x84F9
RGBA, DEPTH_COMPONENT, STENCIL_INDEX = 0x1908, 0x1902, 0x1901
UNSIGNED_BYTE, FLOAT = 0x1401, 0x1406
PACK_ALIGNMENT, PIXEL_PACK_BUFFER = 0x0D05, 0x88EB
RENDERBUFFER_DEPTH_SIZE, RENDERBUFFER_STENCIL_SIZE = 0x8D54, 0x8D55
DRAW_FRAMEBUFFER, SAMPLE_POSITION, SAMPLES = 0x8CA9, 0x8E50, 0x80A9
SAMPLE_MASK = 0x8E51
COLOR_BUFFER_BIT, DEPTH_BUFFER_BIT, STENCIL_BUFFER_BIT, NEAREST = 0x4000, 0x0100, 0x0400, 0x2600

_u = ctypes.c_uint
_i = ctypes.c_int
_f = ctypes.c_float
_d = ctypes.c_double
_b = ctypes.c_ubyte
_p = ctypes.c_void_p

# name: (restype, argtypes)
_PROTOTYPES: dict[str, tuple[Any, tuple[Any, ...]]] = {
    "glGetError": (_u, ()),
    "glEnable": (None, (_u,)),
    "glDisable": (None, (_u,)),
    "glEnablei": (None, (_u, _u)),
    "glDisablei": (None, (_u, _u)),
    "glViewport": (None, (_i, _i, _i, _i)),
    "glDepthRange": (None, (_d, _d)),
    "glDepthFunc": (None, (_u,)),
    "glDepthMask": (None, (_b,)),
    "glColorMask": (None, (_b, _b, _b, _b)),
    "glCullFace": (None, (_u,)),
    "glFrontFace": (None, (_u,)),
    "glProvokingVertex": (None, (_u,)),
    "glBlendFuncSeparate": (None, (_u, _u, _u, _u)),
    "glBlendEquation": (None, (_u,)),
    "glStencilFunc": (None, (_u, _i, _u)),
    "glStencilOp": (None, (_u, _u, _u)),
    "glStencilMask": (None, (_u,)),
    "glStencilFuncSeparate": (None, (_u, _u, _i, _u)),
    "glStencilOpSeparate": (None, (_u, _u, _u, _u)),
    "glStencilMaskSeparate": (None, (_u, _u)),
    "glColorMaski": (None, (_u, _b, _b, _b, _b)),
    "glGenFramebuffers": (None, (_i, _p)),
    "glDeleteFramebuffers": (None, (_i, _p)),
    "glBindFramebuffer": (None, (_u, _u)),
    "glCheckFramebufferStatus": (_u, (_u,)),
    "glGenRenderbuffers": (None, (_i, _p)),
    "glDeleteRenderbuffers": (None, (_i, _p)),
    "glBindRenderbuffer": (None, (_u, _u)),
    "glRenderbufferStorage": (None, (_u, _u, _i, _i)),
    "glGetRenderbufferParameteriv": (None, (_u, _u, _p)),
    "glFramebufferRenderbuffer": (None, (_u, _u, _u, _u)),
    "glRenderbufferStorageMultisample": (None, (_u, _i, _u, _i, _i)),
    "glSampleMaski": (None, (_u, _u)),
    "glGetMultisamplefv": (None, (_u, _u, _p)),
    "glGetIntegerv": (None, (_u, _p)),
    "glBlitFramebuffer": (None, (_i, _i, _i, _i, _i, _i, _i, _i, _u, _u)),
    "glDrawBuffers": (None, (_i, _p)),
    "glClearBufferfv": (None, (_u, _i, _p)),
    "glClearBufferfi": (None, (_u, _i, _f, _i)),
    "glReadBuffer": (None, (_u,)),
    "glBindBuffer": (None, (_u, _u)),
    "glPixelStorei": (None, (_u, _i)),
    "glReadPixels": (None, (_i, _i, _i, _i, _u, _u, _p)),
    "glFinish": (None, ()),
    "glPolygonOffset": (None, (_f, _f)),
}


class GLRaw:
    """Raw GL entry points of the current EGL context, as attributes (``gl.glEnable(...)``).

    Create it after the context is current; the functions dispatch to the current context.
    """

    def __init__(self) -> None:
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        egl = ctypes.CDLL(name)
        get_proc = egl.eglGetProcAddress
        get_proc.restype = ctypes.c_void_p
        get_proc.argtypes = [ctypes.c_char_p]
        for fn_name, (restype, argtypes) in _PROTOTYPES.items():
            address = get_proc(fn_name.encode())
            if not address:
                raise RuntimeError(f"eglGetProcAddress found no {fn_name}")
            setattr(self, fn_name, ctypes.CFUNCTYPE(restype, *argtypes)(address))

    def __getattr__(self, name: str) -> Any:  # only reached for names not loaded
        raise AttributeError(f"GLRaw has no entry point {name}")

    def check(self, what: str) -> None:
        """Raise if GL recorded an error since the last check."""
        error = self.glGetError()
        if error:
            raise RuntimeError(f"OpenGL error 0x{error:04X} after {what}")

    def gen(self, kind: str) -> int:
        """A new framebuffer or renderbuffer name (``kind`` = Framebuffers | Renderbuffers)."""
        out = ctypes.c_uint(0)
        getattr(self, f"glGen{kind}")(1, ctypes.byref(out))
        return int(out.value)

    def delete(self, kind: str, name: int) -> None:
        """Delete one framebuffer or renderbuffer name."""
        value = ctypes.c_uint(name)
        getattr(self, f"glDelete{kind}")(1, ctypes.byref(value))

    def read_pixels(
        self, width: int, height: int, fmt: int, gl_type: int, shape: tuple[int, ...], dtype: type
    ) -> np.ndarray:
        """glReadPixels of the bound read framebuffer into a fresh array, rows bottom-up."""
        out: np.ndarray = np.empty(shape, dtype=dtype)
        self.glBindBuffer(PIXEL_PACK_BUFFER, 0)
        self.glPixelStorei(PACK_ALIGNMENT, 1)
        self.glReadPixels(0, 0, width, height, fmt, gl_type, out.ctypes.data)
        self.check("glReadPixels")
        return out


class RenderbufferFBO:
    """A framebuffer object whose attachments are renderbuffers: create, check, release.

    Args:
        gl: the raw entry points (the context must be current).
        width, height: size of every attachment.
        attachments: (internal format, attachment point) pairs, colour ones first; every
            colour attachment is a draw buffer, in order.
        what: named in the error when the framebuffer is incomplete.
        samples: samples per pixel (1: single-sampled storage; more: multisampled storage,
            which llvmpipe rounds up to its only multisample count, 4).
    """

    def __init__(
        self,
        gl: GLRaw,
        width: int,
        height: int,
        attachments: list[tuple[int, int]],
        what: str,
        samples: int = 1,
    ) -> None:
        self.gl, self.width, self.height, self.samples = gl, width, height, samples
        self.renderbuffers: list[int] = []
        self.name = gl.gen("Framebuffers")
        gl.glBindFramebuffer(FRAMEBUFFER, self.name)
        for internal_format, attachment in attachments:
            rb = gl.gen("Renderbuffers")
            self.renderbuffers.append(rb)
            gl.glBindRenderbuffer(RENDERBUFFER, rb)
            if samples > 1:
                gl.glRenderbufferStorageMultisample(
                    RENDERBUFFER, samples, internal_format, width, height
                )
            else:
                gl.glRenderbufferStorage(RENDERBUFFER, internal_format, width, height)
            gl.glFramebufferRenderbuffer(FRAMEBUFFER, attachment, RENDERBUFFER, rb)
        colour = [a for _, a in attachments if COLOR_ATTACHMENT0 <= a < COLOR_ATTACHMENT0 + 32]
        draw_buffers = np.asarray(colour, dtype=np.uint32)
        gl.glDrawBuffers(len(colour), draw_buffers.ctypes.data)
        status = gl.glCheckFramebufferStatus(FRAMEBUFFER)
        gl.check(f"{what} framebuffer setup")
        if status != FRAMEBUFFER_COMPLETE:
            self.release()
            raise RuntimeError(f"{what}: framebuffer incomplete (status 0x{status:04X})")

    def sample_count(self) -> int:
        """GL_SAMPLES of this framebuffer (bound): the samples the storage really has."""
        self.gl.glBindFramebuffer(FRAMEBUFFER, self.name)
        out = ctypes.c_int(0)
        self.gl.glGetIntegerv(SAMPLES, ctypes.byref(out))
        return int(out.value)

    def sample_positions(self) -> list[tuple[float, float]]:
        """glGetMultisamplefv(GL_SAMPLE_POSITION): each sample's position in the pixel,
        from its lower-left corner, y up."""
        out = []
        for i in range(self.sample_count()):
            v = (ctypes.c_float * 2)()
            self.gl.glGetMultisamplefv(SAMPLE_POSITION, i, v)
            out.append((float(v[0]), float(v[1])))
        self.gl.check("glGetMultisamplefv")
        return out

    def release(self) -> None:
        """Delete the renderbuffers and the framebuffer (the default one is bound again)."""
        for rb in self.renderbuffers:
            self.gl.delete("Renderbuffers", rb)
        self.renderbuffers = []
        if self.name:
            self.gl.glBindFramebuffer(FRAMEBUFFER, 0)
            self.gl.delete("Framebuffers", self.name)
            self.name = 0
