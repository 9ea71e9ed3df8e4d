"""The OpenGL reference: a Scene drawn by Mesa llvmpipe through moderngl (headless EGL).

Shapes (H rows, W columns; every image leaves with row 0 = the TOP row, window y = H-1-row):
    GLFrame.color: (H, W, 4) uint8 RGBA8
    GLFrame.depth: (H, W) float32 window depth read from the D24 buffer
    GLFrame.stencil: (H, W) uint8
    GLFrame.prim_id: (H, W) int32 global primitive id of the last fragment written, -1 none
    GLFrame.bary_persp, GLFrame.bary_screen: (H, W, 3) float32, -1 where nothing was written
    GLFrame.frag_coord: (H, W, 4) float32 gl_FragCoord (x, y window y-up, z window, 1/w)

How it draws (the CPU pipeline's contract, docs/conformance.md's harness notes):
    * one EGL context per process, created on first use and kept (``gl_context``);
    * a framebuffer of its own: RGBA8 colour + D24S8 depth-stencil, and with ``fragments``
      three RGBA32F attachments cleared to -1 that record (bary_persp, prim_id),
      (bary_screen, 0) and gl_FragCoord with blending off, so they hold the values of the
      last fragment that passed the stencil and depth tests, the one whose colour was
      written; viewport (0, 0, W, H), depth range [0, 1];
    * every mesh is one glDrawArrays in scene order, its triangles un-indexed (each corner
      its own vertex, so a one-hot vec3 per corner gives the barycentrics) and
      gl_Position = clip_from_model · p, with clip_from_model computed in float64 and sent
      as float32 (identity matrices pass (n, 4) clip positions through exactly);
    * shading by the equations of ``pipeline/shade.py`` (lit() below), evaluated in float32;
      a material texture is sampled with ``texture()`` at the smooth uv and modulates the
      colour as ``pipeline/texturing.py`` says (the albedo for lambert and blinn_phong, the
      interpolated colour otherwise), the texture object set up by
      ``reference/gl_texture.py`` from the sampler; a procedural material's pattern
      (``reference/procedural_glsl.py``) takes the texel's place, its coordinate's
      derivatives from dFdx and dFdy.

``reference/gl_timed.py`` draws the same pictures with the helpers below (state, attributes,
uniforms, ``LIT_GLSL``), everything made once and a program per shading mode, for timing.

What llvmpipe does with this framebuffer (tests/test_reference_gl.py checks it): x and y
are clipped at ±w like z, with no guard band (llvmpipe enables one only without a depth
buffer and with a single RGBA8 colour buffer), by Sutherland–Hodgman in float32 that
interpolates each new vertex from the vertex nearer the plane; a triangle with a NaN or
infinite coordinate draws nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import importlib.metadata
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

import moderngl
import numpy as np

from rtgp_lab.pipeline.lighting import uses_brdf
from rtgp_lab.pipeline.surface import model_tangents
from rtgp_lab.reference import _glraw as glr
from rtgp_lab.reference import gl_shadow, gl_texture
from rtgp_lab.reference.brdf_glsl import BRDF_GLSL, brdf_light_uniforms, brdf_uniforms
from rtgp_lab.reference.context import GLUnavailable as GLUnavailable
from rtgp_lab.reference.context import gl_context, make_current
from rtgp_lab.reference.gl_cubemap import (
    ENVIRONMENT_GLSL,
    bind_environment,
    environment_uniforms,
)
from rtgp_lab.reference.gl_shadow import SHADOW_GLSL
from rtgp_lab.reference.procedural_glsl import PATTERN_CODES, PROCEDURAL_GLSL, SPACE_CODES
from rtgp_lab.reference.surface_glsl import SURFACE_GLSL, SURFACE_UNIT, surface_uniforms
from rtgp_lab.scene.meshes import vertex_normals
from rtgp_lab.scene.model import MAX_LIGHTS, Mesh, Scene, State

#: The sample counts of llvmpipe's framebuffers (it stores a request for 2 as 4: measured,
#: GL_SAMPLES of a renderbuffer made with 2 samples is 4; docs/conformance.md R16).
GL_SAMPLE_COUNTS: tuple[int, ...] = (1, 4)
#: Primitive ids travel through a float32 attachment: exact below 2^24.
MAX_PRIMITIVES = 1 << 24

SHADING_CODES: dict[str, int] = {
    "unlit": 0,
    "flat": 1,
    "gouraud": 2,
    "lambert": 3,
    "blinn_phong": 4,
    "brdf": 5,  # every draw pipeline/lighting.py shades (reference/brdf_glsl.py)
}
_DEPTH_FUNCS = {
    "never": glr.NEVER,
    "less": glr.LESS,
    "equal": glr.EQUAL,
    "lequal": glr.LEQUAL,
    "greater": glr.GREATER,
    "notequal": glr.NOTEQUAL,
    "gequal": glr.GEQUAL,
    "always": glr.ALWAYS,
}
_STENCIL_OPS = {
    "keep": glr.KEEP,
    "zero": glr.ZERO,
    "replace": glr.REPLACE,
    "incr": glr.INCR,
    "incr_wrap": glr.INCR_WRAP,
    "decr": glr.DECR,
    "decr_wrap": glr.DECR_WRAP,
    "invert": glr.INVERT,
}
# blend mode: (src rgb, dst rgb, src alpha, dst alpha), equation FUNC_ADD
_BLEND_FUNCS = {
    "alpha": (glr.SRC_ALPHA, glr.ONE_MINUS_SRC_ALPHA, glr.SRC_ALPHA, glr.ONE_MINUS_SRC_ALPHA),
    "additive": (glr.ONE, glr.ONE, glr.ONE, glr.ONE),
}

#: lit(N, X, base, with_specular) of pipeline/shade.py in GLSL, with its light uniforms; shared
#: by both stages here and by every shader of ``reference/gl_timed.py``.
LIT_GLSL = (
    f"\nconst int MAX_LIGHTS = {MAX_LIGHTS};\n"
    + """uniform vec3 eye;
uniform float ambient;
uniform float specular_weight;
uniform float shininess;
uniform int n_lights;
uniform int light_point[MAX_LIGHTS];      // 0 directional, 1 point
uniform vec3 light_vector[MAX_LIGHTS];    // direction travelled, or position (world)
uniform vec3 light_intensity[MAX_LIGHTS]; // color * intensity

vec3 lit(vec3 N, vec3 X, vec3 base, bool with_specular) {
    vec3 V = normalize(eye - X);
    vec3 diffuse = vec3(ambient);
    vec3 spec = vec3(0.0);
    for (int i = 0; i < n_lights; ++i) {
        vec3 L = light_point[i] == 1 ? normalize(light_vector[i] - X)
                                      : normalize(-light_vector[i]);
        float n_dot_l = dot(N, L);
        diffuse += light_intensity[i] * max(n_dot_l, 0.0);
        if (with_specular && n_dot_l > 0.0) {
            vec3 H = normalize(L + V);
            spec += light_intensity[i] * pow(max(dot(N, H), 0.0), shininess);
        }
    }
    return base * diffuse + specular_weight * spec;
}
"""
)

_VERTEX_SHADER = (
    "#version 330 core\n"
    + LIT_GLSL
    + """
uniform mat4 clip_from_model;
uniform mat4 world_from_model;
uniform mat3 normal_from_model;  // inverse(world_from_model[:3, :3])^T
uniform int shading;             // SHADING_CODES

in vec4 a_position;  // model, homogeneous
in vec4 a_color;     // base colour
in vec3 a_normal;    // model space
in vec3 a_corner;    // one-hot: which corner of its triangle this vertex is
in vec2 a_uv;        // texture coordinates (zeros without a texture)
in vec4 a_tangent;   // model-space tangent and handedness (zeros without a surface map)

out vec4 v_base;
out vec4 v_lit;
flat out vec4 v_lit_flat;
out vec3 v_normal;
out vec3 v_world;
out vec3 v_object;
smooth out vec3 v_bary_persp;
noperspective out vec3 v_bary_screen;
smooth out vec2 v_uv;
smooth out vec4 v_tangent;

void main() {
    gl_Position = clip_from_model * a_position;
    v_uv = a_uv;
    v_tangent = vec4(mat3(world_from_model) * a_tangent.xyz, a_tangent.w);
    vec4 world = world_from_model * a_position;
    v_world = world.xyz / world.w;
    v_object = a_position.xyz / a_position.w;
    v_normal = normalize(normal_from_model * a_normal);
    v_base = a_color;
    vec4 lit_vertex = a_color;
    if (shading == 1 || shading == 2) {
        lit_vertex = vec4(lit(v_normal, v_world, a_color.rgb, true), a_color.a);
    }
    v_lit = lit_vertex;
    v_lit_flat = lit_vertex;
    v_bary_persp = a_corner;
    v_bary_screen = a_corner;
}
"""
)

_FRAGMENT_SHADER = (
    "#version 330 core\n"
    + LIT_GLSL
    + SHADOW_GLSL
    + BRDF_GLSL
    + PROCEDURAL_GLSL
    + ENVIRONMENT_GLSL
    + SURFACE_GLSL
    + """
uniform int proc_space;  // SPACE_CODES: uv, object, world
uniform int shading;
uniform int prim_base;  // global id of the draw's first triangle
uniform int textured;
uniform sampler2D tex;

in vec4 v_base;
in vec4 v_lit;
flat in vec4 v_lit_flat;
in vec3 v_normal;
in vec3 v_world;
in vec3 v_object;
smooth in vec3 v_bary_persp;
noperspective in vec3 v_bary_screen;
smooth in vec2 v_uv;
smooth in vec4 v_tangent;

layout(location = 0) out vec4 f_color;
layout(location = 1) out vec4 f_bary_persp_id;
layout(location = 2) out vec4 f_bary_screen;
layout(location = 3) out vec4 f_frag_coord;

void main() {
    s_map = shadow_visibility(v_world, normalize(v_normal));  // (uniform control flow)
    // The procedural pattern's coordinate and its derivatives, in uniform control flow.
    vec3 q = proc_scale * (proc_space == 0 ? vec3(v_uv, 0.0)
                                           : (proc_space == 1 ? v_object : v_world));
    vec3 dqdx = dFdx(q);
    vec3 dqdy = dFdy(q);
    // The normal, bump or parallax map's lookups, in uniform control flow (SURFACE_GLSL).
    vec4 texel = texture(surface_map, v_uv);
    vec2 du = vec2(surface_step.x, 0.0), dv = vec2(0.0, surface_step.y);
    float dhdi = 0.5 * (texture(surface_map, v_uv + du).r - texture(surface_map, v_uv - du).r);
    float dhdj = 0.5 * (texture(surface_map, v_uv + dv).r - texture(surface_map, v_uv - dv).r);
    vec2 duv_x = dFdx(v_uv), duv_y = dFdy(v_uv);
    vec3 N = normalize(v_normal);
    vec2 uv = v_uv;
    if (surface_kind == 3) {
        uv += surface_shift(surface_frame(N, v_tangent), normalize(eye - v_world), texel.a);
        texel = textureGrad(surface_map, uv, duv_x, duv_y);
    }
    if (surface_kind != 0) {
        N = surface_normal(N, v_tangent, texel, dhdi, dhdj);
    }
    // A uniform condition: texture() runs in uniform control flow (implicit derivatives).
    vec4 t = textured == 1 ? (surface_kind == 3 ? textureGrad(tex, uv, duv_x, duv_y)
                                                : texture(tex, v_uv)) : vec4(1.0);
    if (procedural != 0) {
        t = procedural_colour(q, dqdx, dqdy, proc_space == 0 ? 2 : 3);
    }
    vec4 c;
    if (shading == 0) {
        c = v_base * t;
    } else if (shading == 1) {
        c = v_lit_flat * t;
    } else if (shading == 2) {
        c = v_lit * t;
    } else if (shading == 5) {
        vec4 albedo = v_base * t;
        vec3 rgb = emission + ambient * albedo.rgb;
        c = vec4(rgb + brdf_lit(N, v_world, albedo.rgb), albedo.a);
    } else {
        vec4 albedo = v_base * t;
        c = vec4(lit(N, v_world, albedo.rgb, shading == 4), albedo.a);
    }
    if (environment != 0) {
        c = environment_mixed(c, normalize(v_normal), v_world);
    }
    f_color = c;
    f_bary_persp_id = vec4(v_bary_persp, float(gl_PrimitiveID + prim_base));
    f_bary_screen = vec4(v_bary_screen, 0.0);
    f_frag_coord = gl_FragCoord;
}
"""
)


@dataclass(frozen=True, eq=False)
class GLFrame:
    """What the reference read back; every image has row 0 = the top row.

    Attributes:
        color: (H, W, 4) uint8 RGBA8 colour buffer.
        depth: (H, W) float32 window depth (the D24 value as a float; clear depth elsewhere).
        stencil: (H, W) uint8 stencil buffer.
        renderer: ``GL_RENDERER`` of the context that drew it.
        prim_id: (H, W) int32 global primitive id of the last fragment written, -1 where none
            (only with ``fragments=True``, else None).
        bary_persp: (H, W, 3) float32 perspective-correct barycentrics of that fragment
            relative to its triangle's original corners, -1 where none (or None).
        bary_screen: (H, W, 3) float32 screen-space (noperspective) barycentrics (or None).
        frag_coord: (H, W, 4) float32 gl_FragCoord: x, y in y-up window coordinates, window z,
            1/w_clip; -1 where none (or None).
    """

    color: np.ndarray
    depth: np.ndarray
    stencil: np.ndarray
    renderer: str
    prim_id: np.ndarray | None = None
    bary_persp: np.ndarray | None = None
    bary_screen: np.ndarray | None = None
    frag_coord: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class _Reference:
    """The process's context with its program and raw GL entry points."""

    ctx: moderngl.Context
    program: moderngl.Program
    gl: glr.GLRaw


def centroid_glsl(source: str, storage: str) -> str:
    """``source`` with every interpolated ``storage`` (``out`` in the vertex shader, ``in``
    in the fragment shader) v_ variable declared ``centroid`` (flat ones stay as they are)."""
    return re.sub(
        rf"^(smooth |noperspective )?{storage} (\w+) (v_\w+);",
        lambda m: f"{m.group(1) or ''}centroid {storage} {m.group(2)} {m.group(3)};",
        source,
        flags=re.MULTILINE,
    )


@functools.lru_cache(maxsize=1)
def _centroid_program() -> moderngl.Program:
    return gl_context().program(vertex_shader=centroid_glsl(_VERTEX_SHADER, "out"),
                                fragment_shader=centroid_glsl(_FRAGMENT_SHADER, "in"))  # fmt: skip


def _reference() -> _Reference:
    """The cached reference, with its context made current: another EGL user in the process
    (pyvista's VTK renders off-screen through EGL too) may have made its own current."""
    ref = _create_reference()
    make_current(ref.ctx)
    return ref


@functools.lru_cache(maxsize=1)
def _create_reference() -> _Reference:
    ctx = gl_context()
    program = ctx.program(vertex_shader=_VERTEX_SHADER, fragment_shader=_FRAGMENT_SHADER)
    return _Reference(ctx=ctx, program=program, gl=glr.GLRaw())


def gl_info() -> dict[str, Any]:
    """What to record beside any result obtained from the reference.

    Returns:
        renderer, vendor, version, subpixel_bits (GL_SUBPIXEL_BITS), max_renderbuffer_size,
        max_samples, moderngl version and the LP_NUM_THREADS environment variable (None when
        unset, llvmpipe then uses one thread per core).
    """
    info = gl_context().info
    return {
        "renderer": info["GL_RENDERER"],
        "vendor": info["GL_VENDOR"],
        "version": info["GL_VERSION"],
        "subpixel_bits": info.get("GL_SUBPIXEL_BITS"),
        "max_renderbuffer_size": info.get("GL_MAX_RENDERBUFFER_SIZE"),
        "max_samples": info.get("GL_MAX_SAMPLES"),
        "moderngl": importlib.metadata.version("moderngl"),
        "lp_num_threads": os.environ.get("LP_NUM_THREADS"),
    }


def render_gl(
    scene: Scene,
    width: int,
    height: int,
    *,
    fragments: bool = False,
    samples: int = 1,
    sample_mask: int | None = None,
    centroid: bool = False,
) -> GLFrame:
    """Draw ``scene`` with OpenGL (llvmpipe) and read the buffers back.

    Args:
        scene: the frame to draw; at most ``MAX_LIGHTS`` lights.
        width: viewport width in pixels, 1 ≤ width ≤ GL_MAX_RENDERBUFFER_SIZE.
        height: viewport height in pixels, likewise.
        fragments: also read prim_id, barycentrics and gl_FragCoord of the visible fragments.
        samples: 1, or 4 for multisampled renderbuffers (GL_MULTISAMPLE on) resolved by
            glBlitFramebuffer into a single-sampled framebuffer before the read (colour:
            the average of the samples; depth and stencil: one sample, NEAREST).
        sample_mask: glSampleMaski(0, mask) with GL_SAMPLE_MASK on: only these samples
            are written (``samples_gl`` draws one sample at a time with it; llvmpipe's
            centroid then sees the masked coverage).
        centroid: the shaders' varyings declared ``centroid`` (flat ones excepted).

    Returns:
        The GLFrame; row 0 of every image is the top row of the window.

    Raises:
        GLUnavailable: no llvmpipe context.
        ValueError: bad size, too many lights or primitives, indices out of range, a
            sample count llvmpipe does not have.
    """
    if scene.passes:  # each pass a frame of its own (gl_passes.py)
        from rtgp_lab.reference.gl_passes import render_passes_gl

        return render_passes_gl(scene, width, height, render_gl, fragments=fragments,
                                samples=samples, sample_mask=sample_mask,
                                centroid=centroid)  # fmt: skip
    ref = _reference()
    width, height = check_frame(ref.ctx, scene, width, height, "render_gl")
    if samples not in GL_SAMPLE_COUNTS:
        raise ValueError(
            f"render_gl: samples must be one of {', '.join(map(str, GL_SAMPLE_COUNTS))} "
            f"(llvmpipe's sample counts), got {samples!r}"
        )
    if centroid:
        ref = replace(ref, program=_centroid_program())
    with _drawn(ref, scene, width, height, 3 if fragments else 0, samples, sample_mask) as fbo:
        return fbo.read(str(ref.ctx.info["GL_RENDERER"]))


@contextlib.contextmanager
def _drawn(
    ref: _Reference,
    scene: Scene,
    width: int,
    height: int,
    n_float: int,
    samples: int,
    sample_mask: int | None,
) -> Iterator[Framebuffer]:
    """The single-sampled framebuffer holding ``scene`` as drawn (and resolved when
    ``samples`` > 1), bound for reading; released afterwards."""
    fbo = Framebuffer(ref.gl, width, height, n_float=n_float, what="render_gl", samples=samples)
    resolved = None
    shadow_objects: list[Any] = []
    try:
        shadow_uniforms, shadow_objects = gl_shadow.depth_pass(
            ref.ctx, ref.gl, scene, fbo.set_draw_state, functools.partial(_draw_mesh, ref)
        )
        fbo.bind_and_clear(scene)
        set_uniforms(ref.program, shadow_uniforms)
        if sample_mask is not None:
            ref.gl.glEnable(glr.SAMPLE_MASK)
            ref.gl.glSampleMaski(0, int(sample_mask))
        set_uniforms(ref.program, light_uniforms(scene))
        set_uniforms(ref.program, brdf_light_uniforms(scene))
        prim_base = 0
        for draw_id, mesh in enumerate(scene.meshes):
            fbo.set_draw_state(scene.draw_state(draw_id))
            _draw_mesh(ref, scene, mesh, prim_base)
            prim_base += len(mesh.indices)
        ref.gl.glDisable(glr.SAMPLE_MASK)
        if samples == 1:
            fbo.finish_and_bind_read()
            yield fbo
        else:
            resolved = Framebuffer(ref.gl, width, height, n_float=n_float, what="render_gl")
            fbo.resolve_into(resolved)
            resolved.finish_and_bind_read()
            yield resolved
    finally:
        fbo.release()
        if resolved is not None:
            resolved.release()
        for obj in shadow_objects:
            obj.release()


def samples_gl(scene: Scene, width: int, height: int, samples: int = 4) -> np.ndarray:
    """Each sample's primitive id as llvmpipe draws ``scene`` multisampled.

    Sample k is drawn alone (sample mask 1 << k) into float attachments cleared to −1; the
    blit's resolve averages the N samples, so with the others at −1 the sample's value is
    v_k = N·avg + (N − 1) (exact in float32 for primitive ids below 2^22).

    Returns:
        (H, W, N) int32 primitive id of the fragment written last at each sample, −1 none;
        row 0 the top row.
    """
    ref = _reference()
    width, height = check_frame(ref.ctx, scene, width, height, "samples_gl")
    if samples not in GL_SAMPLE_COUNTS[1:]:
        raise ValueError(f"samples_gl: samples must be one of {GL_SAMPLE_COUNTS[1:]}, "
                         f"got {samples!r}")  # fmt: skip
    out = np.empty((height, width, samples), dtype=np.int32)
    for k in range(samples):
        with _drawn(ref, scene, width, height, 3, samples, 1 << k) as fbo:
            avg = fbo.read_color(1, glr.FLOAT, np.float32)[::-1, :, 3].astype(np.float64)
        out[..., k] = np.rint(samples * avg + (samples - 1)).astype(np.int32)
    return out


def gl_sample_positions(samples: int = 4) -> list[tuple[float, float]]:
    """llvmpipe's sample positions for a ``samples``-sample framebuffer
    (glGetMultisamplefv): (x, y) from the pixel's lower-left corner, y up."""
    ref = _reference()
    fbo = Framebuffer(ref.gl, 1, 1, n_float=0, what="gl_sample_positions", samples=samples)
    try:
        return fbo.sample_positions()
    finally:
        fbo.release()


def check_frame(
    ctx: moderngl.Context, scene: Scene, width: int, height: int, what: str
) -> tuple[int, int]:
    """Check a frame's size, lights and triangle count against the reference's limits.

    Args:
        ctx: the reference context (its GL_MAX_RENDERBUFFER_SIZE and GL_MAX_VIEWPORT_DIMS).
        scene: the frame to draw.
        width, height: the requested viewport in pixels.
        what: the caller, named in the message.

    Returns:
        (width, height) as Python ints.

    Raises:
        ValueError: bad size, more than ``MAX_LIGHTS`` lights or ``MAX_PRIMITIVES`` triangles.
    """
    limit = int(min(ctx.info["GL_MAX_RENDERBUFFER_SIZE"], *ctx.info["GL_MAX_VIEWPORT_DIMS"]))
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, int | np.integer) or not 1 <= value <= limit:
            raise ValueError(f"{what}: {name} must be an integer in [1, {limit}], got {value!r}")
    if len(scene.lights) > MAX_LIGHTS:
        raise ValueError(f"{what}: at most {MAX_LIGHTS} lights, the scene has {len(scene.lights)}")
    if sum(len(m.indices) for m in scene.meshes) > MAX_PRIMITIVES:
        raise ValueError(f"{what}: more than {MAX_PRIMITIVES} triangles")
    return int(width), int(height)


class Framebuffer(glr.RenderbufferFBO):
    """A framebuffer object: RGBA8 + D24S8, and ``n_float`` RGBA32F colour attachments.

    Args:
        gl: the raw entry points (the reference context current).
        width, height: size of every attachment in pixels.
        n_float: RGBA32F attachments after the RGBA8 one (0, or 3 for the fragment records).
        what: named in the error when the framebuffer is incomplete.
    """

    def __init__(
        self,
        gl: glr.GLRaw,
        width: int,
        height: int,
        n_float: int,
        what: str = "render_gl",
        samples: int = 1,
    ) -> None:
        self.n_float = n_float
        formats = [glr.RGBA8] + [glr.RGBA32F] * n_float
        attachments = [(f, glr.COLOR_ATTACHMENT0 + i) for i, f in enumerate(formats)]
        attachments.append((glr.DEPTH24_STENCIL8, glr.DEPTH_STENCIL_ATTACHMENT))
        super().__init__(gl, width, height, attachments, what, samples)

    def resolve_into(self, target: Framebuffer) -> None:
        """glBlitFramebuffer of every attachment into the single-sampled ``target`` of the
        same size: the multisample resolve (colour averaged, depth and stencil NEAREST)."""
        gl, w, h = self.gl, self.width, self.height
        gl.glFinish()
        gl.glBindFramebuffer(glr.READ_FRAMEBUFFER, self.name)
        gl.glBindFramebuffer(glr.DRAW_FRAMEBUFFER, target.name)
        for i in range(1 + self.n_float):
            gl.glReadBuffer(glr.COLOR_ATTACHMENT0 + i)
            only = np.zeros(1 + self.n_float, dtype=np.uint32)  # GL_NONE elsewhere
            only[i] = glr.COLOR_ATTACHMENT0 + i
            gl.glDrawBuffers(len(only), only.ctypes.data)
            gl.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, glr.COLOR_BUFFER_BIT, glr.NEAREST)
        everything = np.array([glr.COLOR_ATTACHMENT0 + i for i in range(1 + self.n_float)],
                              dtype=np.uint32)  # fmt: skip
        gl.glDrawBuffers(len(everything), everything.ctypes.data)
        depth_stencil = glr.DEPTH_BUFFER_BIT | glr.STENCIL_BUFFER_BIT
        gl.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, depth_stencil, glr.NEAREST)
        gl.check("multisample resolve (glBlitFramebuffer)")

    def bind_and_clear(self, scene: Scene) -> None:
        """Bind and clear every attachment with the scene's clear values."""
        gl, state = self.gl, scene.state
        gl.glBindFramebuffer(glr.FRAMEBUFFER, self.name)
        gl.glViewport(0, 0, self.width, self.height)
        gl.glDepthRange(0.0, 1.0)
        for cap in (
            glr.SCISSOR_TEST,
            glr.DEPTH_CLAMP,
            glr.RASTERIZER_DISCARD,
            glr.POLYGON_OFFSET_FILL,
            glr.MULTISAMPLE,
            glr.FRAMEBUFFER_SRGB,
            glr.SAMPLE_MASK,
        ):
            gl.glDisable(cap)
        if self.samples > 1:
            gl.glEnable(glr.MULTISAMPLE)
        gl.glProvokingVertex(glr.LAST_VERTEX_CONVENTION)
        # Clear with every write mask open.
        gl.glColorMask(1, 1, 1, 1)
        gl.glDepthMask(1)
        gl.glStencilMask(0xFF)
        gl.glClearBufferfv(glr.COLOR, 0, _floats(state.clear_color))
        for i in range(1, 1 + self.n_float):
            gl.glClearBufferfv(glr.COLOR, i, _floats((-1.0, -1.0, -1.0, -1.0)))
        gl.glClearBufferfi(glr.DEPTH_STENCIL, 0, float(state.clear_depth), int(state.clear_stencil))
        gl.check("clear")

    def set_draw_state(self, state: State) -> None:
        """The fixed-function state of the next draw call (cull, depth, stencil, colour mask,
        blend)."""
        gl = self.gl
        # Culling: counter-clockwise front faces (GL §14.6.1).
        gl.glFrontFace(glr.CCW)
        if state.cull == "none":
            gl.glDisable(glr.CULL_FACE)
        else:
            gl.glEnable(glr.CULL_FACE)
            gl.glCullFace(glr.BACK if state.cull == "back" else glr.FRONT)
        # Depth: "false" disables the test, and with it depth writes.
        if state.depth_test == "false":
            gl.glDisable(glr.DEPTH_TEST)
        else:
            gl.glEnable(glr.DEPTH_TEST)
            gl.glDepthFunc(_DEPTH_FUNCS[state.depth_test])
        gl.glDepthMask(1 if state.depth_write else 0)
        # Stencil: each face's own state (two-sided stencil, glStencil*Separate).
        if state.stencil.enabled:
            gl.glEnable(glr.STENCIL_TEST)
            for face, st in ((glr.FRONT, state.stencil), (glr.BACK, state.stencil.back_face)):
                gl.glStencilFuncSeparate(face, _DEPTH_FUNCS[st.func], int(st.ref),
                                         int(st.mask) & 0xFFFFFFFF)  # fmt: skip
                gl.glStencilOpSeparate(face, _STENCIL_OPS[st.fail], _STENCIL_OPS[st.depth_fail],
                                       _STENCIL_OPS[st.depth_pass])  # fmt: skip
                gl.glStencilMaskSeparate(face, int(st.write_mask) & 0xFFFFFFFF)
        else:
            gl.glDisable(glr.STENCIL_TEST)
        # Colour mask: the RGBA8 target's channels; the float records (primitive id,
        # barycentrics) are written with any of them, as ours are (pipeline/merge.py).
        gl.glColorMaski(0, *(1 if c else 0 for c in state.color_mask))
        written = 1 if any(state.color_mask) else 0
        for i in range(1, 1 + self.n_float):
            gl.glColorMaski(i, written, written, written, written)
        # Blending on the RGBA8 target only; the float records are plain writes.
        for i in range(1, 1 + self.n_float):
            gl.glDisablei(glr.BLEND, i)
        if state.blend == "none":
            gl.glDisablei(glr.BLEND, 0)
        else:
            gl.glEnablei(glr.BLEND, 0)
            gl.glBlendEquation(glr.FUNC_ADD)
            gl.glBlendFuncSeparate(*_BLEND_FUNCS[state.blend])
        gl.check("state setup")

    def read_color(
        self, i: int = 0, gl_type: int = glr.UNSIGNED_BYTE, dtype: type = np.uint8
    ) -> np.ndarray:
        """Colour attachment ``i`` as read (bottom row first): (H, W, 4) of ``dtype``."""
        self.gl.glReadBuffer(glr.COLOR_ATTACHMENT0 + i)
        return self.gl.read_pixels(
            self.width, self.height, glr.RGBA, gl_type, (self.height, self.width, 4), dtype
        )

    def read_depth(self) -> np.ndarray:
        """The depth buffer as read (bottom row first): (H, W) float32 window depth."""
        shape = (self.height, self.width)
        return self.gl.read_pixels(
            self.width, self.height, glr.DEPTH_COMPONENT, glr.FLOAT, shape, np.float32
        )

    def finish_and_bind_read(self) -> None:
        """glFinish, then bind this framebuffer for reading."""
        self.gl.glFinish()
        self.gl.glBindFramebuffer(glr.READ_FRAMEBUFFER, self.name)

    def read(self, renderer: str) -> GLFrame:
        """Read every attachment, flipped to row 0 = top."""
        gl, w, h = self.gl, self.width, self.height
        self.finish_and_bind_read()
        rgba = self.read_color()[::-1]
        depth = self.read_depth()[::-1]
        stencil = gl.read_pixels(w, h, glr.STENCIL_INDEX, glr.UNSIGNED_BYTE, (h, w), np.uint8)
        extra: dict[str, np.ndarray] = {}
        if self.n_float:
            persp_id = self.read_color(1, glr.FLOAT, np.float32)[::-1]
            screen = self.read_color(2, glr.FLOAT, np.float32)[::-1]
            extra["prim_id"] = np.ascontiguousarray(persp_id[..., 3]).astype(np.int32)
            extra["bary_persp"] = np.ascontiguousarray(persp_id[..., :3])
            extra["bary_screen"] = np.ascontiguousarray(screen[..., :3])
            extra["frag_coord"] = np.ascontiguousarray(
                self.read_color(3, glr.FLOAT, np.float32)[::-1]
            )
        return GLFrame(
            color=np.ascontiguousarray(rgba),
            depth=np.ascontiguousarray(depth),
            stencil=np.ascontiguousarray(stencil[::-1]),
            renderer=renderer,
            **extra,
        )


def _floats(values: tuple[float, ...]) -> Any:
    return (ctypes.c_float * 4)(*(float(v) for v in values))


def light_uniforms(scene: Scene) -> dict[str, np.ndarray | np.generic]:
    """The uniforms of ``LIT_GLSL`` that belong to the scene: lights (world space,
    I = color · intensity) and the eye.

    Returns:
        n_lights (int32), light_point (MAX_LIGHTS,) int32, light_vector and light_intensity
        (MAX_LIGHTS, 3) float32, eye (3,) float32.
    """
    point = np.zeros(MAX_LIGHTS, dtype=np.int32)
    vector = np.zeros((MAX_LIGHTS, 3), dtype=np.float32)
    intensity = np.zeros((MAX_LIGHTS, 3), dtype=np.float32)
    for i, light in enumerate(scene.lights):
        point[i] = 1 if light.kind == "point" else 0
        vector[i] = light.vector
        intensity[i] = np.asarray(light.color, dtype=np.float64) * light.intensity
    eye = np.linalg.inv(np.asarray(scene.camera.view_from_world, dtype=np.float64))[:3, 3]
    return {
        "n_lights": np.int32(len(scene.lights)),
        "light_point": point,
        "light_vector": vector,
        "light_intensity": intensity,
        "eye": eye.astype(np.float32),
    }


def set_uniforms(program: moderngl.Program, values: dict[str, np.ndarray | np.generic]) -> None:
    """Write each value to the program's uniform of that name (see ``uniform_bytes``)."""
    for member, data in uniform_bytes(program, values):
        member.write(data)


def uniform_bytes(
    program: moderngl.Program, values: dict[str, np.ndarray | np.generic]
) -> list[tuple[moderngl.Uniform, bytes]]:
    """(uniform, bytes) pairs ready to write; uniforms the GLSL compiler removed (unused)
    are not in the program and are skipped."""
    out = []
    for name, value in values.items():
        if name in program:
            member = program[name]
            assert isinstance(member, moderngl.Uniform)
            out.append((member, np.ascontiguousarray(value).tobytes()))
    return out


def shading_mode(scene: Scene, mesh: Mesh) -> str:
    """The mesh's shading mode with ``auto`` resolved (blinn_phong with lights, else unlit)."""
    mode = mesh.material.shading
    if mode == "auto":
        mode = "blinn_phong" if scene.lights else "unlit"
    return mode


@dataclass(frozen=True, eq=False)
class MeshAttributes:
    """One mesh's vertex attributes as the reference sends them (n vertices, m triangles).

    Attributes:
        mode: the shading mode (``auto`` resolved).
        indices: (m, 3) int64 triangle corners, each in [0, n).
        position: (n, 4) float64 homogeneous model positions (w = 1 when given as xyz).
        color: (n, 4) float64 base colours (the material colour without vertex colours).
        normal: (n, 3) float64 model-space normals (the mesh's, or area-weighted vertex
            normals when it has none); zeros for unlit meshes without an environment.
        uv: (n, 2) float64 texture coordinates, zeros without them.
        tangent: (n, 4) float64 model-space tangents and handedness of a material with a
            normal, bump or parallax map (``pipeline/surface.model_tangents``), zeros otherwise.
    """

    mode: str
    indices: np.ndarray
    position: np.ndarray
    color: np.ndarray
    normal: np.ndarray
    uv: np.ndarray
    tangent: np.ndarray


def mesh_attributes(scene: Scene, mesh: Mesh, what: str = "render_gl") -> MeshAttributes:
    """The mesh's attributes (``MeshAttributes``).

    Raises:
        ValueError: an index outside [0, n) (``what`` names the caller).
    """
    indices = np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)
    positions = np.asarray(mesh.positions, dtype=np.float64)
    n = len(positions)
    if len(indices) and (indices.min() < 0 or indices.max() >= n):
        raise ValueError(f"{what}: mesh {mesh.name!r} has indices outside [0, {n})")
    mode = shading_mode(scene, mesh)
    model = np.ones((n, 4))
    model[:, : positions.shape[1]] = positions
    colors = (
        np.asarray(mesh.colors, dtype=np.float64)
        if mesh.colors is not None
        else np.tile(np.asarray(mesh.material.color, dtype=np.float64), (n, 1))
    )
    normals = np.zeros((n, 3))
    if mode != "unlit" or mesh.material.environment is not None:
        normals = (
            np.asarray(mesh.normals, dtype=np.float64)
            if mesh.normals is not None
            else vertex_normals(positions[:, :3], indices)
        )
    uvs = np.zeros((n, 2)) if mesh.uvs is None else np.asarray(mesh.uvs, dtype=np.float64)
    tangents = np.zeros((n, 4)) if mesh.material.surface is None else model_tangents(mesh)
    return MeshAttributes(mode, indices, model, colors, normals, uvs, tangents)


def draw_uniforms(scene: Scene, mesh: Mesh, mode: str) -> dict[str, np.ndarray | np.generic]:
    """The per-draw uniforms: transforms computed in float64 and sent as float32
    (column-major for GLSL), and the material's lighting constants.

    Returns:
        clip_from_model, world_from_model (4, 4) and normal_from_model (3, 3) float32,
        transposed; ambient, specular_weight, shininess float32.
    """
    cam = scene.camera
    world_from_model = np.asarray(mesh.world_from_model, dtype=np.float64)
    clip_from_model = cam.clip_from_view @ cam.view_from_world @ world_from_model
    lit = mode != "unlit" or mesh.material.environment is not None
    normal_from_model = np.linalg.inv(world_from_model[:3, :3]).T if lit else np.eye(3)
    return {
        "clip_from_model": clip_from_model.T.astype(np.float32),
        "world_from_model": world_from_model.T.astype(np.float32),
        "normal_from_model": normal_from_model.T.astype(np.float32),
        "ambient": np.float32(mesh.material.ambient),
        "specular_weight": np.float32(mesh.material.specular),
        "shininess": np.float32(mesh.material.shininess),
    }


def procedural_uniforms(mesh: Mesh) -> dict[str, np.ndarray | np.generic]:
    """The uniforms of ``PROCEDURAL_GLSL`` for the mesh's material (procedural 0: none)."""
    mp = mesh.material.procedural
    if mp is None:
        return {"procedural": np.int32(0)}
    return {
        "procedural": np.int32(PATTERN_CODES[mp.pattern]),
        "proc_space": np.int32(SPACE_CODES[mp.space]),
        "proc_scale": np.float32(mp.scale),
        "proc_octaves": np.int32(mp.octaves),
        "proc_filtered": np.int32(mp.filtered),
        "proc_color_a": np.asarray(mp.color_a, dtype=np.float32),
        "proc_color_b": np.asarray(mp.color_b, dtype=np.float32),
    }


def _draw_mesh(ref: _Reference, scene: Scene, mesh: Mesh, prim_base: int) -> None:
    """One draw call: the mesh's triangles un-indexed, with its uniforms."""
    attrs = mesh_attributes(scene, mesh)
    m = len(attrs.indices)
    if m == 0:
        return
    # Vertex attributes, one row per triangle corner.
    flat = attrs.indices.reshape(-1)
    attributes = {
        "a_position": attrs.position[flat],
        "a_color": attrs.color[flat],
        "a_normal": attrs.normal[flat],
        "a_corner": np.tile(np.eye(3), (m, 1)),
        "a_uv": attrs.uv[flat],
        "a_tangent": attrs.tangent[flat],
    }
    program = ref.program
    mt = mesh.material.texture
    brdf = uses_brdf(scene, attrs.mode)
    if brdf:
        set_uniforms(program, brdf_uniforms(mesh.material, attrs.mode))
    set_uniforms(
        program,
        {
            **draw_uniforms(scene, mesh, attrs.mode),
            "shading": np.int32(SHADING_CODES["brdf" if brdf else attrs.mode]),
            "prim_base": np.int32(prim_base),
            "textured": np.int32(mt is not None),
            **procedural_uniforms(mesh),
            **environment_uniforms(mesh.material.environment, scene.camera.view_from_world),
            **surface_uniforms(mesh),
        },
    )
    cube = None
    if mesh.material.environment is not None:  # its own unit, before the 2D textures' uploads
        cube = bind_environment(mesh.material.environment, scene.camera.view_from_world)
    surface_map = None
    if mesh.material.surface is not None:  # uploaded through unit 0, then on its own unit
        ms = mesh.material.surface.map
        surface_map = gl_texture.bind_texture(ms.texture, ms.sampler, SURFACE_UNIT)
    texture = None
    if mt is not None:
        texture = gl_texture.bind_texture(mt.texture, mt.sampler)
        set_uniforms(program, {"tex": np.int32(0)})

    buffers = []
    content = []
    for name, data in attributes.items():
        if name not in program:
            continue
        buffer = ref.ctx.buffer(np.ascontiguousarray(data, dtype=np.float32).tobytes())
        buffers.append(buffer)
        content.append((buffer, f"{data.shape[1]}f", name))
    vao = ref.ctx.vertex_array(program, content)
    try:
        vao.render(moderngl.TRIANGLES, vertices=3 * m)
        ref.gl.check(f"drawing mesh {mesh.name!r}")
    finally:
        vao.release()
        for buffer in buffers:
            buffer.release()
        for bound in (texture, surface_map, cube):
            if bound is not None:
                bound.release()
