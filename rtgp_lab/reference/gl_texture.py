"""The OpenGL reference for texture sampling: llvmpipe's texture units, read back exactly.

Two entry points:

* ``sample_gl(texture, sampler, width, height, uv_from_pixel)`` draws one full-viewport
  quad whose fragment shader computes, at each pixel centre P = (x + ½, y + ½) (window, y up),
  the projective mapping h = M·(P_x, P_y, 1), uv = h.xy / h.z in float32 (M = uv_from_pixel,
  3 × 3), and samples the texture there with ``texture()`` (implicit derivatives, so llvmpipe
  takes them inside each 2 × 2 quad). It reads back the texel as RGBA8 and as float32, the uv
  and ``textureQueryLod`` (level accessed, λ).
* ``render_textured_gl(scene, width, height)`` draws a scene whose meshes carry uvs and a
  material texture, unlit: colour = base colour × texture(uv) (the CPU pipeline's rule).

Both use their own framebuffer (RGBA8 + RGBA32F attachments, no depth for the quad) so that
llvmpipe's single-RGBA8 "linear" fast path, which samples differently, is never taken.
Images leave with row 0 = the TOP row (window y = H − 1 − row), as in ``reference/gl.py``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import types
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from rtgp_lab.reference import _glraw as glr
from rtgp_lab.reference.context import gl_context, make_current
from rtgp_lab.scene.model import Mesh, Scene
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sampler import Sampler

# GL enums (glcorearb.h) of texturing.
TEXTURE_2D, TEXTURE0 = 0x0DE1, 0x84C0
TEXTURE_MAG_FILTER, TEXTURE_MIN_FILTER = 0x2800, 0x2801
TEXTURE_WRAP_S, TEXTURE_WRAP_T = 0x2802, 0x2803
TEXTURE_BORDER_COLOR = 0x1004
TEXTURE_MIN_LOD, TEXTURE_MAX_LOD = 0x813A, 0x813B
TEXTURE_BASE_LEVEL, TEXTURE_MAX_LEVEL = 0x813C, 0x813D
TEXTURE_LOD_BIAS = 0x8501
TEXTURE_MAX_ANISOTROPY, MAX_TEXTURE_MAX_ANISOTROPY = 0x84FE, 0x84FF
UNPACK_ALIGNMENT, PIXEL_UNPACK_BUFFER = 0x0CF5, 0x88EC
GL_FILTERS = {
    "nearest": 0x2600,
    "linear": 0x2601,
    "nearest_mipmap_nearest": 0x2700,
    "linear_mipmap_nearest": 0x2701,
    "nearest_mipmap_linear": 0x2702,
    "linear_mipmap_linear": 0x2703,
}
GL_WRAPS = {
    "repeat": 0x2901,
    "clamp_to_edge": 0x812F,
    "clamp_to_border": 0x812D,
    "mirrored_repeat": 0x8370,
    "mirror_clamp_to_edge": 0x8743,
}

_u, _i, _f, _p = ctypes.c_uint, ctypes.c_int, ctypes.c_float, ctypes.c_void_p
_PROTOTYPES: dict[str, tuple[Any, tuple[Any, ...]]] = {
    "glGenTextures": (None, (_i, _p)),
    "glDeleteTextures": (None, (_i, _p)),
    "glBindTexture": (None, (_u, _u)),
    "glActiveTexture": (None, (_u,)),
    "glTexImage2D": (None, (_u, _i, _i, _i, _i, _i, _u, _u, _p)),
    "glTexParameteri": (None, (_u, _u, _i)),
    "glTexParameterf": (None, (_u, _u, _f)),
    "glTexParameterfv": (None, (_u, _u, _p)),
    "glGetFloatv": (None, (_u, _p)),
}

_QUAD_VS = """
#version 450 core
in vec2 a_position;
void main() { gl_Position = vec4(a_position, 0.0, 1.0); }
"""

_QUAD_FS = """
#version 450 core
uniform sampler2D tex;
uniform mat3 uv_from_pixel;
layout(location = 0) out vec4 f_color;
layout(location = 1) out vec4 f_value;
layout(location = 2) out vec4 f_uv_lod;
void main() {
    vec3 h = uv_from_pixel * vec3(gl_FragCoord.xy, 1.0);
    vec2 uv = h.xy / h.z;
    vec4 c = texture(tex, uv);
    f_color = c;
    f_value = c;
    f_uv_lod = vec4(uv, textureQueryLod(tex, uv));
}
"""

_MESH_VS = """
#version 450 core
uniform mat4 clip_from_model;
in vec4 a_position;
in vec4 a_color;
in vec2 a_uv;
out vec4 v_color;
out vec2 v_uv;
void main() {
    gl_Position = clip_from_model * a_position;
    v_color = a_color;
    v_uv = a_uv;
}
"""

_MESH_FS = """
#version 450 core
uniform sampler2D tex;
uniform int textured;
in vec4 v_color;
in vec2 v_uv;
layout(location = 0) out vec4 f_color;
layout(location = 1) out vec4 f_value;
layout(location = 2) out vec4 f_uv_lod;
void main() {
    vec4 t = textured == 1 ? texture(tex, v_uv) : vec4(1.0);
    f_color = v_color * t;
    f_value = t;
    f_uv_lod = vec4(v_uv, textured == 1 ? textureQueryLod(tex, v_uv) : vec2(0.0));
}
"""


@dataclass(frozen=True, eq=False)
class GLSamples:
    """What one reference draw read back; row 0 = the top row, window y = H − 1 − row.

    Attributes:
        color: (H, W, 4) uint8 the fragment colour in the RGBA8 attachment.
        value: (H, W, 4) float32 the sampled texel (unquantized, RGBA32F attachment).
        uv: (H, W, 2) float32 the uv the shader sampled at; −1 where nothing was drawn.
        query_lod: (H, W, 2) float32 textureQueryLod: (mipmap level accessed, computed λ).
        renderer: GL_RENDERER.
    """

    color: np.ndarray
    value: np.ndarray
    uv: np.ndarray
    query_lod: np.ndarray
    renderer: str


class _TexGL:
    """The raw texture entry points (loaded like ``_glraw.GLRaw``) plus GLRaw itself."""

    def __init__(self) -> None:
        self.raw = glr.GLRaw()
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
        get_proc = egl.eglGetProcAddress
        get_proc.restype = ctypes.c_void_p
        get_proc.argtypes = [ctypes.c_char_p]
        self.fn = types.SimpleNamespace()
        for name, (restype, argtypes) in _PROTOTYPES.items():
            address = get_proc(name.encode())
            if not address:
                raise RuntimeError(f"eglGetProcAddress found no {name}")
            setattr(self.fn, name, ctypes.CFUNCTYPE(restype, *argtypes)(address))


@dataclass(frozen=True, eq=False)
class _TexReference:
    ctx: moderngl.Context
    quad: moderngl.Program
    mesh: moderngl.Program
    gl: _TexGL


def _reference() -> _TexReference:
    """The cached texture reference, its context made current (see context.make_current)."""
    ref = _create_reference()
    make_current(ref.ctx)
    return ref


@functools.lru_cache(maxsize=1)
def _create_reference() -> _TexReference:
    ctx = gl_context()
    quad = ctx.program(vertex_shader=_QUAD_VS, fragment_shader=_QUAD_FS)
    mesh = ctx.program(vertex_shader=_MESH_VS, fragment_shader=_MESH_FS)
    return _TexReference(ctx, quad, mesh, _TexGL())


def max_anisotropy_gl() -> float:
    """GL_MAX_TEXTURE_MAX_ANISOTROPY of the reference context."""
    ref = _reference()
    out = (ctypes.c_float * 1)()
    ref.gl.fn.glGetFloatv(MAX_TEXTURE_MAX_ANISOTROPY, out)
    ref.gl.raw.check("glGetFloatv(MAX_TEXTURE_MAX_ANISOTROPY)")
    return float(out[0])


def new_texture(gl: _TexGL, target: int) -> int:
    """A new texture object bound to ``target`` on unit 0, pixels unpacked from client
    memory with alignment 1."""
    name = ctypes.c_uint(0)
    gl.fn.glGenTextures(1, ctypes.byref(name))
    gl.fn.glActiveTexture(TEXTURE0)
    gl.fn.glBindTexture(target, name.value)
    gl.raw.glBindBuffer(PIXEL_UNPACK_BUFFER, 0)
    gl.raw.glPixelStorei(UNPACK_ALIGNMENT, 1)
    return int(name.value)


def tex_image(gl: _TexGL, target: int, level: int, texels: np.ndarray, rgba8: bool) -> None:
    """glTexImage2D of one (h, w, 4) level: RGBA8 from uint8 or RGBA32F from float32."""
    data = np.ascontiguousarray(texels, dtype=np.uint8 if rgba8 else np.float32)
    h, w = data.shape[:2]
    gl.fn.glTexImage2D(
        target, level, glr.RGBA8 if rgba8 else glr.RGBA32F, w, h, 0, glr.RGBA,
        glr.UNSIGNED_BYTE if rgba8 else glr.FLOAT, data.ctypes.data,
    )  # fmt: skip


def set_filtering(gl: _TexGL, target: int, n_levels: int, sampler: Sampler) -> None:
    """Levels 0 … n_levels − 1, ``sampler``'s filters, LOD bias and LOD clamps."""
    fn = gl.fn
    fn.glTexParameteri(target, TEXTURE_BASE_LEVEL, 0)
    fn.glTexParameteri(target, TEXTURE_MAX_LEVEL, n_levels - 1)
    fn.glTexParameteri(target, TEXTURE_MAG_FILTER, GL_FILTERS[sampler.mag_filter])
    fn.glTexParameteri(target, TEXTURE_MIN_FILTER, GL_FILTERS[sampler.min_filter])
    fn.glTexParameterf(target, TEXTURE_LOD_BIAS, float(sampler.lod_bias))
    fn.glTexParameterf(target, TEXTURE_MIN_LOD, float(sampler.min_lod))
    fn.glTexParameterf(target, TEXTURE_MAX_LOD, float(sampler.max_lod))


def _upload(gl: _TexGL, texture: Texture, sampler: Sampler) -> int:
    """A GL texture object with every level of ``texture`` and ``sampler``'s state."""
    fn = gl.fn
    name = new_texture(gl, TEXTURE_2D)
    for k, level in enumerate(texture.levels):
        tex_image(gl, TEXTURE_2D, k, level, texture.format == "rgba8")
    set_filtering(gl, TEXTURE_2D, texture.n_levels, sampler)
    fn.glTexParameteri(TEXTURE_2D, TEXTURE_WRAP_S, GL_WRAPS[sampler.wrap_s])
    fn.glTexParameteri(TEXTURE_2D, TEXTURE_WRAP_T, GL_WRAPS[sampler.wrap_t])
    border = (ctypes.c_float * 4)(*(float(c) for c in sampler.border_color))
    fn.glTexParameterfv(TEXTURE_2D, TEXTURE_BORDER_COLOR, border)
    fn.glTexParameterf(TEXTURE_2D, TEXTURE_MAX_ANISOTROPY, float(sampler.max_anisotropy))
    gl.raw.check("texture upload")
    return name


def _delete_texture(gl: _TexGL, name: int) -> None:
    value = ctypes.c_uint(name)
    gl.fn.glDeleteTextures(1, ctypes.byref(value))


@dataclass(frozen=True, eq=False)
class BoundTexture:
    """A texture object for draws of ``reference/gl.py`` and ``reference/gl_timed.py``:
    ``bind`` puts it on texture unit 0 again, ``release`` deletes it."""

    gl: _TexGL
    name: int

    unit: int = 0

    def bind(self) -> None:
        """Bind the texture object to its unit (the context must be current); unit 0
        active afterwards."""
        self.gl.fn.glActiveTexture(TEXTURE0 + self.unit)
        self.gl.fn.glBindTexture(TEXTURE_2D, self.name)
        self.gl.fn.glActiveTexture(TEXTURE0)

    def release(self) -> None:
        _delete_texture(self.gl, self.name)


def bind_texture(texture: Texture, sampler: Sampler, unit: int = 0) -> BoundTexture:
    """Upload ``texture`` with ``sampler``'s state and bind it to texture unit ``unit``
    (uploaded through unit 0, which a texture on another unit leaves unbound)."""
    ref = _reference()
    bound = BoundTexture(ref.gl, _upload(ref.gl, texture, sampler), unit)
    if unit != 0:
        ref.gl.fn.glBindTexture(TEXTURE_2D, 0)
        bound.bind()
    return bound


class _Target(glr.RenderbufferFBO):
    """RGBA8 + two RGBA32F colour attachments (cleared to 0 / −1), optional D24S8."""

    def __init__(self, raw: glr.GLRaw, width: int, height: int, depth: bool) -> None:
        self.raw = raw
        formats = (glr.RGBA8, glr.RGBA32F, glr.RGBA32F)
        attachments = [(f, glr.COLOR_ATTACHMENT0 + i) for i, f in enumerate(formats)]
        if depth:
            attachments.append((glr.DEPTH24_STENCIL8, glr.DEPTH_STENCIL_ATTACHMENT))
        super().__init__(raw, width, height, attachments, "gl_texture")
        raw.glViewport(0, 0, width, height)
        raw.glDepthRange(0.0, 1.0)
        for cap in (glr.SCISSOR_TEST, glr.CULL_FACE, glr.STENCIL_TEST, glr.MULTISAMPLE,
                    glr.FRAMEBUFFER_SRGB, glr.RASTERIZER_DISCARD, glr.DEPTH_CLAMP):  # fmt: skip
            raw.glDisable(cap)
        for i in range(3):
            raw.glDisablei(glr.BLEND, i)
        raw.glColorMask(1, 1, 1, 1)
        raw.glDepthMask(1)
        raw.glClearBufferfv(glr.COLOR, 0, (ctypes.c_float * 4)(0.0, 0.0, 0.0, 0.0))
        for i in (1, 2):
            raw.glClearBufferfv(glr.COLOR, i, (ctypes.c_float * 4)(-1.0, -1.0, -1.0, -1.0))
        if depth:
            raw.glClearBufferfi(glr.DEPTH_STENCIL, 0, 1.0, 0)
            raw.glEnable(glr.DEPTH_TEST)
            raw.glDepthFunc(glr.LESS)
        else:
            raw.glDisable(glr.DEPTH_TEST)
        raw.check("gl_texture target")

    def read(self, renderer: str) -> GLSamples:
        raw, w, h = self.raw, self.width, self.height
        raw.glFinish()
        raw.glBindFramebuffer(glr.READ_FRAMEBUFFER, self.name)

        def color(i: int, gl_type: int, dtype: type) -> np.ndarray:
            raw.glReadBuffer(glr.COLOR_ATTACHMENT0 + i)
            out = raw.read_pixels(w, h, glr.RGBA, gl_type, (h, w, 4), dtype)[::-1]
            return np.ascontiguousarray(out)

        rgba = color(0, glr.UNSIGNED_BYTE, np.uint8)
        value = color(1, glr.FLOAT, np.float32)
        uv_lod = color(2, glr.FLOAT, np.float32)
        return GLSamples(
            color=rgba,
            value=value,
            uv=np.ascontiguousarray(uv_lod[..., :2]),
            query_lod=np.ascontiguousarray(uv_lod[..., 2:]),
            renderer=renderer,
        )


def _set(program: moderngl.Program, name: str, value: np.ndarray | np.generic) -> None:
    if name in program:
        member = program[name]
        assert isinstance(member, moderngl.Uniform)
        member.write(np.ascontiguousarray(value).tobytes())


def sample_gl(
    texture: Texture, sampler: Sampler, width: int, height: int, uv_from_pixel: np.ndarray
) -> GLSamples:
    """Sample ``texture`` with ``sampler`` at uv = (M·(x+½, y+½, 1)).xy / (...).z per pixel.

    Args:
        texture: the levels to upload (GL_TEXTURE_MAX_LEVEL = n_levels − 1).
        sampler: wrap, filters, LOD bias / clamps and anisotropy (``lod`` and ``precision``
            describe our model and are ignored here).
        width, height: viewport in pixels.
        uv_from_pixel: (3, 3) projective map from window pixel-centre coordinates (y up) to
            homogeneous uv, sent as float32.

    Returns:
        GLSamples (every pixel is drawn).

    Raises:
        GLUnavailable: no llvmpipe context.
    """
    ref = _reference()
    m = np.asarray(uv_from_pixel, dtype=np.float64)
    if m.shape != (3, 3):
        raise ValueError(f"sample_gl: uv_from_pixel must be (3, 3), got {m.shape}")
    target = _Target(ref.gl.raw, int(width), int(height), depth=False)
    tex = _upload(ref.gl, texture, sampler)
    try:
        _set(ref.quad, "uv_from_pixel", m.T.astype(np.float32))  # column-major
        _set(ref.quad, "tex", np.int32(0))
        quad = np.array([[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]], np.float32)
        buffer = ref.ctx.buffer(quad.tobytes())
        vao = ref.ctx.vertex_array(ref.quad, [(buffer, "2f", "a_position")])
        try:
            vao.render(moderngl.TRIANGLES, vertices=6)
            ref.gl.raw.check("sample_gl draw")
            return target.read(str(ref.ctx.info["GL_RENDERER"]))
        finally:
            vao.release()
            buffer.release()
    finally:
        _delete_texture(ref.gl, tex)
        target.release()


def uv_at_pixels(uv_from_pixel: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The quad shader's uv at pixel centres (x + ½, y + ½), in float32 like the shader.

    Args:
        uv_from_pixel: (3, 3) projective map.
        x, y: integer window pixel coordinates (y up), any equal shape.

    Returns:
        (..., 2) float32 uv (products and sums in float32; exact when M's entries and the
        half-integer coordinates need few bits, as the conformance tests choose them).
    """
    m = np.asarray(uv_from_pixel, dtype=np.float32)
    px = np.asarray(x, dtype=np.float32) + np.float32(0.5)
    py = np.asarray(y, dtype=np.float32) + np.float32(0.5)
    h = [m[r, 0] * px + m[r, 1] * py + m[r, 2] for r in range(3)]
    return np.stack([h[0] / h[2], h[1] / h[2]], axis=-1).astype(np.float32)


def render_textured_gl(scene: Scene, width: int, height: int) -> GLSamples:
    """Draw ``scene`` unlit with textures: colour = base colour × texture(uv).

    Each mesh is one glDrawArrays of its un-indexed triangles, in scene order, with depth
    test LESS into D24S8, no culling and no blending (the scene's fixed-function state is
    not applied: this reference is for texture conformance). Meshes without a texture draw
    their base colour. Vertex colours (or the material colour) and uvs are smooth
    (perspective-correct) varyings.

    Returns:
        GLSamples: color (RGBA8), value (the texel, float), uv and textureQueryLod; −1 in the
        float attachments where nothing was drawn.
    """
    ref = _reference()
    target = _Target(ref.gl.raw, int(width), int(height), depth=True)
    clear = (ctypes.c_float * 4)(*(float(c) for c in scene.state.clear_color))
    ref.gl.raw.glClearBufferfv(glr.COLOR, 0, clear)
    try:
        cam = scene.camera
        for mesh in scene.meshes:
            _draw_textured(ref, mesh, cam.clip_from_view @ cam.view_from_world)
        return target.read(str(ref.ctx.info["GL_RENDERER"]))
    finally:
        target.release()


def _draw_textured(ref: _TexReference, mesh: Mesh, clip_from_world: np.ndarray) -> None:
    indices = np.asarray(mesh.indices, dtype=np.int64).reshape(-1)
    if len(indices) == 0:
        return
    positions = np.asarray(mesh.positions, dtype=np.float64)
    n = len(positions)
    model = np.ones((n, 4))
    model[:, : positions.shape[1]] = positions
    colors = (
        np.asarray(mesh.colors, dtype=np.float64)
        if mesh.colors is not None
        else np.tile(np.asarray(mesh.material.color, dtype=np.float64), (n, 1))
    )
    uvs = np.zeros((n, 2)) if mesh.uvs is None else np.asarray(mesh.uvs, dtype=np.float64)
    clip_from_model = clip_from_world @ np.asarray(mesh.world_from_model, dtype=np.float64)
    program = ref.mesh
    _set(program, "clip_from_model", clip_from_model.T.astype(np.float32))
    mt = mesh.material.texture
    _set(program, "textured", np.int32(mt is not None))
    _set(program, "tex", np.int32(0))
    tex = _upload(ref.gl, mt.texture, mt.sampler) if mt is not None else 0
    buffers, content = [], []
    try:
        for name, data in (("a_position", model), ("a_color", colors), ("a_uv", uvs)):
            if name not in program:
                continue
            buffer = ref.ctx.buffer(np.ascontiguousarray(data[indices], dtype=np.float32))
            buffers.append(buffer)
            content.append((buffer, f"{data.shape[1]}f", name))
        vao = ref.ctx.vertex_array(program, content)
        try:
            vao.render(moderngl.TRIANGLES, vertices=len(indices))
            ref.gl.raw.check(f"drawing textured mesh {mesh.name!r}")
        finally:
            vao.release()
    finally:
        for buffer in buffers:
            buffer.release()
        if tex:
            _delete_texture(ref.gl, tex)
