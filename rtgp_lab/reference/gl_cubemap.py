"""The OpenGL reference for cube-map sampling: samplerCube on llvmpipe, read back exactly.

``sample_cube_gl(cube, sampler, directions, lod, seamless)`` uploads the six faces (every
level, glTexImage2D on GL_TEXTURE_CUBE_MAP_POSITIVE_X + k), sets GL_TEXTURE_CUBE_MAP_SEAMLESS
as asked, and draws one full-viewport quad over a W × H grid of pixels, one per direction:
pixel (x, y) (window, y up) fetches direction n = y·W + x and its lod from an RGBA32F texture
(texelFetch, no filtering) and writes textureLod(cube, r, lod) into an RGBA8 attachment (the
colour the comparison is made on) and an RGBA32F one (the unquantized value). A float32 cube
map whose texels hold (face, i, j, level) read with NEAREST tells the face and texel GL chose.
"""

from __future__ import annotations

import ctypes
import functools

import moderngl
import numpy as np

from rtgp_lab.gi.cubemap import CubeMap, check_directions
from rtgp_lab.reference import _glraw as glr
from rtgp_lab.reference.context import make_current
from rtgp_lab.reference.gl_fxaa import FULLSCREEN_TRIANGLE_VS
from rtgp_lab.reference.gl_texture import (
    TEXTURE0,
    TEXTURE_WRAP_S,
    TEXTURE_WRAP_T,
    _create_reference,
    new_texture,
    set_filtering,
    tex_image,
)
from rtgp_lab.texture.sampler import Sampler

TEXTURE_CUBE_MAP, CUBE_MAP_POSITIVE_X = 0x8513, 0x8515
TEXTURE_WRAP_R, CLAMP_TO_EDGE = 0x8072, 0x812F
TEXTURE_CUBE_MAP_SEAMLESS = 0x884F

_FS = """
#version 450 core
uniform samplerCube cube;
uniform sampler2D dirs;
layout(location = 0) out vec4 f_color;
layout(location = 1) out vec4 f_value;
void main() {
    vec4 d = texelFetch(dirs, ivec2(gl_FragCoord.xy), 0);
    vec4 c = textureLod(cube, d.xyz, d.w);
    f_color = c;
    f_value = c;
}
"""


@functools.lru_cache(maxsize=1)
def _program() -> moderngl.Program:
    ref = _create_reference()
    return ref.ctx.program(vertex_shader=FULLSCREEN_TRIANGLE_VS, fragment_shader=_FS)


def _upload(cube: CubeMap, sampler: Sampler) -> int:
    """A GL cube-map object with every level of every face and ``sampler``'s filters."""
    gl = _create_reference().gl
    name = new_texture(gl, TEXTURE_CUBE_MAP)
    for k, face in enumerate(cube.faces):
        for level, texels in enumerate(face.levels):
            tex_image(gl, CUBE_MAP_POSITIVE_X + k, level, texels, cube.format == "rgba8")
    set_filtering(gl, TEXTURE_CUBE_MAP, cube.n_levels, sampler)
    for wrap in (TEXTURE_WRAP_S, TEXTURE_WRAP_T, TEXTURE_WRAP_R):
        gl.fn.glTexParameteri(TEXTURE_CUBE_MAP, wrap, CLAMP_TO_EDGE)
    gl.raw.check("cube map upload")
    return name


def sample_cube_gl(
    cube: CubeMap,
    sampler: Sampler,
    directions: np.ndarray,
    lod: float | np.ndarray = 0.0,
    *,
    seamless: bool = True,
    width: int = 64,
) -> tuple[np.ndarray, np.ndarray]:
    """textureLod(cube, r, lod) per direction on llvmpipe (module docstring).

    Args:
        cube: the faces to upload; sampler: its filters and LOD bias / clamps (the wrap
            modes are CLAMP_TO_EDGE, as seamless filtering ignores them anyway).
        directions: (n, 3) directions (sent as float32); lod: scalar or (n,).
        seamless: GL_TEXTURE_CUBE_MAP_SEAMLESS enabled.
        width: pixels per row of the grid the directions are laid out on.

    Returns:
        ((n, 4) uint8 the RGBA8 colour, (n, 4) float32 the value before quantization).

    Raises:
        GLUnavailable: no llvmpipe context.
    """
    d = check_directions(directions)
    n = len(d)
    lods = np.broadcast_to(np.asarray(lod, dtype=np.float64), n)
    ref = _create_reference()
    make_current(ref.ctx)
    ctx = ref.ctx
    w = max(1, min(int(width), n))
    h = max(1, -(-n // w))
    grid = np.zeros((h * w, 4), np.float32)
    grid[:, 2] = 1.0  # the unused pixels look along +z
    grid[:n, :3], grid[:n, 3] = d, lods
    program = _program()
    dirs = ctx.texture((w, h), 4, grid.tobytes(), dtype="f4")
    dirs.filter = (moderngl.NEAREST, moderngl.NEAREST)
    raw = ref.gl.raw
    target = glr.RenderbufferFBO(raw, w, h, [(glr.RGBA8, glr.COLOR_ATTACHMENT0),
                                             (glr.RGBA32F, glr.COLOR_ATTACHMENT0 + 1)],
                                 "sample_cube_gl")  # fmt: skip
    tex = _upload(cube, sampler)
    try:
        raw.glBindFramebuffer(glr.FRAMEBUFFER, target.name)
        raw.glViewport(0, 0, w, h)
        for cap in (glr.SCISSOR_TEST, glr.BLEND, glr.DEPTH_TEST, glr.CULL_FACE):
            raw.glDisable(cap)
        (raw.glEnable if seamless else raw.glDisable)(TEXTURE_CUBE_MAP_SEAMLESS)
        dirs.use(location=1)
        ref.gl.fn.glActiveTexture(TEXTURE0)
        ref.gl.fn.glBindTexture(TEXTURE_CUBE_MAP, tex)
        program["cube"].value = 0  # type: ignore[union-attr]
        program["dirs"].value = 1  # type: ignore[union-attr]
        vao = ctx.vertex_array(program, [])
        try:
            vao.render(moderngl.TRIANGLES, vertices=3)
            raw.check("sample_cube_gl draw")
            raw.glFinish()
            raw.glBindFramebuffer(glr.READ_FRAMEBUFFER, target.name)
            raw.glReadBuffer(glr.COLOR_ATTACHMENT0)
            rgba = raw.read_pixels(w, h, glr.RGBA, glr.UNSIGNED_BYTE, (h, w, 4), np.uint8)
            raw.glReadBuffer(glr.COLOR_ATTACHMENT0 + 1)
            val = raw.read_pixels(w, h, glr.RGBA, glr.FLOAT, (h, w, 4), np.float32)
        finally:
            vao.release()
    finally:
        raw.glDisable(TEXTURE_CUBE_MAP_SEAMLESS)
        t = ctypes.c_uint(tex)
        ref.gl.fn.glDeleteTextures(1, ctypes.byref(t))
        target.release()
        dirs.release()
    return rgba.reshape(-1, 4)[:n].copy(), val.reshape(-1, 4)[:n].copy()
