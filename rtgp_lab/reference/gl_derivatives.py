"""The OpenGL reference for screen-space derivatives: dFdx and dFdy as llvmpipe computes them.

``derivatives_gl(scene, width, height)`` draws the scene's meshes (each one glDrawArrays of its
un-indexed triangles, depth test LESS into a depth buffer, the draw's cull mode, no blending)
with a fragment shader that writes, in float32 attachments cleared to −1:

    uv     (dFdx(uv), dFdy(uv))            of the smooth uv varying (zeros without uvs)
    world  (dFdx(w), dFdy(w), 0)           of the smooth world-position varying
    expr   (dFdx(e), dFdy(e), e, prim)     of the non-linear e = EXPRESSION_GLSL(world)
                                           and gl_PrimitiveID plus the draw's first id

``expression(world)`` is e in numpy (float64). Measured (docs/conformance.md R18):
llvmpipe's dFdx and dFdy are fine differences, along the invocation's own row and column
of its 2 × 2 quad, and so is its dFdxCoarse; helper invocations extrapolate the varyings.
Images leave with row 0 = the top row.
"""

from __future__ import annotations

import ctypes
import functools
from dataclasses import dataclass

import moderngl
import numpy as np

from rtgp_lab.reference import _glraw as glr
from rtgp_lab.reference.context import gl_context, make_current
from rtgp_lab.scene.model import Scene

EXPRESSION_GLSL = "sin(3.0 * w.x) * w.z + w.y * w.y"


def expression(world: np.ndarray) -> np.ndarray:
    """e(w) = sin(3·w_x)·w_z + w_y² for world positions (n, 3)."""
    return np.sin(3.0 * world[:, 0]) * world[:, 2] + world[:, 1] ** 2


_VS = """
#version 450 core
uniform mat4 clip_from_model;
uniform mat4 world_from_model;
in vec4 a_position;
in vec2 a_uv;
out vec2 v_uv;
out vec3 v_world;
void main() {
    gl_Position = clip_from_model * a_position;
    vec4 w = world_from_model * a_position;
    v_world = w.xyz / w.w;
    v_uv = a_uv;
}
"""

_FS = f"""
#version 450 core
uniform int prim_base;
in vec2 v_uv;
in vec3 v_world;
layout(location = 0) out vec4 f_uv;
layout(location = 1) out vec4 f_world_x;
layout(location = 2) out vec4 f_world_y;
layout(location = 3) out vec4 f_expr;
void main() {{
    vec3 w = v_world;
    float e = {EXPRESSION_GLSL};
    f_uv = vec4(dFdx(v_uv), dFdy(v_uv));
    vec3 wx = dFdx(w), wy = dFdy(w);
    f_world_x = vec4(wx, 0.0);
    f_world_y = vec4(wy, 0.0);
    f_expr = vec4(dFdx(e), dFdy(e), e, float(gl_PrimitiveID + prim_base));
}}
"""


@dataclass(frozen=True, eq=False)
class GLDerivatives:
    """What the derivative shader wrote; row 0 = the top row, −1 where nothing was drawn.

    Attributes:
        uv: (H, W, 4) float32 dFdx(uv).xy, dFdy(uv).xy.
        world_dx, world_dy: (H, W, 3) float32 dFdx(world), dFdy(world).
        expr: (H, W, 3) float32 dFdx(e), dFdy(e), e.
        prim_id: (H, W) int64 global primitive id of the written fragment, −1 none.
    """

    uv: np.ndarray
    world_dx: np.ndarray
    world_dy: np.ndarray
    expr: np.ndarray
    prim_id: np.ndarray


@functools.lru_cache(maxsize=1)
def _program() -> moderngl.Program:
    return gl_context().program(vertex_shader=_VS, fragment_shader=_FS)


def derivatives_gl(scene: Scene, width: int, height: int) -> GLDerivatives:
    """Draw ``scene`` with the derivative shader (module docstring).

    Raises:
        GLUnavailable: no llvmpipe context.
    """
    ctx = gl_context()
    make_current(ctx)
    raw = glr.GLRaw()
    program = _program()
    attachments = [(glr.RGBA32F, glr.COLOR_ATTACHMENT0 + i) for i in range(4)]
    attachments.append((glr.DEPTH24_STENCIL8, glr.DEPTH_STENCIL_ATTACHMENT))
    fbo = glr.RenderbufferFBO(raw, width, height, attachments, "derivatives_gl")
    try:
        raw.glBindFramebuffer(glr.FRAMEBUFFER, fbo.name)
        raw.glViewport(0, 0, width, height)
        raw.glDepthRange(0.0, 1.0)
        for cap in (glr.SCISSOR_TEST, glr.STENCIL_TEST, glr.MULTISAMPLE, glr.DEPTH_CLAMP,
                    glr.RASTERIZER_DISCARD, glr.FRAMEBUFFER_SRGB):  # fmt: skip
            raw.glDisable(cap)
        for i in range(4):
            raw.glDisablei(glr.BLEND, i)
        raw.glColorMask(1, 1, 1, 1)
        raw.glDepthMask(1)
        for i in range(4):
            raw.glClearBufferfv(glr.COLOR, i, (ctypes.c_float * 4)(-1.0, -1.0, -1.0, -1.0))
        raw.glClearBufferfi(glr.DEPTH_STENCIL, 0, 1.0, 0)
        raw.glEnable(glr.DEPTH_TEST)
        raw.glDepthFunc(glr.LESS)
        raw.glFrontFace(glr.CCW)
        raw.check("derivatives_gl setup")
        cam = scene.camera
        prim_base = 0
        for d, mesh in enumerate(scene.meshes):
            indices = np.asarray(mesh.indices, dtype=np.int64).reshape(-1)
            m = len(indices) // 3
            if m:
                cull = scene.draw_state(d).cull
                if cull == "none":
                    raw.glDisable(glr.CULL_FACE)
                else:
                    raw.glEnable(glr.CULL_FACE)
                    raw.glCullFace(glr.BACK if cull == "back" else glr.FRONT)
                _draw(ctx, program, mesh, cam.clip_from_view @ cam.view_from_world, indices,
                      prim_base)  # fmt: skip
                raw.check(f"derivatives_gl drawing {mesh.name!r}")
            prim_base += m
        raw.glFinish()
        raw.glBindFramebuffer(glr.READ_FRAMEBUFFER, fbo.name)

        def read(i: int) -> np.ndarray:
            raw.glReadBuffer(glr.COLOR_ATTACHMENT0 + i)
            out = raw.read_pixels(width, height, glr.RGBA, glr.FLOAT, (height, width, 4),
                                  np.float32)  # fmt: skip
            return np.ascontiguousarray(out[::-1])

        uv, wx, wy, ex = (read(i) for i in range(4))
        prim = np.where(ex[..., 3] >= 0, ex[..., 3], -1).astype(np.int64)
        return GLDerivatives(uv, wx[..., :3], wy[..., :3], ex[..., :3], prim)
    finally:
        raw.glDisable(glr.CULL_FACE)
        raw.glDisable(glr.DEPTH_TEST)
        fbo.release()


def _draw(ctx: moderngl.Context, program: moderngl.Program, mesh, clip_from_world: np.ndarray,
          indices: np.ndarray, prim_base: int) -> None:  # fmt: skip
    positions = np.asarray(mesh.positions, dtype=np.float64)
    model = np.ones((len(positions), 4))
    model[:, : positions.shape[1]] = positions
    uvs = np.zeros((len(positions), 2)) if mesh.uvs is None else np.asarray(mesh.uvs)
    world_from_model = np.asarray(mesh.world_from_model, dtype=np.float64)
    for name, value in (("clip_from_model", clip_from_world @ world_from_model),
                        ("world_from_model", world_from_model)):  # fmt: skip
        if name in program:
            program[name].write(value.T.astype(np.float32).tobytes())  # type: ignore[union-attr]
    if "prim_base" in program:
        program["prim_base"].value = prim_base  # type: ignore[union-attr]
    buffers = [ctx.buffer(np.ascontiguousarray(a[indices], dtype=np.float32).tobytes())
               for a in (model, uvs)]  # fmt: skip
    content = [(b, f, n) for b, f, n in zip(buffers, ("4f", "2f"), ("a_position", "a_uv"),
                                            strict=True) if n in program]  # fmt: skip
    vao = ctx.vertex_array(program, content)
    try:
        vao.render(moderngl.TRIANGLES, vertices=len(indices))
    finally:
        vao.release()
        for b in buffers:
            b.release()
